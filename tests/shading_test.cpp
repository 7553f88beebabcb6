// The four seed shading models checked pixel by pixel against ../shared/seed/NOTES.md, not
// against the shader: each test renders one finely tessellated sphere with the player, casts
// the ray through a pixel's centre with the same camera, intersects the analytic sphere and
// evaluates the NOTES.md formula on the CPU in linear light, then encodes to 8-bit sRGB as the
// GL_SRGB8_ALPHA8 framebuffer does. Named probes catch the mistakes the notes warn about (the
// wrong reflection lobes, the text's hemisphere weight, ambient in Lambert); a sweep over the
// whole disc catches everything else. Every probe also checks that the mistake it targets
// would change the pixel by more than the tolerance, so no probe passes by construction.
//
// What pack format 2.0 added is checked the same way, from packs written with the pack writer
// (the player alone, whatever the compiler makes of a scene): emission on every model, the
// unlit model, the uv transform on a textured quad, and an entity without a model as a parent.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <functional>
#include <numbers>
#include <optional>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "diff/image.h"
#include "diff/png_io.h"
#include "pack/pack_streams.h"
#include "pack/pack_writer.h"
#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::q;
using testing::TempDir;
using Rgb = glm::dvec3;  // linear RGB
using Srgb8 = std::array<int, 3>;

// Per channel, in 8-bit sRGB steps: the bound for a formula evaluated at a pixel.
constexpr int kTolerance = 2;

// ---- Colour: the standard sRGB transfer function (IEC 61966-2-1) ----

