#include "player/play_error.h"

namespace diorama::play {

const char* code_id(PlayCode c) {
  switch (c) {
#define DIORAMA_X(name, code, status, summary) case PlayCode::name: return code;
    DIORAMA_PLAY_ERRORS(DIORAMA_X)
#undef DIORAMA_X
  }
  return "E07??";
}

int exit_status(PlayCode c) {
  switch (c) {
#define DIORAMA_X(name, code, status, summary) case PlayCode::name: return status;
    DIORAMA_PLAY_ERRORS(DIORAMA_X)
#undef DIORAMA_X
  }
  return 1;
}

const char* code_summary(PlayCode c) {
  switch (c) {
#define DIORAMA_X(name, code, status, summary) case PlayCode::name: return summary;
    DIORAMA_PLAY_ERRORS(DIORAMA_X)
#undef DIORAMA_X
  }
  return "";
}

std::string format_error(const PlayError& e) {
  std::string out = e.where.empty() ? std::string("diorama-play") : e.where;
  out += ": error[";
  out += code_id(e.code);
  out += "]: ";
  out += e.message;
  return out;
}

}  // namespace diorama::play
