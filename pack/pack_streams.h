// Vertex streams of a mesh, a morph target or a vertex frame: appending them to a pack being
// built and finding them again. Shared by the compiler, the player and the tests, so the
// 16-byte alignment and the (semantic, set) lookup are written once.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "pack/pack_contents.h"

namespace diorama::pack {

// Bytes of one element of a stream: components * component_size(format).
constexpr std::uint32_t stream_stride(const StreamRecord& s) {
  return s.components * component_size(static_cast<ComponentType>(s.format));
}

// Appends `data` to c.vertex_data at the next multiple of kSectionAlignment (zero padding
// before it) and its record to c.streams; returns the record's index. `data` must hold
// vertex_count elements of `components` values of `format`, little-endian.
std::uint32_t append_stream(PackContents& c, StreamSemantic semantic, std::uint32_t set,
                            ComponentType format, std::uint32_t components,
                            std::span<const std::uint8_t> data);

// The index in `streams` of the stream with (semantic, set) among
// [first, first + count), or kNone. For a verified pack there is at most one.
std::uint32_t find_stream(std::span<const StreamRecord> streams, std::uint32_t first,
                          std::uint32_t count, StreamSemantic semantic, std::uint32_t set = 0);

// Appends a rigid mesh given in the compiler's interleaved form: Position, Normal and
// TexCoord set 0 streams, the indices (16-byte aligned in c.index_data) and the record, with
// bounds of the positions. Returns the mesh's index. For tests and tools that build packs by
// hand; the compiler's content store does the same with deduplication.
std::uint32_t append_vertex_mesh(PackContents& c, std::span<const Vertex> vertices,
                                 std::span<const std::uint32_t> indices);

}  // namespace diorama::pack
