// diorama-compile as a user runs it: exit codes, output streams, diagnostics format.
#include <gtest/gtest.h>

#include <fstream>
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

// The flags of the shared parser (common/cli.h): bad values are usage errors naming the flag,
// an unknown option gets a suggestion, and every spelling of a value works.
TEST(Cli, NewFlagsRefuseBadValues) {
  TempDir tmp;
  const std::string scene = q(tmp.write("c.yaml", "{}\n")) + " -o " + q(tmp / "o.pack") + " -q ";
  for (const char* bad : {"--cache-max-size 1Q", "--cache-max-size=", "-j x", "--jobs -1", "-j 99999",
                          "--diagnostics-format=xml", "--diagnostics-format", "-MF", "--report", "--cache-dir",
                          "--cache-dir ''", "--no-cache=1", "-MD=x"}) {
    const CliRun r = run(scene + bad, tmp);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find("usage: diorama-compile"), std::string::npos) << bad << "\n" << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(tmp / "o.pack"));
  const CliRun typo = run(scene + "--no-cahce", tmp);
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("unknown option '--no-cahce'; did you mean '--no-cache'?"), std::string::npos) << typo.err;
  const CliRun value = run(scene + "--jobs=banana", tmp);
  EXPECT_EQ(value.exit_code, 2);
  EXPECT_NE(value.err.find("--jobs: expected a whole number"), std::string::npos) << value.err;
}

TEST(Cli, NewFlagsAreAccepted) {
  TempDir tmp;
  const auto scene = testing::source_dir() / "scenes" / "orbit.yaml";
  const std::vector<std::string> cases = {
      "-j 1", "-j4", "--jobs=2", "--no-cache", "--cache-dir " + q(tmp / "cache"), "--cache-max-size 64MiB",
      "--cache-max-size=1G", "--diagnostics-format=text", "--diagnostics-format text", "-q -q",
      "-o " + q(tmp / "first.pack")};
  for (const std::string& flags : cases) {
    std::filesystem::remove(tmp / "o.pack");
    const CliRun r = run(q(scene) + " " + flags + " -o " + q(tmp / "o.pack") + " -q", tmp);
    EXPECT_EQ(r.exit_code, 0) << flags << "\n" << r.err;
    EXPECT_TRUE(std::filesystem::exists(tmp / "o.pack")) << flags;
  }
  EXPECT_FALSE(std::filesystem::exists(tmp / "first.pack")) << "a repeated -o: the last one wins, as with GCC";
}

