// Writer and checked reader of the pack format: round trip, byte layout, determinism, and
// refusal of damaged or hostile files (every tampering test re-fixes the checksum so the
// check under test, not the checksum, is what refuses the file).
#include <gtest/gtest.h>

#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "pack/pack_reader.h"
#include "pack/pack_writer.h"

namespace diorama::pack {
namespace {

using Bytes = std::vector<std::uint8_t>;

// ---------------------------------------------------------------------------------------------
// Little-endian access written independently of the library, so layout tests do not just
// compare the writer with itself.

std::uint64_t get_le(const Bytes& b, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t(b.at(at + i)) << (8 * i);
  return v;
}
void put_le(Bytes& b, std::size_t at, std::uint64_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) b.at(at + i) = std::uint8_t(v >> (8 * i));
}
std::uint32_t get32(const Bytes& b, std::size_t at) { return std::uint32_t(get_le(b, at, 4)); }
std::uint64_t get64(const Bytes& b, std::size_t at) { return get_le(b, at, 8); }
void put32(Bytes& b, std::size_t at, std::uint32_t v) { put_le(b, at, v, 4); }
void put64(Bytes& b, std::size_t at, std::uint64_t v) { put_le(b, at, v, 8); }
void append32(Bytes& b, std::uint32_t v) {
  b.resize(b.size() + 4);
  put32(b, b.size() - 4, v);
}
template <class E> constexpr std::uint32_t u(E e) { return static_cast<std::uint32_t>(e); }

constexpr std::size_t kHeaderSize = 64;
constexpr std::size_t kEntrySize = 32;
constexpr std::size_t kChecksumAt = 24;

void refix_checksum(Bytes& b) { put64(b, kChecksumAt, compute_checksum(b.data(), b.size())); }

// File offset of the section-table entry for `kind`.
std::size_t entry_at(const Bytes& b, SectionKind kind) {
  const std::uint32_t count = get32(b, 32);
  const std::uint32_t table = get32(b, 36);
  for (std::size_t i = 0; i < count; ++i) {
    if (get32(b, table + i * kEntrySize) == u(kind)) return table + i * kEntrySize;
  }
  ADD_FAILURE() << "no section " << u(kind);
  return 0;
}
std::uint64_t section_offset(const Bytes& b, SectionKind kind) { return get64(b, entry_at(b, kind) + 8); }

// ---------------------------------------------------------------------------------------------
// A small pack using every record kind.

void append_vertex(Bytes& b, std::array<float, 3> p, std::array<float, 3> n, std::array<float, 2> uv) {
  for (float f : p) append32(b, std::bit_cast<std::uint32_t>(f));
  for (float f : n) append32(b, std::bit_cast<std::uint32_t>(f));
  for (float f : uv) append32(b, std::bit_cast<std::uint32_t>(f));
}

std::array<float, 16> translation(float x, float y, float z) {
  return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1};
}

