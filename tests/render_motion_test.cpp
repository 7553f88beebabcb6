// The renderer's posed and instanced draws, in process on a headless context: packs written
// with the pack writer (so the player alone is checked against pack_format.h), drawn by
// play::Renderer into an offscreen target at 128x72 and read back.
//
//  - instancing: rigid parts sharing a mesh and material are one draw call, and the image is
//    exactly the one of a draw call per part (the same rasteriser, so no tolerance);
//  - skinning: a strip whose upper joint a clip turns by 90 degrees covers the pixels a CPU
//    skinning of its vertices (written here, from the glTF rules) projects to, and leaves the
//    bind pose's pixels to the sky;
//  - morph targets: weights 0 and 1 differ exactly where the deltas move the surface, and
//    eight targets all apply;
//  - vertex colours multiply the diffuse colour, per vertex, in linear light;
//  - frame blending: fraction 0 and 1 are the frames themselves, one half is half way.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "pack/pack_reader.h"
#include "pack/pack_streams.h"
#include "pack/pack_writer.h"
#include "player/gl_context.h"
#include "player/offscreen.h"
#include "player/renderer.h"
#include "test_util.h"

namespace diorama {
namespace {

namespace pk = pack;
template <class E> constexpr std::uint32_t u32(E e) { return static_cast<std::uint32_t>(e); }

constexpr int kWidth = 128;
constexpr int kHeight = 72;
constexpr std::array<float, 16> kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
const glm::vec3 kEye{0.0f, 0.0f, 4.0f};
constexpr float kFov = 40.0f;
constexpr std::array<float, 3> kSky = {0.02f, 0.02f, 0.03f};

// ---- Colour ----

using Srgb8 = std::array<int, 3>;

int srgb8(double linear) {
  const double l = std::clamp(linear, 0.0, 1.0);
  return static_cast<int>(std::lround(255.0 * (l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055)));
}
Srgb8 srgb8(const glm::dvec3& c) { return {srgb8(c.x), srgb8(c.y), srgb8(c.z)}; }

std::string str(const Srgb8& s) {
  return "(" + std::to_string(s[0]) + ", " + std::to_string(s[1]) + ", " + std::to_string(s[2]) + ")";
}

// ---- Packs ----

pk::StringRef name(pk::PackContents& c, const std::string& s) { return pk::StringTable(c.strings).add(s); }

std::vector<std::uint8_t> floats(const std::vector<float>& f) {
  std::vector<std::uint8_t> b(f.size() * 4);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto u = std::bit_cast<std::uint32_t>(f[i]);
    for (int k = 0; k < 4; ++k) b[i * 4 + std::size_t(k)] = std::uint8_t(u >> (8 * k));
  }
  return b;
}

// A camera at kEye looking down -z, a directional light, a dark uniform sky.
pk::PackContents base_pack() {
  pk::PackContents c;
  c.scene.name = name(c, "render_motion");
  c.scene.duration = 2.0f;
  c.scene.frame_rate = 10.0f;
  c.scene.default_camera = 0;
  c.scene.sky_kind = u32(pk::SkyKind::Color);
  c.scene.sky_color = kSky;
  c.scene.environment = pk::kNone;
  c.scene.ibl_specular = pk::kNone;
  c.scene.ambient_top = {0.2f, 0.2f, 0.2f};
  c.scene.ambient_bottom = {0.05f, 0.05f, 0.05f};
  c.cameras.push_back({name(c, "front"), {kEye.x, kEye.y, kEye.z}, kFov, {0, 0, 0, 1}, 0.1f, 100.0f, {}});
  c.lights.push_back({name(c, "sun"), u32(pk::LightKind::Directional), 1.2f, {1, 1, 1}, 0, {0, 0, 0}, 0,
                      {-0.3f, -0.5f, -0.8f}, 0, {1, 0, 0}, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  return c;
}

std::uint32_t add_material(pk::PackContents& c, pk::Shading shading, const std::array<float, 3>& diffuse) {
  pk::MaterialRecord m = pk::default_material();
  m.name = name(c, "material" + std::to_string(c.materials.size()));
  m.shading = u32(shading);
  m.diffuse = diffuse;
  c.materials.push_back(m);
  return std::uint32_t(c.materials.size() - 1);
}

// A one-part model of `mesh`; the part on `skin` when given.
std::uint32_t add_model(pk::PackContents& c, std::uint32_t mesh, std::uint32_t skin = pk::kNone) {
  c.parts.push_back({mesh, pk::kNone, kIdentity, pk::kNone, skin});
  pk::ModelRecord m{};
  m.name = name(c, "model" + std::to_string(c.models.size()));
  m.first_part = std::uint32_t(c.parts.size() - 1);
  m.part_count = 1;
  m.bounds_min = c.meshes[mesh].bounds_min;
  m.bounds_max = c.meshes[mesh].bounds_max;
  m.first_node = m.first_skin = m.first_clip = m.first_tag = 0;
  c.models.push_back(m);
  return std::uint32_t(c.models.size() - 1);
}

std::uint32_t add_entity(pk::PackContents& c, std::uint32_t model, std::uint32_t material, const glm::vec3& at = {},
                         const glm::quat& rotation = {1, 0, 0, 0}, const glm::vec3& scale = {1, 1, 1}) {
  pk::EntityRecord e{};
  e.name = name(c, "entity" + std::to_string(c.entities.size()));
  e.parent = pk::kNone;
  e.model = model;
  e.material = material;
  e.rotation_mode = u32(pk::RotationMode::Quaternion);
  e.translate = {at.x, at.y, at.z};
  e.rotation = {rotation.x, rotation.y, rotation.z, rotation.w};
  e.scale = {scale.x, scale.y, scale.z};
  e.clip = pk::kNone;
  e.clip_speed = 1.0f;
  e.clip_mode = u32(pk::PathMode::Once);
  e.fade_clip = pk::kNone;
  e.attach_kind = u32(pk::AttachKind::None);
  e.attach_index = pk::kNone;
  c.entities.push_back(e);
  return std::uint32_t(c.entities.size() - 1);
}

// A cube of edge 1 with flat normals: 24 vertices, 36 indices.
std::uint32_t add_cube(pk::PackContents& c) {
  std::vector<pk::Vertex> v;
  std::vector<std::uint32_t> idx;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      glm::vec3 n(0.0f);
      n[axis] = float(sign);
      const glm::vec3 a = axis == 0 ? glm::vec3(0, 1, 0) : axis == 1 ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
      const glm::vec3 b = glm::cross(n, a);
      const auto base = std::uint32_t(v.size());
      for (int k = 0; k < 4; ++k) {
        const glm::vec3 p = (n + ((k & 1) ? 1.0f : -1.0f) * a + ((k & 2) ? 1.0f : -1.0f) * b) * 0.5f;
        v.push_back({{p.x, p.y, p.z}, {n.x, n.y, n.z}, {0, 0}});
      }
      idx.insert(idx.end(), {base, base + 1, base + 2, base + 2, base + 1, base + 3});
    }
  }
  return pk::append_vertex_mesh(c, v, idx);
}

// The square [x0, x1] x [y0, y1] at z = 0 facing +z, as a grid of `columns` x `rows` cells.
std::uint32_t add_grid(pk::PackContents& c, float x0, float x1, float y0, float y1, int columns, int rows) {
  std::vector<pk::Vertex> v;
  std::vector<std::uint32_t> idx;
  for (int r = 0; r <= rows; ++r)
    for (int k = 0; k <= columns; ++k)
      v.push_back({{x0 + (x1 - x0) * float(k) / float(columns), y0 + (y1 - y0) * float(r) / float(rows), 0.0f},
                   {0, 0, 1},
                   {float(k) / float(columns), 1.0f - float(r) / float(rows)}});
  for (int r = 0; r < rows; ++r) {
    for (int k = 0; k < columns; ++k) {
      const auto a = std::uint32_t(r * (columns + 1) + k);
      const auto b = a + std::uint32_t(columns + 1);
      idx.insert(idx.end(), {a, a + 1, b, b, a + 1, b + 1});
    }
  }
  return pk::append_vertex_mesh(c, v, idx);
}

// The vertex positions of mesh `m`, from its Position stream.
std::vector<glm::vec3> positions(const pk::PackContents& c, std::uint32_t m) {
  const pk::MeshRecord& mesh = c.meshes[m];
  const std::uint32_t s = pk::find_stream(c.streams, mesh.first_stream, mesh.stream_count, pk::StreamSemantic::Position);
  std::vector<glm::vec3> out(mesh.vertex_count);
  std::memcpy(out.data(), c.vertex_data.data() + c.streams[s].offset, out.size() * 12);
  return out;
}

std::vector<std::uint32_t> indices(const pk::PackContents& c, std::uint32_t m) {
  const pk::MeshRecord& mesh = c.meshes[m];
  std::vector<std::uint32_t> out(mesh.index_count);
  std::memcpy(out.data(), c.index_data.data() + mesh.index_offset, out.size() * 4);
  return out;
}

// Adds a stream to the mesh that was added last (its streams are the last ones).
void add_mesh_stream(pk::PackContents& c, std::uint32_t m, pk::StreamSemantic semantic, pk::ComponentType format,
                     std::uint32_t components, const std::vector<std::uint8_t>& data) {
  ASSERT_EQ(c.meshes[m].first_stream + c.meshes[m].stream_count, c.streams.size()) << "not the last mesh";
  pk::append_stream(c, semantic, 0, format, components, data);
  ++c.meshes[m].stream_count;
}

// ---- Rendering ----

struct Image {
  std::vector<std::uint8_t> rgba;  // rows bottom-up, as read back
  play::DrawStats stats;

