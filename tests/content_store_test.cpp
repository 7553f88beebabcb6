// The bake stage's content store: equal meshes and textures are stored once, and different
// ones are never merged, even when their hashes collide. The store takes its hash function as
// a parameter, so these tests force collisions that XXH3-128 would practically never give.
#include <gtest/gtest.h>

#include <cstring>

#include "compiler/bake_internal.h"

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

// The vertices of mesh `index` as stored in `out`.
std::vector<pack::Vertex> stored_vertices(const pack::PackContents& out, std::uint32_t index) {
  const pack::MeshRecord& r = out.meshes.at(index);
  std::vector<pack::Vertex> v(r.vertex_count);
  std::memcpy(v.data(), out.vertex_data.data() + r.vertex_offset, v.size() * sizeof(pack::Vertex));
  return v;
}

TEST(ContentStore, CollidingMeshesAreKeptApart) {
  pack::PackContents out;
  ContentStore store(out, colliding_hash);
  const MeshData a = triangle(0.0f), b = triangle(0.5f);
  const std::uint32_t ia = store.add_mesh(a);
  const std::uint32_t ib = store.add_mesh(b);
  EXPECT_NE(ia, ib);
  ASSERT_EQ(out.meshes.size(), 2u);
  EXPECT_EQ(stored_vertices(out, ia)[0].position[0], 0.0f);
  EXPECT_EQ(stored_vertices(out, ib)[0].position[0], 0.5f);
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
