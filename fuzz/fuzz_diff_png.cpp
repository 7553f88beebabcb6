// diorama-diff's PNG reader (diff/png_io.h). It decodes through common/png_decode but checks
// the header and describes non-PNG input itself first; that wrapper is what this covers.
#include <cstddef>
#include <cstdint>
#include <span>

#include "diff/png_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  diorama::diff::DecodeLimits limits;
  limits.max_side = 4096;
  limits.max_pixels = 1 << 20;
  (void)diorama::diff::decode_png_file(std::span<const std::uint8_t>(data, size), "fuzz.png", limits);
  return 0;
}
