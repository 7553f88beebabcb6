#include "pack/pack_streams.h"

#include <algorithm>
#include <bit>

namespace diorama::pack {
namespace {

void align_to_section(std::vector<std::uint8_t>& blob) {
  blob.resize((blob.size() + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment, 0);
}

void put_f32(std::vector<std::uint8_t>& out, float f) {
  const auto u = std::bit_cast<std::uint32_t>(f);
  for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(u >> (8 * i)));
}

}  // namespace

std::uint32_t append_stream(PackContents& c, StreamSemantic semantic, std::uint32_t set,
                            ComponentType format, std::uint32_t components,
                            std::span<const std::uint8_t> data) {
  align_to_section(c.vertex_data);
  StreamRecord s{};
  s.semantic = static_cast<std::uint32_t>(semantic);
  s.set = set;
  s.format = static_cast<std::uint32_t>(format);
  s.components = components;
  s.offset = c.vertex_data.size();
  s.size = data.size();
  c.vertex_data.insert(c.vertex_data.end(), data.begin(), data.end());
  c.streams.push_back(s);
  return static_cast<std::uint32_t>(c.streams.size() - 1);
}

std::uint32_t find_stream(std::span<const StreamRecord> streams, std::uint32_t first,
                          std::uint32_t count, StreamSemantic semantic, std::uint32_t set) {
  const auto want = static_cast<std::uint32_t>(semantic);
  for (std::uint32_t k = 0; k < count && std::size_t(first) + k < streams.size(); ++k) {
    const StreamRecord& s = streams[first + k];
    if (s.semantic == want && s.set == set) return first + k;
  }
  return kNone;
}

std::uint32_t append_vertex_mesh(PackContents& c, std::span<const Vertex> vertices,
                                 std::span<const std::uint32_t> indices) {
  MeshRecord m{};
  m.vertex_count = static_cast<std::uint32_t>(vertices.size());
  m.index_count = static_cast<std::uint32_t>(indices.size());
  m.first_stream = static_cast<std::uint32_t>(c.streams.size());
  m.first_morph = static_cast<std::uint32_t>(c.morphs.size());
  m.first_frame = static_cast<std::uint32_t>(c.frames.size());
  std::vector<std::uint8_t> bytes;
  const auto stream = [&](StreamSemantic s, std::uint32_t components, auto&& field) {
    bytes.clear();
    for (const Vertex& v : vertices)
      for (float f : field(v)) put_f32(bytes, f);
    append_stream(c, s, 0, ComponentType::Float32, components, bytes);
  };
  stream(StreamSemantic::Position, 3, [](const Vertex& v) { return v.position; });
  stream(StreamSemantic::Normal, 3, [](const Vertex& v) { return v.normal; });
  stream(StreamSemantic::TexCoord, 2, [](const Vertex& v) { return v.uv; });
  m.stream_count = 3;
  align_to_section(c.index_data);
  m.index_offset = c.index_data.size();
  for (std::uint32_t i : indices)
    for (int b = 0; b < 4; ++b) c.index_data.push_back(std::uint8_t(i >> (8 * b)));
  if (!vertices.empty()) {
    m.bounds_min = m.bounds_max = vertices.front().position;
    for (const Vertex& v : vertices) {
      for (int k = 0; k < 3; ++k) {
        m.bounds_min[k] = std::min(m.bounds_min[k], v.position[k]);
        m.bounds_max[k] = std::max(m.bounds_max[k], v.position[k]);
      }
    }
  }
  c.meshes.push_back(m);
  return static_cast<std::uint32_t>(c.meshes.size() - 1);
}

}  // namespace diorama::pack
