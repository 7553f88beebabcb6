// The animation.cfg parser of Quake 3 player models (compiler/import/md3_animation_cfg.h), on text.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "compiler/import/md3_animation_cfg.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string error;
  (void)diorama::quake::parse_animation_cfg(std::string_view(reinterpret_cast<const char*>(data), size), error);
  return 0;
}
