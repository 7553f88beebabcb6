// The bake stage's content store: equal meshes and textures are stored once, and different
// ones are never merged, even when their hashes collide. The store takes its hash function as
// a parameter, so these tests force collisions that XXH3-128 would practically never give.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "compiler/bake/bake_internal.h"

namespace diorama::bake_detail {
namespace {

// Every input hashes to the same value: each add is a collision with everything stored before.
Hash128 colliding_hash(std::span<const std::span<const std::uint8_t>>) { return {42, 42}; }

MeshData triangle(float x) {
  MeshData m;
  m.vertices = {pack::Vertex{{x, 0, 0}, {0, 0, 1}, {0, 0}}, pack::Vertex{{1, 0, 0}, {0, 0, 1}, {1, 0}},
                pack::Vertex{{0, 1, 0}, {0, 0, 1}, {0, 1}}};
  m.indices = {0, 1, 2};
  m.has_uvs = true;
  return m;
}

std::vector<std::vector<Image>> one_level(std::uint8_t value) {
  Image img;
  img.width = 2;
  img.height = 2;
  img.rgba.assign(2 * 2 * 4, value);
  return {{img}};
}

std::uint32_t add_2d(ContentStore& store, const std::string& name, std::uint8_t value,
                     pack::ColorSpace space = pack::ColorSpace::Srgb) {
  return store.add_texture(name, pack::TextureKind::Texture2D, one_level(value), space, pack::Wrap::Repeat,
                           pack::Wrap::Repeat, pack::Filter::Linear, pack::Filter::Linear);
}

// The floats of stream (semantic, set) among `first`, `count` streams in `out`; empty when absent.
std::vector<float> stored_floats(const pack::PackContents& out, std::uint32_t first, std::uint32_t count,
                                 pack::StreamSemantic semantic, std::uint32_t set = 0) {
  for (std::uint32_t k = first; k < first + count; ++k) {
    const pack::StreamRecord& s = out.streams.at(k);
    if (s.semantic != static_cast<std::uint32_t>(semantic) || s.set != set) continue;
    EXPECT_EQ(s.format, static_cast<std::uint32_t>(pack::ComponentType::Float32));
    EXPECT_EQ(s.offset % pack::kSectionAlignment, 0u);
    std::vector<float> v(s.size / 4);
    std::memcpy(v.data(), out.vertex_data.data() + s.offset, s.size);
    return v;
  }
  return {};
}

std::vector<float> stored(const pack::PackContents& out, std::uint32_t mesh, pack::StreamSemantic semantic,
                          std::uint32_t set = 0) {
  const pack::MeshRecord& r = out.meshes.at(mesh);
  return stored_floats(out, r.first_stream, r.stream_count, semantic, set);
}

TEST(ContentStore, CollidingMeshesAreKeptApart) {
  pack::PackContents out;
  ContentStore store(out, colliding_hash);
  const MeshData a = triangle(0.0f), b = triangle(0.5f);
  const std::uint32_t ia = store.add_mesh(a);
  const std::uint32_t ib = store.add_mesh(b);
  EXPECT_NE(ia, ib);
  ASSERT_EQ(out.meshes.size(), 2u);
  EXPECT_EQ(stored(out, ia, pack::StreamSemantic::Position).at(0), 0.0f);
  EXPECT_EQ(stored(out, ib, pack::StreamSemantic::Position).at(0), 0.5f);
  EXPECT_EQ(out.meshes[ib].bounds_min[0], 0.0f);
  EXPECT_EQ(out.meshes[ib].bounds_max[0], 1.0f);
}

TEST(ContentStore, MeshesWithTheSameVerticesButOtherIndicesAreKeptApart) {
  pack::PackContents out;
  ContentStore store(out, colliding_hash);
  MeshData a = triangle(0.0f), b = triangle(0.0f);
  b.indices = {0, 2, 1};  // the other winding
  EXPECT_NE(store.add_mesh(a), store.add_mesh(b));
  EXPECT_EQ(out.meshes.size(), 2u);
}

TEST(ContentStore, EqualMeshesAreStoredOnceWhateverTheHash) {
  for (const ContentHasher hash : {colliding_hash, xxh3_128}) {
    pack::PackContents out;
    ContentStore store(out, hash);
    const std::uint32_t a = store.add_mesh(triangle(0.0f));
    const std::uint32_t b = store.add_mesh(triangle(0.5f));
    EXPECT_EQ(store.add_mesh(triangle(0.0f)), a);
    EXPECT_EQ(store.add_mesh(triangle(0.5f)), b);
    EXPECT_EQ(out.meshes.size(), 2u);
  }
}

// The same floats must reach the player as the interleaved form held: each base stream is the
// matching field of every vertex, in order.
TEST(ContentStore, StoresTheBaseStreamsOfEveryVertex) {
  pack::PackContents out;
  ContentStore store(out);
  const MeshData m = triangle(0.25f);
  const std::uint32_t i = store.add_mesh(m);
  const auto pos = stored(out, i, pack::StreamSemantic::Position);
  const auto nrm = stored(out, i, pack::StreamSemantic::Normal);
  const auto uv = stored(out, i, pack::StreamSemantic::TexCoord);
  ASSERT_EQ(pos.size(), 9u);
  ASSERT_EQ(nrm.size(), 9u);
  ASSERT_EQ(uv.size(), 6u);
  for (std::size_t v = 0; v < 3; ++v) {
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(pos[3 * v + k], m.vertices[v].position[k]);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(nrm[3 * v + k], m.vertices[v].normal[k]);
    for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(uv[2 * v + k], m.vertices[v].uv[k]);
  }
  EXPECT_EQ(out.meshes[i].stream_count, 3u);  // no colours, tangents, uv1 or skin: none stored
}

TEST(ContentStore, AMeshWithoutUvsStoresNoTexCoordStream) {
  pack::PackContents out;
  ContentStore store(out);
  MeshData m = triangle(0.0f);
  for (pack::Vertex& v : m.vertices) v.uv = {0, 0};
  m.has_uvs = false;
  const std::uint32_t i = store.add_mesh(m);
  EXPECT_EQ(out.meshes[i].stream_count, 2u);
  EXPECT_TRUE(stored(out, i, pack::StreamSemantic::TexCoord).empty());
  // The same positions with coordinates are another mesh.
  m.has_uvs = true;
  EXPECT_NE(store.add_mesh(m), i);
}

TEST(ContentStore, StoresOptionalStreamsMorphsAndFrames) {
  pack::PackContents out;
  ContentStore store(out);
  MeshData m = triangle(0.0f);
  m.colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 0.5f}};
  m.uv1 = {{0.5f, 0.5f}, {1, 0}, {0, 1}};
  m.joints = {{0, 1, 0, 0}, {2, 0, 0, 0}, {1, 2, 0, 0}};
  m.weights = {{0.5f, 0.5f, 0, 0}, {1, 0, 0, 0}, {0.25f, 0.75f, 0, 0}};
  m.morphs.push_back({"smile", {{0, 1, 0}, {0, 0, 0}, {0, 0, 0}}, {}, {}, 0.5f});
  m.frames.push_back({"stand1", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}}});
  m.frames.push_back({"stand2", {{0, 0, 0}, {3, 0, 0}, {0, 1, -2}}, {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}}});
  const std::uint32_t i = store.add_mesh(m);
  const pack::MeshRecord& r = out.meshes[i];
  EXPECT_EQ(stored(out, i, pack::StreamSemantic::Color).at(11), 0.5f);
  EXPECT_EQ(stored(out, i, pack::StreamSemantic::TexCoord, 1).at(0), 0.5f);
  EXPECT_EQ(stored(out, i, pack::StreamSemantic::Weights).at(9), 0.75f);
  bool joints = false;
  for (std::uint32_t k = r.first_stream; k < r.first_stream + r.stream_count; ++k) {
    const pack::StreamRecord& s = out.streams[k];
    if (s.semantic != static_cast<std::uint32_t>(pack::StreamSemantic::Joints)) continue;
    joints = true;
    EXPECT_EQ(s.format, static_cast<std::uint32_t>(pack::ComponentType::Uint8));  // every index < 256
    ASSERT_EQ(s.size, 12u);
    EXPECT_EQ(out.vertex_data[s.offset + 8], 1u);
    EXPECT_EQ(out.vertex_data[s.offset + 9], 2u);
  }
  EXPECT_TRUE(joints);
  ASSERT_EQ(r.morph_count, 1u);
  const pack::MorphTargetRecord& t = out.morphs[r.first_morph];
  EXPECT_EQ(out.strings.substr(t.name.offset, t.name.length), "smile");
  EXPECT_EQ(t.default_weight, 0.5f);
  EXPECT_EQ(t.stream_count, 1u);
  EXPECT_EQ(stored_floats(out, t.first_stream, t.stream_count, pack::StreamSemantic::Position).at(1), 1.0f);
  ASSERT_EQ(r.frame_count, 2u);
  const pack::VertexFrameRecord& f = out.frames[r.first_frame + 1];
  EXPECT_EQ(f.stream_count, 2u);
  EXPECT_EQ(stored_floats(out, f.first_stream, f.stream_count, pack::StreamSemantic::Position).at(3), 3.0f);
  EXPECT_EQ(f.bounds_max[0], 3.0f);
  EXPECT_EQ(f.bounds_min[2], -2.0f);
  // The mesh's bounds cover the base positions and every frame.
  EXPECT_EQ(r.bounds_max[0], 3.0f);
  EXPECT_EQ(r.bounds_min[2], -2.0f);
}

