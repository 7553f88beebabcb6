// Small helpers shared by the tests: temporary folders and files.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace diorama::testing {

// A fresh folder named after the running test, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // Parameterised tests have '/' in their names; one folder per test, not a nested tree.
    std::string name = "diorama_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
                       std::to_string(::getpid());
    std::replace(name.begin(), name.end(), '/', '_');
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  std::filesystem::path path_;
};


inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct CliRun {
  int exit_code = -1;  // 128 + signal when the program was killed
  std::string out;
  std::string err;
};

// Runs `exe` with `args` (already shell-quoted) and no standard input, capturing both streams;
// stderr goes through a file in `tmp`.
// `env` is prepended to the command line, e.g. "LP_NUM_THREADS=2 ".
inline CliRun run_program(const std::string& exe, const std::string& args, const TempDir& tmp,
                          const std::string& env = "") {
  const auto err_file = tmp / "stderr.txt";
  const std::string cmd = env + "'" + exe + "' " + args + " 2>'" + err_file.string() + "' </dev/null";
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  const auto err = read_bytes(err_file);
  r.err.assign(err.begin(), err.end());
  return r;
}

// A path quoted for the shell.
inline std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// Whether `name` is a program on PATH, for tests that skip (with the reason) without ffmpeg,
// ffprobe or xvfb-run.
inline bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

inline std::filesystem::path source_dir() { return DIORAMA_SOURCE_DIR; }
inline std::filesystem::path shared_assets() { return DIORAMA_SHARED_ASSETS; }

// Whether this is a CI run: CI=true in the environment (what CI systems set; set it by hand to
// run as CI does). CI always has ../shared, so there a missing asset is a failure.
inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

// Empty when the shared third-party assets (folder `rel` of them, or all of them) are there;
// otherwise why a test that needs them cannot run.
inline std::string shared_assets_missing(const std::string& rel = "") {
  const std::filesystem::path dir = rel.empty() ? shared_assets() : shared_assets() / rel;
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) return "";
  return "needs the shared test assets, and " + dir.string() +
         " is not a folder (DIORAMA_SHARED_ASSETS, by default ../shared/assets next to the checkout)";
}

}  // namespace diorama::testing

// The first statement of a test (or a fixture's SetUp) that reads ../shared/assets[/REL]: when
// they are missing, the test is skipped with the reason, or fails with it under CI=true. Never
// a silent pass. A macro because GTEST_SKIP and FAIL return from the function they are in.
#define DIORAMA_NEED_SHARED_ASSETS(...)                                                           \
  do {                                                                                           \
    if (const std::string why_missing = ::diorama::testing::shared_assets_missing(__VA_ARGS__);  \
        !why_missing.empty()) {                                                                  \
      if (::diorama::testing::in_ci()) FAIL() << "CI=true: " << why_missing;                     \
      GTEST_SKIP() << why_missing;                                                               \
    }                                                                                            \
  } while (false)
