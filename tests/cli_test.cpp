// diorama-compile as a user runs it: exit codes, output streams, diagnostics format.
#include <gtest/gtest.h>

#include <regex>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace diorama {
namespace {

using testing::TempDir;

using testing::CliRun;
using testing::q;

// Runs diorama-compile with `args` (already shell-quoted), capturing both streams.
CliRun run(const std::string& args, const TempDir& tmp) { return testing::run_program(DIORAMA_COMPILE_EXE, args, tmp); }

TEST(Cli, HelpDocumentsExitCodes) {
  TempDir tmp;
  const CliRun r = run("--help", tmp);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"0  success", "1  invalid input", "2  usage", "3  I/O or internal", "--info", "--json"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(Cli, UsageErrorsExit2) {
  TempDir tmp;
  EXPECT_EQ(run("", tmp).exit_code, 2);
  EXPECT_EQ(run("scene.yaml", tmp).exit_code, 2);  // no -o
  EXPECT_EQ(run("--bogus", tmp).exit_code, 2);
  EXPECT_EQ(run("a.yaml b.yaml -o x.pack", tmp).exit_code, 2);
  EXPECT_EQ(run("-o", tmp).exit_code, 2);
}

TEST(Cli, CompilesAndSummarisesAsJson) {
  TempDir tmp;
  const auto pack = tmp / "orbit.pack";
  CliRun r = run(q(testing::source_dir() / "scenes" / "orbit.yaml") + " -o " + q(pack), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("entities"), std::string::npos);
  r = run("--info " + q(pack) + " --json", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"meshes", "textures", "materials", "entities", "bytes"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["bytes"].get<std::uint64_t>(), std::filesystem::file_size(pack));
  EXPECT_EQ(j["entities"].get<int>(), 5);
}

TEST(Cli, InvalidSceneExits1WithLocatedDiagnostics) {
  TempDir tmp;
  const auto scene = tmp.write("bad.yaml", "scene: { name: x, duration: 1, frame_rate: 30 }\nentities:\n  a: { model: nope }\n  b: { model: nope2 }\n");
  const CliRun r = run(q(scene) + " -o " + q(tmp / "bad.pack"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  const std::regex line(R"(^.*bad\.yaml:\d+:\d+: error\[E\d{4}\]: .+$)");
  int located = 0;
  std::size_t start = 0;
  while (start < r.err.size()) {
    const std::size_t end = r.err.find('\n', start);
    const std::string l = r.err.substr(start, end - start);
    located += std::regex_match(l, line);
    start = end == std::string::npos ? r.err.size() : end + 1;
  }
  EXPECT_EQ(located, 2) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "bad.pack"));
}

TEST(Cli, UnsupportedModelFormatIsNamed) {
  TempDir tmp;
  const CliRun r = run(q(testing::shared_assets() / "md2" / "faerie.md2") + " -o " + q(tmp / "f.pack"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("error[E0300]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(".md2"), std::string::npos) << r.err;
}

TEST(Cli, CorruptPackExits1) {
  TempDir tmp;
  const auto pack = tmp / "orbit.pack";
  ASSERT_EQ(run(q(testing::source_dir() / "scenes" / "orbit.yaml") + " -o " + q(pack) + " -q", tmp).exit_code, 0);
  auto bytes = testing::read_bytes(pack);
  bytes[bytes.size() / 2] ^= 0x40;
  tmp.write("corrupt.pack", std::string(bytes.begin(), bytes.end()));
  const CliRun r = run("--info " + q(tmp / "corrupt.pack"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("error[E0600]"), std::string::npos) << r.err;
  EXPECT_EQ(run("--info " + q(tmp / "missing.pack"), tmp).exit_code, 1);
}

TEST(Cli, UnwritableOutputExits3) {
  TempDir tmp;
  const CliRun r = run(q(testing::source_dir() / "scenes" / "orbit.yaml") + " -o " + q(tmp / "no" / "such" / "dir.pack"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("error[E0500]"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace diorama