// Two meshes differing only in what is not a base stream are different content, whatever the
// hash says; the same one added again is found.
TEST(ContentStore, MeshesDifferingOnlyInMorphsOrFramesAreKeptApart) {
  for (const ContentHasher hash : {colliding_hash, xxh3_128}) {
    pack::PackContents out;
    ContentStore store(out, hash);
    MeshData plain = triangle(0.0f);
    MeshData morphed = plain;
    morphed.morphs.push_back({"a", {{0, 1, 0}, {0, 0, 0}, {0, 0, 0}}, {}, {}, 0.0f});
    MeshData renamed = morphed;
    renamed.morphs[0].name = "b";
    MeshData weighted = morphed;
    weighted.morphs[0].default_weight = 1.0f;
    MeshData framed = plain;
    framed.frames.push_back({"f", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}}});
    MeshData coloured = plain;
    coloured.colors = {{1, 1, 1, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}};
    const std::uint32_t ids[] = {store.add_mesh(plain), store.add_mesh(morphed), store.add_mesh(renamed),
                                 store.add_mesh(weighted), store.add_mesh(framed), store.add_mesh(coloured)};
    EXPECT_EQ(out.meshes.size(), 6u);
    for (std::size_t a = 0; a < 6; ++a)
      for (std::size_t b = a + 1; b < 6; ++b) EXPECT_NE(ids[a], ids[b]) << a << " " << b;
    EXPECT_EQ(store.add_mesh(morphed), ids[1]);
    EXPECT_EQ(store.add_mesh(framed), ids[4]);
    EXPECT_EQ(store.add_mesh(coloured), ids[5]);
    EXPECT_EQ(out.meshes.size(), 6u);
  }
}