PackContents make_contents() {
  PackContents c;
  StringTable names(c.strings);
  // Braced lists evaluate left to right, so names are added in reading order.
  // name, duration, frame_rate, default_camera, sky_kind, sky_color, environment, sky_top, pad,
  // sky_bottom, pad, ambient_top, pad, ambient_bottom, pad
  c.scene = {names.add("demo scene"), 4.0f, 30.0f, 1, u(SkyKind::Environment), {0.1f, 0.2f, 0.3f},
             1, {0.4f, 0.5f, 0.9f}, 0, {0.2f, 0.2f, 0.1f}, 0, {0.2f, 0.2f, 0.25f}, 0,
             {0.05f, 0.04f, 0.03f}, 0};
  // name, position, yfov_degrees, rotation, near_plane, far_plane, pad
  c.cameras = {
      {names.add("overview"), {0, 2, 8}, 50, {0, 0, 0, 1}, 0.1f, 100, {}},
      {names.add("close-up"), {1, 1, 2}, 35, {0, 0.3826834f, 0, 0.9238795f}, 0.05f, 20, {}},
  };
  // name, kind, intensity, color, pad, position, pad, direction, pad, attenuation, pad
  c.lights = {
      {names.add("sun"), u(LightKind::Directional), 2.5f, {1, 0.95f, 0.9f}, 0, {0, 0, 0}, 0,
       {0, -1, 0}, 0, {1, 0, 0}, 0},
      {names.add("bulb"), u(LightKind::Point), 10, {1, 0.8f, 0.6f}, 0, {0, 3, 0}, 0, {0, -1, 0}, 0,
       {1, 0.1f, 0.01f}, 0},
  };
  // A 4x2 2D texture with its full chain (4x2, 2x1, 1x1), and a 2x2 cube with two levels.
  // name, kind, width, height, faces, mip_count, color_space, wrap_s, wrap_t, min_filter,
  // mag_filter, data_offset, data_size
  c.textures = {
      {names.add("checker.png"), u(TextureKind::Texture2D), 4, 2, 1, full_mip_count(4, 2),
       u(ColorSpace::Srgb), u(Wrap::Repeat), u(Wrap::MirroredRepeat), u(Filter::Linear),
       u(Filter::Nearest), 0, texel_data_size(4, 2, 1, 3)},
      {names.add("sky"), u(TextureKind::Cube), 2, 2, 6, 2, u(ColorSpace::Linear),
       u(Wrap::ClampToEdge), u(Wrap::ClampToEdge), u(Filter::Linear), u(Filter::Linear), 48,
       texel_data_size(2, 2, 6, 2)},
  };
  c.texel_data.resize(48 + c.textures[1].data_size);
  for (std::size_t i = 0; i < c.texel_data.size(); ++i) c.texel_data[i] = std::uint8_t(i * 7 + 3);
  // name, shading, diffuse_texture, diffuse, shininess, specular, reflectivity
  c.materials = {
      {names.add("matte"), u(Shading::Lambert), kNone, {0.8f, 0.8f, 0.8f}, 1, {0, 0, 0}, 0},
      {names.add("checkered"), u(Shading::PhongHemisphereTexture), 0, {1, 1, 1}, 32,
       {0.5f, 0.5f, 0.5f}, 0},
      {names.add("mirror"), u(Shading::PhongEnvironment), kNone, {0.1f, 0.1f, 0.1f}, 128,
       {1, 1, 1}, 0.8f},
  };

  // Mesh 0: one triangle; mesh 1: a quad, its indices starting on the next 16-byte boundary.
  append_vertex(c.vertex_data, {0, 0, 0}, {0, 0, 1}, {0, 1});
  append_vertex(c.vertex_data, {1, 0, 0}, {0, 0, 1}, {1, 1});
  append_vertex(c.vertex_data, {0, 1, 0}, {0, 0, 1}, {0, 0});
  append_vertex(c.vertex_data, {-1, 0, -1}, {0, 1, 0}, {0, 1});
  append_vertex(c.vertex_data, {1, 0, -1}, {0, 1, 0}, {1, 1});
  append_vertex(c.vertex_data, {-1, 0, 1}, {0, 1, 0}, {0, 0});
  append_vertex(c.vertex_data, {1, 0, 1}, {0, 1, 0}, {1, 0});
  for (std::uint32_t i : {0u, 1u, 2u, 0u /* padding */}) append32(c.index_data, i);
  for (std::uint32_t i : {0u, 2u, 1u, 1u, 2u, 3u}) append32(c.index_data, i);
  // vertex_offset, vertex_count, index_count, index_offset, bounds_min, pad, bounds_max, pad
  c.meshes = {
      {0, 3, 3, 0, {0, 0, 0}, 0, {1, 1, 0}, 0},
      {3 * sizeof(Vertex), 4, 6, 16, {-1, 0, -1}, 0, {1, 0, 1}, 0},
  };
  // name, first_part, part_count, bounds_min, pad, bounds_max, pad
  c.models = {
      {names.add("triangle"), 0, 1, {0, 0, 0}, 0, {1, 1, 0}, 0},
      {names.add("floor"), 1, 2, {-1, 0, -1}, 0, {3, 0, 1}, 0},
  };
  // mesh, material, transform (column-major)
  c.parts = {{0, kNone, translation(0, 0, 0)}, {1, 0, translation(0, 0, 0)}, {1, 1, translation(2, 0, 0)}};

  // A parent chain root <- arm <- hand, and a second root without animators.
  // name, parent, model, material, rotation_mode, translate, first_animator, euler_degrees,
  // animator_count, rotation, scale, pad
  const std::array<float, 4> turned = {0, 0.3826834f, 0, 0.9238795f};
  const std::array<float, 4> identity = {0, 0, 0, 1};
  c.entities = {
      {names.add("root"), kNone, 1, kNone, u(RotationMode::EulerXYZ), {0, 0, 0}, 0, {0, 45, 0}, 1,
       turned, {1, 1, 1}, 0},
      {names.add("arm"), 0, 0, 2, u(RotationMode::Quaternion), {0, 1, 0}, 1, {0, 0, 0}, 1, identity,
       {1, 1, 1}, 0},
      {names.add("hand"), 1, 0, kNone, u(RotationMode::Quaternion), {0, 0.5f, 0}, 2, {0, 0, 0}, 1,
       identity, {0.5f, 0.5f, 0.5f}, 0},
      {names.add("ground"), kNone, 1, kNone, u(RotationMode::EulerXYZ), {0, 0, 0}, 0, {0, 0, 0}, 0,
       identity, {1, 1, 1}, 0},
  };
  // kind, channel, component, path_mode, amplitude, frequency, phase_radians, offset, axis,
  // degrees_per_second, track_first, track_count
  c.animators = {
      {u(AnimatorKind::Oscillate), u(Channel::Translate), 1, 0, 0.5f, 0.25f, 1.5707964f, 1,
       {0, 0, 0}, 0, {0, 0, 0}, {0, 0, 0}},
      {u(AnimatorKind::Spin), 0, 0, 0, 0, 0, 0, 0, {0, 1, 0}, 90, {0, 0, 0}, {0, 0, 0}},
      {u(AnimatorKind::Path), 0, 0, u(PathMode::PingPong), 0, 0, 0, 0, {0, 0, 0}, 0, {0, 3, 0},
       {3, 2, 0}},  // translate keys [0, 3), rotate keys [3, 5)
  };
  c.keyframes = {{0.0f, {0, 0, 0, 0}}, {1.0f, {1, 0, 0, 0}}, {2.5f, {1, 1, 0, 0}},
                 {0.0f, {0, 0, 0, 1}}, {4.0f, {0, 1, 0, 0}}};
  return c;
}

// Records have no implicit padding (pack_format.h pins their sizes), so bytes compare values.
template <class R> bool same(const R& a, const R& b) { return std::memcmp(&a, &b, sizeof(R)) == 0; }

template <class R> void expect_same_records(const std::vector<R>& got, const std::vector<R>& want,
                                            const char* what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(same(got[i], want[i])) << what << " " << i;
}

template <class T> bool blob_equals(std::span<const std::uint8_t> got, const T& want) {
  return got.size() == want.size() && std::equal(got.begin(), got.end(),
                                                 reinterpret_cast<const std::uint8_t*>(want.data()));
}

const ReadFailure* failure_of(const ReadResult& r) { return std::get_if<ReadFailure>(&r); }

std::string describe(const ReadResult& r) {
  if (const ReadFailure* f = failure_of(r)) {
    return std::string(read_error_name(f->code)) + " at " + std::to_string(f->offset) + ": " + f->message;
  }
  return "accepted";
}

// Reads `bytes` and expects refusal with `code`; returns the failure (or a blank one).
ReadFailure expect_refused(const Bytes& bytes, ReadError code) {
  const ReadResult r = read_pack(bytes);
  const ReadFailure* f = failure_of(r);
  if (f == nullptr) {
    ADD_FAILURE() << "pack was accepted; expected " << read_error_name(code);
    return ReadFailure{code, 0, ""};
  }
  EXPECT_EQ(f->code, code) << describe(r);
  EXPECT_FALSE(f->message.empty());
  return *f;
}

