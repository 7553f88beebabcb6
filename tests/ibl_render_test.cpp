// Image-based lighting in the player: the prefiltered cube bound on its own unit and read at the
// roughness's level, the SH irradiance uniforms, and the environment-BRDF fit, each through the
// GLSL helpers of shading/glsl/surface.glsl (environment_filtered, irradiance, env_brdf_approx)
// in a custom shading function, against compiler/image/ibl.h evaluated on the CPU. The packs are
// written with the pack writer, so only the player is under test here; ibl_test checks the
// computation itself and compile_test what the compiler stores.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "compiler/image/ibl.h"
#include "diff/image.h"
#include "diff/png_io.h"
#include "pack/pack_streams.h"
#include "pack/pack_writer.h"
#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
namespace pk = pack;
using testing::q;
using testing::TempDir;
using Rgb = glm::dvec3;
using Texel = std::array<std::uint8_t, 4>;

constexpr int kTolerance = 2;  // 8-bit sRGB steps, the bound
constexpr int kSize = 128;
constexpr double kFov = 40;
const glm::dvec3 kEye{0, 0, 4};

std::uint32_t u32(auto v) { return static_cast<std::uint32_t>(v); }
std::array<float, 3> f3(const glm::dvec3& v) { return {float(v.x), float(v.y), float(v.z)}; }
pk::StringRef name(pk::PackContents& c, const std::string& s) { return pk::StringTable(c.strings).add(s); }

double srgb_encode(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}
double decode(std::uint8_t code) { return srgb_to_linear(float(code) / 255.0f); }
std::array<int, 3> to_srgb8(const Rgb& l) {
  return {int(std::lround(255 * srgb_encode(l.x))), int(std::lround(255 * srgb_encode(l.y))),
          int(std::lround(255 * srgb_encode(l.z)))};
}
int max_delta(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  return std::max({std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2])});
}

// ---- The camera (unrotated: it looks down -z) and the unit sphere at the origin ----

glm::dmat4 view_projection() {
  return glm::perspective(glm::radians(kFov), 1.0, 0.1, 100.0) * glm::lookAt(kEye, glm::dvec3(0), glm::dvec3(0, 1, 0));
}

struct Hit {
  glm::dvec3 N;
  glm::dvec3 wo;
};

std::optional<Hit> hit_sphere(int x, int y) {
  const glm::dmat4 inv = glm::inverse(view_projection());
  const glm::dvec2 ndc(2.0 * (x + 0.5) / kSize - 1.0, 1.0 - 2.0 * (y + 0.5) / kSize);
  const glm::dvec4 a = inv * glm::dvec4(ndc, -1.0, 1.0), b = inv * glm::dvec4(ndc, 1.0, 1.0);
  const glm::dvec3 d = glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
  const double p = glm::dot(kEye, d), disc = p * p - (glm::dot(kEye, kEye) - 1.0);
  if (disc < 0) return std::nullopt;
  const glm::dvec3 at = kEye + (-p - std::sqrt(disc)) * d;
  return Hit{at, glm::normalize(kEye - at)};
}

// ---- Environments: six faces with their sRGB mip chains, as the compiler stores a sky ----

std::vector<std::vector<Image>> make_cube(std::uint32_t n, const std::function<Texel(int, glm::dvec3)>& texel) {
  std::vector<std::vector<Image>> cube;
  for (int face = 0; face < 6; ++face) {
    Image img;
    img.width = img.height = n;
    for (std::uint32_t j = 0; j < n; ++j)
      for (std::uint32_t i = 0; i < n; ++i) {
        const double s = (2.0 * i + 1.0) / n - 1.0, t = (2.0 * j + 1.0) / n - 1.0;
        const glm::dvec3 dirs[6] = {{1, -t, -s}, {-1, -t, s}, {s, 1, t}, {s, -1, -t}, {s, -t, 1}, {-s, -t, -1}};
        const Texel v = texel(face, glm::normalize(dirs[face]));
        img.rgba.insert(img.rgba.end(), v.begin(), v.end());
      }
    cube.push_back(build_mip_chain(img, true));
  }
  return cube;
}