double srgb_encode(double linear) {
  const double l = std::clamp(linear, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

double srgb_decode(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

Srgb8 to_srgb8(const Rgb& linear) {
  Srgb8 out{};
  for (int c = 0; c < 3; ++c) out[c] = static_cast<int>(std::lround(255.0 * srgb_encode(linear[c])));
  return out;
}

Rgb from_srgb8(const Srgb8& s) {
  return {srgb_decode(s[0] / 255.0), srgb_decode(s[1] / 255.0), srgb_decode(s[2] / 255.0)};
}

int max_delta(const Srgb8& a, const Srgb8& b) {
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a[c] - b[c]));
  return d;
}

std::string str(const Srgb8& s) {
  return "(" + std::to_string(s[0]) + ", " + std::to_string(s[1]) + ", " + std::to_string(s[2]) + ")";
}

std::string str(const glm::dvec3& v) {
  std::ostringstream o;
  o.precision(4);
  o << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return o.str();
}

// A value for the scene file, precise enough that the compiler's float is the nearest one.
std::string yaml(const glm::dvec3& v) {
  std::ostringstream o;
  o.precision(17);
  o << "[" << v.x << ", " << v.y << ", " << v.z << "]";
  return o.str();
}

// ---- The shading models of NOTES.md ----

struct DirectionalLight {
  glm::dvec3 wi;   // unit, from the surface towards the light
  Rgb radiance;    // Llight: colour * intensity
};

struct Hemisphere {
  Rgb top;
  Rgb bottom;
};

struct Material {
  Rgb diffuse;   // rho_d (times the texture, where there is one)
  Rgb specular;  // rho_s
  double shininess = 1;
  double reflectivity = 0;
};

// Reflects `v` about the unit normal `n`, as GLSL's reflect(v, n) does.
glm::dvec3 reflect(const glm::dvec3& v, const glm::dvec3& n) { return v - 2.0 * glm::dot(n, v) * n; }

Rgb lambert(const glm::dvec3& N, const Material& m, const DirectionalLight& light) {
  return light.radiance * m.diffuse * std::max(0.0, glm::dot(N, light.wi));
}

// The light's part of every Phong model: diffuse plus the highlight, with R the mirror of the
// light direction and no highlight where N·wi <= 0.
Rgb phong_direct(const glm::dvec3& N, const glm::dvec3& wo, const Material& m, const DirectionalLight& light) {
  const double n_dot_wi = glm::dot(N, light.wi);
  Rgb L = light.radiance * m.diffuse * std::max(0.0, n_dot_wi);
  if (n_dot_wi > 0.0) {
    const glm::dvec3 R = reflect(-light.wi, N);
    L += light.radiance * m.specular * std::pow(std::max(0.0, glm::dot(R, wo)), m.shininess);
  }
  return L;
}

Rgb ambient_average(const Hemisphere& a) { return (a.top + a.bottom) * 0.5; }

Rgb ambient_hemisphere(const Hemisphere& a, const glm::dvec3& N) {
  return a.bottom + (a.top - a.bottom) * ((N.y + 1.0) * 0.5);
}

Rgb phong(const glm::dvec3& N, const glm::dvec3& wo, const Material& m, const DirectionalLight& light,
          const Hemisphere& ambient) {
  return m.diffuse * ambient_average(ambient) + phong_direct(N, wo, m, light);
}

Rgb phong_hemisphere(const glm::dvec3& N, const glm::dvec3& wo, const Material& m, const DirectionalLight& light,
                     const Hemisphere& ambient) {
  return m.diffuse * ambient_hemisphere(ambient, N) + phong_direct(N, wo, m, light);
}

// The environment seen along Rv, the mirror of the view direction.
glm::dvec3 view_reflection(const glm::dvec3& N, const glm::dvec3& wo) { return reflect(-wo, N); }

// A cube map of six uniform faces, px nx py ny pz nz, as 8-bit sRGB.
using CubeColours = std::array<Srgb8, 6>;

// The face a direction looks up: the axis of its largest component.
int cube_face(const glm::dvec3& d) {
  const glm::dvec3 a = glm::abs(d);
  if (a.x >= a.y && a.x >= a.z) return d.x >= 0 ? 0 : 1;
  if (a.y >= a.z) return d.y >= 0 ? 2 : 3;
  return d.z >= 0 ? 4 : 5;
}

// How clearly `d` lies inside its face: the second largest component over the largest, so
// 0 is the face's centre and 1 its edge.
double edge_closeness(const glm::dvec3& d) {
  std::array<double, 3> a{std::abs(d.x), std::abs(d.y), std::abs(d.z)};
  std::sort(a.begin(), a.end());
  return a[1] / a[2];
}

Rgb phong_environment(const glm::dvec3& N, const glm::dvec3& wo, const Material& m, const DirectionalLight& light,
                      const Hemisphere& ambient, const CubeColours& env) {
  return phong_hemisphere(N, wo, m, light, ambient) +
         from_srgb8(env[static_cast<std::size_t>(cube_face(view_reflection(N, wo)))]) * m.reflectivity;
}

// ---- The camera, built as the player builds it, and the analytic sphere ----

struct Camera {
  glm::dvec3 eye{0, 0, 4};
  glm::dvec3 target{0, 0, 0};
  double fov_degrees = 35;
  double near_plane = 0.1;
  double far_plane = 100;
  int width = 300;
  int height = 200;

  glm::dmat4 view_projection() const {
    return glm::perspective(glm::radians(fov_degrees), double(width) / double(height), near_plane, far_plane) *
           glm::lookAt(eye, target, glm::dvec3(0, 1, 0));
  }

  // The ray through the centre of pixel (x, y), rows counted from the top as in the PNG.
  glm::dvec3 ray(int x, int y) const {
    const glm::dmat4 inv = glm::inverse(view_projection());
    const glm::dvec2 ndc(2.0 * (x + 0.5) / width - 1.0, 1.0 - 2.0 * (y + 0.5) / height);
    const glm::dvec4 near_point = inv * glm::dvec4(ndc, -1.0, 1.0);
    const glm::dvec4 far_point = inv * glm::dvec4(ndc, 1.0, 1.0);
    return glm::normalize(glm::dvec3(far_point) / far_point.w - glm::dvec3(near_point) / near_point.w);
  }

  // The pixel a world point falls in.
  std::array<int, 2> pixel_of(const glm::dvec3& p) const {
    const glm::dvec4 clip = view_projection() * glm::dvec4(p, 1.0);
    const glm::dvec2 ndc = glm::dvec2(clip) / clip.w;
    return {static_cast<int>(std::floor((ndc.x + 1.0) * 0.5 * width)),
            static_cast<int>(std::floor((1.0 - ndc.y) * 0.5 * height))};
  }
};

constexpr double kRadius = 1.0;

// What the ray through a pixel sees of the sphere at the origin.
struct Hit {
  glm::dvec3 N;   // the unit normal there
  glm::dvec3 wo;  // unit, towards the eye
};

std::optional<Hit> hit_sphere(const Camera& cam, int x, int y) {
  const glm::dvec3 d = cam.ray(x, y);
  const glm::dvec3 o = cam.eye;
  const double b = glm::dot(o, d);
  const double disc = b * b - (glm::dot(o, o) - kRadius * kRadius);
  if (disc < 0) return std::nullopt;
  const double t = -b - std::sqrt(disc);
  if (t <= 0) return std::nullopt;
  const glm::dvec3 p = o + t * d;
  return Hit{p / kRadius, glm::normalize(cam.eye - p)};
}

// The pixel whose sphere point has the normal closest to `n` (n must face the camera).
std::array<int, 2> pixel_facing(const Camera& cam, const glm::dvec3& n) {
  return cam.pixel_of(glm::normalize(n) * kRadius);
}

// ---- Scenes and renders ----

// A scene with one sphere at the origin, the camera of `cam`, one directional light and the
// given ambient; `material` and `extra` (textures, sky) are YAML written by the test.
std::string sphere_scene(const Camera& cam, const DirectionalLight& light, const Hemisphere& ambient,
                         const std::string& material, const std::string& extra) {
  std::ostringstream s;
  s << "scene: {name: shading, duration: 1, frame_rate: 10}\n"
    << "cameras:\n  front: {position: " << yaml(cam.eye) << ", look_at: " << yaml(cam.target)
    << ", fov: " << cam.fov_degrees << ", near: " << cam.near_plane << ", far: " << cam.far_plane << "}\n"
    // The scene gives the direction the light travels; the formulas use the one towards it.
    // Half the radiance as colour and an intensity of 2, so both must reach Llight.
    << "lights:\n  sun: {type: directional, direction: " << yaml(-light.wi)
    << ", color: " << yaml(light.radiance * 0.5) << ", intensity: 2}\n"
    << "ambient: {top: " << yaml(ambient.top) << ", bottom: " << yaml(ambient.bottom) << "}\n"
    << "models:\n  ball: {primitive: {type: sphere, radius: " << kRadius << ", segments: 256, rings: 128}}\n"
    << "materials:\n  surface: " << material << "\n"
    << "entities:\n  ball: {model: ball, material: surface}\n"
    << extra;
  return s.str();
}

std::string material_yaml(const std::string& shading, const Material& m, const std::string& more = "") {
  std::ostringstream s;
  s.precision(17);
  s << "{shading: " << shading << ", diffuse: " << yaml(m.diffuse) << ", specular: " << yaml(m.specular)
    << ", shininess: " << m.shininess << ", reflectivity: " << m.reflectivity << more << "}";
  return s.str();
}

// A width x height RGB PNG of one sRGB colour.
void write_uniform_png(const fs::path& path, int width, int height, const Srgb8& colour) {
  diff::Image img{width, height, 3, {}};
  for (int i = 0; i < width * height; ++i)
    for (int c = 0; c < 3; ++c) img.pixels.push_back(static_cast<std::uint8_t>(colour[c]));
  const auto written = diff::write_png(path, img);
  ASSERT_TRUE(written.ok()) << diff::format_error(written.error());
}

// Renders the default camera of the pack at `pack` at the camera's size.
void play(const TempDir& tmp, const Camera& cam, const fs::path& pack, diff::Image& out) {
  const fs::path png = tmp / "frame.png";
  const auto played = testing::run_player(
      q(pack) + " --size " + std::to_string(cam.width) + "x" + std::to_string(cam.height) + " -o " + q(png), tmp);
  ASSERT_EQ(played.exit_code, 0) << played.err;
  auto img = diff::read_png(png);
  ASSERT_TRUE(img.ok()) << diff::format_error(img.error());
  ASSERT_EQ(img->width, cam.width);
  ASSERT_EQ(img->height, cam.height);
  ASSERT_GE(img->channels, 3);
  out = std::move(*img);
}

// Compiles `scene` in `tmp` and renders its default camera at the camera's size.
void render(const TempDir& tmp, const Camera& cam, const std::string& scene, diff::Image& out) {
  const fs::path src = tmp.write("scene.yaml", scene);
  const fs::path pack = tmp / "scene.pack";
  const auto compiled = testing::run_program(DIORAMA_COMPILE_EXE, q(src) + " -o " + q(pack) + " -q", tmp);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err << "\n" << scene;
  ASSERT_NO_FATAL_FAILURE(play(tmp, cam, pack, out));
}

Srgb8 pixel(const diff::Image& img, int x, int y) {
  const std::size_t at = (static_cast<std::size_t>(y) * img.width + x) * img.channels;
  return {img.pixels[at], img.pixels[at + 1], img.pixels[at + 2]};
}

// A rendered pixel against an expected linear colour.
::testing::AssertionResult pixel_is(const diff::Image& img, const std::array<int, 2>& xy, const Rgb& expected,
                                    int tolerance = kTolerance) {
  if (xy[0] < 0 || xy[1] < 0 || xy[0] >= img.width || xy[1] >= img.height)
    return ::testing::AssertionFailure() << "pixel (" << xy[0] << ", " << xy[1] << ") is outside the image";
  const Srgb8 want = to_srgb8(expected);
  const Srgb8 got = pixel(img, xy[0], xy[1]);
  const int d = max_delta(want, got);
  if (d <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "pixel (" << xy[0] << ", " << xy[1] << "): expected sRGB " << str(want)
                                       << " (linear " << str(expected) << "), got " << str(got) << ": off by " << d
                                       << " > " << tolerance;
}

// A probe's mistaken alternative must move the pixel by more than the tolerance, or the probe
// could not tell the two apart.
::testing::AssertionResult distinguishes(const Rgb& right, const Rgb& wrong) {
  const int d = max_delta(to_srgb8(right), to_srgb8(wrong));
  if (d > 2 * kTolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "the probe cannot fail: the mistake it targets gives "
                                       << str(to_srgb8(wrong)) << " instead of " << str(to_srgb8(right));
}

// Where a value is neither clipped nor lost in the dark, so the pixel carries information.
::testing::AssertionResult informative(const Rgb& linear) {
  for (int c = 0; c < 3; ++c) {
    if (linear[c] < 0.01 || linear[c] > 0.95)
      return ::testing::AssertionFailure() << "channel " << c << " of " << str(linear)
                                           << " carries no information";
  }
  return ::testing::AssertionSuccess();
}

// Every pixel whose ray meets the sphere well inside its outline (N·wo > 0.3, away from the
// tessellated silhouette) and that `include` accepts must match `expected` within the
// tolerance. Reports how many do not, the worst, and the mean signed error per channel (a
// systematic offset shows there even when every pixel is within the tolerance).
struct SweepResult {
  int checked = 0;
  int failed = 0;
  int worst = 0;
  std::string worst_message;
  glm::dvec3 mean_error{0.0};  // rendered minus expected, in 8-bit steps
};

SweepResult sweep(const diff::Image& img, const Camera& cam, const std::function<bool(const Hit&)>& include,
                  const std::function<Rgb(const Hit&)>& expected) {
  SweepResult r;
  glm::dvec3 sum(0.0);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto hit = hit_sphere(cam, x, y);
      if (!hit || glm::dot(hit->N, hit->wo) < 0.3 || !include(*hit)) continue;
      const Rgb e = expected(*hit);
      const Srgb8 want = to_srgb8(e);
      const Srgb8 got = pixel(img, x, y);
      for (int c = 0; c < 3; ++c) sum[c] += got[c] - want[c];
      ++r.checked;
      const int d = max_delta(want, got);
      if (d > kTolerance) ++r.failed;
      if (d > r.worst) {
        r.worst = d;
        r.worst_message = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "), N " + str(hit->N) +
                          ": expected " + str(want) + ", got " + str(got);
      }
    }
  }
  if (r.checked > 0) r.mean_error = sum / double(r.checked);
  return r;
}

void expect_sweep_matches(const SweepResult& r, int at_least) {
  EXPECT_GE(r.checked, at_least) << "too few pixels swept";
  EXPECT_EQ(r.failed, 0) << r.failed << " of " << r.checked << " pixels off by more than " << kTolerance
                         << "; worst by " << r.worst << " at " << r.worst_message << "; mean error "
                         << str(r.mean_error);
  for (int c = 0; c < 3; ++c)
    EXPECT_LT(std::abs(r.mean_error[c]), 0.5) << "systematic offset in channel " << c << ": mean error "
                                               << str(r.mean_error) << " over " << r.checked << " pixels";
}

// The pixel of the sphere where the light's mirror direction R points most nearly at the eye.
std::array<int, 2> highlight_pixel(const Camera& cam, const DirectionalLight& light) {
  std::array<int, 2> best{-1, -1};
  double best_dot = -2;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto hit = hit_sphere(cam, x, y);
      if (!hit || glm::dot(hit->N, light.wi) <= 0) continue;
      const double d = glm::dot(reflect(-light.wi, hit->N), hit->wo);
      if (d > best_dot) {
        best_dot = d;
        best = {x, y};
      }
    }
  }
  return best;
}

