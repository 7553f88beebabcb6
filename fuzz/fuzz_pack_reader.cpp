// The pack reader (pack/pack_reader.h), the player's only defence against a damaged or hostile
// pack: every input must come back as a PackView or a ReadFailure.
#include <cstddef>
#include <cstdint>
#include <span>

#include "pack/pack_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const diorama::pack::ReadResult result = diorama::pack::read_pack(std::span<const std::uint8_t>(data, size));
  (void)result;
  return 0;
}
