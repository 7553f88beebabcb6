// The pack reader (pack/pack_reader.h), the player's only defence against a damaged or hostile
// pack: every input must come back as a PackView or a ReadFailure.
//
// Almost every mutation breaks the checksum, which the reader checks before anything else, so
// the input is also read with its checksum (and file size) made to match: that is what lets
// the fuzzer reach the section table and the record verifier.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "pack/pack_reader.h"
#include "pack/pack_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace diorama::pack;
  const ReadResult as_given = read_pack(std::span<const std::uint8_t>(data, size));
  (void)as_given;
  if (size >= sizeof(Header)) {
    std::vector<std::uint8_t> fixed(data, data + size);
    for (std::size_t i = 0; i < 8; ++i) fixed[offsetof(Header, file_size) + i] = std::uint8_t(std::uint64_t(size) >> (8 * i));
    const std::uint64_t sum = compute_checksum(fixed.data(), fixed.size());
    for (std::size_t i = 0; i < 8; ++i) fixed[offsetof(Header, checksum) + i] = std::uint8_t(sum >> (8 * i));
    const ReadResult checked = read_pack(fixed);
    (void)checked;
  }
  return 0;
}
