// Texture-coordinate generation rendered by the player: each mode on a primitive (and on an
// OFF model without coordinates), named pixels against the mapping of docs/rendering.md
// evaluated on the CPU from the ray through the pixel. The texture is a 4x4 grid of distinct
// colours read with nearest filtering on an unlit material, so a pixel shows exactly one
// texel and any flip, swap, mirror, offset or wrong scale picks another one; pixels within a
// small margin of a texel edge are left out, since the tessellated surface sits slightly off
// the analytic one. Also: E0307 still refuses a texture on a model without coordinates
// unless the material generates them.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "diff/image.h"
#include "diff/png_io.h"
#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::q;
using testing::TempDir;
using Srgb8 = std::array<int, 3>;

constexpr double kPi = std::numbers::pi;
constexpr int kSize = 64;
constexpr int kCells = 4;
constexpr double kMargin = 0.12;  // of a texel: pixels nearer an edge are not checked

Srgb8 cell_colour(int x, int y) {
  // Distinct in every channel combination, none near another.
  static constexpr Srgb8 kColours[16] = {
      {255, 0, 0},   {0, 255, 0},   {0, 0, 255},   {255, 255, 0},  {255, 0, 255},  {0, 255, 255},
      {255, 255, 255}, {40, 40, 40}, {128, 0, 0},  {0, 128, 0},    {0, 0, 128},    {128, 128, 0},
      {128, 0, 128}, {0, 128, 128}, {200, 120, 40}, {40, 120, 200}};
  return kColours[y * kCells + x];
}

void write_grid(const fs::path& path) {
  diff::Image img{kCells, kCells, 3, {}};
  for (int y = 0; y < kCells; ++y)
    for (int x = 0; x < kCells; ++x)
      for (int c : cell_colour(x, y)) img.pixels.push_back(static_cast<std::uint8_t>(c));
  const auto written = diff::write_png(path, img);
  ASSERT_TRUE(written.ok()) << diff::format_error(written.error());
}

// The texel (u, v) reads with wrap: repeat, or nullopt when it is too near a texel edge.
std::optional<Srgb8> texel(glm::dvec2 uv) {
  const glm::dvec2 t = uv * double(kCells);
  const glm::dvec2 f = t - glm::floor(t);
  if (f.x < kMargin || f.x > 1 - kMargin || f.y < kMargin || f.y > 1 - kMargin) return std::nullopt;
  auto wrap = [](double x) { return ((static_cast<int>(std::floor(x)) % kCells) + kCells) % kCells; };
  return cell_colour(wrap(t.x), wrap(t.y));
}

// ---- Camera and rays, as the player builds its camera ----

struct Camera {
  glm::dvec3 eye{0, 0, 4};
  glm::dvec3 target{0, 0, 0};
  double fov_degrees = 35;
  glm::dmat4 view_projection() const {
    return glm::perspective(glm::radians(fov_degrees), 1.0, 0.1, 100.0) * glm::lookAt(eye, target, glm::dvec3(0, 1, 0));
  }
  glm::dvec3 ray(int x, int y) const {
    const glm::dmat4 inv = glm::inverse(view_projection());
    const glm::dvec2 ndc(2.0 * (x + 0.5) / kSize - 1.0, 1.0 - 2.0 * (y + 0.5) / kSize);
    const glm::dvec4 a = inv * glm::dvec4(ndc, -1.0, 1.0), b = inv * glm::dvec4(ndc, 1.0, 1.0);
    return glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
  }
  std::string yaml() const {
    std::ostringstream s;
    s << "{position: [" << eye.x << ", " << eye.y << ", " << eye.z << "], look_at: [" << target.x << ", " << target.y
      << ", " << target.z << "], fov: " << fov_degrees << ", near: 0.1, far: 100}";
    return s.str();
  }
};

struct Hit {
  glm::dvec3 p;  // world position
  glm::dvec3 n;  // unit normal
};

std::optional<Hit> hit_sphere(const Camera& cam, int x, int y, const glm::dvec3& centre) {
  const glm::dvec3 d = cam.ray(x, y), o = cam.eye - centre;
  const double b = glm::dot(o, d), disc = b * b - (glm::dot(o, o) - 1.0);
  if (disc < 0) return std::nullopt;
  const double t = -b - std::sqrt(disc);
  const glm::dvec3 p = cam.eye + t * d;
  // Grazing pixels mix the background and tessellation: only clearly facing ones.
  if (glm::dot(p - centre, -d) < 0.3) return std::nullopt;
  return Hit{p, p - centre};
}