  // Pixel (x, y), y counted from the top.
  Srgb8 at(int x, int y) const {
    const std::size_t i = (std::size_t(kHeight - 1 - y) * kWidth + std::size_t(x)) * 4;
    return {rgba[i], rgba[i + 1], rgba[i + 2]};
  }
  int count_not(const Srgb8& colour) const {
    int n = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) n += at(x, y) != colour ? 1 : 0;
    return n;
  }
};

// Draws a verified pack at each of `times` with one renderer.
std::vector<Image> render_view(const pk::PackView& view, const std::vector<double>& times, bool instancing = true) {
  std::vector<Image> out;
  auto context = play::open_headless_context(play::ContextOptions{});
  if (!context) {
    ADD_FAILURE() << play::format_error(context.error());
    return out;
  }
  const GladGLContext& gl = (*context)->gl();
  auto renderer = play::Renderer::create(gl, view, play::RendererOptions{instancing});
  if (!renderer) {
    ADD_FAILURE() << play::format_error(renderer.error());
    return out;
  }
  auto target = play::OffscreenTarget::create(gl, kWidth, kHeight, 0);
  if (!target) {
    ADD_FAILURE() << play::format_error(target.error());
    return out;
  }
  for (double t : times) {
    (*renderer)->draw(target->draw_framebuffer(), play::FrameRequest{0, t, kWidth, kHeight});
    play::Frame frame;
    target->read_back(frame);
    out.push_back(Image{std::move(frame.rgba), (*renderer)->last_stats()});
  }
  return out;
}

