// Fixtures shared by the pack tests (pack_roundtrip_test.cpp, pack_reader_test.cpp): a small
// pack using every record kind, byte access written independently of the library, and checks
// of what a player relies on.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "pack/expression.h"
#include "pack/pack_reader.h"
#include "pack/pack_writer.h"

namespace diorama::pack::test_util {

using Bytes = std::vector<std::uint8_t>;

// ---------------------------------------------------------------------------------------------
// Little-endian access written independently of the library, so layout tests do not just
// compare the writer with itself.

inline std::uint64_t get_le(const Bytes& b, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t(b.at(at + i)) << (8 * i);
  return v;
}
inline void put_le(Bytes& b, std::size_t at, std::uint64_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) b.at(at + i) = std::uint8_t(v >> (8 * i));
}
inline std::uint32_t get32(const Bytes& b, std::size_t at) { return std::uint32_t(get_le(b, at, 4)); }
inline std::uint64_t get64(const Bytes& b, std::size_t at) { return get_le(b, at, 8); }
inline void put32(Bytes& b, std::size_t at, std::uint32_t v) { put_le(b, at, v, 4); }
inline void put64(Bytes& b, std::size_t at, std::uint64_t v) { put_le(b, at, v, 8); }
inline void append32(Bytes& b, std::uint32_t v) {
  b.resize(b.size() + 4);
  put32(b, b.size() - 4, v);
}
template <class E> constexpr std::uint32_t u(E e) { return static_cast<std::uint32_t>(e); }
template <class E> constexpr std::uint8_t u8(E e) { return static_cast<std::uint8_t>(e); }

inline constexpr std::size_t kHeaderSize = 64;
inline constexpr std::size_t kEntrySize = 32;
inline constexpr std::size_t kChecksumAt = 24;

inline void refix_checksum(Bytes& b) { put64(b, kChecksumAt, compute_checksum(b.data(), b.size())); }

// File offset of the section-table entry for `kind`.
inline std::size_t entry_at(const Bytes& b, SectionKind kind) {
  const std::uint32_t count = get32(b, 32);
  const std::uint32_t table = get32(b, 36);
  for (std::size_t i = 0; i < count; ++i) {
    if (get32(b, table + i * kEntrySize) == u(kind)) return table + i * kEntrySize;
  }
  ADD_FAILURE() << "no section " << u(kind);
  return 0;
}
inline std::uint64_t section_offset(const Bytes& b, SectionKind kind) { return get64(b, entry_at(b, kind) + 8); }

// ---------------------------------------------------------------------------------------------
// A small pack using every record kind.

// A Float32 stream of `components` values per vertex, set 0, at the next 16-byte boundary of
// the Vertices blob.
inline void append_stream(PackContents& c, StreamSemantic semantic, std::uint32_t components,
                          std::initializer_list<float> values) {
  c.vertex_data.resize((c.vertex_data.size() + 15) / 16 * 16, 0);
  const std::uint64_t offset = c.vertex_data.size();
  for (float f : values) append32(c.vertex_data, std::bit_cast<std::uint32_t>(f));
  c.streams.push_back({u(semantic), 0, u(ComponentType::Float32), components, offset, values.size() * 4});
}

inline std::array<float, 16> translation(float x, float y, float z) {
  return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1};
}