// The unit cube at the origin (slab method); the face's normal.
std::optional<Hit> hit_cube(const Camera& cam, int x, int y) {
  const glm::dvec3 d = cam.ray(x, y), o = cam.eye;
  double t0 = -1e30, t1 = 1e30;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    const double ta = (-0.5 - o[a]) / d[a], tb = (0.5 - o[a]) / d[a];
    const double lo = std::min(ta, tb), hi = std::max(ta, tb);
    if (lo > t0) t0 = lo, axis = a;
    t1 = std::min(t1, hi);
  }
  if (t0 > t1 || axis < 0) return std::nullopt;
  glm::dvec3 n(0.0);
  n[axis] = d[axis] < 0 ? 1.0 : -1.0;
  const glm::dvec3 p = o + t0 * d;
  // Away from the cube's edges, where a pixel may show the neighbouring face.
  for (int a = 0; a < 3; ++a)
    if (a != axis && std::abs(std::abs(p[a]) - 0.5) < 0.03) return std::nullopt;
  return Hit{p, n};
}

// ---- Rendering ----

std::string scene(const Camera& cam, const std::string& model, const std::string& material,
                  const std::string& entity = "{model: thing, material: m}") {
  return "scene: {name: texgen, duration: 1, frame_rate: 10}\n"
         "cameras:\n  front: " + cam.yaml() + "\n"
         "lights:\n  sun: {type: directional, direction: [0, 0, -1], color: [1, 1, 1], intensity: 1}\n"
         "models:\n  thing: " + model + "\n"
         "textures:\n  grid: {file: grid.png, filter: nearest}\n"
         "materials:\n  m: {shading: unlit, diffuse: [1, 1, 1], diffuse_texture: grid, " + material + "}\n"
         "entities:\n  thing: " + entity + "\n";
}

const std::string kSphere = "{primitive: {type: sphere, radius: 1, segments: 256, rings: 128}}";

testing::CliRun compile(const TempDir& tmp, const std::string& text) {
  const fs::path src = tmp.write("scene.yaml", text);
  return testing::run_program(DIORAMA_COMPILE_EXE, q(src) + " -o " + q(tmp / "scene.pack") + " -q", tmp);
}

void render(const TempDir& tmp, const std::string& text, diff::Image& out) {
  ASSERT_NO_FATAL_FAILURE(write_grid(tmp / "grid.png"));
  const auto compiled = compile(tmp, text);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err << "\n" << text;
  const fs::path png = tmp / "frame.png";
  const auto played = testing::run_player(
      q(tmp / "scene.pack") + " --size " + std::to_string(kSize) + "x" + std::to_string(kSize) + " -o " + q(png), tmp);
  ASSERT_EQ(played.exit_code, 0) << played.err;
  auto img = diff::read_png(png);
  ASSERT_TRUE(img.ok()) << diff::format_error(img.error());
  ASSERT_EQ(img->width, kSize);
  ASSERT_GE(img->channels, 3);
  out = std::move(*img);
}

Srgb8 pixel(const diff::Image& img, int x, int y) {
  const std::size_t at = (static_cast<std::size_t>(y) * img.width + x) * img.channels;
  return {img.pixels[at], img.pixels[at + 1], img.pixels[at + 2]};
}

std::string str(const Srgb8& s) {
  return "(" + std::to_string(s[0]) + ", " + std::to_string(s[1]) + ", " + std::to_string(s[2]) + ")";
}

// Every pixel where `hit` meets the surface and `expected_uv` gives a texel clear of its
// edges shows that texel (within 2 sRGB steps: the texture round-trips through linear).
template <class HitFn, class UvFn>
void expect_mapping(const diff::Image& img, HitFn&& hit, UvFn&& expected_uv, std::size_t at_least) {
  std::size_t checked = 0, failed = 0;
  std::string first;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const std::optional<Hit> h = hit(x, y);
      if (!h) continue;
      const std::optional<Srgb8> want = texel(expected_uv(*h));
      if (!want) continue;
      ++checked;
      const Srgb8 got = pixel(img, x, y);
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(got[c] - (*want)[c]));
      if (d > 2 && failed++ == 0) {
        const glm::dvec2 uv = expected_uv(*h);
        first = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") at uv (" + std::to_string(uv.x) + ", " +
                std::to_string(uv.y) + "): expected " + str(*want) + ", got " + str(got);
      }
    }
  }
  EXPECT_GE(checked, at_least) << "too few pixels checked";
  EXPECT_EQ(failed, 0u) << failed << " of " << checked << " pixels show the wrong texel; first " << first;
}

