// Every error code of the player and the diff tool is documented, like the compiler's.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "diff/diff_error.h"
#include "player/play_error.h"

namespace diorama {
namespace {

std::string diagnostics_doc() {
  std::ifstream in(std::string(DIORAMA_SOURCE_DIR) + "/docs/diagnostics.md");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ToolCodes, EveryPlayerCodeIsDocumented) {
  const std::string doc = diagnostics_doc();
#define DIORAMA_X(name, code, status, summary)                                                  \
  EXPECT_NE(doc.find("| `" code "` | " #status " |"), std::string::npos) << code " (exit " #status ")"; \
  EXPECT_EQ(play::exit_status(play::PlayCode::name), status);
  DIORAMA_PLAY_ERRORS(DIORAMA_X)
#undef DIORAMA_X
}

TEST(ToolCodes, EveryDiffCodeIsDocumented) {
  const std::string doc = diagnostics_doc();
#define DIORAMA_X(name, code, status, summary) \
  EXPECT_NE(doc.find("| `" code "` | " #status " |"), std::string::npos) << code " (exit " #status ")";
  DIORAMA_DIFF_ERRORS(DIORAMA_X)
#undef DIORAMA_X
}

TEST(ToolCodes, FormatNamesTheCodeAndPlace) {
  EXPECT_EQ(play::format_error({play::PlayCode::PackInvalid, "a.pack", "bad"}), "a.pack: error[E0702]: bad");
}

}  // namespace
}  // namespace diorama