// What a player relies on after read_pack() succeeds, checked independently of the reader.
void expect_drawable(const PackView& v) {
  const auto inside = [](std::uint64_t first, std::uint64_t count, std::uint64_t size) {
    return first <= size && count <= size - first;
  };
  const auto name_ok = [&](StringRef r) { return inside(r.offset, r.length, v.strings.size()); };
  ASSERT_LT(v.scene.default_camera, v.cameras.size());
  ASSERT_TRUE(name_ok(v.scene.name));
  if (v.scene.sky_kind == u(SkyKind::Environment)) {
    ASSERT_LT(v.scene.environment, v.textures.size());
    ASSERT_EQ(v.textures[v.scene.environment].kind, u(TextureKind::Cube));
  }
  for (const CameraRecord& c : v.cameras) {
    ASSERT_TRUE(name_ok(c.name) && c.near_plane > 0 && c.far_plane > c.near_plane);
  }
  for (const TextureRecord& t : v.textures) {
    ASSERT_TRUE(name_ok(t.name) && t.data_size != 0);
    ASSERT_EQ(t.data_size, texel_data_size(t.width, t.height, t.faces, t.mip_count));
    ASSERT_TRUE(inside(t.data_offset, t.data_size, v.texel_data.size()));
  }
  for (const MaterialRecord& m : v.materials) {
    ASSERT_TRUE(name_ok(m.name) && m.shading < kShadingCount);
    ASSERT_TRUE(m.diffuse_texture == kNone || m.diffuse_texture < v.textures.size());
  }
  for (const MeshRecord& m : v.meshes) {
    ASSERT_TRUE(inside(m.vertex_offset, std::uint64_t(m.vertex_count) * 32, v.vertex_data.size()));
    ASSERT_TRUE(inside(m.index_offset, std::uint64_t(m.index_count) * 4, v.index_data.size()));
    for (std::uint32_t k = 0; k < m.index_count; ++k) {
      const std::uint8_t* p = v.index_data.data() + m.index_offset + 4 * k;
      ASSERT_LT(p[0] | p[1] << 8 | p[2] << 16 | std::uint32_t(p[3]) << 24, m.vertex_count);
    }
  }
  for (const ModelRecord& m : v.models) {
    ASSERT_TRUE(name_ok(m.name));
    ASSERT_TRUE(m.part_count == 0 || inside(m.first_part, m.part_count, v.parts.size()));
  }
  for (const PartRecord& p : v.parts) {
    ASSERT_LT(p.mesh, v.meshes.size());
    ASSERT_TRUE(p.material == kNone || p.material < v.materials.size());
  }
  for (std::size_t i = 0; i < v.entities.size(); ++i) {
    const EntityRecord& e = v.entities[i];
    ASSERT_TRUE(name_ok(e.name));
    ASSERT_TRUE(e.parent == kNone || e.parent < i);
    ASSERT_LT(e.model, v.models.size());
    ASSERT_TRUE(e.material == kNone || e.material < v.materials.size());
    ASSERT_TRUE(e.animator_count == 0 || inside(e.first_animator, e.animator_count, v.animators.size()));
  }
  for (const AnimatorRecord& a : v.animators) {
    for (std::size_t c = 0; c < 3; ++c) {
      if (a.track_count[c] == 0) continue;
      ASSERT_TRUE(inside(a.track_first[c], a.track_count[c], v.keyframes.size()));
      for (std::uint32_t k = 1; k < a.track_count[c]; ++k) {
        ASSERT_LT(v.keyframes[a.track_first[c] + k - 1].time, v.keyframes[a.track_first[c] + k].time);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Writer

TEST(StringTable, StoresEachDistinctStringOnceInOrder) {
  std::string blob;
  StringTable t(blob);
  const StringRef a = t.add("camera");
  const StringRef b = t.add("light");
  const StringRef a2 = t.add("camera");
  const StringRef inner = t.add("ame");  // already present inside "camera"
  const StringRef empty = t.add("");
  EXPECT_EQ(blob, "cameralight");
  EXPECT_TRUE(same(a, StringRef{0, 6}));
  EXPECT_TRUE(same(b, StringRef{6, 5}));
  EXPECT_TRUE(same(a2, a));
  EXPECT_EQ(blob.substr(inner.offset, inner.length), "ame");
  EXPECT_EQ(empty.length, 0u);
  EXPECT_LE(empty.offset, blob.size());
}

TEST(PackWriter, LaysOutHeaderAndSectionsAsDocumented) {
  const PackContents c = make_contents();
  const Bytes b = write_pack(c);
  ASSERT_GE(b.size(), kHeaderSize);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 8), "DIORPACK");
  EXPECT_EQ(get_le(b, 8, 2), kVersionMajor);
  EXPECT_EQ(get_le(b, 10, 2), kVersionMinor);
  EXPECT_EQ(get32(b, 12), 0u);
  EXPECT_EQ(get64(b, 16), b.size());
  EXPECT_EQ(get32(b, 32), 15u);
  EXPECT_EQ(get32(b, 36), kHeaderSize);
  for (std::size_t i = 40; i < kHeaderSize; ++i) EXPECT_EQ(b[i], 0) << "reserved byte " << i;

  // The checksum is XXH3-64 of the file with its own field zeroed, computed here directly.
  Bytes zeroed = b;
  put64(zeroed, kChecksumAt, 0);
  EXPECT_EQ(get64(b, kChecksumAt), XXH3_64bits(zeroed.data(), zeroed.size()));
  EXPECT_EQ(get64(b, kChecksumAt), compute_checksum(b.data(), b.size()));

  const std::array<std::pair<const char*, std::uint32_t>, 15> order = {{
      {"STRS", 1}, {"SCNE", 104}, {"CAMS", 56}, {"LGHT", 80}, {"TEXR", 64}, {"MATL", 48},
      {"MESH", 56}, {"MODL", 48}, {"PART", 72}, {"ENTS", 88}, {"ANIM", 72}, {"KEYS", 20},
      {"VTXS", 1}, {"IDXS", 1}, {"TEXD", 1}}};
  std::uint64_t end = kHeaderSize + 15 * kEntrySize;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::size_t e = kHeaderSize + i * kEntrySize;
    EXPECT_EQ(std::string(b.begin() + e, b.begin() + e + 4), order[i].first);
    EXPECT_EQ(get32(b, e + 4), order[i].second) << order[i].first;
    const std::uint64_t offset = get64(b, e + 8);
    const std::uint64_t size = get64(b, e + 16);
    EXPECT_EQ(offset % kSectionAlignment, 0u) << order[i].first;
    EXPECT_GE(offset, end) << order[i].first << " must follow the previous section";
    EXPECT_LT(offset, end + kSectionAlignment) << order[i].first << " must not leave a gap";
    for (std::uint64_t p = end; p < offset; ++p) EXPECT_EQ(b[p], 0) << "padding byte " << p;
    EXPECT_EQ(size, get64(b, e + 24) * order[i].second) << order[i].first;
    end = offset + size;
  }
  EXPECT_EQ(end, b.size());

  // A few fields at their documented offsets, as little-endian bytes.
  const std::uint64_t cams = section_offset(b, SectionKind::Cameras);
  EXPECT_EQ(get32(b, cams + 56 + 20), std::bit_cast<std::uint32_t>(35.0f));  // cameras[1].yfov
  const std::uint64_t meshes = section_offset(b, SectionKind::Meshes);
  EXPECT_EQ(get64(b, meshes + 56 + 0), 96u);   // meshes[1].vertex_offset
  EXPECT_EQ(get32(b, meshes + 56 + 12), 6u);   // meshes[1].index_count
  EXPECT_EQ(get64(b, meshes + 56 + 16), 16u);  // meshes[1].index_offset
  const std::uint64_t ents = section_offset(b, SectionKind::Entities);
  EXPECT_EQ(get32(b, ents + 2 * 88 + 8), 1u);  // entities[2].parent
  EXPECT_EQ(get32(b, ents + 0 * 88 + 56 + 12), std::bit_cast<std::uint32_t>(0.9238795f));  // rotation.w
  const std::uint64_t anims = section_offset(b, SectionKind::Animators);
  EXPECT_EQ(get32(b, anims + 2 * 72 + 48 + 4), 3u);  // animators[2].track_first[Rotate]
  const std::uint64_t strs = section_offset(b, SectionKind::Strings);
  EXPECT_EQ(std::string(b.begin() + strs, b.begin() + strs + 10), "demo scene");
}

TEST(PackWriter, OutputIsDeterministicAndPaddingIsZeroed) {
  const PackContents c = make_contents();
  const Bytes first = write_pack(c);
  EXPECT_EQ(first, write_pack(c));
  EXPECT_EQ(first, write_pack(make_contents()));
  PackContents dirty = c;
  dirty.scene.pad2 = 0xDEADBEEF;
  dirty.cameras[0].pad = {1, 2};
  dirty.meshes[1].pad1 = 7;
  dirty.entities[3].pad0 = 9;
  EXPECT_EQ(write_pack(dirty), first);
}

TEST(PackWriter, WritesEveryRecordSectionEvenWhenEmpty) {
  PackContents c;
  c.scene.duration = 1;
  c.scene.frame_rate = 24;
  c.scene.environment = kNone;
  c.cameras.push_back({{}, {0, 0, 0}, 60, {0, 0, 0, 1}, 1, 2, {}});
  const Bytes b = write_pack(c);
  const ReadResult r = read_pack(b);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  EXPECT_EQ(v.sections.size(), 15u);
  EXPECT_TRUE(v.entities.empty());
  EXPECT_TRUE(v.vertex_data.empty());
  for (const SectionEntry& e : v.sections) EXPECT_EQ(e.offset % kSectionAlignment, 0u);
}

// ---------------------------------------------------------------------------------------------
// Reader: acceptance

TEST(PackReader, RoundTripsEveryRecordAndBlob) {
  const PackContents c = make_contents();
  const Bytes b = write_pack(c);
  const ReadResult r = read_pack(b);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  EXPECT_EQ(v.header.version_major, kVersionMajor);
  EXPECT_EQ(v.header.file_size, b.size());
  EXPECT_TRUE(same(v.scene, c.scene));
  expect_same_records(v.cameras, c.cameras, "camera");
  expect_same_records(v.lights, c.lights, "light");
  expect_same_records(v.textures, c.textures, "texture");
  expect_same_records(v.materials, c.materials, "material");
  expect_same_records(v.meshes, c.meshes, "mesh");
  expect_same_records(v.models, c.models, "model");
  expect_same_records(v.parts, c.parts, "part");
  expect_same_records(v.entities, c.entities, "entity");
  expect_same_records(v.animators, c.animators, "animator");
  expect_same_records(v.keyframes, c.keyframes, "keyframe");
  EXPECT_EQ(v.strings, c.strings);
  EXPECT_TRUE(blob_equals(v.vertex_data, c.vertex_data));
  EXPECT_TRUE(blob_equals(v.index_data, c.index_data));
  EXPECT_TRUE(blob_equals(v.texel_data, c.texel_data));
  // Blobs are views into the caller's buffer, not copies.
  EXPECT_GE(v.texel_data.data(), b.data());
  EXPECT_LE(v.texel_data.data() + v.texel_data.size(), b.data() + b.size());
  EXPECT_EQ(v.str(v.cameras[1].name), "close-up");
  EXPECT_EQ(v.str(v.entities[2].name), "hand");
  ASSERT_EQ(v.sections.size(), 15u);
  EXPECT_EQ(v.sections[0].kind, u(SectionKind::Strings));
  EXPECT_EQ(v.sections[14].kind, u(SectionKind::TexelData));
  expect_drawable(v);
}

TEST(PackReader, ReadsFromAnUnalignedBuffer) {
  const Bytes b = write_pack(make_contents());
  std::vector<std::uint8_t> storage(b.size() + 1);
  std::copy(b.begin(), b.end(), storage.begin() + 1);
  const ReadResult r = read_pack(std::span<const std::uint8_t>(storage.data() + 1, b.size()));
  ASSERT_FALSE(failure_of(r)) << describe(r);
  EXPECT_TRUE(same(std::get<PackView>(r).meshes[1], make_contents().meshes[1]));
}

// A version 1.0 pack kept as bytes: the writer's output may change only on purpose, and every
// later reader of major version 1 must still accept it. On a mismatch the new bytes are left in
// the working folder for review; copy them over the golden file only with a format change.
TEST(PackFormat, MatchesTheVersion1GoldenBlob) {
  const std::string path = DIORAMA_SOURCE_DIR "/tests/data/pack/demo-v1.0.pack";
  std::ifstream in(path, std::ios::binary);
  const Bytes golden{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const Bytes written = write_pack(make_contents());
  if (golden != written) {
    std::ofstream("demo-v1.0.actual.pack", std::ios::binary)
        .write(reinterpret_cast<const char*>(written.data()), std::streamsize(written.size()));
    const auto diff = std::mismatch(golden.begin(), golden.end(), written.begin(), written.end());
    ADD_FAILURE() << path << " (" << golden.size() << " bytes) differs from the writer's "
                  << written.size() << " bytes from byte " << (diff.first - golden.begin());
  }
  const ReadResult r = read_pack(golden);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  expect_same_records(std::get<PackView>(r).animators, make_contents().animators, "animator");
}

TEST(PackReader, ErrorNamesAreStable) {
  EXPECT_STREQ(read_error_name(ReadError::Truncated), "truncated");
  EXPECT_STREQ(read_error_name(ReadError::BadMagic), "bad-magic");
  EXPECT_STREQ(read_error_name(ReadError::UnsupportedVersion), "unsupported-version");
  EXPECT_STREQ(read_error_name(ReadError::BadChecksum), "bad-checksum");
  EXPECT_STREQ(read_error_name(ReadError::BadSectionTable), "bad-section-table");
  EXPECT_STREQ(read_error_name(ReadError::BadRecord), "bad-record");
}

// Inserts a 32-byte entry after the table (shifting every section by 32, which keeps their
// alignment) and appends a 16-byte section of `kind` at the end.
Bytes with_extra_section(const Bytes& b, std::uint32_t kind, std::uint16_t minor) {
  const std::uint32_t count = get32(b, 32);
  const std::size_t table_end = kHeaderSize + count * kEntrySize;
  Bytes out(b.begin(), b.begin() + table_end);
  out.resize(table_end + kEntrySize, 0);
  out.insert(out.end(), b.begin() + table_end, b.end());
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t e = kHeaderSize + i * kEntrySize;
    put64(out, e + 8, get64(out, e + 8) + kEntrySize);
  }
  out.resize((out.size() + 15) / 16 * 16, 0);
  const std::size_t extra = out.size();
  for (int i = 0; i < 16; ++i) out.push_back(std::uint8_t(0xA0 + i));
  put32(out, table_end, kind);  // record size 1, offset, size 16, count 16
  put32(out, table_end + 4, 1);
  for (std::size_t k = 0; k < 3; ++k) put64(out, table_end + 8 + 8 * k, k == 0 ? extra : 16);
  put32(out, 32, count + 1);
  put64(out, 16, out.size());
  put_le(out, 10, minor, 2);
  refix_checksum(out);
  return out;
}

TEST(PackReader, AcceptsNewerMinorVersionAndSkipsItsUnknownSections) {
  const Bytes b = write_pack(make_contents());
  Bytes newer = b;
  put_le(newer, 10, kVersionMinor + 1, 2);
  refix_checksum(newer);
  ASSERT_FALSE(failure_of(read_pack(newer))) << describe(read_pack(newer));

  const Bytes extended = with_extra_section(b, fourcc('N', 'E', 'W', 'S'), kVersionMinor + 1);
  const ReadResult r = read_pack(extended);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  EXPECT_EQ(v.sections.size(), 16u);
  EXPECT_EQ(v.sections[15].kind, fourcc('N', 'E', 'W', 'S'));
  expect_same_records(v.entities, make_contents().entities, "entity");
  EXPECT_TRUE(blob_equals(v.texel_data, make_contents().texel_data));
}

// ---------------------------------------------------------------------------------------------
// Reader: framing

TEST(PackReader, RejectsTruncatedAtEveryByteOfTheHeader) {
  const Bytes b = write_pack(make_contents());
  for (std::size_t n = 0; n < kHeaderSize; ++n) {
    const Bytes cut(b.begin(), b.begin() + n);
    const ReadFailure f = expect_refused(cut, ReadError::Truncated);
    EXPECT_EQ(f.offset, n);
  }
}

TEST(PackReader, RejectsTruncatedAtEverySectionBoundary) {
  const Bytes b = write_pack(make_contents());
  std::vector<std::size_t> cuts = {kHeaderSize, kHeaderSize + 15 * kEntrySize - 1};
  for (std::size_t i = 0; i < 15; ++i) {
    const std::size_t e = kHeaderSize + i * kEntrySize;
    cuts.push_back(get64(b, e + 8));
    cuts.push_back(get64(b, e + 8) + get64(b, e + 16));
  }
  for (std::size_t n : cuts) {
    if (n >= b.size()) continue;
    SCOPED_TRACE("cut at " + std::to_string(n));
    const Bytes cut(b.begin(), b.begin() + n);
    EXPECT_EQ(expect_refused(cut, ReadError::Truncated).offset, n);
    // A consistent truncation (file_size and checksum fixed) must still be refused by the
    // structure it cuts: the table, or a section running past the end.
    Bytes consistent = cut;
    put64(consistent, 16, n);
    refix_checksum(consistent);
    const ReadResult r = read_pack(consistent);
    const ReadFailure* f = failure_of(r);
    ASSERT_NE(f, nullptr);
    if (n < kHeaderSize + 15 * kEntrySize) {
      EXPECT_EQ(f->code, ReadError::Truncated) << describe(r);
    } else {
      EXPECT_EQ(f->code, ReadError::BadSectionTable) << describe(r);
      EXPECT_NE(f->message.find("past the end"), std::string::npos) << f->message;
    }
  }
}

TEST(PackReader, RejectsTrailingBytes) {
  Bytes b = write_pack(make_contents());
  b.push_back(0);
  EXPECT_EQ(expect_refused(b, ReadError::BadSectionTable).offset, 16u);
}

TEST(PackReader, RejectsWrongMagic) {
  Bytes b = write_pack(make_contents());
  b[3] = 'X';
  refix_checksum(b);
  const ReadFailure f = expect_refused(b, ReadError::BadMagic);
  EXPECT_EQ(f.offset, 0u);
  EXPECT_NE(f.message.find("DIOXPACK"), std::string::npos) << f.message;
}

TEST(PackReader, RejectsUnknownMajorVersion) {
  Bytes b = write_pack(make_contents());
  put_le(b, 8, 2, 2);
  refix_checksum(b);
  const ReadFailure f = expect_refused(b, ReadError::UnsupportedVersion);
  EXPECT_EQ(f.message, "pack version 2.0 is not supported by this reader (reads version 1.x)");
  EXPECT_EQ(f.offset, 8u);
  put_le(b, 8, 0, 2);
  put_le(b, 10, 7, 2);
  refix_checksum(b);
  EXPECT_NE(expect_refused(b, ReadError::UnsupportedVersion).message.find("0.7"), std::string::npos);
}

TEST(PackReader, ChecksumCatchesEveryFlippedByte) {
  const Bytes b = write_pack(make_contents());
  for (std::size_t p = 0; p < b.size(); ++p) {
    Bytes bad = b;
    bad[p] ^= 0x10;
    SCOPED_TRACE("byte " + std::to_string(p));
    if (p < 8) {
      expect_refused(bad, ReadError::BadMagic);
    } else if (p < 10) {
      expect_refused(bad, ReadError::UnsupportedVersion);
    } else if (p >= 16 && p < 24) {
      const ReadResult r = read_pack(bad);
      const ReadFailure* f = failure_of(r);
      ASSERT_NE(f, nullptr);
      EXPECT_TRUE(f->code == ReadError::Truncated || f->code == ReadError::BadSectionTable);
    } else {
      expect_refused(bad, ReadError::BadChecksum);
    }
  }
}

// With the checksum re-fixed after each change, every deeper check faces hostile bytes. The
// test passes if nothing crashes (run it under ASan) and whatever is accepted is drawable.
TEST(PackReader, MemorySafeOnFlippedBytes) {
  const Bytes b = write_pack(make_contents());
  std::size_t accepted = 0;
  for (std::size_t p = 0; p < b.size(); ++p) {
    for (std::uint8_t mask : {std::uint8_t(0x01), std::uint8_t(0x80), std::uint8_t(0xFF)}) {
      Bytes bad = b;
      bad[p] ^= mask;
      if (p < kChecksumAt || p >= kChecksumAt + 8) refix_checksum(bad);
      const ReadResult r = read_pack(bad);
      if (const PackView* v = std::get_if<PackView>(&r)) {
        ++accepted;
        SCOPED_TRACE("byte " + std::to_string(p));
        expect_drawable(*v);
      }
    }
  }
  EXPECT_LT(accepted, 3 * b.size());  // most single-byte changes break something checked
  // Random multi-byte damage, deterministic: also large values in offsets and counts.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto next = [&state] {  // xorshift64
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return state;
  };
  for (int round = 0; round < 3000; ++round) {
    Bytes bad = b;
    const int edits = 1 + int(next() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t p = kHeaderSize + next() % (b.size() - kHeaderSize - 4);
      if (next() % 2 == 0) {
        put32(bad, p, std::uint32_t(next()));
      } else {
        bad[p] = std::uint8_t(next());
      }
    }
    refix_checksum(bad);
    const ReadResult r = read_pack(bad);
    if (const PackView* v = std::get_if<PackView>(&r)) expect_drawable(*v);
  }
}