double around(const glm::dvec3& r) { return std::atan2(r.x, r.z) / (2 * kPi) + 0.5; }

TEST(TexGenRender, SphericalPutsThePoleAtTheTopAndTheFrontInTheMiddle) {
  TempDir tmp;
  const Camera cam;
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp, scene(cam, kSphere, "texgen: {mode: spherical}"), img));
  expect_mapping(
      img, [&](int x, int y) { return hit_sphere(cam, x, y, {}); },
      [](const Hit& h) { return glm::dvec2(around(h.p), std::acos(h.p.y) / kPi); }, 600);
}

// Scale and offset: u' = 2 u + 0.25 (twice round, shifted a quarter), v' = 0.5 - y.
TEST(TexGenRender, CylindricalWithScaleAndOffset) {
  TempDir tmp;
  const Camera cam;
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(
      render(tmp, scene(cam, kSphere, "texgen: {mode: cylindrical, axis: y, scale: [2, 1], offset: [0.25, 0]}"), img));
  expect_mapping(
      img, [&](int x, int y) { return hit_sphere(cam, x, y, {}); },
      [](const Hit& h) { return glm::dvec2(2 * around(h.p) + 0.25, 0.5 - h.p.y); }, 600);
}

// Planar along z in world space on an entity moved right: the texture stays where the world
// puts it, u = x + 0.5, v = 0.5 - y; in object space it moves with the entity.
TEST(TexGenRender, PlanarInWorldAndObjectSpace) {
  const Camera cam;
  const glm::dvec3 at(0.3, -0.2, 0);
  const std::string entity = "{model: thing, material: m, translate: [0.3, -0.2, 0]}";
  for (const bool world : {true, false}) {
    TempDir tmp;
    diff::Image img;
    ASSERT_NO_FATAL_FAILURE(render(
        tmp, scene(cam, kSphere, std::string("texgen: {mode: planar, axis: z, space: ") + (world ? "world" : "object") + "}", entity),
        img));
    expect_mapping(
        img, [&](int x, int y) { return hit_sphere(cam, x, y, at); },
        [&](const Hit& h) {
          const glm::dvec3 p = world ? h.p : h.p - at;
          return glm::dvec2(p.x + 0.5, 0.5 - p.y);
        },
        600);
  }
}

// A cube seen from two opposite corners shows all six faces, each carrying the planar lookup
// of its own face, upright and unmirrored from outside (a flat face weighs 1 on its own axis).
TEST(TexGenRender, TriplanarFacesOfACube) {
  for (const glm::dvec3 eye : {glm::dvec3(2.2, 1.9, 2.6), glm::dvec3(-2.6, -1.9, -2.2)}) {
    TempDir tmp;
    Camera cam;
    cam.eye = eye;
    diff::Image img;
    ASSERT_NO_FATAL_FAILURE(
        render(tmp, scene(cam, "{primitive: {type: cube, size: 1}}", "texgen: {mode: triplanar, scale: [2, 2]}"), img));
    expect_mapping(
        img, [&](int x, int y) { return hit_cube(cam, x, y); },
        [](const Hit& h) {
          const glm::dvec3& p = h.p;
          glm::dvec2 uv;
          if (h.n.x != 0) uv = {0.5 - h.n.x * p.z, 0.5 - p.y};       // +x: right is -z
          else if (h.n.y != 0) uv = {0.5 + p.x, 0.5 + h.n.y * p.z};  // +y: up is -z
          else uv = {0.5 + h.n.z * p.x, 0.5 - p.y};                  // +z: right is +x
          return uv * 2.0;
        },
        250);
  }
}

// A projector at (0, 0.5, 5) looking at (0, 0.5, 0) with a 20 degree field: perspective, so
// u = 0.5 + 0.5 x / (depth tan 10), v = 0.5 - 0.5 (y - 0.5) / (depth tan 10), depth = 5 - z.
TEST(TexGenRender, ProjectorProjectsInPerspective) {
  TempDir tmp;
  const Camera cam;
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(
      tmp,
      scene(cam, kSphere,
            "texgen: {mode: projector, space: world, projector: {position: [0, 0.5, 5], look_at: [0, 0.5, 0], fov: 20}}"),
      img));
  const double t = std::tan(glm::radians(10.0));
  expect_mapping(
      img, [&](int x, int y) { return hit_sphere(cam, x, y, {}); },
      [&](const Hit& h) {
        const double depth = 5.0 - h.p.z;
        return glm::dvec2(0.5 + 0.5 * h.p.x / (depth * t), 0.5 - 0.5 * (h.p.y - 0.5) / (depth * t));
      },
      600);
}

