// Errors of the player, as values: a stable code, the file or flag it concerns, and a sentence
// for the person who ran it. Only main() prints them or turns them into an exit status.
#pragma once

#include <string>

#include "common/result.h"

namespace diorama::play {

// X(name, code, exit status, summary). Codes are stable and listed in docs/diagnostics.md;
// a new one is added at the end of its group, never renumbered.
#define DIORAMA_PLAY_ERRORS(X)                                                            \
  X(Usage, "E0700", 2, "bad command line")                                               \
  X(PackRead, "E0701", 1, "the pack file cannot be opened or read")                      \
  X(PackInvalid, "E0702", 1, "the pack file failed verification")                        \
  X(NoContext, "E0703", 1, "no OpenGL 3.3 core context could be created")                \
  X(Gl, "E0704", 1, "an OpenGL call failed (shader, framebuffer, resource)")             \
  X(Output, "E0705", 1, "an output file cannot be written")                              \
  X(Video, "E0706", 1, "ffmpeg is missing or failed while encoding")                     \
  X(UnknownCamera, "E0707", 1, "--camera names no camera in the pack")                   \
  X(Unsupported, "E0708", 1, "the pack needs more than this player supports")            \
  X(OutputIsPack, "E0709", 2, "an output names the pack being played")

enum class PlayCode {
#define DIORAMA_X(name, code, status, summary) name,
  DIORAMA_PLAY_ERRORS(DIORAMA_X)
#undef DIORAMA_X
};

const char* code_id(PlayCode c);      // "E0702"
int exit_status(PlayCode c);          // 1 for failures of input or environment, 2 for the command line
const char* code_summary(PlayCode c);

struct PlayError {
  PlayCode code;
  std::string where;    // a file path or a flag, e.g. "scene.pack" or "--frames"
  std::string message;  // one sentence: what was expected, what was found
};

// "where: error[E0702]: message", the compiler's diagnostic shape without line and column.
std::string format_error(const PlayError& e);

template <class T>
using Result = diorama::Result<T, PlayError>;
using Ok = diorama::Ok;
using Status = Result<Ok>;

}  // namespace diorama::play