TEST(Cli, HelpListsEveryFlag) {
  TempDir tmp;
  const CliRun r = run("--help", tmp);
  ASSERT_EQ(r.exit_code, 0);
  for (const char* s : {"-o, --output PACK", "--info PACK", "--json", "-q, --quiet", "--werror, -Werror",
                        "--frame-margin M", "--view-direction X,Y,Z", "--cache-dir DIR", "--no-cache",
                        "--cache-max-size SIZE", "-MD", "-MF FILE", "--report FILE.json",
                        "--diagnostics-format FORMAT", "-j, --jobs N", "-h, --help", "--version"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

// The version comes from CMake's project(VERSION), not from a string typed into main.cpp.
TEST(Cli, VersionIsTheProjectVersion) {
  TempDir tmp;
  const CliRun r = run("--version", tmp);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind(std::string("diorama-compile ") + DIORAMA_TEST_VERSION + " (pack format ", 0), 0u) << r.out;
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
  const auto model = tmp / "hero.mdl";  // Quake 1, which nobody asked for
  {
    std::ofstream out(model, std::ios::binary);
    out << "IDPO\x06\0\0\0";
  }
  const CliRun r = run(q(model) + " -o " + q(tmp / "f.pack"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("error[E0300]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(".mdl"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "f.pack"));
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

// One rule for every file named on the command line (docs/cli.md, --help): one that does not
// exist or is not a regular file is invalid input (1); one that exists but cannot be read, and
// an output that cannot be written, are I/O failures (3).
TEST(Cli, MissingAndUnreadableInputsExitConsistently) {
  TempDir tmp;
  struct Case {
    std::string args;
    int exit_code;
    const char* code;
  };
  std::vector<Case> cases = {
      {q(tmp / "missing.yaml") + " -o " + q(tmp / "a.pack"), 1, "error[E0200]"},
      {q(tmp / "missing.json") + " -o " + q(tmp / "a.pack"), 1, "error[E0200]"},
      {q(tmp / "missing.glb") + " -o " + q(tmp / "a.pack"), 1, "error[E0200]"},
      {"--info " + q(tmp / "missing.pack"), 1, "error[E0200]"},
      {q(tmp.path()) + "/ -o " + q(tmp / "a.pack"), 1, "error["},  // a folder is taken for a model
  };
  std::filesystem::create_directories(tmp / "dir.yaml");
  std::filesystem::create_directories(tmp / "dir.pack");
  cases.push_back({q(tmp / "dir.yaml") + " -o " + q(tmp / "a.pack"), 1, "error[E0203]"});
  cases.push_back({"--info " + q(tmp / "dir.pack"), 1, "error[E0203]"});
  // A file that exists but cannot be read: /proc/self/mem is a regular file whose first page
  // gives EIO to read(), even for root (for whom chmod 000 changes nothing).
  if (std::filesystem::exists("/proc/self/mem")) {
    std::filesystem::create_symlink("/proc/self/mem", tmp / "eio.yaml");
    std::filesystem::create_symlink("/proc/self/mem", tmp / "eio.pack");
    cases.push_back({q(tmp / "eio.yaml") + " -o " + q(tmp / "a.pack"), 3, "error[E0100]"});
    cases.push_back({"--info " + q(tmp / "eio.pack"), 3, "error[E0205]"});
  } else {
    ADD_FAILURE() << "no /proc/self/mem to test an unreadable input with";
  }
  for (const Case& c : cases) {
    const CliRun r = run(c.args, tmp);
    EXPECT_EQ(r.exit_code, c.exit_code) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.code), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "a.pack")) << c.args;
  }
}

// --help and docs/cli.md say the same about exit codes.
TEST(Cli, DocsAndHelpAgreeOnExitCodes) {
  TempDir tmp;
  const CliRun help = run("--help", tmp);
  std::ifstream in(testing::source_dir() / "docs" / "cli.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string compiler = doc.substr(0, doc.find("## `diorama-play`"));
  for (const char* s : {"does not exist or is not a regular file", "exists but cannot be read", "E0502"}) {
    EXPECT_NE(help.out.find(s), std::string::npos) << "--help lacks: " << s;
    EXPECT_NE(compiler.find(s), std::string::npos) << "docs/cli.md's compiler section lacks: " << s;
  }
}

// The output may not be the scene or any file the compile reads, by any name: the check is by
// device and inode. Each refusal names the file and leaves every file as it was.
TEST(Cli, OutputThatIsAnInputIsRefused) {
  TempDir tmp;
  const auto assets = testing::source_dir() / "scenes" / "assets";
  std::filesystem::copy_file(assets / "checker.png", tmp / "tex.png");
  const std::string scene_text =
      "textures: {t: {file: tex.png}}\nmaterials: {m: {diffuse_texture: t}}\n"
      "models: {box: {primitive: {type: cube}}}\nentities: {e: {model: box, material: m}}\n";
  const auto scene = tmp.write("v.yaml", scene_text);
  std::filesystem::create_hard_link(tmp / "tex.png", tmp / "hard.png");
  std::filesystem::create_symlink("tex.png", tmp / "soft.pack");
  std::filesystem::create_symlink("v.yaml", tmp / "scene_link.pack");
  std::filesystem::create_hard_link(scene, tmp / "scene_hard.pack");
  const std::vector<std::uint8_t> texture = testing::read_bytes(tmp / "tex.png");
  for (const std::string out : {"v.yaml", "tex.png", "hard.png", "soft.pack", "scene_link.pack", "scene_hard.pack",
                                "./sub/../tex.png"}) {
    std::filesystem::create_directories(tmp / "sub");
    const CliRun r = run(q(scene) + " -o " + q(tmp / out), tmp);
    EXPECT_EQ(r.exit_code, 1) << out << "\n" << r.err;
    EXPECT_NE(r.err.find("error[E0502]"), std::string::npos) << out << "\n" << r.err;
    EXPECT_NE(r.err.find(out), std::string::npos) << "the message names the output: " << r.err;
    const std::vector<std::uint8_t> scene_now = testing::read_bytes(scene);
    EXPECT_EQ(std::string(scene_now.begin(), scene_now.end()), scene_text) << out;
    EXPECT_EQ(testing::read_bytes(tmp / "tex.png"), texture) << out;
    EXPECT_TRUE(std::filesystem::is_symlink(tmp / "soft.pack")) << out;
  }
  // A different output compiles.
  const CliRun ok = run(q(scene) + " -o " + q(tmp / "v.pack") + " -q", tmp);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST(Cli, ModelFileGivenAsOutputIsRefused) {
  TempDir tmp;
  tmp.write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::vector<std::uint8_t> before = testing::read_bytes(tmp / "tri.obj");
  const CliRun r = run(q(tmp / "tri.obj") + " -o " + q(tmp / "tri.obj"), tmp);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("error[E0502]"), std::string::npos) << r.err;
  EXPECT_EQ(testing::read_bytes(tmp / "tri.obj"), before);
}

// The JSON twin of the showcase (read as strict JSON now) gives the very same pack.
TEST(Cli, JsonAndYamlTwinsCompileToTheSamePack) {
  TempDir tmp;
  const auto scenes = testing::source_dir() / "tests" / "data" / "scenes" / "valid";
  ASSERT_EQ(run(q(scenes / "showcase.yaml") + " -o " + q(tmp / "y.pack") + " -q", tmp).exit_code, 0);
  const CliRun r = run(q(scenes / "showcase.json") + " -o " + q(tmp / "j.pack") + " -q", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(testing::read_bytes(tmp / "y.pack"), testing::read_bytes(tmp / "j.pack"));
}

TEST(Cli, UnwritableOutputExits3) {
  TempDir tmp;
  const CliRun r = run(q(testing::source_dir() / "scenes" / "orbit.yaml") + " -o " + q(tmp / "no" / "such" / "dir.pack"), tmp);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("error[E0500]"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace diorama