TEST(PackReader, RejectsMisalignedSection) {
  Bytes b = write_pack(make_contents());
  const std::size_t e = entry_at(b, SectionKind::Cameras);
  put64(b, e + 8, get64(b, e + 8) + 4);
  refix_checksum(b);
  const ReadFailure f = expect_refused(b, ReadError::BadSectionTable);
  EXPECT_EQ(f.offset, e + 8);
  EXPECT_NE(f.message.find("multiple of 16"), std::string::npos) << f.message;
}

TEST(PackReader, RejectsOverlappingSections) {
  Bytes b = write_pack(make_contents());
  const std::size_t lights = entry_at(b, SectionKind::Lights);
  put64(b, lights + 8, section_offset(b, SectionKind::Cameras));
  refix_checksum(b);
  EXPECT_NE(expect_refused(b, ReadError::BadSectionTable).message.find("overlaps"), std::string::npos);

  Bytes into_table = write_pack(make_contents());
  put64(into_table, entry_at(into_table, SectionKind::Lights) + 8, kHeaderSize + kEntrySize);
  refix_checksum(into_table);
  EXPECT_NE(expect_refused(into_table, ReadError::BadSectionTable).message.find("section table"),
            std::string::npos);
}

TEST(PackReader, RejectsBadSectionEntries) {
  const Bytes good = write_pack(make_contents());
  // `edit` gets the file offset of `kind`'s entry: kind +0, record_size +4, offset +8,
  // size +16, count +24.
  struct Case {
    const char* message;  // a part of the expected message
    SectionKind kind;
    void (*edit)(Bytes&, std::size_t);
  };
  const Case cases[] = {
      {"duplicate", SectionKind::Lights, [](auto& b, auto e) { put32(b, e, u(SectionKind::Cameras)); }},
      {"unknown section kind", SectionKind::Lights,
       [](auto& b, auto e) { put32(b, e, fourcc('Z', 'Z', 'Z', 'Z')); }},
      {"expected 56", SectionKind::Cameras,  // half the record size, twice the count
       [](auto& b, auto e) { put32(b, e + 4, 28); put64(b, e + 24, get64(b, e + 24) * 2); }},
      {"not count", SectionKind::Meshes, [](auto& b, auto e) { put64(b, e + 24, get64(b, e + 24) + 1); }},
      {"record size 0", SectionKind::Vertices, [](auto& b, auto e) { put32(b, e + 4, 0); }},
      {"past the end", SectionKind::TexelData,
       [](auto& b, auto e) { put64(b, e + 16, get64(b, e + 16) + 16); put64(b, e + 24, get64(b, e + 24) + 16); }},
      {"past the end", SectionKind::Indices, [](auto& b, auto e) { put64(b, e + 8, ~std::uint64_t(15)); }},
      {"exactly one", SectionKind::Scene, [](auto& b, auto e) { put64(b, e + 16, 0); put64(b, e + 24, 0); }},
      {"(TexelData) is missing", SectionKind::Strings, [](auto& b, auto) { put32(b, 32, 14); }},
      {"section table", SectionKind::Strings, [](auto& b, auto) { put32(b, 32, 0x7FFFFFFF); }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    Bytes b = good;
    c.edit(b, entry_at(b, c.kind));
    refix_checksum(b);
    const ReadResult r = read_pack(b);
    const ReadFailure* f = failure_of(r);
    ASSERT_NE(f, nullptr);
    EXPECT_TRUE(f->code == ReadError::BadSectionTable || f->code == ReadError::Truncated) << describe(r);
    EXPECT_NE(f->message.find(c.message), std::string::npos) << f->message;
  }
  // A known kind added by a newer minor version is still a duplicate.
  const Bytes dup = with_extra_section(good, u(SectionKind::Strings), kVersionMinor + 1);
  EXPECT_NE(expect_refused(dup, ReadError::BadSectionTable).message.find("duplicate"), std::string::npos);
  const Bytes old = with_extra_section(good, fourcc('N', 'E', 'W', 'S'), kVersionMinor);
  EXPECT_NE(expect_refused(old, ReadError::BadSectionTable).message.find("unknown"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Reader: records. The writer does not validate, so each case breaks the contents and the
// file is otherwise well formed with a correct checksum.

void put_f32_at(Bytes& blob, std::size_t at, float f) { put32(blob, at, std::bit_cast<std::uint32_t>(f)); }

TEST(PackReader, RejectsInvalidRecords) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  struct Case {
    const char* message;  // a part of the expected message
    void (*edit)(PackContents&);
  };
  const Case cases[] = {
      // references
      {"entity 2 \"hand\": model is 2; expected an index below 2 (the pack has 2 models)",
       [](auto& c) { c.entities[2].model = 2; }},
      {"model is none", [](auto& c) { c.entities[0].model = kNone; }},
      {"material is 3", [](auto& c) { c.entities[1].material = 3; }},
      {"parent is 2; expected an entity before this one", [](auto& c) { c.entities[1].parent = 2; }},
      {"entity 2 \"hand\": parent is 2", [](auto& c) { c.entities[2].parent = 2; }},  // itself
      {"entity 0 \"root\": parent is 2", [](auto& c) { c.entities[0].parent = 2; }},  // a cycle
      {"animators [2, 4)", [](auto& c) { c.entities[2].animator_count = 2; }},
      {"animators [4294967294, 4294967298)",
       [](auto& c) { c.entities[2].first_animator = 0xFFFFFFFE; c.entities[2].animator_count = 4; }},
      {"part 1: mesh is 5", [](auto& c) { c.parts[1].mesh = 5; }},
      {"part 1: material is 3", [](auto& c) { c.parts[1].material = 3; }},
      {"parts [1, 4)", [](auto& c) { c.models[1].part_count = 3; }},
      {"diffuse_texture is 2", [](auto& c) { c.materials[1].diffuse_texture = 2; }},
      {"not a 2D texture", [](auto& c) { c.materials[1].diffuse_texture = 1; }},
      {"default_camera is 2", [](auto& c) { c.scene.default_camera = 2; }},
      {"not a cube texture", [](auto& c) { c.scene.environment = 0; }},
      {"environment is none", [](auto& c) { c.scene.environment = kNone; }},
      {"expected none", [](auto& c) { c.scene.sky_kind = u(SkyKind::Gradient); }},
      {"rotate track [3, 6)", [](auto& c) { c.animators[2].track_count[1] = 3; }},
      {"scale track [4294967295, 4294967297)",
       [](auto& c) { c.animators[2].track_first[2] = kNone; c.animators[2].track_count[2] = 2; }},
      {"keyframe 2 has time 1, not after the previous key's 1", [](auto& c) { c.keyframes[2].time = 1; }},
      {"light 1: name", [](auto& c) { c.lights[1].name.length = 1000; }},
      {"model 0: name", [](auto& c) { c.models[0].name = StringRef{0xFFFFFFF0, 0x20}; }},
      // meshes
      {"mesh 1: index 5 is 4; expected below the mesh's vertex_count (4)",
       [](auto& c) { put32(c.index_data, 16 + 4 * 5, 4); }},
      {"5 vertices at offset 96", [](auto& c) { c.meshes[1].vertex_count = 5; }},
      {"9 indices at offset 16", [](auto& c) { c.meshes[1].index_count = 9; }},
      {"multiple of 3", [](auto& c) { c.meshes[0].index_count = 2; }},
      {"vertex_offset 8 is not a multiple of 16", [](auto& c) { c.meshes[1].vertex_offset = 8; }},
      {"index_offset 4 is not a multiple of 16", [](auto& c) { c.meshes[1].index_offset = 4; }},
      {"mesh 1: vertex 1 normal", [](auto& c) { put_f32_at(c.vertex_data, 4 * 32 + 16, kNaN); }},
      // enumerations
      {"kind is 2, not a known LightKind", [](auto& c) { c.lights[0].kind = 2; }},
      {"not a known Shading", [](auto& c) { c.materials[2].shading = kShadingCount; }},
      {"not a known SkyKind", [](auto& c) { c.scene.sky_kind = 3; }},
      {"wrap_t is 3", [](auto& c) { c.textures[0].wrap_t = 3; }},
      {"mag_filter is 9", [](auto& c) { c.textures[1].mag_filter = 9; }},
      {"not a known ColorSpace", [](auto& c) { c.textures[1].color_space = 2; }},
      {"not a known RotationMode", [](auto& c) { c.entities[3].rotation_mode = 2; }},
      {"not a known AnimatorKind", [](auto& c) { c.animators[1].kind = 3; }},
      {"not a known Channel", [](auto& c) { c.animators[0].channel = 3; }},
      {"component is 3", [](auto& c) { c.animators[0].component = 3; }},
      {"not a known PathMode", [](auto& c) { c.animators[2].path_mode = 3; }},
      // floats
      {"camera 1 \"close-up\": rotation[2] is nan", [](auto& c) { c.cameras[1].rotation[2] = kNaN; }},
      {"transform[12] is inf", [](auto& c) { c.parts[2].transform[12] = kInf; }},
      {"keyframe 1: time is nan", [](auto& c) { c.keyframes[1].time = kNaN; }},
      {"duration is 0", [](auto& c) { c.scene.duration = 0; }},
      {"frame_rate is -30", [](auto& c) { c.scene.frame_rate = -30; }},
      {"near_plane is 0", [](auto& c) { c.cameras[0].near_plane = 0; }},
      {"far_plane is 0.1", [](auto& c) { c.cameras[0].far_plane = 0.1f; }},
      {"yfov_degrees is 180", [](auto& c) { c.cameras[0].yfov_degrees = 180; }},
      // textures
      {"faces is 1; expected 6", [](auto& c) { c.textures[1].faces = 1; }},
      {"mip_count is 4; expected 1 to 3", [](auto& c) { c.textures[0].mip_count = 4; }},
      {"data_size is 40; expected 44", [](auto& c) { c.textures[0].data_size = 40; }},
      {"texel data (offset 64", [](auto& c) { c.textures[1].data_offset = 64; }},
      {"texel data", [](auto& c) { c.textures[1].data_offset = ~std::uint64_t(0) - 8; }},
      {"size is 0x2", [](auto& c) { c.textures[0].width = 0; }},
      {"expected square faces", [](auto& c) { c.textures[1].height = 1; }},
  };
  for (const Case& rc : cases) {
    SCOPED_TRACE(rc.message);
    PackContents c = make_contents();
    rc.edit(c);
    const ReadFailure f = expect_refused(write_pack(c), ReadError::BadRecord);
    EXPECT_NE(f.message.find(rc.message), std::string::npos) << f.message;
  }
}

TEST(PackReader, ReportsTheOffsetOfTheBadField) {
  PackContents c = make_contents();
  c.entities[3].model = 9;
  Bytes b = write_pack(c);
  EXPECT_EQ(expect_refused(b, ReadError::BadRecord).offset,
            section_offset(b, SectionKind::Entities) + 3 * sizeof(EntityRecord) + offsetof(EntityRecord, model));

  // The same kind of damage made to the file's bytes, checksum re-fixed.
  b = write_pack(make_contents());
  const std::uint64_t parent_at =
      section_offset(b, SectionKind::Entities) + 1 * sizeof(EntityRecord) + offsetof(EntityRecord, parent);
  put32(b, parent_at, 1);
  refix_checksum(b);
  const ReadFailure f = expect_refused(b, ReadError::BadRecord);
  EXPECT_EQ(f.offset, parent_at);
  EXPECT_NE(f.message.find("entity 1 \"arm\": parent is 1"), std::string::npos) << f.message;

  PackContents bad_index = make_contents();
  put32(bad_index.index_data, 8, 3);
  b = write_pack(bad_index);
  EXPECT_EQ(expect_refused(b, ReadError::BadRecord).offset, section_offset(b, SectionKind::Indices) + 8);
}

TEST(PackReader, ChecksIndicesSharedBetweenMeshesAgainstEachMesh) {
  // Mesh 0 reuses the quad's indices but owns only 3 vertices: index 3 is out of its range
  // even though the quad alone would accept it.
  PackContents c = make_contents();
  c.meshes[0].index_offset = 16;
  c.meshes[0].index_count = 6;
  const ReadFailure f = expect_refused(write_pack(c), ReadError::BadRecord);
  EXPECT_NE(f.message.find("mesh 0: index 5 is 3"), std::string::npos) << f.message;
  // Sharing is fine when every mesh's vertex count covers the indices.
  c.meshes[0].vertex_offset = 96;
  c.meshes[0].vertex_count = 4;
  const Bytes b = write_pack(c);  // the view refers into it
  const ReadResult r = read_pack(b);
  EXPECT_FALSE(failure_of(r)) << describe(r);
}

TEST(PackReader, AcceptsEmptyRangesAndUnusedFields) {
  PackContents c = make_contents();
  c.models[0] = {{}, kNone, 0, {0, 0, 0}, 0, {0, 0, 0}, 0};  // an empty range may point anywhere
  c.entities[3].first_animator = kNone;
  c.animators[1].channel = 77;  // Spin does not use channel, component or path_mode
  c.animators[1].component = c.animators[1].path_mode = 9;
  c.scene.sky_kind = u(SkyKind::Color);
  c.scene.environment = kNone;
  const Bytes b = write_pack(c);  // the view refers into it
  const ReadResult r = read_pack(b);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  expect_drawable(std::get<PackView>(r));
}

}  // namespace
}  // namespace diorama::pack