std::uint32_t add_cube(pk::PackContents& c, const std::string& cube_name, const std::vector<std::vector<Image>>& chains) {
  const std::uint32_t n = chains[0][0].width, levels = std::uint32_t(chains[0].size());
  const std::uint64_t offset = c.texel_data.size();
  for (const auto& chain : chains)
    for (const Image& level : chain) c.texel_data.insert(c.texel_data.end(), level.rgba.begin(), level.rgba.end());
  c.textures.push_back({name(c, cube_name), u32(pk::TextureKind::Cube), n, n, 6, levels, u32(pk::ColorSpace::Srgb),
                        u32(pk::Wrap::ClampToEdge), u32(pk::Wrap::ClampToEdge), u32(pk::Filter::Linear),
                        u32(pk::Filter::Linear), offset, pk::texel_data_size(n, n, 6, levels)});
  return std::uint32_t(c.textures.size() - 1);
}

// ---- The pack: the sphere drawn with a custom shading function under the environment ----

constexpr std::array<float, 16> kIdentity4 = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

void add_sphere(pk::PackContents& c) {
  constexpr int kSegments = 256, kRings = 128;
  std::vector<pk::Vertex> v;
  for (int r = 0; r <= kRings; ++r) {
    const double theta = 3.14159265358979323846 * r / kRings;
    for (int s = 0; s <= kSegments; ++s) {
      const double phi = 2.0 * 3.14159265358979323846 * s / kSegments;
      const glm::dvec3 n(std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi));
      v.push_back({f3(n), f3(n), {float(s) / kSegments, float(r) / kRings}});
    }
  }
  std::vector<std::uint32_t> idx;
  for (int r = 0; r < kRings; ++r)
    for (int s = 0; s < kSegments; ++s) {
      const auto a = std::uint32_t(r * (kSegments + 1) + s), b = a + kSegments + 1;
      idx.insert(idx.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  const auto mesh = pk::append_vertex_mesh(c, v, idx);
  const pk::MeshRecord& m = c.meshes[mesh];
  c.parts.push_back({mesh, pk::kNone, kIdentity4, pk::kNone, pk::kNone});
  c.models.push_back({name(c, "sphere"), 0, 1, m.bounds_min, 0, m.bounds_max, 0, 0, 0, 0, 0, 0, 0, 0, 0});
}

// `shade` is the body of the custom `vec3 shade(Surface s)`. With `with_ibl` false the pack has
// the environment sky but no IBL records, as a pack without them would.
pk::PackContents ibl_pack(const std::vector<std::vector<Image>>& env, const Ibl& ibl, const std::string& shade,
                          const glm::dvec3& diffuse, bool with_ibl = true) {
  pk::PackContents c;
  // An ambient no environment gives, so falling back to it shows.
  const glm::dvec3 ambient_top{0.9, 0.1, 0.5}, ambient_bottom{0.1, 0.8, 0.2};
  c.scene = {name(c, "ibl"), 1.0f, 10.0f, 0, u32(pk::SkyKind::Environment), {0, 0, 0}, pk::kNone, {0, 0, 0}, 0,
             {0, 0, 0}, 0, f3(ambient_top), 0, f3(ambient_bottom), 0, pk::kNone, {}};
  c.cameras = {{name(c, "front"), f3(kEye), float(kFov), {0, 0, 0, 1}, 0.1f, 100.0f, {}}};
  c.scene.environment = add_cube(c, "sky", env);
  if (with_ibl) {
    c.scene.ibl_specular = add_cube(c, "sky/ibl", ibl.specular);
    c.scene.irradiance_sh = ibl.irradiance_sh;
  }
  add_sphere(c);
  c.shaders.push_back({name(c, "ibl_probe.glsl"), name(c, "vec3 shade(Surface s) {\n" + shade + "\n}\n")});
  pk::MaterialRecord m = pk::default_material();
  m.name = name(c, "probe");
  m.shading = u32(pk::Shading::Custom);
  m.shader = 0;
  m.diffuse = f3(diffuse);
  c.materials.push_back(m);
  c.entities.push_back({name(c, "ball"), pk::kNone, 0, 0, u32(pk::RotationMode::Quaternion), {0, 0, 0}, 0, {0, 0, 0},
                        0, {0, 0, 0, 1}, {1, 1, 1}, 0, pk::kNone, 1, 0, 0, pk::kNone, 0, 0, 1, 0,
                        u32(pk::AttachKind::None), pk::kNone, 0});
  return c;
}

void render(const pk::PackContents& contents, diff::Image& out) {
  TempDir tmp;
  const std::vector<std::uint8_t> bytes = pk::write_pack(contents);
  const fs::path pack = tmp / "ibl.pack", png = tmp / "frame.png";
  std::ofstream(pack, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  const auto played = testing::run_player(q(pack) + " --size " + std::to_string(kSize) + "x" + std::to_string(kSize) +
                                              " -o " + q(png),
                                          tmp);
  ASSERT_EQ(played.exit_code, 0) << played.err;
  auto img = diff::read_png(png);
  ASSERT_TRUE(img.ok()) << diff::format_error(img.error());
  ASSERT_EQ(img->width, kSize);
  ASSERT_GE(img->channels, 3);
  out = std::move(*img);
}

struct Sweep {
  int checked = 0, failed = 0, worst = 0;
  std::string worst_at;
};

// Every pixel well inside the sphere's outline whose hit `include` accepts, against `expected`.
Sweep sweep(const diff::Image& img, const std::function<bool(const Hit&)>& include,
            const std::function<Rgb(const Hit&)>& expected) {
  Sweep r;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const auto h = hit_sphere(x, y);
      if (!h || glm::dot(h->N, h->wo) < 0.3 || !include(*h)) continue;
      const auto want = to_srgb8(expected(*h));
      const std::size_t at = (std::size_t(y) * img.width + x) * img.channels;
      const std::array<int, 3> got{img.pixels[at], img.pixels[at + 1], img.pixels[at + 2]};
      const int d = max_delta(want, got);
      ++r.checked;
      if (d > kTolerance) ++r.failed;
      if (d > r.worst) {
        r.worst = d;
        r.worst_at = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "): expected (" +
                     std::to_string(want[0]) + ", " + std::to_string(want[1]) + ", " + std::to_string(want[2]) +
                     "), got (" + std::to_string(got[0]) + ", " + std::to_string(got[1]) + ", " +
                     std::to_string(got[2]) + ")";
      }
    }
  return r;
}

void expect_matches(const Sweep& r, int at_least) {
  EXPECT_GE(r.checked, at_least);
  EXPECT_EQ(r.failed, 0) << r.failed << " of " << r.checked << " pixels off by more than " << kTolerance
                         << "; worst by " << r.worst << " at " << r.worst_at;
}

Ibl compute(const std::vector<std::vector<Image>>& env) {
  auto r = compute_ibl(env);
  EXPECT_TRUE(r.ok());
  return r.ok() ? *r : Ibl{};
}

// A rough metal under a uniform environment: the split sum gives Lenv * (F0 A + B) with the
// environment BRDF fit at N.V, plus rho_d * Lenv from the irradiance (a white furnace for the
// diffuse part). The shader is the pbr model's IBL term written out with the helpers.
TEST(IblRender, RoughMetalUnderAUniformEnvironmentIsTheSplitSum) {
  const Texel sky{180, 150, 120, 255};
  const auto env = make_cube(16, [&](int, glm::dvec3) { return sky; });
  const Ibl ibl = compute(env);
  const glm::dvec3 rho_d{0.1, 0.2, 0.05}, f0{0.95, 0.64, 0.54};
  const double roughness = 0.6;
  const std::string shade =
      "  float nv = max(dot(s.normal, s.view), 0.0);\n"
      "  vec2 ab = env_brdf_approx(nv, 0.6);\n"
      "  vec3 f0 = vec3(0.95, 0.64, 0.54);\n"
      "  return environment_filtered(reflect(-s.view, s.normal), 0.6) * (f0 * ab.x + ab.y) +\n"
      "         s.base_color * irradiance(s.normal);";
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(ibl_pack(env, ibl, shade, rho_d), img));
  const Rgb lenv{decode(sky[0]), decode(sky[1]), decode(sky[2])};
  const auto expected = [&](const Hit& h) {
    const auto ab = env_brdf_approx(float(std::max(0.0, glm::dot(h.N, h.wo))), float(roughness));
    return lenv * (f0 * double(ab[0]) + double(ab[1])) + rho_d * lenv;
  };
  expect_matches(sweep(img, [](const Hit&) { return true; }, expected), 5000);
}