// Writes `contents`, reads it back through the verifier and draws it at each of `times`.
std::vector<Image> render(const pk::PackContents& contents, const std::vector<double>& times, bool instancing = true) {
  const std::vector<std::uint8_t> bytes = pk::write_pack(contents);
  auto read = pk::read_pack(bytes);
  if (auto* f = std::get_if<pk::ReadFailure>(&read)) {
    ADD_FAILURE() << "the test's pack does not verify: " << f->message;
    return {};
  }
  return render_view(std::get<pk::PackView>(read), times, instancing);
}

Image render_one(const pk::PackContents& contents, double t = 0.0, bool instancing = true) {
  std::vector<Image> images = render(contents, {t}, instancing);
  return images.empty() ? Image{} : std::move(images.front());
}

// The pixel a world point falls in, (column, row from the top), by the camera of base_pack()
// built independently of the player: glm's perspective and look-at.
std::array<int, 2> pixel_of(const glm::vec3& p) {
  const glm::dmat4 vp = glm::perspective(glm::radians(double(kFov)), double(kWidth) / kHeight, 0.1, 100.0) *
                        glm::lookAt(glm::dvec3(kEye), glm::dvec3(kEye) + glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0));
  const glm::dvec4 clip = vp * glm::dvec4(glm::dvec3(p), 1.0);
  const glm::dvec2 ndc = glm::dvec2(clip) / clip.w;
  return {int(std::floor((ndc.x + 1.0) * 0.5 * kWidth)), int(std::floor((1.0 - ndc.y) * 0.5 * kHeight))};
}

// The x at which the ray through the centre of pixel column `x` (in the middle row) meets z = 0.
double plane_x(int x) {
  const double aspect = double(kWidth) / kHeight;
  const double ndc = 2.0 * (x + 0.5) / kWidth - 1.0;
  return ndc * aspect * std::tan(glm::radians(double(kFov)) / 2.0) * double(kEye.z);
}

const Srgb8 kSkyPixel = srgb8(glm::dvec3(kSky[0], kSky[1], kSky[2]));

::testing::AssertionResult pixel_is(const Image& img, const glm::vec3& p, const Srgb8& want, int tolerance = 1) {
  const auto [x, y] = pixel_of(p);
  if (img.rgba.empty()) return ::testing::AssertionFailure() << "no image";
  if (x < 0 || y < 0 || x >= kWidth || y >= kHeight)
    return ::testing::AssertionFailure() << "(" << p.x << ", " << p.y << ", " << p.z << ") is outside the image";
  const Srgb8 got = img.at(x, y);
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(got[std::size_t(c)] - want[std::size_t(c)]));
  if (d <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "pixel (" << x << ", " << y << ") at (" << p.x << ", " << p.y << ", " << p.z
                                       << "): expected " << str(want) << ", got " << str(got);
}

// ---- Instancing ----

TEST(RenderInstancing, SharedMeshAndMaterialIsOneDrawCallWithTheImageOfOneDrawPerPart) {
  pk::PackContents c = base_pack();
  const std::uint32_t lambert = add_material(c, pk::Shading::Lambert, {0.7f, 0.5f, 0.3f});
  const std::uint32_t phong = add_material(c, pk::Shading::Phong, {0.3f, 0.5f, 0.7f});
  const std::uint32_t cube = add_model(c, add_cube(c));
  // Twelve cubes turned and scaled differently, children of a pivot scaled unevenly (so their
  // world matrices shear and the normal matrix is not the world matrix), nine with one
  // material and three with another: two batches.
  const std::uint32_t pivot = add_entity(c, pk::kNone, pk::kNone, {0, 0, 0}, {1, 0, 0, 0}, {1.3f, 0.7f, 1.0f});
  for (int i = 0; i < 12; ++i) {
    const glm::vec3 at(-2.1f + 0.85f * float(i % 6), i < 6 ? 0.6f : -0.6f, -0.5f * float(i % 3));
    const glm::quat q = glm::angleAxis(0.4f + 0.5f * float(i), glm::normalize(glm::vec3(1.0f, float(i % 4), 0.5f)));
    const glm::vec3 scale(0.45f, 0.3f + 0.05f * float(i % 5), 0.5f);
    const std::uint32_t e = add_entity(c, cube, i % 4 == 3 ? phong : lambert, at / glm::vec3(1.3f, 0.7f, 1.0f), q, scale);
    c.entities[e].parent = pivot;
  }
  const Image instanced = render_one(c, 0.0, true);
  const Image separate = render_one(c, 0.0, false);
  ASSERT_FALSE(instanced.rgba.empty());
  ASSERT_FALSE(separate.rgba.empty());
  EXPECT_EQ(instanced.stats.draw_calls, 2u);
  EXPECT_EQ(instanced.stats.instances, 12u);
  EXPECT_EQ(separate.stats.draw_calls, 12u);
  EXPECT_GT(instanced.count_not(kSkyPixel), 1000) << "the cubes are in view";
  int differing = 0;
  for (std::size_t i = 0; i < instanced.rgba.size(); ++i) differing += instanced.rgba[i] != separate.rgba[i];
  EXPECT_EQ(differing, 0) << "bytes differ between the instanced draw and one draw per cube";
}