TEST(ContentStore, AStreamOfTheWrongLengthIsAnImporterBug) {
  pack::PackContents out;
  ContentStore store(out);
  MeshData m = triangle(0.0f);
  m.colors = {{1, 1, 1, 1}};
  EXPECT_THROW(store.add_mesh(m), std::invalid_argument);
}

TEST(ContentStore, CollidingTexturesAreKeptApart) {
  pack::PackContents out;
  ContentStore store(out, colliding_hash);
  const std::uint32_t dark = add_2d(store, "dark", 10);
  const std::uint32_t light = add_2d(store, "light", 200);
  EXPECT_NE(dark, light);
  ASSERT_EQ(out.textures.size(), 2u);
  EXPECT_EQ(out.texel_data.at(out.textures[dark].data_offset), 10);
  EXPECT_EQ(out.texel_data.at(out.textures[light].data_offset), 200);
}

TEST(ContentStore, EqualTexturesAreStoredOnceWhateverTheHash) {
  for (const ContentHasher hash : {colliding_hash, xxh3_128}) {
    pack::PackContents out;
    ContentStore store(out, hash);
    const std::uint32_t first = add_2d(store, "first", 10);
    EXPECT_EQ(add_2d(store, "again", 10), first);
    // The same texels read as linear data are another texture.
    EXPECT_NE(add_2d(store, "linear", 10, pack::ColorSpace::Linear), first);
    EXPECT_EQ(out.textures.size(), 2u);
  }
}

TEST(ContentStore, TheDefaultHashIsXxh3OfThePartsAsOneRun) {
  const std::vector<std::uint8_t> whole = {1, 2, 3, 4, 5, 6, 7};
  const std::span<const std::uint8_t> one[] = {whole};
  const std::span<const std::uint8_t> split[] = {std::span(whole).first(3), std::span(whole).subspan(3)};
  EXPECT_EQ(xxh3_128(std::span(one)), xxh3_128(std::span(split)));
  const std::vector<std::uint8_t> other = {1, 2, 3, 4, 5, 6, 8};
  const std::span<const std::uint8_t> changed[] = {other};
  EXPECT_NE(xxh3_128(std::span(one)), xxh3_128(std::span(changed)));
}

}  // namespace
}  // namespace diorama::bake_detail
