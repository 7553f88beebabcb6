// decode_image (compiler/image/image.h) on PCX seeds: the format is recognised from the bytes, so a
// mutant may also reach the other decoders. Small limits, as for the importers.
#include <cstddef>
#include <cstdint>
#include <span>

#include "compiler/image/image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  diorama::Diagnostics diags;
  (void)diorama::decode_image(std::span<const std::uint8_t>(data, size), diorama::ImageLimits{1u << 20, 4096}, {},
                              "fuzz", diags);
  return 0;
}