inline PackContents make_contents() {
  PackContents c;
  StringTable names(c.strings);
  // Braced lists evaluate left to right, so names are added in reading order.
  // name, duration, frame_rate, default_camera, sky_kind, sky_color, environment, sky_top, pad,
  // sky_bottom, pad, ambient_top, pad, ambient_bottom, pad
  c.scene = {names.add("demo scene"), 4.0f, 30.0f, 1, u(SkyKind::Environment), {0.1f, 0.2f, 0.3f},
             1, {0.4f, 0.5f, 0.9f}, 0, {0.2f, 0.2f, 0.1f}, 0, {0.2f, 0.2f, 0.25f}, 0,
             {0.05f, 0.04f, 0.03f}, 0, kNone, {}};
  // name, position, yfov_degrees, rotation, near_plane, far_plane, pad
  c.cameras = {
      {names.add("overview"), {0, 2, 8}, 50, {0, 0, 0, 1}, 0.1f, 100, {}},
      {names.add("close-up"), {1, 1, 2}, 35, {0, 0.3826834f, 0, 0.9238795f}, 0.05f, 20, {}},
  };
  // name, kind, intensity, color, pad, position, pad, direction, pad, attenuation, pad,
  // spot inner and outer degrees, shadow, shadow_resolution, bias, slope bias, softness, pad
  c.lights = {
      {names.add("sun"), u(LightKind::Directional), 2.5f, {1, 0.95f, 0.9f}, 0, {0, 0, 0}, 0,
       {0, -1, 0}, 0, {1, 0, 0}, 0, 0, 0, 1, 1024, 1.0f, 2.0f, 1.5f, 0},
      {names.add("bulb"), u(LightKind::Point), 10, {1, 0.8f, 0.6f}, 0, {0, 3, 0}, 0, {0, -1, 0}, 0,
       {1, 0.1f, 0.01f}, 0, 0, 0, 0, 0, 0, 0, 0, 0},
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
  // name, shading, diffuse_texture, diffuse, shininess, specular, reflectivity, emissive, pad,
  // uv_transform. "checkered" glows and tiles its texture, so neither field is only ever neutral.
  // then (version 4) first_param, param_count, shader, alpha_mode, alpha_cutoff, flags, texgen,
  // texgen_space, texgen_matrix, outline_mode, outline_width, outline_color, pad. "checkered"
  // is masked, double-sided, planar-mapped and outlined; "mirror" has a parameter block.
  c.materials = {
      {names.add("matte"), u(Shading::Lambert), kNone, {0.8f, 0.8f, 0.8f}, 1, {0, 0, 0}, 0,
       {0, 0, 0}, 0, kIdentityUvTransform, 0, 0, kNone, u(AlphaMode::Opaque), 0.5f, kMaterialCastShadows | kMaterialReceiveShadows, u(TexGen::None),
       u(TexGenSpace::Object), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, u(OutlineMode::None), 0, {0, 0, 0}, 0},
      {names.add("checkered"), u(Shading::PhongHemisphereTexture), 0, {1, 1, 1}, 32,
       {0.5f, 0.5f, 0.5f}, 0, {0.25f, 0.5f, 1.5f}, 0, {2, 0, 0.25f, 0, 3, -0.5f}, 0, 0, kNone,
       u(AlphaMode::Mask), 0.25f, kMaterialDoubleSided | kMaterialCastShadows, u(TexGen::Planar), u(TexGenSpace::World),
       {0.5f, 0, 0, 0.25f, 0, 0, 0.5f, 0, 0, 1, 0, 0}, u(OutlineMode::Hull), 3, {0.8f, 0.1f, 0.1f}, 0},
      {names.add("mirror"), u(Shading::PhongEnvironment), kNone, {0.1f, 0.1f, 0.1f}, 128,
       {1, 1, 1}, 0.8f, {0, 0, 0}, 0, kIdentityUvTransform, 0, 1, kNone, u(AlphaMode::Opaque), 0.5f,
       kMaterialCastShadows | kMaterialReceiveShadows, u(TexGen::None), u(TexGenSpace::Object),
       {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, u(OutlineMode::None), 0, {0, 0, 0}, 0},
      {names.add("lamp"), u(Shading::Unlit), kNone, {1, 0.9f, 0.6f}, 1, {0, 0, 0}, 0,
       {2, 1.8f, 1.2f}, 0, kIdentityUvTransform, 0, 0, kNone, u(AlphaMode::Opaque), 0.5f, kMaterialCastShadows | kMaterialReceiveShadows, u(TexGen::None),
       u(TexGenSpace::Object), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, u(OutlineMode::None), 0, {0, 0, 0}, 0},
  };
  // name, type, texture, value, texcoord_set, pad, uv_transform
  c.params = {{names.add("opacity"), u(ParamType::Float), kNone, {0.5f, 0, 0, 0}, 0, 0, kIdentityUvTransform}};

  // Mesh 0: one triangle; mesh 1: a quad, its indices starting on the next 16-byte boundary.
  // Each has Position, Normal and TexCoord set 0 streams, each stream 16-byte aligned:
  // mesh 0's at 0, 48 and 96, mesh 1's at 128, 176 and 224.
  append_stream(c, StreamSemantic::Position, 3, {0, 0, 0, 1, 0, 0, 0, 1, 0});
  append_stream(c, StreamSemantic::Normal, 3, {0, 0, 1, 0, 0, 1, 0, 0, 1});
  append_stream(c, StreamSemantic::TexCoord, 2, {0, 1, 1, 1, 0, 0});
  append_stream(c, StreamSemantic::Position, 3, {-1, 0, -1, 1, 0, -1, -1, 0, 1, 1, 0, 1});
  append_stream(c, StreamSemantic::Normal, 3, {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0});
  append_stream(c, StreamSemantic::TexCoord, 2, {0, 1, 1, 1, 0, 0, 1, 0});
  for (std::uint32_t i : {0u, 1u, 2u, 0u /* padding */}) append32(c.index_data, i);
  for (std::uint32_t i : {0u, 2u, 1u, 1u, 2u, 3u}) append32(c.index_data, i);
  // vertex_count, index_count, index_offset, first_stream, stream_count, first_morph,
  // morph_count, first_frame, frame_count, bounds_min, bounds_max
  c.meshes = {
      {3, 3, 0, 0, 3, 0, 0, 0, 0, {0, 0, 0}, {1, 1, 0}},
      {4, 6, 16, 3, 3, 0, 0, 0, 0, {-1, 0, -1}, {1, 0, 1}},
  };
  // name, first_part, part_count, bounds_min, pad, bounds_max, pad, then the (empty) node,
  // skin, clip and tag ranges
  c.models = {
      {names.add("triangle"), 0, 1, {0, 0, 0}, 0, {1, 1, 0}, 0, 0, 0, 0, 0, 0, 0, 0, 0},
      {names.add("floor"), 1, 2, {-1, 0, -1}, 0, {3, 0, 1}, 0, 0, 0, 0, 0, 0, 0, 0, 0},
  };
  // mesh, material, transform (column-major), node, skin
  c.parts = {{0, kNone, translation(0, 0, 0), kNone, kNone},
             {1, 0, translation(0, 0, 0), kNone, kNone},
             {1, 1, translation(2, 0, 0), kNone, kNone}};

  // A parent chain root <- arm <- hand whose root is a pivot (no model), and a second root
  // without animators.
  // name, parent, model, material, rotation_mode, translate, first_animator, euler_degrees,
  // animator_count, rotation, scale, pad, then no clip: clip, clip_speed, clip_mode,
  // clip_start, fade_clip, fade_start, fade_duration, fade_speed, fade_mode, attach_kind,
  // attach_index, pad
  const std::array<float, 4> turned = {0, 0.3826834f, 0, 0.9238795f};
  const std::array<float, 4> identity = {0, 0, 0, 1};
#define kNoClip kNone, 1, 0, 0, kNone, 0, 0, 1, 0, u(AttachKind::None), kNone, 0
  c.entities = {
      {names.add("root"), kNone, kNone, kNone, u(RotationMode::EulerXYZ), {0, 0, 0}, 0, {0, 45, 0}, 1,
       turned, {1, 1, 1}, 0, kNoClip},
      {names.add("arm"), 0, 0, 2, u(RotationMode::Quaternion), {0, 1, 0}, 1, {0, 0, 0}, 1, identity,
       {1, 1, 1}, 0, kNoClip},
      {names.add("hand"), 1, 0, kNone, u(RotationMode::Quaternion), {0, 0.5f, 0}, 2, {0, 0, 0}, 1,
       identity, {0.5f, 0.5f, 0.5f}, 0, kNoClip},
      {names.add("ground"), kNone, 1, kNone, u(RotationMode::EulerXYZ), {0, 0, 0}, 0, {0, 0, 0}, 0,
       identity, {1, 1, 1}, 0, kNoClip},
  };
#undef kNoClip
  // kind, channel, component, path_mode, amplitude, frequency, phase_radians, offset, axis,
  // degrees_per_second, track_first, track_count, then the version 3 fields at their neutral
  // values: interpolation, orient, expression_offset, expression_size, velocity, start,
  // acceleration, ground, ground_height, restitution, max_bounces, pad
#define kV3 0, 0, 0, 0, {0, 0, 0}, 0, {0, 0, 0}, 0, 0, 0, 0, 0
  c.animators = {
      {u(AnimatorKind::Oscillate), u(Channel::Translate), 1, 0, 0.5f, 0.25f, 1.5707964f, 1,
       {0, 0, 0}, 0, {0, 0, 0}, {0, 0, 0}, kV3},
      {u(AnimatorKind::Spin), 0, 0, 0, 0, 0, 0, 0, {0, 1, 0}, 90, {0, 0, 0}, {0, 0, 0}, kV3},
      {u(AnimatorKind::Path), 0, 0, u(PathMode::PingPong), 0, 0, 0, 0, {0, 0, 0}, 0, {0, 3, 0},
       {3, 2, 0}, kV3},  // translate keys [0, 3), rotate keys [3, 5)
  };
#undef kV3
  // time, value, easing, handle_in, handle_out
  c.keyframes = {{0.0f, {0, 0, 0, 0}, 0, {}, {}}, {1.0f, {1, 0, 0, 0}, 0, {}, {}}, {2.5f, {1, 1, 0, 0}, 0, {}, {}},
                 {0.0f, {0, 0, 0, 1}, 0, {}, {}}, {4.0f, {0, 1, 0, 0}, 0, {}, {}}};
  return c;
}

// A Uint8 x4 stream at the next 16-byte boundary of the Vertices blob.
inline void append_u8x4_stream(PackContents& c, StreamSemantic semantic, std::initializer_list<std::uint8_t> values) {
  c.vertex_data.resize((c.vertex_data.size() + 15) / 16 * 16, 0);
  const std::uint64_t offset = c.vertex_data.size();
  c.vertex_data.insert(c.vertex_data.end(), values.begin(), values.end());
  c.streams.push_back({u(semantic), 0, u(ComponentType::Uint8), 4, offset, values.size()});
}

// make_contents() plus a posed model "walker" (model 2) using every version 3 record:
// - mesh 2: a skinned triangle (Joints, Weights) with one morph target, on skin 0 and node 0;
// - mesh 3: a vertex-animated triangle with 2 frames, on node 1;
// - nodes 0 "root" and 1 "arm" (child of root), skin 0 of both nodes;
// - clip 0 "wave" (rotation of arm, morph weights of root, the vertex frame) and clip 1 "still";
// - tag 0 "tag_weapon" with one transform per frame;
// - entity 4 "walker" playing wave, fading to still; entity 5 "sword" attached to the tag, with
//   an expression and a ballistic animator.
inline PackContents make_posed_contents() {
  PackContents c = make_contents();
  StringTable names(c.strings);
  // Mesh 2: streams 6..9, morph stream 10. Its indices are mesh 0's (0, 1, 2).
  append_stream(c, StreamSemantic::Position, 3, {0, 0, 0, 1, 0, 0, 0, 1, 0});
  append_stream(c, StreamSemantic::Normal, 3, {0, 0, 1, 0, 0, 1, 0, 0, 1});
  append_u8x4_stream(c, StreamSemantic::Joints, {0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0});
  append_stream(c, StreamSemantic::Weights, 4, {0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  append_stream(c, StreamSemantic::Position, 3, {0, 0, 0.5f, 0, 0, 0.5f, 0, 0, 0.5f});
  c.morphs = {{names.add("bulge"), 10, 1, 0.25f, 0}};
  // Mesh 3: streams 11, 12; frames 0 and 1 with streams 13..16.
  for (int k = 0; k < 3; ++k) {
    append_stream(c, StreamSemantic::Position, 3, {0, 0, 0, 1, 0, 0, 0, float(k), 0});
    append_stream(c, StreamSemantic::Normal, 3, {0, 0, 1, 0, 0, 1, 0, 0, 1});
  }
  c.frames = {{names.add("run1"), 13, 2, {0, 0, 0}, {1, 1, 0}}, {names.add("run2"), 15, 2, {0, 0, 0}, {1, 2, 0}}};
  c.meshes.push_back({3, 3, 0, 6, 4, 0, 1, 0, 0, {0, 0, 0}, {1, 1, 0.5f}});
  c.meshes.push_back({3, 3, 0, 11, 2, 0, 0, 0, 2, {0, 0, 0}, {1, 2, 0}});
  // AnimData: sampler 0 times [0, 2) and rotations [2, 10); sampler 1 [10, 12) and weights
  // [12, 14); sampler 2 [14, 16) and frame indices [16, 18); the tag's 2 frames [18, 42); the
  // root's default weight [42, 43).
  c.anim_data = {0, 1, 0, 0, 0, 1, 0, 0.7071068f, 0, 0.7071068f, 0, 0.5f, 0, 1, 0, 1, 0, 1};
  for (int f = 0; f < 2; ++f) {
    for (float v : std::initializer_list<float>{0, 1, float(f), 1, 0, 0, 0, 1, 0, 0, 0, 1}) c.anim_data.push_back(v);
  }
  c.anim_data.push_back(0.5f);
  // name, parent, weight_count, translate, rotation, scale, weights_offset, pad
  c.nodes = {{names.add("root"), kNone, 1, {0, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}, 42, 0},
             {names.add("arm"), 0, 0, {0, 1, 0}, {0, 0, 0, 1}, {1, 1, 1}, 0, 0}};
  c.skins = {{names.add("body"), 0, 2, 0, 0}};
  c.joints = {{0, 0, translation(0, 0, 0)}, {1, 0, translation(0, -1, 0)}};
  c.clips = {{names.add("wave"), 1.0f, 0, 3, 10.0f}, {names.add("still"), 0.0f, 3, 0, 0.0f}};
  c.channels = {{0, 1, u(ChannelPath::Rotation), 0},
                {1, 0, u(ChannelPath::Weights), 0},
                {2, kNone, u(ChannelPath::VertexFrame), 0}};
  c.samplers = {{u(Interpolation::Linear), 2, 0, 2, 4, 0},
                {u(Interpolation::Step), 2, 10, 12, 1, 0},
                {u(Interpolation::Linear), 2, 14, 16, 1, 0}};
  c.tags = {{names.add("tag_weapon"), 18, 2}};
  c.parts.push_back({2, kNone, translation(0, 0, 0), 0, 0});
  c.parts.push_back({3, kNone, translation(0, 0, 0), 1, kNone});
  c.models.push_back({names.add("walker"), 3, 2, {0, 0, 0}, 0, {1, 2, 1}, 0, 0, 2, 0, 1, 0, 2, 0, 1});
  // The expression `t`: push t, one value left.
  c.expression_data = {u8(ExprOp::Time)};
  const std::uint32_t first_animator = static_cast<std::uint32_t>(c.animators.size());
  AnimatorRecord expr{};
  expr.kind = u(AnimatorKind::Expression);
  expr.channel = u(Channel::Translate);
  expr.component = 1;
  expr.expression_offset = 0;
  expr.expression_size = 1;
  AnimatorRecord ball{};
  ball.kind = u(AnimatorKind::Ballistic);
  ball.velocity = {0, 2, 0};
  ball.acceleration = {0, -9.8f, 0};
  ball.ground = 1;
  ball.restitution = 0.5f;
  ball.max_bounces = 8;
  c.animators.push_back(expr);
  c.animators.push_back(ball);
  EntityRecord walker = c.entities[3];
  walker.name = names.add("walker");
  walker.model = 2;
  walker.clip = 0;
  walker.clip_mode = u(PathMode::Loop);
  walker.fade_clip = 1;
  walker.fade_start = 2;
  walker.fade_duration = 0.5f;
  walker.fade_mode = u(PathMode::Once);
  c.entities.push_back(walker);
  EntityRecord sword = c.entities[3];
  sword.name = names.add("sword");
  sword.parent = 4;
  sword.model = 0;
  sword.first_animator = first_animator;
  sword.animator_count = 2;
  sword.attach_kind = u(AttachKind::Tag);
  sword.attach_index = 0;
  c.entities.push_back(sword);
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

inline const ReadFailure* failure_of(const ReadResult& r) { return std::get_if<ReadFailure>(&r); }

inline std::string describe(const ReadResult& r) {
  if (const ReadFailure* f = failure_of(r)) {
    return std::string(read_error_name(f->code)) + " at " + std::to_string(f->offset) + ": " + f->message;
  }
  return "accepted";
}

// What a player relies on after read_pack() succeeds, checked independently of the reader.
inline void expect_drawable(const PackView& v) {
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
    for (float e : m.emissive) ASSERT_GE(e, 0.0f);
  }
  for (const MeshRecord& m : v.meshes) {
    ASSERT_TRUE(inside(m.first_stream, m.stream_count, v.streams.size()));
    bool position = false, normal = false;
    for (std::uint32_t k = m.first_stream; k < m.first_stream + m.stream_count; ++k) {
      const StreamRecord& st = v.streams[k];
      position = position || st.semantic == u(StreamSemantic::Position);
      normal = normal || st.semantic == u(StreamSemantic::Normal);
      ASSERT_EQ(st.size, std::uint64_t(m.vertex_count) * st.components * component_size(ComponentType(st.format)));
      ASSERT_TRUE(inside(st.offset, st.size, v.vertex_data.size()));
    }
    ASSERT_TRUE(position && normal);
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
    ASSERT_TRUE(p.node == kNone || p.node < v.nodes.size());
    ASSERT_TRUE(p.skin == kNone || p.skin < v.skins.size());
    ASSERT_TRUE(p.material == kNone || p.material < v.materials.size());
  }
  for (std::size_t i = 0; i < v.entities.size(); ++i) {
    const EntityRecord& e = v.entities[i];
    ASSERT_TRUE(name_ok(e.name));
    ASSERT_TRUE(e.parent == kNone || e.parent < i);
    ASSERT_TRUE(e.model == kNone || e.model < v.models.size());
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

// Inserts a 32-byte entry after the table (shifting every section by 32, which keeps their
// alignment) and appends a 16-byte section of `kind` at the end.
inline Bytes with_extra_section(const Bytes& b, std::uint32_t kind, std::uint16_t minor) {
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

// Index in the section table of the entry for `kind`.
inline std::size_t entry_index(const Bytes& b, SectionKind kind) { return (entry_at(b, kind) - get32(b, 36)) / kEntrySize; }

// The same pack with every record of every record section `delta` bytes longer (0xEE filler
// appended to each record) or shorter (its last bytes cut), sections laid out again in table
// order, with minor version `minor` and a fixed checksum: what a newer minor version that
// appends fields would write, or a broken writer.
inline Bytes with_longer_records(const Bytes& b, int delta, std::uint16_t minor) {
  const std::uint32_t count = get32(b, 32);
  const std::size_t table = get32(b, 36);
  Bytes out(b.begin(), b.begin() + std::ptrdiff_t(table + count * kEntrySize));
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t e = table + i * kEntrySize;
    const std::uint32_t size = get32(b, e + 4);
    const std::uint64_t offset = get64(b, e + 8), n = get64(b, e + 24);
    out.resize((out.size() + 15) / 16 * 16, 0);
    put64(out, e + 8, out.size());
    if (size == 1) {
      out.insert(out.end(), b.begin() + std::ptrdiff_t(offset), b.begin() + std::ptrdiff_t(offset + n));
      continue;
    }
    const std::uint32_t new_size = std::uint32_t(std::int64_t(size) + delta);
    for (std::uint64_t r = 0; r < n; ++r) {
      const auto at = b.begin() + std::ptrdiff_t(offset + r * size);
      out.insert(out.end(), at, at + std::min(size, new_size));
      for (std::uint32_t k = size; k < new_size; ++k) out.push_back(0xEE);
    }
    put32(out, e + 4, new_size);
    put64(out, e + 16, n * new_size);
  }
  put64(out, 16, out.size());
  put_le(out, 10, minor, 2);
  refix_checksum(out);
  return out;
}

}  // namespace diorama::pack::test_util