TEST(RenderInstancing, AnEntityScaledToNothingIsLeftOutOfItsBatch) {
  pk::PackContents c = base_pack();
  const std::uint32_t m = add_material(c, pk::Shading::Unlit, {0.9f, 0.6f, 0.2f});
  const std::uint32_t cube = add_model(c, add_cube(c));
  add_entity(c, cube, m, {-1, 0, 0});
  add_entity(c, cube, m, {0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0});
  add_entity(c, cube, m, {1, 0, 0});
  const Image img = render_one(c);
  EXPECT_EQ(img.stats.draw_calls, 1u);
  EXPECT_EQ(img.stats.instances, 2u);
  const Srgb8 colour = srgb8(glm::dvec3(0.9, 0.6, 0.2));
  EXPECT_TRUE(pixel_is(img, {-1, 0, 0.5f}, colour));
  EXPECT_TRUE(pixel_is(img, {0, 0, 0.5f}, kSkyPixel));
  EXPECT_TRUE(pixel_is(img, {1, 0, 0.5f}, colour));
}

// ---- Skinning ----

// A strip x in [-0.5, 0.5], y in [-1, 1], 2 x 8 cells, on two joints: `lower` at (0, -1) and
// its child `upper` at (0, 0). Vertices below y = 0 follow lower, above it upper, the row at
// y = 0 both by half. A clip turns upper about z from 0 at t = 0 to 90 degrees at t = 1
// (LINEAR), played once.
struct SkinnedStrip {
  pk::PackContents pack;
  std::vector<glm::vec3> rest;  // vertex positions, model space
  std::vector<std::uint32_t> triangles;
  std::vector<std::array<float, 2>> weights;  // lower, upper per vertex
};

SkinnedStrip skinned_strip() {
  SkinnedStrip s{base_pack(), {}, {}, {}};
  pk::PackContents& c = s.pack;
  const std::uint32_t material = add_material(c, pk::Shading::Unlit, {0.9f, 0.7f, 0.2f});
  const std::uint32_t mesh = add_grid(c, -0.5f, 0.5f, -1.0f, 1.0f, 2, 8);
  s.rest = positions(c, mesh);
  s.triangles = indices(c, mesh);
  std::vector<std::uint8_t> joints;
  std::vector<float> weights;
  for (const glm::vec3& p : s.rest) {
    const float upper = p.y > 1e-6f ? 1.0f : p.y < -1e-6f ? 0.0f : 0.5f;
    s.weights.push_back({1.0f - upper, upper});
    joints.insert(joints.end(), {0, 1, 0, 0});
    weights.insert(weights.end(), {1.0f - upper, upper, 0.0f, 0.0f});
  }
  add_mesh_stream(c, mesh, pk::StreamSemantic::Joints, pk::ComponentType::Uint8, 4, joints);
  add_mesh_stream(c, mesh, pk::StreamSemantic::Weights, pk::ComponentType::Float32, 4, floats(weights));

  // name, parent, weight_count, translate, rotation, scale, weights_offset, pad
  c.nodes.push_back({name(c, "lower"), pk::kNone, 0, {0, -1, 0}, {0, 0, 0, 1}, {1, 1, 1}, 0, 0});
  c.nodes.push_back({name(c, "upper"), 0, 0, {0, 1, 0}, {0, 0, 0, 1}, {1, 1, 1}, 0, 0});
  c.skins.push_back({name(c, "strip"), 0, 2, 0, 0});
  // Inverse bind matrices: joint-from-model at rest, lower at (0, -1), upper at (0, 0).
  c.joints.push_back({0, 0, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1}});
  c.joints.push_back({1, 0, kIdentity});
  // The clip: upper's rotation, keys at 0 and 1 s.
  const float h = float(std::sqrt(0.5));
  const auto keys = std::uint32_t(c.anim_data.size());
  c.anim_data.insert(c.anim_data.end(), {0.0f, 1.0f, 0, 0, 0, 1, 0, 0, h, h});
  c.samplers.push_back({u32(pk::Interpolation::Linear), 2, keys, keys + 2, 4, 0});
  c.channels.push_back({0, 1, u32(pk::ChannelPath::Rotation), 0});
  c.clips.push_back({name(c, "bend"), 1.0f, 0, 1, 0.0f});

  const std::uint32_t model = add_model(c, mesh, 0);
  c.models[model].first_node = 0;
  c.models[model].node_count = 2;
  c.models[model].first_skin = 0;
  c.models[model].skin_count = 1;
  c.models[model].first_clip = 0;
  c.models[model].clip_count = 1;
  const std::uint32_t e = add_entity(c, model, material);
  c.entities[e].clip = 0;
  return s;
}

// The strip's vertex `i` at clip time c (in [0, 1]), skinned here by the glTF rules:
// sum_j w_j * joint_model_j * inverse_bind_j * p, with upper turned by 90 c degrees about z.
glm::vec3 cpu_skinned(const SkinnedStrip& s, std::size_t i, float c) {
  const glm::mat4 lower_model = glm::translate(glm::mat4(1.0f), {0, -1, 0});
  const glm::mat4 upper_model =
      lower_model * glm::translate(glm::mat4(1.0f), {0, 1, 0}) * glm::rotate(glm::mat4(1.0f), glm::radians(90.0f * c), {0, 0, 1});
  const glm::mat4 lower_skin = lower_model * glm::translate(glm::mat4(1.0f), {0, 1, 0});
  const glm::mat4 upper_skin = upper_model;
  const glm::vec4 p(s.rest[i], 1.0f);
  return glm::vec3(s.weights[i][0] * (lower_skin * p) + s.weights[i][1] * (upper_skin * p));
}