// A hemisphere light (white above the horizon, black below): the irradiance uniforms must
// reach the shader in the documented order, giving the CPU's E(n) (and so (1 + N.y) / 2).
TEST(IblRender, IrradianceOfAHemisphereLightIsTheCpuPolynomial) {
  const auto env = make_cube(32, [](int, glm::dvec3 d) { return d.y > 0 ? Texel{255, 255, 255, 255} : Texel{0, 0, 0, 255}; });
  const Ibl ibl = compute(env);
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(ibl_pack(env, ibl, "  return irradiance(s.normal);", {1, 1, 1}), img));
  const auto expected = [&](const Hit& h) {
    const auto e = evaluate_irradiance(ibl.irradiance_sh, {float(h.N.x), float(h.N.y), float(h.N.z)});
    return Rgb(std::max(0.0f, e[0]), std::max(0.0f, e[1]), std::max(0.0f, e[2]));
  };
  // Where E is above 0.05: darker, sRGB's steep start turns the cube's discretisation into
  // more than 2 steps, and nothing about the uniforms is learnt there.
  const auto lit = [](const Hit& h) { return h.N.y > -0.85; };
  expect_matches(sweep(img, lit, expected), 5000);
  // And the CPU polynomial is the analytic hemisphere, so the check is not circular.
  for (const glm::dvec3 n : {glm::dvec3(0, 1, 0), glm::dvec3(0.6, 0, 0.8), glm::normalize(glm::dvec3(1, -1, 1))}) {
    const auto e = evaluate_irradiance(ibl.irradiance_sh, {float(n.x), float(n.y), float(n.z)});
    EXPECT_NEAR(e[0], (1.0 + n.y) / 2.0, 0.01);
  }
  // Without the IBL records the helper falls back to the ambient hemisphere.
  diff::Image fallback;
  ASSERT_NO_FATAL_FAILURE(render(ibl_pack(env, ibl, "  return irradiance(s.normal);", {1, 1, 1}, false), fallback));
  const auto ambient = [](const Hit& h) {
    return glm::mix(glm::dvec3{0.1, 0.8, 0.2}, glm::dvec3{0.9, 0.1, 0.5}, (h.N.y + 1.0) / 2.0);
  };
  expect_matches(sweep(fallback, lit, ambient), 5000);
}

