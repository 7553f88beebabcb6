// Running the compiler and the player from tests, the way a user or CI would.
#pragma once

#include <filesystem>
#include <string>

#include "test_util.h"

namespace diorama::testing {

// Environment for every player run: llvmpipe's thread count pinned (so pixels never depend on
// the machine's core count), Mesa's on-disk shader cache off (runs do not depend on earlier ones) and, in sanitizer builds, LeakSanitizer told about leaks inside
// Mesa and LLVM that are not ours.
inline std::string player_env() {
  return "LP_NUM_THREADS=2 MESA_SHADER_CACHE_DISABLE=true LSAN_OPTIONS=suppressions='" + (source_dir() / "tests" / "lsan_gl.supp").string() + "' ";
}

inline CliRun run_player(const std::string& args, const TempDir& tmp) {
  return run_program(DIORAMA_PLAY_EXE, args, tmp, player_env());
}

// Compiles a scene from the source tree (e.g. "scenes/orbit.yaml") into `tmp`; fails the test
// when the compiler does.
inline std::filesystem::path compile_scene(const std::string& scene, const TempDir& tmp) {
  const auto pack = tmp / (std::filesystem::path(scene).stem().string() + ".pack");
  const CliRun r = run_program(DIORAMA_COMPILE_EXE, q(source_dir() / scene) + " -o " + q(pack) + " -q", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return pack;
}

}  // namespace diorama::testing
