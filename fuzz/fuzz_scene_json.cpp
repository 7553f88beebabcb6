// The scene loader on a .json file (see fuzz_scene.h).
#include "fuzz/fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  diorama::fuzz::load_scene_bytes(data, size, "scene.json");
  return 0;
}