Hit hit_at(const Camera& cam, const std::array<int, 2>& xy) {
  const auto hit = hit_sphere(cam, xy[0], xy[1]);
  EXPECT_TRUE(hit.has_value()) << "pixel (" << xy[0] << ", " << xy[1] << ") misses the sphere";
  return hit.value_or(Hit{{0, 0, 1}, {0, 0, 1}});
}

// ---- The tests ----

TEST(Shading, LambertIsLightTimesDiffuseTimesCosineAndNothingOnTheUnlitSide) {
  TempDir tmp;
  const Camera cam;
  const DirectionalLight light{glm::normalize(glm::dvec3(0.6, 0.45, 0.6)), {0.9, 0.8, 0.7}};
  // An ambient hemisphere Lambert must ignore.
  const Hemisphere ambient{{0.3, 0.3, 0.35}, {0.1, 0.1, 0.1}};
  const Material m{{0.7, 0.5, 0.35}, {0, 0, 0}, 1, 0};
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(
      render(tmp, cam, sphere_scene(cam, light, ambient, material_yaml("lambert", m), ""), img));

  // The centre of the lit side faces the light: L = Llight * rho_d * N·wi with N·wi ~ 1.
  const auto centre = pixel_facing(cam, light.wi);
  const Hit c = hit_at(cam, centre);
  ASSERT_GT(glm::dot(c.N, light.wi), 0.999);
  EXPECT_TRUE(informative(lambert(c.N, m, light)));
  EXPECT_TRUE(pixel_is(img, centre, lambert(c.N, m, light))) << "centre of the lit side";

  // Halfway round to the terminator, N·wi ~ 0.5: the cosine, not a constant.
  const auto half = pixel_facing(cam, {-0.2, -0.05, 0.98});
  const Hit h = hit_at(cam, half);
  ASSERT_NEAR(glm::dot(h.N, light.wi), 0.5, 0.1);
  EXPECT_TRUE(pixel_is(img, half, lambert(h.N, m, light))) << "half-lit point";

  // Everything the light does not reach is black: no ambient term in Lambert.
  ASSERT_TRUE(distinguishes(Rgb(0.0), m.diffuse * ambient_average(ambient)));
  int unlit = 0;
  int not_black = 0;
  std::string first;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto hit = hit_sphere(cam, x, y);
      if (!hit || glm::dot(hit->N, hit->wo) < 0.3 || glm::dot(hit->N, light.wi) > -0.02) continue;
      ++unlit;
      if (pixel(img, x, y) != Srgb8{0, 0, 0} && not_black++ == 0)
        first = "(" + std::to_string(x) + ", " + std::to_string(y) + ") is " + str(pixel(img, x, y));
    }
  }
  EXPECT_GT(unlit, 1000);
  EXPECT_EQ(not_black, 0) << not_black << " of " << unlit << " unlit pixels are not black; first " << first;

  const auto lit = [&](const Hit& x) { return glm::dot(x.N, light.wi) > 0.02; };
  expect_sweep_matches(sweep(img, cam, lit, [&](const Hit& x) { return lambert(x.N, m, light); }), 5000);
}

TEST(Shading, PhongHasTheAmbientAverageAndTheMirrorOfTheLightAsHighlight) {
  TempDir tmp;
  const Camera cam;
  // From the right and behind, 120 degrees from the view: the highlight's normal is halfway,
  // 60 degrees from the eye, and on the unlit front the light's mirror direction points
  // towards the eye (wi·wo < 0), where a highlight without the N·wi > 0 condition would show.
  const DirectionalLight light{glm::normalize(glm::dvec3(0.78, 0.38, -0.5)), {0.9, 0.85, 0.8}};
  const Hemisphere ambient{{0.35, 0.3, 0.25}, {0.05, 0.08, 0.12}};
  const Material m{{0.5, 0.35, 0.25}, {0.45, 0.45, 0.5}, 4, 0};
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp, cam, sphere_scene(cam, light, ambient, material_yaml("phong", m), ""), img));
  const auto expected = [&](const Hit& x) { return phong(x.N, x.wo, m, light, ambient); };

  // The highlight, where R = reflect(-wi, N) points most nearly at the eye.
  const auto peak = highlight_pixel(cam, light);
  const Hit p = hit_at(cam, peak);
  ASSERT_GT(glm::dot(p.N, p.wo), 0.35) << "the highlight is too close to the outline";
  ASSERT_GT(glm::dot(reflect(-light.wi, p.N), p.wo), 0.99);
  EXPECT_TRUE(informative(expected(p)));
  EXPECT_TRUE(pixel_is(img, peak, expected(p))) << "highlight";
  // The text's reflect(wi, N) is the opposite lobe: no highlight here.
  const Rgb wrong_lobe =
      m.diffuse * ambient_average(ambient) + light.radiance * m.diffuse * glm::dot(p.N, light.wi);
  ASSERT_TRUE(distinguishes(expected(p), wrong_lobe));

  // The unlit front: rho_d times the ambient average, the same high and low on the sphere.
  for (const glm::dvec3 n : {glm::dvec3(-0.3, 0.75, 0.6), glm::dvec3(-0.3, -0.75, 0.6), glm::dvec3(0, 0, 1)}) {
    const auto xy = pixel_facing(cam, n);
    const Hit u = hit_at(cam, xy);
    ASSERT_LT(glm::dot(u.N, light.wi), -0.05);
    EXPECT_TRUE(informative(expected(u)));
    EXPECT_TRUE(pixel_is(img, xy, m.diffuse * ambient_average(ambient))) << "unlit, N " << str(u.N);
    if (std::abs(u.N.y) > 0.5) {
      ASSERT_TRUE(distinguishes(expected(u), m.diffuse * ambient_hemisphere(ambient, u.N)));
    }
  }

  // No highlight on the unlit side, where R·wo would be largest without the N·wi > 0 rule.
  std::array<int, 2> spurious{-1, -1};
  double spurious_dot = -2;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto hit = hit_sphere(cam, x, y);
      if (!hit || glm::dot(hit->N, hit->wo) < 0.3 || glm::dot(hit->N, light.wi) > -0.03) continue;
      const double d = glm::dot(reflect(-light.wi, hit->N), hit->wo);
      if (d > spurious_dot) {
        spurious_dot = d;
        spurious = {x, y};
      }
    }
  }
  const Hit s = hit_at(cam, spurious);
  const Rgb unguarded =
      expected(s) + light.radiance * m.specular * std::pow(std::max(0.0, spurious_dot), m.shininess);
  ASSERT_TRUE(distinguishes(expected(s), unguarded));
  EXPECT_TRUE(pixel_is(img, spurious, expected(s))) << "unlit side where an unguarded highlight would be";

  // Right at the terminator the highlight switches off: a sliver of pixels either side may go
  // either way with interpolated normals.
  const auto away_from_terminator = [&](const Hit& x) { return std::abs(glm::dot(x.N, light.wi)) > 0.02; };
  expect_sweep_matches(sweep(img, cam, away_from_terminator, expected), 10000);
}

