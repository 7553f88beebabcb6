// The strict JPEG decoder (common/jpeg_decode.h): libjpeg's errors and warnings must all come
// back as DecodeError. Small limits keep a mutated frame header from asking for gigabytes.
#include <cstddef>
#include <cstdint>
#include <span>

#include "common/jpeg_decode.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  diorama::jpeg::DecodeLimits limits;
  limits.max_edge = 4096;
  limits.max_pixels = 1u << 20;
  (void)diorama::jpeg::decode_rgba8(std::span<const std::uint8_t>(data, size), limits);
  return 0;
}