// Whether p is inside triangle abc or within `margin` of it.
bool near_triangle(const glm::vec2& p, const glm::vec2& a, const glm::vec2& b, const glm::vec2& c, float margin) {
  const auto cross = [](const glm::vec2& u, const glm::vec2& v) { return u.x * v.y - u.y * v.x; };
  const float d1 = cross(b - a, p - a), d2 = cross(c - b, p - b), d3 = cross(a - c, p - c);
  if ((d1 >= 0 && d2 >= 0 && d3 >= 0) || (d1 <= 0 && d2 <= 0 && d3 <= 0)) return true;
  const auto segment_distance = [](const glm::vec2& q, const glm::vec2& u, const glm::vec2& v) {
    const glm::vec2 d = v - u;
    const float f = std::clamp(glm::dot(q - u, d) / glm::dot(d, d), 0.0f, 1.0f);
    return glm::length(q - (u + f * d));
  };
  return std::min({segment_distance(p, a, b), segment_distance(p, b, c), segment_distance(p, c, a)}) < margin;
}

TEST(RenderSkinning, TheTurnedJointMovesItsVerticesWhereCpuSkinningPutsThem) {
  const SkinnedStrip s = skinned_strip();
  const std::vector<Image> images = render(s.pack, {0.0, 0.5, 1.0});
  ASSERT_EQ(images.size(), 3u);
  const Srgb8 colour = srgb8(glm::dvec3(0.9, 0.7, 0.2));
  for (std::size_t k = 0; k < images.size(); ++k) {
    const float clip_time = 0.5f * float(k);
    SCOPED_TRACE("clip time " + std::to_string(clip_time));
    EXPECT_EQ(images[k].stats.skinned, 1u);
    int covered_probes = 0, sky_probes = 0;
    for (std::size_t t = 0; t + 2 < s.triangles.size(); t += 3) {
      std::array<glm::vec3, 3> posed{}, rest{};
      for (std::size_t v = 0; v < 3; ++v) {
        posed[v] = cpu_skinned(s, s.triangles[t + v], clip_time);
        rest[v] = s.rest[s.triangles[t + v]];
      }
      // Inside every posed triangle: its centroid is drawn.
      const glm::vec3 centroid = (posed[0] + posed[1] + posed[2]) / 3.0f;
      EXPECT_TRUE(pixel_is(images[k], centroid, colour)) << "posed triangle " << t / 3;
      ++covered_probes;
      // Where the rest pose had a triangle that the pose moved away from: the sky, unless a
      // posed triangle (or its edge, within two pixels' width) covers the place.
      const glm::vec3 rest_centroid = (rest[0] + rest[1] + rest[2]) / 3.0f;
      bool covered = false;
      for (std::size_t u = 0; u + 2 < s.triangles.size(); u += 3) {
        const auto xy = [&](std::size_t v) { return glm::vec2(cpu_skinned(s, s.triangles[u + v], clip_time)); };
        covered = covered || near_triangle(glm::vec2(rest_centroid), xy(0), xy(1), xy(2), 0.1f);
      }
      if (!covered) {
        EXPECT_TRUE(pixel_is(images[k], rest_centroid, kSkyPixel)) << "rest triangle " << t / 3;
        ++sky_probes;
      }
    }
    EXPECT_EQ(covered_probes, 32);
    if (k > 0) {
      // Counted for this strip: 3 rest centroids clear of the posed strip at 45 degrees, 8 at 90.
      EXPECT_GE(sky_probes, k == 1 ? 3 : 8) << "the turn moves the upper half off its rest place";
    }
  }
  // The turned tip: (0.25, 0.875) at rest, (-0.875, 0.25) after 90 degrees.
  EXPECT_TRUE(pixel_is(images[0], {0.25f, 0.875f, 0}, colour));
  EXPECT_TRUE(pixel_is(images[0], {-0.875f, 0.25f, 0}, kSkyPixel));
  EXPECT_TRUE(pixel_is(images[2], {0.25f, 0.875f, 0}, kSkyPixel));
  EXPECT_TRUE(pixel_is(images[2], {-0.875f, 0.25f, 0}, colour));
}