TEST(Shading, PhongHemisphereTextureBlendsTheAmbientByHalfOfNyPlusOne) {
  TempDir tmp;
  const Camera cam;
  // From the right, level: the top and bottom of the left half are unlit, where the
  // hemisphere term is all there is.
  const DirectionalLight light{glm::normalize(glm::dvec3(0.85, 0.0, 0.5)), {0.8, 0.8, 0.85}};
  const Hemisphere ambient{{0.5, 0.45, 0.4}, {0.06, 0.08, 0.1}};
  const Srgb8 texel{180, 140, 120};
  ASSERT_NO_FATAL_FAILURE(write_uniform_png(tmp / "albedo.png", 4, 4, texel));
  const Rgb factor{0.9, 1.0, 0.8};
  // rho_d(x): the texture decoded from sRGB, times `diffuse`.
  const Material m{from_srgb8(texel) * factor, {0.3, 0.3, 0.3}, 20, 0};
  const std::string material = material_yaml("phong_hemisphere_texture", {factor, m.specular, m.shininess, 0},
                                             ", diffuse_texture: albedo");
  diff::Image img;
  const std::string textures = "textures:\n  albedo: {file: albedo.png}\n";
  ASSERT_NO_FATAL_FAILURE(render(tmp, cam, sphere_scene(cam, light, ambient, material, textures), img));
  const auto expected = [&](const Hit& x) { return phong_hemisphere(x.N, x.wo, m, light, ambient); };

  // Near the top, the bottom and the equator of the unlit side: the text's weight 2 N.y - 1
  // leaves the range between the colours below N.y = 0.5, the average ignores N.
  for (const glm::dvec3 n : {glm::dvec3(-0.4, 0.85, 0.34), glm::dvec3(-0.4, -0.85, 0.34), glm::dvec3(-0.7, 0, 0.7),
                             glm::dvec3(-0.6, 0.45, 0.66)}) {
    const auto xy = pixel_facing(cam, n);
    const Hit u = hit_at(cam, xy);
    ASSERT_LT(glm::dot(u.N, light.wi), -0.05) << str(u.N);
    const Rgb want = expected(u);
    EXPECT_TRUE(informative(want));
    EXPECT_TRUE(pixel_is(img, xy, m.diffuse * ambient_hemisphere(ambient, u.N))) << "unlit, N " << str(u.N);
    const double text_weight = 2.0 * u.N.y - 1.0;
    const Rgb text = m.diffuse * (ambient.bottom + (ambient.top - ambient.bottom) * text_weight);
    ASSERT_TRUE(distinguishes(want, text)) << "N " << str(u.N);
  }
  // The top probe alone with the average: a hemisphere that is not blended at all.
  const Hit top = hit_at(cam, pixel_facing(cam, {-0.4, 0.85, 0.34}));
  ASSERT_TRUE(distinguishes(expected(top), m.diffuse * ambient_average(ambient)));

  // The lit side and its highlight, with the textured diffuse colour.
  const auto peak = highlight_pixel(cam, light);
  const Hit p = hit_at(cam, peak);
  EXPECT_TRUE(informative(expected(p)));
  EXPECT_TRUE(pixel_is(img, peak, expected(p))) << "highlight";
  const auto lit = pixel_facing(cam, {0.55, 0.5, 0.67});
  const Hit l = hit_at(cam, lit);
  ASSERT_GT(glm::dot(l.N, light.wi), 0.5);
  EXPECT_TRUE(pixel_is(img, lit, expected(l))) << "lit side";
  // A texture sampled as linear data, not decoded from sRGB, would be far brighter.
  const Material undecoded{Rgb(texel[0], texel[1], texel[2]) / 255.0 * factor, m.specular, m.shininess, 0};
  ASSERT_TRUE(distinguishes(expected(l), phong_hemisphere(l.N, l.wo, undecoded, light, ambient)));

  const auto away_from_terminator = [&](const Hit& x) { return std::abs(glm::dot(x.N, light.wi)) > 0.02; };
  expect_sweep_matches(sweep(img, cam, away_from_terminator, expected), 10000);
}

TEST(Shading, PhongEnvironmentReflectsTheViewDirectionIntoTheSky) {
  TempDir tmp;
  const Camera cam;
  const DirectionalLight light{glm::normalize(glm::dvec3(0.6, 0.5, 0.62)), {0.7, 0.7, 0.7}};
  const Hemisphere ambient{{0.3, 0.3, 0.3}, {0.05, 0.05, 0.05}};
  // Six faces, each its own colour, so the face a direction looks up is known from the pixel.
  const CubeColours faces{
      {{200, 70, 60}, {60, 190, 80}, {80, 90, 210}, {190, 180, 60}, {170, 60, 180}, {60, 170, 190}}};
  const char* names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
  std::string sky = "sky:\n  environment:\n    faces:\n";
  for (int f = 0; f < 6; ++f) {
    const std::string file = std::string(names[f]) + ".png";
    ASSERT_NO_FATAL_FAILURE(write_uniform_png(tmp / file, 16, 16, faces[std::size_t(f)]));
    sky += "      " + std::string(names[f]) + ": " + file + "\n";
  }
  const Material m{{0.12, 0.1, 0.08}, {0.3, 0.3, 0.3}, 24, 0.5};
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(
      render(tmp, cam, sphere_scene(cam, light, ambient, material_yaml("phong_environment", m), sky), img));
  const auto expected = [&](const Hit& x) { return phong_environment(x.N, x.wo, m, light, ambient, faces); };

  // Probes named by the face the mirror of the view direction should hit. At the middle of
  // the sphere the view reflects straight back (+z); reflect(wo, N) would look behind (-z).
  struct Probe {
    const char* face;
    glm::dvec3 normal;
  };
  for (const Probe& probe : {Probe{"pz", {0, 0, 1}}, Probe{"py", {0, 1, 1}}, Probe{"ny", {0, -1, 1}},
                             Probe{"nx", {-1, 0, 1}}, Probe{"px", {1, 0, 1}}}) {
    const auto xy = pixel_facing(cam, probe.normal);
    const Hit h = hit_at(cam, xy);
    const glm::dvec3 rv = view_reflection(h.N, h.wo);
    ASSERT_STREQ(names[cube_face(rv)], probe.face) << "Rv " << str(rv);
    ASSERT_LT(edge_closeness(rv), 0.3) << "Rv " << str(rv) << " is near a cube edge";
    const Rgb want = expected(h);
    EXPECT_TRUE(informative(want));
    EXPECT_TRUE(pixel_is(img, xy, want)) << "Rv towards " << probe.face << ", N " << str(h.N);
    const Rgb wrong = phong_hemisphere(h.N, h.wo, m, light, ambient) +
                      from_srgb8(faces[std::size_t(cube_face(reflect(h.wo, h.N)))]) * m.reflectivity;
    ASSERT_TRUE(distinguishes(want, wrong)) << probe.face;
  }

  // Behind the sphere the sky shows the face looked at: the camera looks down -z.
  const std::array<std::array<int, 2>, 5> background{{{5, cam.height / 2},
                                                      {cam.width - 6, cam.height / 2},
                                                      {0, 0},
                                                      {cam.width - 1, cam.height - 1},
                                                      {cam.width / 2, 3}}};
  for (const auto& xy : background) {
    ASSERT_FALSE(hit_sphere(cam, xy[0], xy[1]).has_value());
    ASSERT_STREQ(names[cube_face(cam.ray(xy[0], xy[1]))], "nz");
    EXPECT_TRUE(pixel_is(img, xy, from_srgb8(faces[5]))) << "sky";
  }

  // Everywhere on the disc whose reflection is clear of the cube's edges.
  const auto clear_of_edges = [&](const Hit& x) {
    return edge_closeness(view_reflection(x.N, x.wo)) < 0.9 && std::abs(glm::dot(x.N, light.wi)) > 0.02;
  };
  expect_sweep_matches(sweep(img, cam, clear_of_edges, expected), 8000);
}

