// Serialises a PackContents into the bytes of a pack file.
#pragma once

#include <cstdint>
#include <vector>

#include "pack/pack_contents.h"

namespace diorama::pack {

// Lays out the header, the section table and every section in a fixed order, fills in
// offsets, sizes, padding and the checksum. The output depends only on `contents`: the same
// contents give the same bytes. Empty record sections are still written (count 0) so a
// reader sees every section it expects. `contents` must already be internally consistent
// (the compiler builds it so); the writer does not validate references.
std::vector<std::uint8_t> write_pack(const PackContents& contents);
// The same bytes, releasing each of `contents`' large blobs (vertices, indices, texels) as
// soon as it is copied, so that a large pack is held about once rather than twice at the
// peak. `contents` is left valid but unspecified.
std::vector<std::uint8_t> write_pack(PackContents&& contents);

// XXH3-64 of `bytes` with the header's checksum field read as zero. `bytes` must hold at
// least a Header.
std::uint64_t compute_checksum(const std::uint8_t* bytes, std::size_t size);

}  // namespace diorama::pack