// An OFF cube has no texture coordinates: a texture on it is E0307, unless texgen makes them.
std::string off_cube() {
  return "OFF\n8 6 0\n-0.5 -0.5 -0.5\n0.5 -0.5 -0.5\n0.5 0.5 -0.5\n-0.5 0.5 -0.5\n"
         "-0.5 -0.5 0.5\n0.5 -0.5 0.5\n0.5 0.5 0.5\n-0.5 0.5 0.5\n"
         "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n";
}

TEST(TexGenRender, AModelWithoutCoordinatesNeedsTexgenToWearATexture) {
  TempDir tmp;
  Camera cam;
  cam.eye = {2.2, 1.9, 2.6};
  tmp.write("cube.off", off_cube());
  ASSERT_NO_FATAL_FAILURE(write_grid(tmp / "grid.png"));
  const auto refused = compile(tmp, scene(cam, "{file: cube.off}", "uv: {scale: [1, 1]}"));
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("E0307"), std::string::npos) << refused.err;

  // Planar along z: the importer's smooth normals do not matter to it. The front face only.
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp, scene(cam, "{file: cube.off}", "texgen: {mode: planar, axis: z, scale: [2, 2]}"), img));
  expect_mapping(
      img,
      [&](int x, int y) {
        auto h = hit_cube(cam, x, y);
        return h && h->n.z > 0 ? h : std::nullopt;
      },
      [](const Hit& h) { return glm::dvec2(h.p.x + 0.5, 0.5 - h.p.y) * 2.0; }, 100);
}

// ---- Normal maps: the tangent frame the compiler generates, and texgen's derived one ----

double srgb_encode(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}
Srgb8 to_srgb8(const glm::dvec3& linear) {
  return {static_cast<int>(std::lround(255 * srgb_encode(linear.r))), static_cast<int>(std::lround(255 * srgb_encode(linear.g))),
          static_cast<int>(std::lround(255 * srgb_encode(linear.b)))};
}
int max_delta(const Srgb8& a, const Srgb8& b) {
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a[c] - b[c]));
  return d;
}

// A plane facing +y (u along +x, v along +z, so the image's up is -z: T = +x, B = -z in its
// own space), turned 90 degrees about y, so in the world T = -z and B = -x (and a frame made
// from the normal alone, +x and -z, is told apart). Lit by one directional light, lambert:
// rho_d * Llight * max(0, N'.wi) with N' the map's normal in that frame. The map is one
// linear texel m * 0.5 + 0.5.
struct NormalMapCase {
  // Picked so that each mistake below moves the pixel by tens of steps.
  glm::dvec3 m = glm::normalize(glm::dvec3(0.6, -0.5, 0.6245));  // tangent space, +y up the image
  glm::dvec3 wi = glm::normalize(glm::dvec3(-0.8, 0.8, -0.4));   // towards the light
  double rho = 0.8;
  std::array<int, 3> texel() const {
    return {static_cast<int>(std::lround((m.x * 0.5 + 0.5) * 255)), static_cast<int>(std::lround((m.y * 0.5 + 0.5) * 255)),
            static_cast<int>(std::lround((m.z * 0.5 + 0.5) * 255))};
  }
  // The normal the shader reconstructs from the 8-bit texel, x and y scaled.
  glm::dvec3 decoded(double scale) const {
    const auto t = texel();
    glm::dvec3 d(t[0] / 255.0 * 2 - 1, t[1] / 255.0 * 2 - 1, t[2] / 255.0 * 2 - 1);
    d.x *= scale;
    d.y *= scale;
    return d;
  }
  Srgb8 expected(const glm::dvec3& T, const glm::dvec3& B, double scale) const {
    const glm::dvec3 d = decoded(scale);
    const glm::dvec3 n = glm::normalize(d.x * T + d.y * B + d.z * glm::dvec3(0, 1, 0));
    return to_srgb8(glm::dvec3(rho * std::max(0.0, glm::dot(n, wi))));
  }
};

