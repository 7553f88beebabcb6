// The strict PNG decoder (common/png_decode.h), with both 16-bit policies so that the paths of
// the compiler (KeepHighByte) and of the diff tool (Refuse) are both reached. Small limits keep
// a mutated header from asking for gigabytes of pixels, which would only measure the allocator.
#include <cstddef>
#include <cstdint>
#include <span>

#include "common/png_decode.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace png = diorama::png;
  const std::span<const std::uint8_t> bytes(data, size);
  png::DecodeOptions options;
  options.limits.max_edge = 4096;
  options.limits.max_pixels = 1u << 20;
  (void)png::has_signature(bytes);
  (void)png::decode_rgba8(bytes, options);
  options.sixteen_bit = png::SixteenBit::Refuse;
  (void)png::decode_rgba8(bytes, options);
  return 0;
}