// A point light near the sphere: the direction to it changes across the surface, and its
// radiance falls off as 1 / (constant + linear d + quadratic d^2) with the distance d, which
// the other tests (directional lights only) never exercise.
TEST(Shading, PointLightFallsOffWithTheSceneAttenuation) {
  TempDir tmp;
  const Camera cam;
  const glm::dvec3 light_position(1.2, 1.0, 2.0);
  const Rgb radiance(1.8, 1.6, 1.4);  // colour * intensity
  const glm::dvec3 k(0.5, 0.3, 0.2);  // constant, linear, quadratic
  const Material m{{0.7, 0.5, 0.35}, {0, 0, 0}, 1, 0};
  std::ostringstream scene;
  scene << "scene: {name: point, duration: 1, frame_rate: 10}\n"
        << "cameras:\n  front: {position: " << yaml(cam.eye) << ", look_at: " << yaml(cam.target)
        << ", fov: " << cam.fov_degrees << ", near: " << cam.near_plane << ", far: " << cam.far_plane << "}\n"
        << "lights:\n  bulb: {type: point, position: " << yaml(light_position) << ", color: " << yaml(radiance * 0.5)
        << ", intensity: 2, attenuation: {constant: " << k.x << ", linear: " << k.y << ", quadratic: " << k.z << "}}\n"
        << "models:\n  ball: {primitive: {type: sphere, radius: " << kRadius << ", segments: 256, rings: 128}}\n"
        << "materials:\n  surface: " << material_yaml("lambert", m) << "\n"
        << "entities:\n  ball: {model: ball, material: surface}\n";
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp, cam, scene.str(), img));

  const auto expected = [&](const Hit& h) {
    const glm::dvec3 p = h.N * kRadius;
    const double d = glm::length(light_position - p);
    const glm::dvec3 wi = (light_position - p) / d;
    return radiance / (k.x + k.y * d + k.z * d * d) * m.diffuse * std::max(0.0, glm::dot(h.N, wi));
  };
  const auto unattenuated = [&](const Hit& h) {
    const glm::dvec3 wi = glm::normalize(light_position - h.N * kRadius);
    return radiance * m.diffuse * std::max(0.0, glm::dot(h.N, wi));
  };
  // The point nearest the light: the falloff there is what a renderer without it would miss.
  const auto nearest = pixel_facing(cam, light_position);
  const Hit n = hit_at(cam, nearest);
  EXPECT_TRUE(informative(expected(n)));
  EXPECT_TRUE(distinguishes(expected(n), unattenuated(n) / k.x));
  EXPECT_TRUE(pixel_is(img, nearest, expected(n))) << "the point nearest the light";

  const auto lit = [&](const Hit& h) {
    return glm::dot(h.N, glm::normalize(light_position - h.N * kRadius)) > 0.02;
  };
  expect_sweep_matches(sweep(img, cam, lit, expected), 3000);
}

// ---- Pack format 2.0: emission, the unlit model, the uv transform, model-less entities ----
//
// These packs are written with the pack library's writer, not compiled from a scene, so they
// check the player alone against the pack format's definitions (pack/pack_format.h): what a
// scene key means is the compiler's business and its tests'.

namespace pk = pack;

template <class E> constexpr std::uint32_t u32(E e) { return static_cast<std::uint32_t>(e); }

std::array<float, 3> f3(const glm::dvec3& v) { return {float(v.x), float(v.y), float(v.z)}; }

pk::StringRef name(pk::PackContents& c, const std::string& s) { return pk::StringTable(c.strings).add(s); }

constexpr std::array<float, 16> kIdentity4 = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

// A pack with the test camera (identity rotation: it looks down -z, so `cam` must too), one
// directional light and the ambient hemisphere; a uniform sky of `sky`.
pk::PackContents base_pack(const Camera& cam, const DirectionalLight& light, const Hemisphere& ambient,
                           const Rgb& sky = Rgb(0.0)) {
  EXPECT_EQ(glm::normalize(cam.target - cam.eye), glm::dvec3(0, 0, -1)) << "the camera record is unrotated";
  pk::PackContents c;
  c.scene = {name(c, "shading"), 1.0f, 10.0f, 0, u32(pk::SkyKind::Color), f3(sky), pk::kNone, {0, 0, 0}, 0,
             {0, 0, 0}, 0, f3(ambient.top), 0, f3(ambient.bottom), 0, pk::kNone, {}};
  c.cameras = {{name(c, "front"), f3(cam.eye), float(cam.fov_degrees), {0, 0, 0, 1}, float(cam.near_plane),
                float(cam.far_plane), {}}};
  // Half the radiance as colour and an intensity of 2, so both must reach Llight.
  c.lights = {{name(c, "sun"), u32(pk::LightKind::Directional), 2.0f, f3(light.radiance * 0.5), 0, {0, 0, 0}, 0,
               f3(-light.wi), 0, {1, 0, 0}, 0, 0, 0, 0, 0, 0, 0, 0, 0}};
  return c;
}

// Appends a mesh and a one-part model of it; returns the model's index.
std::uint32_t add_model(pk::PackContents& c, const std::string& model_name, const std::vector<pk::Vertex>& vertices,
                        const std::vector<std::uint32_t>& indices) {
  const auto mesh = pk::append_vertex_mesh(c, vertices, indices);
  const pk::MeshRecord& m = c.meshes[mesh];
  c.parts.push_back({mesh, pk::kNone, kIdentity4, pk::kNone, pk::kNone});
  c.models.push_back({name(c, model_name), std::uint32_t(c.parts.size() - 1), 1, m.bounds_min, 0, m.bounds_max, 0,
                      0, 0, 0, 0, 0, 0, 0, 0});
  return std::uint32_t(c.models.size() - 1);
}