std::string normal_map_scene(const NormalMapCase& c, const std::string& more) {
  std::ostringstream s;
  s.precision(17);
  s << "scene: {name: normals, duration: 1, frame_rate: 10}\n"
    << "cameras:\n  top: {position: [0, 3, 1.5], look_at: [0, 0, 0], fov: 35}\n"
    << "lights:\n  sun: {type: directional, direction: [" << -c.wi.x << ", " << -c.wi.y << ", " << -c.wi.z
    << "], color: [1, 1, 1], intensity: 1}\n"
    << "models:\n  floor: {primitive: {type: plane, size: 3}}\n"
    << "textures:\n  bumps: {file: bumps.png, color_space: linear, filter: nearest}\n"
    << "materials:\n  m: {shading: lambert, diffuse: [" << c.rho << ", " << c.rho << ", " << c.rho
    << "], normal_texture: bumps" << more << "}\n"
    << "entities:\n  floor: {model: floor, material: m, rotate: [0, 90, 0]}\n";
  return s.str();
}

void render_normal_map(const TempDir& tmp, const NormalMapCase& c, const std::string& more, diff::Image& out) {
  diff::Image tex{1, 1, 3, {}};
  for (int v : c.texel()) tex.pixels.push_back(static_cast<std::uint8_t>(v));
  ASSERT_TRUE(diff::write_png(tmp / "bumps.png", tex).ok());
  const std::string text = normal_map_scene(c, more);
  const auto compiled = compile(tmp, text);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err << "\n" << text;
  const fs::path png = tmp / "frame.png";
  const auto played = testing::run_player(q(tmp / "scene.pack") + " --size 64x64 -o " + q(png), tmp);
  ASSERT_EQ(played.exit_code, 0) << played.err;
  auto img = diff::read_png(png);
  ASSERT_TRUE(img.ok()) << diff::format_error(img.error());
  out = std::move(*img);
}

// The centre pixel (on the plane) against the formula; each usual mistake (no map, swapped
// tangent and bitangent, bitangent down the image, no tangents but a frame from the normal
// alone, the scale ignored) must move it by more
// than the tolerance, or the check would prove nothing.
void expect_normal_mapped(const diff::Image& img, const NormalMapCase& c, double scale) {
  const glm::dvec3 T(0, 0, -1), B(-1, 0, 0);
  const Srgb8 want = c.expected(T, B, scale);
  for (const Srgb8 wrong : {c.expected(T, B, 0.0), c.expected(B, T, scale), c.expected(T, -B, scale),
                            c.expected({1, 0, 0}, {0, 0, -1}, scale)}) {
    ASSERT_GT(max_delta(want, wrong), 4) << "the probe cannot tell a mistake from the formula";
  }
  if (scale != 1.0) {
    ASSERT_GT(max_delta(want, c.expected(T, B, 1.0)), 4);
  }
  for (const auto& [x, y] : {std::pair{32, 32}, std::pair{24, 36}, std::pair{40, 28}}) {
    const Srgb8 got = pixel(img, x, y);
    EXPECT_LE(max_delta(got, want), 2) << "pixel (" << x << ", " << y << "): expected " << str(want) << ", got " << str(got);
  }
}

TEST(NormalMapRender, GeneratedTangentsOrientTheMap) {
  TempDir tmp;
  const NormalMapCase c;
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render_normal_map(tmp, c, "", img));
  expect_normal_mapped(img, c, 1.0);
}

TEST(NormalMapRender, NormalScaleScalesTheTangentPart) {
  TempDir tmp;
  const NormalMapCase c;
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render_normal_map(tmp, c, ", normal_scale: 2.5", img));
  expect_normal_mapped(img, c, 2.5);
}

// Planar texgen along y lays the texture as the plane's own uvs do, so the frame derived from
// the generated coordinates must be the same T = +x, B = -z.
TEST(NormalMapRender, TexgenDerivesTheFrameFromTheGeneratedCoordinates) {
  TempDir tmp;
  const NormalMapCase c;
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render_normal_map(tmp, c, ", texgen: {mode: planar, axis: y}", img));
  expect_normal_mapped(img, c, 1.0);
}

TEST(TexGenRender, AProjectorThatLooksNowhereIsRefusedAtItsPlace) {
  TempDir tmp;
  const auto r = compile(tmp, scene(Camera{}, kSphere,
                                    "texgen: {mode: projector, projector: {position: [0, 0, 5], look_at: [0, 0, 5]}}"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("E0109"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scene.yaml:11:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("looks nowhere"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace diorama