// Each face of the sky a different colour, so the rough levels blend neighbouring faces and
// differ from the sky's own mips. environment_filtered(N, r) with r = (levels - 2) / (levels - 1)
// reads the 2x2 level; near the +z face's centre bilinear filtering stays inside the face, so
// the CPU can filter the same four texels. A shader reading the sky (unit 1) instead of the
// prefiltered cube, the wrong level, or a mirrored face fails here.
TEST(IblRender, PrefilteredCubeIsReadAtTheRoughnessLevel) {
  const Texel faces[6] = {{250, 40, 40, 255}, {40, 250, 40, 255}, {40, 40, 250, 255},
                          {250, 250, 40, 255}, {120, 120, 120, 255}, {40, 250, 250, 255}};
  const auto env = make_cube(32, [&](int face, glm::dvec3) { return faces[face]; });
  const Ibl ibl = compute(env);
  const std::size_t levels = ibl.specular[4].size();
  ASSERT_EQ(levels, 6u);
  const Image& level = ibl.specular[4][levels - 2];  // +z, 2x2
  ASSERT_EQ(level.width, 2u);
  const auto texel = [&](int i, int j) {
    const std::size_t at = (std::size_t(j) * 2 + std::size_t(i)) * 4;
    return Rgb(decode(level.rgba[at]), decode(level.rgba[at + 1]), decode(level.rgba[at + 2]));
  };
  // The four texels must differ, or a mirrored face would pass.
  ASSERT_GT(max_delta(to_srgb8(texel(0, 0)), to_srgb8(texel(1, 0))), 3 * kTolerance);
  ASSERT_GT(max_delta(to_srgb8(texel(0, 0)), to_srgb8(texel(0, 1))), 3 * kTolerance);
  ASSERT_GT(max_delta(to_srgb8(texel(0, 0)), to_srgb8(Rgb(decode(120)))), 3 * kTolerance);

  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(ibl_pack(env, ibl, "  return environment_filtered(s.normal, 0.8);", {1, 1, 1}), img));
  // The +z face of OpenGL's table: s = x / z, t = -y / z; texel centres at s, t = -0.5, 0.5.
  const auto face_st = [](const Hit& h) { return glm::dvec2(h.N.x / h.N.z, -h.N.y / h.N.z); };
  const auto central = [&](const Hit& h) {
    const glm::dvec2 st = face_st(h);
    return h.N.z > 0 && std::abs(st.x) < 0.4 && std::abs(st.y) < 0.4;
  };
  const auto expected = [&](const Hit& h) {
    const glm::dvec2 st = face_st(h);
    const double u = std::clamp((st.x + 1.0) * 0.5 * 2 - 0.5, 0.0, 1.0), v = std::clamp((st.y + 1.0) * 0.5 * 2 - 0.5, 0.0, 1.0);
    return glm::mix(glm::mix(texel(0, 0), texel(1, 0), u), glm::mix(texel(0, 1), texel(1, 1), u), v);
  };
  expect_matches(sweep(img, central, expected), 1000);
}

}  // namespace
}  // namespace diorama