// A unit UV sphere as finely tessellated as the compiled one of the tests above.
std::uint32_t add_sphere(pk::PackContents& c) {
  constexpr int kSegments = 256;
  constexpr int kRings = 128;
  std::vector<pk::Vertex> v;
  for (int r = 0; r <= kRings; ++r) {
    const double theta = std::numbers::pi * r / kRings;  // from +y
    for (int s = 0; s <= kSegments; ++s) {
      const double phi = 2.0 * std::numbers::pi * s / kSegments;
      const glm::dvec3 n(std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi));
      v.push_back({f3(n * kRadius), f3(n), {float(s) / kSegments, float(r) / kRings}});
    }
  }
  std::vector<std::uint32_t> idx;
  for (int r = 0; r < kRings; ++r) {
    for (int s = 0; s < kSegments; ++s) {
      const auto a = std::uint32_t(r * (kSegments + 1) + s);
      const auto b = a + kSegments + 1;
      idx.insert(idx.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  }
  return add_model(c, "sphere", v, idx);
}

// The square [-kQuad, kQuad]^2 in the plane z = 0, facing +z, uv (0, 0) at its top left.
constexpr double kQuad = 1.0;
std::uint32_t add_quad(pk::PackContents& c) {
  const float h = float(kQuad);
  const std::vector<pk::Vertex> v = {{{-h, h, 0}, {0, 0, 1}, {0, 0}},
                                     {{h, h, 0}, {0, 0, 1}, {1, 0}},
                                     {{-h, -h, 0}, {0, 0, 1}, {0, 1}},
                                     {{h, -h, 0}, {0, 0, 1}, {1, 1}}};
  return add_model(c, "quad", v, {0, 2, 1, 1, 2, 3});
}

pk::MaterialRecord material_record(pk::PackContents& c, pk::Shading shading, const Material& m, const Rgb& emissive) {
  pk::MaterialRecord r = pk::default_material();
  r.name = name(c, "surface");
  r.shading = u32(shading);
  r.diffuse = f3(m.diffuse);
  r.shininess = float(m.shininess);
  r.specular = f3(m.specular);
  r.reflectivity = float(m.reflectivity);
  r.emissive = f3(emissive);
  return r;
}

pk::EntityRecord entity_record(pk::PackContents& c, const std::string& entity_name, std::uint32_t parent,
                               std::uint32_t model, std::uint32_t material, const glm::dvec3& translate = {},
                               const glm::dquat& rotation = {1, 0, 0, 0}, double scale = 1.0) {
  pk::EntityRecord e{name(c, entity_name), parent, model, material, u32(pk::RotationMode::Quaternion), f3(translate), 0,
                     {0, 0, 0}, 0, {float(rotation.x), float(rotation.y), float(rotation.z), float(rotation.w)},
                     {float(scale), float(scale), float(scale)}, 0,
                     // no clip, no fade, no attachment
                     pk::kNone, 1, 0, 0, pk::kNone, 0, 0, 1, 0, u32(pk::AttachKind::None), pk::kNone, 0};
  return e;
}

// One sphere at the origin drawn with `shading`, `m` and emission `E`.
pk::PackContents sphere_pack(const Camera& cam, const DirectionalLight& light, const Hemisphere& ambient,
                             pk::Shading shading, const Material& m, const Rgb& E) {
  pk::PackContents c = base_pack(cam, light, ambient);
  c.materials.push_back(material_record(c, shading, m, E));
  c.entities.push_back(entity_record(c, "ball", pk::kNone, add_sphere(c), 0));
  return c;
}

void render_pack(const TempDir& tmp, const Camera& cam, const pk::PackContents& contents, diff::Image& out) {
  const std::vector<std::uint8_t> bytes = pk::write_pack(contents);
  const fs::path pack = tmp / "scene.pack";
  std::ofstream(pack, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  ASSERT_EQ(fs::file_size(pack), bytes.size());
  ASSERT_NO_FATAL_FAILURE(play(tmp, cam, pack, out));
}

// Emission is added to what every lit model computes, in linear light before the framebuffer's
// sRGB encoding, not scaled by the diffuse colour and not in place of the shading.
TEST(Shading, EmissionIsAddedInLinearLightToEveryLitModel) {
  const Camera cam;
  const DirectionalLight light{glm::normalize(glm::dvec3(0.6, 0.45, 0.6)), {0.9, 0.8, 0.7}};
  const Hemisphere ambient{{0.3, 0.3, 0.35}, {0.1, 0.1, 0.1}};
  const Rgb E{0.05, 0.12, 0.03};
  const Material m{{0.5, 0.35, 0.25}, {0.3, 0.3, 0.3}, 8, 0.4};
  const Srgb8 env_colour{90, 120, 160};
  const CubeColours env{env_colour, env_colour, env_colour, env_colour, env_colour, env_colour};
  struct Case {
    pk::Shading shading;
    std::function<Rgb(const Hit&)> shaded;  // the model's own colour, without emission
  };
  const Case cases[] = {
      {pk::Shading::Lambert, [&](const Hit& h) { return lambert(h.N, m, light); }},
      {pk::Shading::Phong, [&](const Hit& h) { return phong(h.N, h.wo, m, light, ambient); }},
      {pk::Shading::PhongHemisphereTexture, [&](const Hit& h) { return phong_hemisphere(h.N, h.wo, m, light, ambient); }},
      {pk::Shading::PhongEnvironment,
       [&](const Hit& h) { return phong_environment(h.N, h.wo, m, light, ambient, env); }},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE("shading " + std::to_string(u32(k.shading)));
    TempDir tmp;
    pk::PackContents c = sphere_pack(cam, light, ambient, k.shading, m, E);
    if (k.shading == pk::Shading::PhongEnvironment) {  // a 1x1 cube of one colour
      c.scene.sky_kind = u32(pk::SkyKind::Environment);
      c.scene.environment = 0;
      c.textures.push_back({name(c, "env"), u32(pk::TextureKind::Cube), 1, 1, 6, 1, u32(pk::ColorSpace::Srgb),
                            u32(pk::Wrap::ClampToEdge), u32(pk::Wrap::ClampToEdge), u32(pk::Filter::Linear),
                            u32(pk::Filter::Linear), 0, 24});
      for (int f = 0; f < 6; ++f)
        for (int ch = 0; ch < 4; ++ch) c.texel_data.push_back(std::uint8_t(ch < 3 ? env_colour[std::size_t(ch)] : 255));
    }
    diff::Image img;
    ASSERT_NO_FATAL_FAILURE(render_pack(tmp, cam, c, img));
    const auto expected = [&](const Hit& h) { return k.shaded(h) + E; };

    // The unlit side, where the light adds nothing: for Lambert the emission is all there is.
    const auto xy = pixel_facing(cam, {-0.7, -0.4, 0.6});
    const Hit h = hit_at(cam, xy);
    ASSERT_LT(glm::dot(h.N, light.wi), -0.05);
    EXPECT_TRUE(pixel_is(img, xy, expected(h))) << "unlit side, N " << str(h.N);
    if (k.shading == pk::Shading::Lambert) {
      EXPECT_TRUE(informative(E));
      EXPECT_TRUE(pixel_is(img, xy, E)) << "an unlit Lambert surface shows its emission alone";
    }
    ASSERT_TRUE(distinguishes(expected(h), k.shaded(h))) << "no emission";
    ASSERT_TRUE(distinguishes(expected(h), k.shaded(h) + E * m.diffuse)) << "emission times the diffuse colour";
    Rgb after_encode;  // emission added to the sRGB-encoded value
    for (int ch = 0; ch < 3; ++ch) after_encode[ch] = srgb_decode(srgb_encode(k.shaded(h)[ch]) + E[ch]);
    ASSERT_TRUE(distinguishes(expected(h), after_encode)) << "emission added after the sRGB encoding";

    // A lit point: emission is added to the shading, it does not replace it.
    const auto lit = pixel_facing(cam, light.wi);
    const Hit l = hit_at(cam, lit);
    EXPECT_TRUE(pixel_is(img, lit, expected(l))) << "lit side";
    ASSERT_TRUE(distinguishes(expected(l), E)) << "emission instead of the shading";

    const auto away_from_terminator = [&](const Hit& x) {
      return std::abs(glm::dot(x.N, light.wi)) > 0.02 &&
             (k.shading != pk::Shading::PhongEnvironment || edge_closeness(view_reflection(x.N, x.wo)) < 0.9);
    };
    expect_sweep_matches(sweep(img, cam, away_from_terminator, expected), 8000);
  }
}

// Unlit: the diffuse colour plus emission wherever the surface is seen, whatever the lights,
// the ambient and the normal.
TEST(Shading, UnlitIsTheDiffuseColourPlusEmissionWithoutLightsOrAmbient) {
  TempDir tmp;
  const Camera cam;
  const DirectionalLight light{glm::normalize(glm::dvec3(0.6, 0.45, 0.6)), {1.5, 1.4, 1.3}};
  const Hemisphere ambient{{0.4, 0.4, 0.45}, {0.2, 0.15, 0.1}};
  const Material m{{0.45, 0.25, 0.12}, {0.5, 0.5, 0.5}, 8, 0.5};  // specular and reflectivity unused
  const Rgb E{0.1, 0.04, 0.15};
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(
      render_pack(tmp, cam, sphere_pack(cam, light, ambient, pk::Shading::Unlit, m, E), img));
  const Rgb want = m.diffuse + E;
  EXPECT_TRUE(informative(want));

  const auto lit = pixel_facing(cam, light.wi);
  const Hit l = hit_at(cam, lit);
  EXPECT_TRUE(pixel_is(img, lit, want)) << "facing the light";
  ASSERT_TRUE(distinguishes(want, want + lambert(l.N, m, light))) << "lit by the light";
  ASSERT_TRUE(distinguishes(want, lambert(l.N, m, light) + E)) << "shaded as Lambert";
  const auto dark = pixel_facing(cam, {-0.7, -0.4, 0.6});
  const Hit d = hit_at(cam, dark);
  ASSERT_LT(glm::dot(d.N, light.wi), -0.05);
  EXPECT_TRUE(pixel_is(img, dark, want)) << "facing away from the light";
  ASSERT_TRUE(distinguishes(want, want + m.diffuse * ambient_hemisphere(ambient, d.N))) << "ambient added";
  ASSERT_TRUE(distinguishes(want, m.diffuse)) << "no emission";

  expect_sweep_matches(sweep(img, cam, [](const Hit&) { return true; }, [&](const Hit&) { return want; }), 15000);
}

// ---- The texture on a quad facing the camera, through the material's uv transform ----

// A 4x4 sRGB texture whose texels all differ by far more than the tolerance, sampled nearest
// with repeat, so the pixel tells which texel, and so which texture coordinate, it shows.
constexpr int kTexels = 4;
Srgb8 texel_colour(int s, int t) { return {40 + 60 * s, 40 + 60 * t, 220 - 12 * (t * kTexels + s)}; }

using UvTransform = std::array<double, 6>;  // as pack::MaterialRecord::uv_transform, row-major 2x3

glm::dvec2 apply(const UvTransform& m, const glm::dvec2& uv) {
  return {m[0] * uv.x + m[1] * uv.y + m[2], m[3] * uv.x + m[4] * uv.y + m[5]};
}

// Where the ray through a pixel centre meets the quad, as texture coordinates before the
// transform; nothing near the quad's edges.
std::optional<glm::dvec2> quad_uv(const Camera& cam, int x, int y) {
  const glm::dvec3 d = cam.ray(x, y);
  const glm::dvec3 p = cam.eye + d * (-cam.eye.z / d.z);
  if (std::abs(p.x) > 0.97 * kQuad || std::abs(p.y) > 0.97 * kQuad) return std::nullopt;
  return glm::dvec2((p.x + kQuad) / (2 * kQuad), (kQuad - p.y) / (2 * kQuad));
}

// The texel nearest sampling with repeat picks at `uv`, or nothing within `margin` texels of
// a texel edge, where rounding may pick either neighbour.
std::optional<std::array<int, 2>> texel_at(const glm::dvec2& uv, double margin) {
  std::array<int, 2> st{};
  for (int k = 0; k < 2; ++k) {
    const double x = uv[k] * kTexels;
    const double f = x - std::floor(x);
    if (margin > 0 && (f < margin || f > 1.0 - margin)) return std::nullopt;
    st[std::size_t(k)] = ((int(std::floor(x)) % kTexels) + kTexels) % kTexels;
  }
  return st;
}

struct UvCase {
  const char* what;
  UvTransform transform;
  // Mistakes a player could make with this transform, as the uv it would sample instead.
  std::vector<std::pair<const char*, std::function<glm::dvec2(const glm::dvec2&)>>> mistakes;
};

// Renders the quad with an unlit, textured material of `transform` and checks every pixel
// clear of texel edges against the texel the transform selects, times the diffuse factor,
// plus emission. Each mistake must change at least a quarter of those pixels beyond the
// tolerance, so the check could not pass with it.
void expect_uv_case(const UvCase& k) {
  SCOPED_TRACE(k.what);
  TempDir tmp;
  const Camera cam;
  const DirectionalLight light{glm::normalize(glm::dvec3(0.3, 0.4, 0.87)), {1.0, 1.0, 1.0}};  // must not matter
  const Hemisphere ambient{{0.3, 0.3, 0.3}, {0.1, 0.1, 0.1}};
  const Rgb sky{0.01, 0.01, 0.01};
  pk::PackContents c = base_pack(cam, light, ambient, sky);
  const Rgb factor{0.9, 1.0, 0.8};
  const Rgb E{0.02, 0.0, 0.03};
  pk::MaterialRecord mat = material_record(c, pk::Shading::Unlit, {factor, {0, 0, 0}, 1, 0}, E);
  mat.diffuse_texture = 0;
  for (std::size_t i = 0; i < 6; ++i) mat.uv_transform[i] = float(k.transform[i]);
  c.materials.push_back(mat);
  c.textures.push_back({name(c, "texels"), u32(pk::TextureKind::Texture2D), kTexels, kTexels, 1, 1,
                        u32(pk::ColorSpace::Srgb), u32(pk::Wrap::Repeat), u32(pk::Wrap::Repeat),
                        u32(pk::Filter::Nearest), u32(pk::Filter::Nearest), 0, kTexels * kTexels * 4});
  for (int t = 0; t < kTexels; ++t)  // rows top to bottom: row t is at v in [t/4, (t+1)/4)
    for (int s = 0; s < kTexels; ++s)
      for (int ch = 0; ch < 4; ++ch) c.texel_data.push_back(std::uint8_t(ch < 3 ? texel_colour(s, t)[std::size_t(ch)] : 255));
  c.entities.push_back(entity_record(c, "quad", pk::kNone, add_quad(c), 0));
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render_pack(tmp, cam, c, img));

  const auto colour = [&](const std::array<int, 2>& st) { return from_srgb8(texel_colour(st[0], st[1])) * factor + E; };
  int checked = 0;
  int failed = 0;
  std::string first_failure;
  std::vector<int> caught(k.mistakes.size(), 0);
  int caught_untextured = 0;  // the mistake of drawing the factor alone
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto uv = quad_uv(cam, x, y);
      if (!uv) continue;
      const auto st = texel_at(apply(k.transform, *uv), 0.12);
      if (!st) continue;
      ++checked;
      const Rgb want = colour(*st);
      const auto result = pixel_is(img, {x, y}, want);
      if (!result && failed++ == 0) {
        first_failure = std::string(result.message()) + " at uv (" + std::to_string(uv->x) + ", " +
                        std::to_string(uv->y) + "), texel (" + std::to_string((*st)[0]) + ", " +
                        std::to_string((*st)[1]) + ")";
      }
      if (distinguishes(want, factor + E)) ++caught_untextured;
      for (std::size_t i = 0; i < k.mistakes.size(); ++i) {
        if (distinguishes(want, colour(*texel_at(k.mistakes[i].second(*uv), 0)))) ++caught[i];
      }
    }
  }
  EXPECT_GT(checked, 4000);
  EXPECT_EQ(failed, 0) << failed << " of " << checked << " pixels differ; first: " << first_failure;
  EXPECT_GT(caught_untextured, checked / 4) << "the texture ignored";
  for (std::size_t i = 0; i < k.mistakes.size(); ++i) {
    EXPECT_GT(caught[i], checked / 4) << "the mistake \"" << k.mistakes[i].first << "\" changes only " << caught[i]
                                      << " of " << checked << " pixels";
  }
  // Outside the quad: the sky, so the quad is where the geometry says.
  EXPECT_TRUE(pixel_is(img, {3, 3}, sky));
}