// The glTF tutorial's simple skin (../shared/assets/gltf/simple_skin/simple_skin.gltf) through
// the compiler: a strip of 10 vertices (x in {0, 1}, y in {0, 0.5, ..., 2}) on joints node 1 at
// (0, 1, 0) and its child node 2, whose rotation the file's clip turns about z; both inverse
// bind matrices translate by (-0.5, -1, 0), and the weights of joint node 2 are 0, 0.25, 0.5,
// 0.75, 1 by row. At 1 s the clip's key is the quaternion (0, 0, 0.707, 0.707). The expected
// positions below are those numbers, skinned here by the glTF rules; the entity stands at
// (0, -1, 0) so the strip is in the middle of the picture.
TEST(RenderSkinning, TheTutorialSimpleSkinBendsWhereItsFileSaysAtOneSecond) {
  DIORAMA_NEED_SHARED_ASSETS("gltf/simple_skin");
  testing::TempDir tmp;
  const std::string scene = R"(scene: {name: skin, duration: 5.5, frame_rate: 10}
cameras:
  front: {position: [0, 0, 4], look_at: [0, 0, 0], fov: 40, near: 0.1, far: 100}
sky: {color: [0.02, 0.02, 0.03]}
models:
  strip: {file: simple_skin.gltf}
materials:
  flat: {shading: unlit, diffuse: [0.9, 0.7, 0.2]}
entities:
  strip: {model: strip, material: flat, translate: [0, -1, 0], animation: "animation 0"}
)";
  // Scene paths are relative to the scene: the file (its buffer embedded) goes next to it.
  std::filesystem::copy_file(testing::shared_assets() / "gltf/simple_skin/simple_skin.gltf", tmp / "simple_skin.gltf");
  const auto src = tmp.write("skin.yaml", scene);
  const auto pack_path = tmp / "skin.pack";
  const auto compiled = testing::run_program(DIORAMA_COMPILE_EXE, testing::q(src) + " -o " + testing::q(pack_path) + " -q", tmp);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err;
  const std::vector<std::uint8_t> bytes = testing::read_bytes(pack_path);
  auto read = pk::read_pack(bytes);
  ASSERT_TRUE(std::holds_alternative<pk::PackView>(read));
  const pk::PackView& view = std::get<pk::PackView>(read);
  ASSERT_EQ(view.skins.size(), 1u) << "the compiler kept the skin";
  const std::vector<Image> images = render_view(view, {0.0, 1.0});
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[1].stats.skinned, 1u);

  const glm::vec3 at(0, -1, 0);
  const float h = 0.707f / std::sqrt(0.707f * 0.707f * 2.0f);
  const glm::mat4 ibm = glm::translate(glm::mat4(1.0f), {-0.5f, -1.0f, 0.0f});
  const glm::mat4 joint1 = glm::translate(glm::mat4(1.0f), {0, 1, 0});
  const auto skinned = [&](const glm::vec3& p, float w2, float turn) {
    const glm::mat4 joint2 = joint1 * glm::mat4_cast(glm::quat(turn > 0 ? h : 1.0f, 0, 0, turn > 0 ? h : 0.0f));
    return at + glm::vec3((1.0f - w2) * (joint1 * ibm * glm::vec4(p, 1)) + w2 * (joint2 * ibm * glm::vec4(p, 1)));
  };
  const Srgb8 colour = srgb8(glm::dvec3(0.9, 0.7, 0.2));
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(k == 0 ? "at 0 s" : "at 1 s");
    // The middle of each of the strip's four cells, skinned: each cell's corners moved by the
    // joints, its centre inside the moved quad.
    for (int row = 0; row < 4; ++row) {
      const float w0 = 0.25f * float(row), w1 = 0.25f * float(row + 1);
      const glm::vec3 corners[4] = {skinned({0, 0.5f * row, 0}, w0, float(k)), skinned({1, 0.5f * row, 0}, w0, float(k)),
                                    skinned({0, 0.5f * (row + 1), 0}, w1, float(k)),
                                    skinned({1, 0.5f * (row + 1), 0}, w1, float(k))};
      const glm::vec3 centre = (corners[0] + corners[1] + corners[2] + corners[3]) / 4.0f;
      EXPECT_TRUE(pixel_is(images[std::size_t(k)], centre, colour)) << "cell " << row;
    }
  }
  // The top cell's centre at rest is (0, 1.75) - 0.5 in x; after the turn nothing is there,
  // and the tip is to the left.
  EXPECT_TRUE(pixel_is(images[0], at + glm::vec3(0.0f, 1.75f, 0), colour));
  EXPECT_TRUE(pixel_is(images[1], at + glm::vec3(0.0f, 1.75f, 0), kSkyPixel));
  EXPECT_TRUE(pixel_is(images[0], at + glm::vec3(-0.75f, 1.25f, 0), kSkyPixel));
}

// ---- Morph targets ----

// The quad [-0.5, 0.5]^2 with `targets` morph targets of position deltas `delta(k, vertex)`
// and default weights `weight(k)`.
template <class Delta, class Weight>
pk::PackContents morph_quad(int targets, Delta delta, Weight weight, const std::array<float, 3>& colour) {
  pk::PackContents c = base_pack();
  const std::uint32_t material = add_material(c, pk::Shading::Unlit, colour);
  const std::uint32_t mesh = add_grid(c, -0.5f, 0.5f, -0.5f, 0.5f, 1, 1);
  const std::vector<glm::vec3> rest = positions(c, mesh);
  c.meshes[mesh].first_morph = std::uint32_t(c.morphs.size());
  c.meshes[mesh].morph_count = std::uint32_t(targets);
  for (int k = 0; k < targets; ++k) {
    std::vector<float> d;
    for (std::size_t v = 0; v < rest.size(); ++v) {
      const glm::vec3 x = delta(k, rest[v]);
      d.insert(d.end(), {x.x, x.y, x.z});
    }
    const std::uint32_t stream = pk::append_stream(c, pk::StreamSemantic::Position, 0, pk::ComponentType::Float32, 3, floats(d));
    c.morphs.push_back({name(c, "target" + std::to_string(k)), stream, 1, weight(k), 0});
  }
  add_entity(c, add_model(c, mesh), material);
  return c;
}

