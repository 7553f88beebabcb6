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

// docs/cli.md's exit-status table for diorama-play names every code in the row of the status
// the program exits with, and --help lists the same statuses.
TEST(ToolCodes, CliDocExitStatusesMatchThePlayer) {
  std::ifstream in(std::string(DIORAMA_SOURCE_DIR) + "/docs/cli.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::size_t begin = doc.find("## `diorama-play`");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("\n## ", begin + 1);
  const std::string section = doc.substr(begin, end - begin);
  auto row = [&](int status) {
    const std::string start = "\n| " + std::to_string(status) + " | ";
    const std::size_t at = section.find(start);
    if (at == std::string::npos) return std::string();
    return section.substr(at + 1, section.find('\n', at + 1) - at - 1);
  };
  ASSERT_FALSE(row(0).empty()) << "no exit status 0 row";
  int codes = 0;
#define DIORAMA_X(name, code, status, summary)                                                              \
  EXPECT_NE(row(status).find(code), std::string::npos) << code " is not in the exit " #status " row: " << row(status); \
  EXPECT_EQ(row(3 - status).find(code), std::string::npos) << code " is in the wrong row";                         \
  ++codes;
  DIORAMA_PLAY_ERRORS(DIORAMA_X)
#undef DIORAMA_X
  EXPECT_GT(codes, 0);
  EXPECT_TRUE(row(3).empty()) << "the player never exits 3: " << row(3);
  EXPECT_NE(section.find("| 128 + N |"), std::string::npos) << "the signal exit is not documented";
}

TEST(ToolCodes, FormatNamesTheCodeAndPlace) {
  EXPECT_EQ(play::format_error({play::PlayCode::PackInvalid, "a.pack", "bad"}), "a.pack: error[E0702]: bad");
}

}  // namespace
}  // namespace diorama