const auto kUntransformed = [](const glm::dvec2& uv) { return uv; };

// A column-major reading of the six floats: columns (m0, m1), (m2, m3), (m4, m5).
std::function<glm::dvec2(const glm::dvec2&)> column_major(const UvTransform& m) {
  return [m](const glm::dvec2& uv) { return glm::dvec2(m[0] * uv.x + m[2] * uv.y + m[4], m[1] * uv.x + m[3] * uv.y + m[5]); };
}

TEST(Shading, UnlitTextureShowsEachTexelAtItsUvWithTheIdentityTransform) {
  expect_uv_case({"identity",
                  {1, 0, 0, 0, 1, 0},
                  {{"v flipped (uv (0, 0) at the bottom)", [](const glm::dvec2& uv) { return glm::dvec2(uv.x, 1.0 - uv.y); }},
                   {"u and v swapped", [](const glm::dvec2& uv) { return glm::dvec2(uv.y, uv.x); }}}});
}

TEST(Shading, UvScaleTwoTilesTheTextureTwice) {
  const UvTransform m{2, 0, 0, 0, 2, 0};
  expect_uv_case({"scale 2",
                  m,
                  {{"no transform", kUntransformed},
                   {"the inverse scale", [](const glm::dvec2& uv) { return uv * 0.5; }}}});
}