TEST(RenderMorph, WeightOneMovesTheSurfaceByTheDeltasAndWeightZeroDoesNot) {
  const std::array<float, 3> colour = {0.3f, 0.8f, 0.4f};
  // The right edge's vertices move 0.6 to the right.
  const auto delta = [](int, const glm::vec3& p) { return p.x > 0 ? glm::vec3(0.6f, 0, 0) : glm::vec3(0.0f); };
  const Image rest = render_one(morph_quad(1, delta, [](int) { return 0.0f; }, colour));
  const Image moved = render_one(morph_quad(1, delta, [](int) { return 1.0f; }, colour));
  const Srgb8 c = srgb8(glm::dvec3(0.3, 0.8, 0.4));
  EXPECT_EQ(moved.stats.morphed, 1u);
  EXPECT_EQ(rest.stats.morphed, 0u) << "a zero weight is not an active target";
  for (const Image* img : {&rest, &moved}) EXPECT_TRUE(pixel_is(*img, {0, 0, 0}, c)) << "the quad's middle";
  EXPECT_TRUE(pixel_is(rest, {0.8f, 0, 0}, kSkyPixel));
  EXPECT_TRUE(pixel_is(moved, {0.8f, 0, 0}, c)) << "the moved edge covers x = 0.8";
  EXPECT_TRUE(pixel_is(moved, {1.3f, 0, 0}, kSkyPixel)) << "and no further than x = 1.1";
  // Left of the moved edge the two images are the same pixels.
  const int edge_x = pixel_of({0.4f, 0, 0})[0];
  int differing = 0, differing_right = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (rest.at(x, y) == moved.at(x, y)) continue;
      if (x < edge_x) ++differing;
      else ++differing_right;
    }
  }
  EXPECT_EQ(differing, 0) << "pixels left of x = 0.4 changed";
  EXPECT_GT(differing_right, 150) << "the region x in [0.5, 1.1] (about 20 x 25 pixels) changed";
}

TEST(RenderMorph, EightActiveTargetsAllApplyAndTheSmallestBeyondEightIsLeftOut) {
  const std::array<float, 3> colour = {0.8f, 0.3f, 0.6f};
  // Targets 0..7 each shift the quad 0.1 to the right at weight 1; target 8 would lift it by 1
  // but has the smallest weight, so it is the one kMaxActiveMorphTargets leaves out.
  const auto delta = [](int k, const glm::vec3&) { return k < 8 ? glm::vec3(0.1f, 0, 0) : glm::vec3(0, 1.0f, 0); };
  const Image img = render_one(morph_quad(9, delta, [](int k) { return k < 8 ? 1.0f : 0.25f; }, colour));
  const Srgb8 c = srgb8(glm::dvec3(0.8, 0.3, 0.6));
  // Shifted by 0.8: the quad covers x in [0.3, 1.3].
  EXPECT_TRUE(pixel_is(img, {-0.2f, 0, 0}, kSkyPixel)) << "not left where it was";
  EXPECT_TRUE(pixel_is(img, {1.2f, 0, 0}, c)) << "all eight shifts applied (four would end at 0.9)";
  EXPECT_TRUE(pixel_is(img, {0.8f, 0.3f, 0}, c)) << "the ninth target's lift left out";
  EXPECT_TRUE(pixel_is(img, {0.8f, 0.7f, 0}, kSkyPixel)) << "the ninth target's lift left out";
}

// ---- Vertex colours ----

TEST(RenderVertexColor, ColoursMultiplyTheDiffuseColourPerVertexInLinearLight) {
  const std::array<float, 3> diffuse = {0.8f, 0.9f, 0.7f};
  const auto quad = [&](std::optional<pk::ComponentType> format) {
    pk::PackContents c = base_pack();
    const std::uint32_t material = add_material(c, pk::Shading::Unlit, diffuse);
    // Two quads side by side in one mesh: the left one's vertices orange, the right one's blue.
    const std::uint32_t mesh = add_grid(c, -1.0f, 1.0f, -0.5f, 0.5f, 1, 1);
    const std::vector<glm::vec3> rest = positions(c, mesh);
    if (format) {
      std::vector<float> f;
      for (const glm::vec3& p : rest) {
        const glm::vec4 col = p.x < 0 ? glm::vec4(1.0f, 0.6f, 0.2f, 1.0f) : glm::vec4(0.2f, 0.4f, 1.0f, 1.0f);
        f.insert(f.end(), {col.r, col.g, col.b, col.a});
      }
      std::vector<std::uint8_t> bytes;
      if (*format == pk::ComponentType::Float32) {
        bytes = floats(f);
      } else {
        for (float x : f) bytes.push_back(std::uint8_t(std::lround(x * 255.0f)));
      }
      add_mesh_stream(c, mesh, pk::StreamSemantic::Color, *format, 4, bytes);
    }
    add_entity(c, add_model(c, mesh), material);
    return render_one(c);
  };
  const Image plain = quad(std::nullopt);
  const glm::dvec3 d(diffuse[0], diffuse[1], diffuse[2]);
  EXPECT_TRUE(pixel_is(plain, {-0.9f, 0, 0}, srgb8(d))) << "no colours: constant white";
  EXPECT_TRUE(pixel_is(plain, {0.9f, 0, 0}, srgb8(d)));
  for (const auto format : {pk::ComponentType::Float32, pk::ComponentType::Unorm8}) {
    SCOPED_TRACE(format == pk::ComponentType::Float32 ? "Float32" : "Unorm8");
    const Image img = quad(format);
    const glm::dvec3 orange(1.0, 0.6, 0.2), blue(0.2, 0.4, 1.0);
    const auto stored = [format](const glm::dvec3& c) {  // what the stream holds
      return format == pk::ComponentType::Unorm8 ? glm::round(c * 255.0) / 255.0 : glm::dvec3(glm::vec3(c));
    };
    const glm::dvec3 left = stored(orange), right = stored(blue);
    // Along the row through the middle, every pixel clear of the ends: the colour
    // interpolated linearly in x (the quad faces the camera, so perspective-correct
    // interpolation is linear on it), times the diffuse colour.
    const int row = pixel_of({0, 0, 0})[1];
    int checked = 0, failed = 0;
    std::string first;
    for (int x = pixel_of({-0.95f, 0, 0})[0]; x <= pixel_of({0.95f, 0, 0})[0]; ++x) {
      const double u = (plane_x(x) + 1.0) / 2.0;
      const Srgb8 want = srgb8(d * (left + (right - left) * u));
      const Srgb8 got = img.at(x, row);
      int delta = 0;
      for (std::size_t ch = 0; ch < 3; ++ch) delta = std::max(delta, std::abs(got[ch] - want[ch]));
      ++checked;
      if (delta > 1 && failed++ == 0) first = "column " + std::to_string(x) + ": expected " + str(want) + ", got " + str(got);
    }
    EXPECT_GT(checked, 40);
    EXPECT_EQ(failed, 0) << failed << " of " << checked << " pixels off; first " << first;
    // What the mistakes would draw is far from that at both ends.
    EXPECT_GT(std::abs(srgb8(d * left)[2] - srgb8(d)[2]), 40) << "the untinted colour would pass";
    EXPECT_GT(std::abs(srgb8(d * right)[0] - srgb8(d)[0]), 40) << "the untinted colour would pass";
  }
}

// ---- Vertex frames ----

// A unit quad as a two-frame mesh: frame 0 at x in [-1.5, -0.5], frame 1 at x in [0.5, 1.5].
// A clip blends them linearly from frame 0 at 0 s to frame 1 at 1 s, played once.
pk::PackContents frame_pack(std::optional<int> rigid_frame, const std::array<float, 3>& colour) {
  pk::PackContents c = base_pack();
  const std::uint32_t material = add_material(c, pk::Shading::Lambert, colour);
  const float x0 = rigid_frame.value_or(0) == 0 ? -1.5f : 0.5f;
  const std::uint32_t mesh = add_grid(c, x0, x0 + 1.0f, -0.5f, 0.5f, 1, 1);
  if (rigid_frame) {
    add_entity(c, add_model(c, mesh), material);
    return c;
  }
  const std::vector<glm::vec3> rest = positions(c, mesh);
  c.meshes[mesh].first_frame = 0;
  c.meshes[mesh].frame_count = 2;
  for (int f = 0; f < 2; ++f) {
    std::vector<float> p, n;
    for (const glm::vec3& v : rest) {
      p.insert(p.end(), {v.x + 2.0f * float(f), v.y, v.z});
      n.insert(n.end(), {0.0f, 0.0f, 1.0f});
    }
    const std::uint32_t first = pk::append_stream(c, pk::StreamSemantic::Position, 0, pk::ComponentType::Float32, 3, floats(p));
    pk::append_stream(c, pk::StreamSemantic::Normal, 0, pk::ComponentType::Float32, 3, floats(n));
    c.frames.push_back({name(c, "frame" + std::to_string(f)), first, 2, {x0 + 2.0f * float(f), -0.5f, 0},
                        {x0 + 2.0f * float(f) + 1.0f, 0.5f, 0}});
  }
  c.meshes[mesh].bounds_max[0] = 1.5f;
  const auto keys = std::uint32_t(c.anim_data.size());
  c.anim_data.insert(c.anim_data.end(), {0.0f, 1.0f, 0.0f, 1.0f});
  c.samplers.push_back({u32(pk::Interpolation::Linear), 2, keys, keys + 2, 1, 0});
  c.channels.push_back({0, pk::kNone, u32(pk::ChannelPath::VertexFrame), 0});
  c.clips.push_back({name(c, "slide"), 1.0f, 0, 1, 2.0f});
  const std::uint32_t model = add_model(c, mesh);
  c.models[model].first_clip = 0;
  c.models[model].clip_count = 1;
  const std::uint32_t e = add_entity(c, model, material);
  c.entities[e].clip = 0;
  return c;
}

TEST(RenderFrames, FractionZeroAndOneAreTheFramesAndOneHalfIsHalfWay) {
  const std::array<float, 3> colour = {0.6f, 0.6f, 0.9f};
  const std::vector<Image> blended = render(frame_pack(std::nullopt, colour), {0.0, 0.5, 1.0});
  ASSERT_EQ(blended.size(), 3u);
  const Image frame0 = render_one(frame_pack(0, colour));
  const Image frame1 = render_one(frame_pack(1, colour));
  EXPECT_EQ(blended[0].stats.frame_blended, 1u);
  ASSERT_NE(frame0.rgba, frame1.rgba) << "the frames differ, or the comparisons below prove nothing";
  const auto max_delta = [](const Image& a, const Image& b) {
    int d = 0;
    for (std::size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i) d = std::max(d, std::abs(a.rgba[i] - b.rgba[i]));
    return d;
  };
  // The lighting is the same up to the renormalised normal's rounding.
  EXPECT_LE(max_delta(blended[0], frame0), 1) << "fraction 0 is frame 0";
  EXPECT_LE(max_delta(blended[2], frame1), 1) << "fraction 1 is frame 1";
  // Half way: the quad at x in [-0.5, 0.5].
  const Image& half = blended[1];
  EXPECT_EQ(half.at(pixel_of({0, 0, 0})[0], pixel_of({0, 0, 0})[1]), frame0.at(pixel_of({-1, 0, 0})[0], pixel_of({-1, 0, 0})[1]));
  EXPECT_TRUE(pixel_is(half, {-1.0f, 0, 0}, kSkyPixel));
  EXPECT_TRUE(pixel_is(half, {1.0f, 0, 0}, kSkyPixel));
}

}  // namespace
}  // namespace diorama