TEST(Shading, UvOffsetShiftsTheTexture) {
  const UvTransform m{1, 0, 0.25, 0, 1, 0.75};
  expect_uv_case({"offset (0.25, 0.75)",
                  m,
                  {{"no transform", kUntransformed},
                   {"the offset subtracted", [](const glm::dvec2& uv) { return uv - glm::dvec2(0.25, 0.75); }},
                   {"column-major", column_major(m)}}});
}

TEST(Shading, UvRotationTurnsTheTexture) {
  // A quarter turn about the texture's centre: u' = 1 - v, v' = u.
  const UvTransform m{0, -1, 1, 1, 0, 0};
  expect_uv_case({"rotation 90",
                  m,
                  {{"no transform", kUntransformed},
                   {"the other way round (transposed)", [](const glm::dvec2& uv) { return glm::dvec2(uv.y, 1.0 - uv.x); }},
                   {"column-major", column_major(m)}}});
}

TEST(Shading, UvTransformIsAGeneralAffineMap) {
  // Scale, shear, rotation and offset at once, each element distinct.
  const UvTransform m{1.3, -0.45, 0.2, 0.35, 0.9, -0.15};
  expect_uv_case({"general affine",
                  m,
                  {{"no transform", kUntransformed},
                   {"column-major", column_major(m)},
                   {"offset ignored", [m](const glm::dvec2& uv) { return apply({m[0], m[1], 0, m[3], m[4], 0}, uv); }},
                   {"rows swapped", [m](const glm::dvec2& uv) { return apply({m[3], m[4], m[5], m[0], m[1], m[2]}, uv); }}}});
}

// ---- Entities without a model ----

// A pivot (no model) turned and moved, with a small unlit sphere as its child: the child is
// drawn where the pivot's transform puts it, and the pivot itself draws nothing.
TEST(Shading, ModelLessParentPlacesItsChildAndDrawsNothing) {
  TempDir tmp;
  const Camera cam;
  const DirectionalLight light{glm::normalize(glm::dvec3(0.3, 0.4, 0.87)), {1.0, 1.0, 1.0}};
  const Hemisphere ambient{{0.3, 0.3, 0.3}, {0.1, 0.1, 0.1}};
  const Rgb sky{0.02, 0.03, 0.05};
  pk::PackContents c = base_pack(cam, light, ambient, sky);
  const Rgb moon_colour{0.7, 0.5, 0.2};
  c.materials.push_back(material_record(c, pk::Shading::Unlit, {moon_colour, {0, 0, 0}, 1, 0}, Rgb(0.0)));
  const std::uint32_t sphere = add_sphere(c);
  const glm::dvec3 pivot_at(0.6, -0.2, 0.0);
  const glm::dquat quarter_turn_z = glm::angleAxis(std::numbers::pi / 2, glm::dvec3(0, 0, 1));
  const glm::dvec3 moon_local(0.7, 0.0, 0.0);
  const double moon_radius = 0.15;
  c.entities.push_back(entity_record(c, "pivot", pk::kNone, pk::kNone, pk::kNone, pivot_at, quarter_turn_z));
  c.entities.push_back(entity_record(c, "moon", 0, sphere, 0, moon_local, {1, 0, 0, 0}, moon_radius));
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render_pack(tmp, cam, c, img));

  const glm::dvec3 moon_world = pivot_at + quarter_turn_z * moon_local;  // (0.6, 0.5, 0)
  EXPECT_TRUE(pixel_is(img, cam.pixel_of(moon_world), moon_colour)) << "where the pivot puts the child";
  ASSERT_TRUE(distinguishes(moon_colour, sky));
  // Where a player that ignored a part of the pivot's transform would draw it.
  for (const glm::dvec3& wrong : {moon_local, pivot_at + moon_local, quarter_turn_z * moon_local}) {
    ASSERT_GT(glm::length(wrong - moon_world), 3 * moon_radius);
    EXPECT_TRUE(pixel_is(img, cam.pixel_of(wrong), sky)) << "no child at " << str(wrong);
  }
  // Nothing else: every pixel clear of the child's outline is the sky, exactly as in a corner.
  EXPECT_TRUE(pixel_is(img, {0, 0}, sky));
  const Srgb8 sky_pixel = pixel(img, 0, 0);
  const auto centre = cam.pixel_of(moon_world);
  const double pixels_per_unit = cam.height / (2.0 * cam.eye.z * std::tan(glm::radians(cam.fov_degrees) / 2));
  const double outline = moon_radius * pixels_per_unit + 3;
  int not_sky = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      if (std::hypot(x - centre[0], y - centre[1]) < outline) continue;
      if (pixel(img, x, y) != sky_pixel) ++not_sky;
    }
  }
  EXPECT_EQ(not_sky, 0) << "pixels outside the child that are not sky";
}

}  // namespace
}  // namespace diorama
