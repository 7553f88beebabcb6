// The analytic shading models (blinn_phong, cook_torrance with each distribution, ward,
// ashikhmin_shirley, toon's bands) rendered by the real compiler and player and checked pixel
// by pixel against the CPU reference of shading/brdf_reference.h, as tests/shading_test.cpp
// checks the seed models: one finely tessellated sphere, the ray through each pixel's centre
// intersected with the analytic sphere, the formula evaluated there in linear light and
// encoded to 8-bit sRGB as the GL_SRGB8_ALPHA8 framebuffer does; named pixels and a sweep over
// the whole disc must agree within 2/255.
//
// Every check is also shown to catch the usual mistakes: each model lists deliberately wrong
// variants of its formula (a wrong half-vector, no 4 (N.wi)(N.wo) denominator, swapped tangent
// axes, Fresnel on the wrong angle, ...), and the rendered image must differ from each by more
// than the tolerance at the pixel where that mistake shows most, and at many pixels of the
// sweep; so a shader with that mistake would have failed the check.
//
// Two lights: a key light in front and to the right, which gives the highlight, and a rim light
// from behind on the left, whose half-vectors are far from N and whose microfacet angles are
// grazing, where Fresnel on the wrong angle and a missing denominator show.
//
// All seven spheres are drawn in one frame (one compile, one player run, about a second), each
// with its own material; every check reads only its own sphere's disc.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "diff/image.h"
#include "diff/png_io.h"
#include "player_test_util.h"
#include "shading/brdf_reference.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
namespace ref = shading::reference;
using ref::Rgb;
using testing::q;
using testing::TempDir;
using Srgb8 = std::array<int, 3>;

// Per channel, in 8-bit sRGB steps: the bound for a formula evaluated at a pixel.
constexpr int kTolerance = 2;

double srgb_decode(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

double srgb_encode(double linear) {
  const double l = std::clamp(linear, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

Srgb8 to_srgb8(const Rgb& linear) {
  Srgb8 out{};
  for (int c = 0; c < 3; ++c) out[c] = static_cast<int>(std::lround(255.0 * srgb_encode(linear[c])));
  return out;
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

std::string yaml(const glm::dvec3& v) {
  std::ostringstream o;
  o.precision(17);
  o << "[" << v.x << ", " << v.y << ", " << v.z << "]";
  return o.str();
}

std::string yaml(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

// ---- The camera, as the player builds it, and the analytic sphere ----

struct Camera {
  glm::dvec3 eye{0, 0, 9};
  double fov_degrees = 35;
  int width = 560;
  int height = 280;

  glm::dmat4 view_projection() const {
    return glm::perspective(glm::radians(fov_degrees), double(width) / double(height), 0.1, 100.0) *
           glm::lookAt(eye, glm::dvec3(0.0), glm::dvec3(0, 1, 0));
  }

  glm::dvec3 ray(int x, int y) const {
    const glm::dmat4 inv = glm::inverse(view_projection());
    const glm::dvec2 ndc(2.0 * (x + 0.5) / width - 1.0, 1.0 - 2.0 * (y + 0.5) / height);
    const glm::dvec4 a = inv * glm::dvec4(ndc, -1.0, 1.0);
    const glm::dvec4 b = inv * glm::dvec4(ndc, 1.0, 1.0);
    return glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
  }
};

// What the ray through a pixel sees of the unit sphere at `centre`, with the tangent frame
// the compiler generates for the sphere primitive: T along dP/du, the line of latitude (its
// sign does not matter to any model here, which all square h.T and h.B).
struct Hit {
  ref::Frame frame;
  glm::dvec3 wo;
};

std::optional<Hit> hit_sphere(const Camera& cam, const glm::dvec3& centre, int x, int y) {
  const glm::dvec3 d = cam.ray(x, y);
  const glm::dvec3 o = cam.eye - centre;
  const double b = glm::dot(o, d);
  const double disc = b * b - (glm::dot(o, o) - 1.0);
  if (disc < 0) return std::nullopt;
  const glm::dvec3 p = cam.eye + (-b - std::sqrt(disc)) * d;
  const glm::dvec3 n = glm::normalize(p - centre);
  const glm::dvec3 t = glm::normalize(glm::dvec3(n.z, 0.0, -n.x));
  return Hit{{n, t, glm::cross(n, t)}, glm::normalize(cam.eye - p)};
}

// ---- The scene ----

const std::array<ref::Light, 2> kLights = {{
    {glm::normalize(glm::dvec3(0.55, 0.45, 0.7)), {0.95, 0.9, 0.85}},   // key: front right, above
    {glm::normalize(glm::dvec3(-0.75, 0.2, -0.6)), {0.5, 0.55, 0.7}},   // rim: behind, left
}};
const Rgb kAmbientTop{0.12, 0.13, 0.16};
const Rgb kAmbientBottom{0.03, 0.025, 0.02};
Rgb ambient_average() { return (kAmbientTop + kAmbientBottom) * 0.5; }
Rgb hemisphere(const glm::dvec3& n) { return kAmbientBottom + (kAmbientTop - kAmbientBottom) * ((n.y + 1.0) * 0.5); }

// One sphere per check, in two rows of four, each with the material `materials[i]`.
glm::dvec3 centre_of(std::size_t i) { return {-3.9 + 2.6 * double(i % 4), i < 4 ? 1.3 : -1.3, 0.0}; }

std::string spheres_scene(const Camera& cam, const std::vector<std::string>& materials, const std::string& extra) {
  std::ostringstream s;
  s << "scene: {name: brdf, duration: 1, frame_rate: 10}\n"
    << "cameras:\n  front: {position: " << yaml(cam.eye) << ", look_at: [0, 0, 0], fov: " << cam.fov_degrees
    << ", near: 0.1, far: 100}\n"
    << "lights:\n";
  // The scene gives the direction the light travels; half the radiance as colour and an
  // intensity of 2, so both must reach Llight.
  for (std::size_t i = 0; i < kLights.size(); ++i) {
    s << "  light" << i << ": {type: directional, direction: " << yaml(-kLights[i].wi)
      << ", color: " << yaml(kLights[i].radiance * 0.5) << ", intensity: 2}\n";
  }
  s << "ambient: {top: " << yaml(kAmbientTop) << ", bottom: " << yaml(kAmbientBottom) << "}\n"
    << "models:\n  ball: {primitive: {type: sphere, radius: 1, segments: 256, rings: 128}}\n"
    << "materials:\n";
  for (std::size_t i = 0; i < materials.size(); ++i) s << "  m" << i << ": " << materials[i] << "\n";
  s << "entities:\n";
  for (std::size_t i = 0; i < materials.size(); ++i)
    s << "  ball" << i << ": {model: ball, material: m" << i << ", translate: " << yaml(centre_of(i)) << "}\n";
  s << extra;
  return s.str();
}

Srgb8 pixel(const diff::Image& img, int x, int y) {
  const std::size_t at = (static_cast<std::size_t>(y) * img.width + x) * img.channels;
  return {img.pixels[at], img.pixels[at + 1], img.pixels[at + 2]};
}

void render(const TempDir& tmp, const Camera& cam, const std::string& scene, diff::Image& out) {
  const fs::path src = tmp.write("scene.yaml", scene);
  const fs::path pack = tmp / "scene.pack";
  const auto compiled = testing::run_program(DIORAMA_COMPILE_EXE, q(src) + " -o " + q(pack) + " -q", tmp);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err << "\n" << scene;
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

// ---- The checks ----

using Shade = std::function<Rgb(const Hit&)>;

struct Mistake {
  const char* what;
  Shade shade;
};

struct Check {
  const char* model;
  std::string material;  // the scene's YAML for it
  Shade expected;
  // Pixels the sweep leaves out: where the formula has a step (the terminator, a toon band's
  // edge) and an interpolated normal a hair off the analytic one may land on either side.
  std::function<bool(const Hit&)> include;
  std::vector<Mistake> mistakes;
  int min_pixels = 4000;
};

struct Pixel {
  int x, y;
  Hit hit;
};

// Every pixel of the sphere at `centre` well inside its outline (N.wo > 0.3, away from the
// tessellated silhouette) that the check includes.
std::vector<Pixel> disc(const Camera& cam, const glm::dvec3& centre, const Check& check) {
  std::vector<Pixel> out;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto hit = hit_sphere(cam, centre, x, y);
      if (!hit || glm::dot(hit->frame.n, hit->wo) < 0.3 || !check.include(*hit)) continue;
      out.push_back({x, y, *hit});
    }
  }
  return out;
}

// One check against its sphere (the one at `centre`) of the rendered image.
void run_check(const diff::Image& img, const Camera& cam, const glm::dvec3& centre, const Check& check) {
  SCOPED_TRACE(check.model);
  const std::vector<Pixel> pixels = disc(cam, centre, check);
  ASSERT_GE(int(pixels.size()), check.min_pixels) << "too few pixels swept";

  // The sweep: every pixel within the tolerance, and no systematic offset.
  int failed = 0;
  int worst = 0;
  std::string worst_message;
  glm::dvec3 sum(0.0);
  std::vector<Srgb8> want(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Pixel& p = pixels[i];
    want[i] = to_srgb8(check.expected(p.hit));
    const Srgb8 got = pixel(img, p.x, p.y);
    for (int c = 0; c < 3; ++c) sum[c] += got[c] - want[i][c];
    const int d = max_delta(want[i], got);
    if (d > kTolerance) ++failed;
    if (d > worst) {
      worst = d;
      worst_message = "pixel (" + std::to_string(p.x) + ", " + std::to_string(p.y) + "), N " + str(p.hit.frame.n) +
                      ": expected " + str(want[i]) + ", got " + str(got);
    }
  }
  const glm::dvec3 mean = sum / double(pixels.size());
  EXPECT_EQ(failed, 0) << failed << " of " << pixels.size() << " pixels off by more than " << kTolerance
                       << "; worst by " << worst << " at " << worst_message << "; mean error " << str(mean);
  for (int c = 0; c < 3; ++c) EXPECT_LT(std::abs(mean[c]), 0.5) << "systematic offset in channel " << c;

  // The named pixels: the brightest one (the highlight) and, for each mistake, the pixel where
  // it shows most. There the render must match the formula and differ from the mistake.
  std::size_t brightest = 0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    if (want[i][0] + want[i][1] + want[i][2] > want[brightest][0] + want[brightest][1] + want[brightest][2])
      brightest = i;
  }
  const auto expect_pixel = [&](std::size_t i, const std::string& name) {
    const Srgb8 got = pixel(img, pixels[i].x, pixels[i].y);
    EXPECT_LE(max_delta(got, want[i]), kTolerance)
        << name << " at (" << pixels[i].x << ", " << pixels[i].y << "), N " << str(pixels[i].hit.frame.n)
        << ": expected " << str(want[i]) << ", got " << str(got);
  };
  expect_pixel(brightest, "the highlight");
  EXPECT_GT(want[brightest][0] + want[brightest][1] + want[brightest][2], 3 * 60) << "no highlight to check";

  for (const Mistake& m : check.mistakes) {
    std::size_t most = 0;
    int most_delta = -1;
    int caught = 0;  // pixels where the render tells the mistake from the formula
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const Srgb8 wrong = to_srgb8(m.shade(pixels[i].hit));
      const int d = max_delta(wrong, want[i]);
      if (d > most_delta) {
        most_delta = d;
        most = i;
      }
      if (max_delta(wrong, pixel(img, pixels[i].x, pixels[i].y)) > kTolerance) ++caught;
    }
    expect_pixel(most, std::string("where '") + m.what + "' shows most");
    EXPECT_GT(most_delta, 2 * kTolerance) << "'" << m.what << "' is not visible in this scene: the check cannot fail";
    EXPECT_GE(caught, 20) << "the render is within the tolerance of '" << m.what << "' almost everywhere";
  }
}

// The radiance of a BRDF model for both lights, with the model's ambient.
template <class Model>
Shade radiance_of(const Model& m, std::function<Rgb(const glm::dvec3&)> ambient) {
  return [m, ambient](const Hit& h) { return ref::radiance(m, h.frame, h.wo, ambient(h.frame.n), kLights); };
}

// The same sum with a mistaken BRDF in place of the model's: f(frame, wi, wo) -> pi f.
Shade with_brdf(std::function<Rgb(const ref::Frame&, const glm::dvec3&, const glm::dvec3&)> pi_f, Rgb rho_a,
                std::function<Rgb(const glm::dvec3&)> ambient) {
  return [=](const Hit& h) {
    Rgb L = rho_a * ambient(h.frame.n);
    for (const ref::Light& l : kLights) {
      const double c = glm::dot(h.frame.n, l.wi);
      if (c > 0.0) L += l.radiance * pi_f(h.frame, l.wi, h.wo) * c;
    }
    return L;
  };
}

// Away from either light's terminator.
bool off_terminators(const Hit& h) {
  for (const ref::Light& l : kLights) {
    if (std::abs(glm::dot(h.frame.n, l.wi)) < 0.02) return false;
  }
  return true;
}

std::string rgb(const Rgb& c) { return yaml(c); }

// ---- blinn_phong ----

Check blinn_phong_check() {
  const ref::BlinnPhong m{{0.45, 0.3, 0.2}, {0.4, 0.4, 0.45}, 24};
  const auto amb = [](const glm::dvec3&) { return ambient_average(); };
  const Rgb rho_a = m.diffuse;
  Check check{"blinn_phong",
              "{shading: blinn_phong, diffuse: " + rgb(m.diffuse) + ", specular: " + rgb(m.specular) +
                  ", shininess: " + yaml(m.shininess) + "}",
              radiance_of(m, amb), off_terminators, {}};
  check.mistakes = {
      {"the half-vector of wi and -wo",
       with_brdf([m](const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
         const glm::dvec3 h = glm::normalize(wi - wo);
         return m.diffuse + m.specular * std::pow(std::max(0.0, glm::dot(f.n, h)), m.shininess);
       }, rho_a, amb)},
      {"the seed Phong's mirror lobe R.wo",
       with_brdf([m](const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
         const glm::dvec3 r = glm::reflect(-wi, f.n);
         return m.diffuse + m.specular * std::pow(std::max(0.0, glm::dot(r, wo)), m.shininess);
       }, rho_a, amb)},
      {"the highlight not multiplied by N.wi",
       with_brdf([m](const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
         const glm::dvec3 h = glm::normalize(wi + wo);
         return m.diffuse + m.specular * std::pow(std::max(0.0, glm::dot(f.n, h)), m.shininess) / glm::dot(f.n, wi);
       }, rho_a, amb)},
      {"the hemisphere ambient instead of its average", radiance_of(m, hemisphere)},
  };
  return check;
}

// ---- cook_torrance ----

const char* distribution_name(ref::Distribution d) { return d == ref::Distribution::Ggx ? "ggx" : "beckmann"; }

// Cook-Torrance's pi f with one of its parts replaced: the tests' catalogue of mistakes.
struct CtParts {
  ref::CookTorrance m;
  bool denominator = true;   // 4 (N.wi)(N.wo)
  bool fresnel_on_n = false; // Schlick on N.wo instead of wo.h
  bool minus_half = false;   // h = normalize(wi - wo)
  bool pi = true;            // the catalogue's factor pi on the lobe
  bool alpha_is_roughness = false;
  Rgb operator()(const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) const {
    const double a = alpha_is_roughness ? m.roughness : ref::alpha(m);
    const glm::dvec3 h = glm::normalize(minus_half ? wi - wo : wi + wo);
    const double n_wi = glm::dot(f.n, wi);
    const double n_wo = glm::dot(f.n, wo);
    const double D = ref::distribution(m.distribution, a, glm::dot(f.n, h));
    const double G = ref::smith_g1(m.distribution, a, n_wi) * ref::smith_g1(m.distribution, a, n_wo);
    const Rgb F = ref::schlick(ref::fresnel_f0(m), fresnel_on_n ? n_wo : glm::dot(wo, h));
    const Rgb spec = F * (D * G / (denominator ? 4.0 * n_wi * n_wo : 1.0)) * (pi ? ref::kPi : 1.0);
    return m.diffuse + spec;
  }
};

Check cook_torrance_check(const ref::CookTorrance& m, const std::string& fresnel_yaml) {
  const Rgb rho_a = m.diffuse;
  std::ostringstream material;
  material << "{shading: cook_torrance, distribution: " << distribution_name(m.distribution)
           << ", diffuse: " << rgb(m.diffuse) << ", roughness: " << yaml(m.roughness) << fresnel_yaml << "}";
  Check check{distribution_name(m.distribution), material.str(), radiance_of(m, hemisphere), off_terminators, {}};
  ref::CookTorrance other = m;
  other.distribution = m.distribution == ref::Distribution::Ggx ? ref::Distribution::Beckmann : ref::Distribution::Ggx;
  CtParts no_denominator{m};
  no_denominator.denominator = false;
  CtParts fresnel_on_n{m};
  fresnel_on_n.fresnel_on_n = true;
  CtParts minus_half{m};
  minus_half.minus_half = true;
  CtParts no_pi{m};
  no_pi.pi = false;
  CtParts alpha_is_roughness{m};
  alpha_is_roughness.alpha_is_roughness = true;
  check.mistakes = {
      {"no 4 (N.wi)(N.wo) denominator", with_brdf(no_denominator, rho_a, hemisphere)},
      {"Fresnel on N.wo instead of wo.h", with_brdf(fresnel_on_n, rho_a, hemisphere)},
      {"the half-vector of wi and -wo", with_brdf(minus_half, rho_a, hemisphere)},
      {"the lobe without the catalogue's pi", with_brdf(no_pi, rho_a, hemisphere)},
      {"alpha = roughness rather than roughness^2", with_brdf(alpha_is_roughness, rho_a, hemisphere)},
      {"the other distribution", radiance_of(other, hemisphere)},
  };
  return check;
}

Check ggx_check() {
  // A coloured F0 (a gold-like metal over a dim diffuse), so a channel mix-up shows too.
  const ref::CookTorrance m{{0.06, 0.05, 0.04}, ref::Distribution::Ggx, 0.45, {0.9, 0.6, 0.25}, 0};
  return cook_torrance_check(m, ", f0: " + rgb(m.f0));
}

Check beckmann_check() {
  // A dielectric given by its index of refraction: F0 = 0.04, where Fresnel's rise at grazing
  // microfacet angles is largest.
  const ref::CookTorrance m{{0.3, 0.12, 0.08}, ref::Distribution::Beckmann, 0.4, Rgb(0.0), 1.5};
  return cook_torrance_check(m, ", ior: 1.5");
}

// ---- ward ----

Check ward_check() {
  const ref::Ward m{{0.3, 0.22, 0.15}, {0.35, 0.35, 0.4}, 0.18, 0.5};
  Check check{"ward",
              "{shading: ward, diffuse: " + rgb(m.diffuse) + ", specular: " + rgb(m.specular) +
                  ", roughness_x: " + yaml(m.roughness_x) + ", roughness_y: " + yaml(m.roughness_y) + "}",
              radiance_of(m, hemisphere), off_terminators, {}};
  ref::Ward swapped = m;
  std::swap(swapped.roughness_x, swapped.roughness_y);
  const auto lobe = [m](const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo, bool minus, bool sqrt_term) {
    const glm::dvec3 h = glm::normalize(minus ? wi - wo : wi + wo);
    const double hx = glm::dot(h, f.t) / m.roughness_x;
    const double hy = glm::dot(h, f.b) / m.roughness_y;
    const double hn = glm::dot(h, f.n);
    const double denom = 4.0 * m.roughness_x * m.roughness_y *
                         (sqrt_term ? std::sqrt(glm::dot(f.n, wi) * glm::dot(f.n, wo)) : 1.0);
    return m.diffuse + m.specular * (std::exp(-(hx * hx + hy * hy) / (hn * hn)) / denom);
  };
  check.mistakes = {
      {"tangent and bitangent swapped", radiance_of(swapped, hemisphere)},
      {"the half-vector of wi and -wo",
       with_brdf([lobe](const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
         return lobe(f, wi, wo, true, true);
       }, m.diffuse, hemisphere)},
      {"no sqrt((N.wi)(N.wo)) denominator",
       with_brdf([lobe](const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
         return lobe(f, wi, wo, false, false);
       }, m.diffuse, hemisphere)},
  };
  return check;
}

// ---- ashikhmin_shirley ----

Check ashikhmin_shirley_check() {
  const ref::AshikhminShirley m{{0.35, 0.25, 0.18}, {0.08, 0.08, 0.1}, 12, 120};
  Check check{"ashikhmin_shirley",
              "{shading: ashikhmin_shirley, diffuse: " + rgb(m.diffuse) + ", specular: " + rgb(m.specular) +
                  ", exponent_u: " + yaml(m.exponent_u) + ", exponent_v: " + yaml(m.exponent_v) + "}",
              radiance_of(m, hemisphere), off_terminators, {}};
  ref::AshikhminShirley swapped = m;
  std::swap(swapped.exponent_u, swapped.exponent_v);
  // pi f with the Fresnel term on N.wo, or the half-vector of wi and -wo.
  const auto variant = [m](bool fresnel_on_n, bool minus) {
    return [m, fresnel_on_n, minus](const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
      const glm::dvec3 h = glm::normalize(minus ? wi - wo : wi + wo);
      const double n_wi = glm::dot(f.n, wi);
      const double n_wo = glm::dot(f.n, wo);
      const double ht = glm::dot(h, f.t);
      const double hb = glm::dot(h, f.b);
      const double sin2 = ht * ht + hb * hb;
      const double e = sin2 > 0.0 ? (m.exponent_u * ht * ht + m.exponent_v * hb * hb) / sin2 : m.exponent_u;
      const double hk = std::abs(glm::dot(h, wi));
      const Rgb F = ref::schlick(m.specular, fresnel_on_n ? n_wo : hk);
      const Rgb spec = F * (std::sqrt((m.exponent_u + 1) * (m.exponent_v + 1)) / 8.0 *
                            std::pow(std::max(0.0, glm::dot(h, f.n)), e) / (hk * std::max(n_wi, n_wo)));
      const auto fifth = [](double x) { return x * x * x * x * x; };
      const Rgb diffuse = m.diffuse * (Rgb(1.0) - m.specular) * (28.0 / 23.0) * (1.0 - fifth(1.0 - 0.5 * n_wi)) *
                          (1.0 - fifth(1.0 - 0.5 * n_wo));
      return diffuse + spec;
    };
  };
  check.mistakes = {
      {"tangent and bitangent swapped", radiance_of(swapped, hemisphere)},
      {"Fresnel on N.wo instead of h.wi", with_brdf(variant(true, false), m.diffuse, hemisphere)},
      {"the half-vector of wi and -wo", with_brdf(variant(false, true), m.diffuse, hemisphere)},
      {"Lambert's rho_d for the coupled diffuse",
       with_brdf([m](const ref::Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
         const ref::AshikhminShirley specular_only{Rgb(0.0), m.specular, m.exponent_u, m.exponent_v};
         return m.diffuse + ref::kPi * ref::brdf(specular_only, f, wi, wo);
       }, m.diffuse, hemisphere)},
  };
  return check;
}

// ---- toon ----

Check toon_check() {
  const ref::Toon m{{0.55, 0.35, 0.25}, {0.3, 0.3, 0.3}, 30, 4, 0.5};
  const Shade expected = [m](const Hit& h) {
    return ref::toon_radiance(m, h.frame, h.wo, ambient_average(), kLights);
  };
  // Away from every step: the terminators, the band edges and the highlight's edge.
  const auto include = [m](const Hit& h) {
    for (const ref::Light& l : kLights) {
      const double t = glm::dot(h.frame.n, l.wi);
      if (std::abs(t) < 0.02) return false;
      const double scaled = t * m.bands;
      if (std::abs(scaled - std::round(scaled)) < 0.04) return false;
      const double spec = std::pow(std::max(0.0, glm::dot(h.frame.n, glm::normalize(l.wi + h.wo))), m.shininess);
      if (t > 0 && std::abs(spec - m.specular_threshold) < 0.06) return false;
    }
    return true;
  };
  const auto toon_with = [m](std::function<double(double)> tone, bool highlight) {
    return [m, tone, highlight](const Hit& h) {
      Rgb L = m.diffuse * ambient_average();
      for (const ref::Light& l : kLights) {
        const double t = std::max(0.0, glm::dot(h.frame.n, l.wi));
        L += l.radiance * m.diffuse * tone(t);
        const double spec = std::pow(std::max(0.0, glm::dot(h.frame.n, glm::normalize(l.wi + h.wo))), m.shininess);
        if (highlight && t > 0 && spec >= m.specular_threshold) L += l.radiance * m.specular;
      }
      return L;
    };
  };
  const double n = m.bands;
  Check check{"toon",
              "{shading: toon, diffuse: " + rgb(m.diffuse) + ", specular: " + rgb(m.specular) +
                  ", shininess: " + yaml(m.shininess) + ", bands: " + std::to_string(m.bands) +
                  ", specular_threshold: " + yaml(m.specular_threshold) + "}",
              expected, include, {}, 3000};
  check.mistakes = {
      {"floor instead of ceil (the lit tones one band down)",
       toon_with([n](double t) { return std::floor(t * n) / n; }, true)},
      {"bands - 1 steps (tone = round(t (bands - 1)) / (bands - 1))",
       toon_with([n](double t) { return std::round(t * (n - 1)) / (n - 1); }, true)},
      {"smooth Lambert instead of bands", toon_with([](double t) { return t; }, true)},
      {"no specular band", toon_with([n](double t) { return std::ceil(t * n) / n; }, false)},
      {"the hemisphere ambient instead of its average",
       [m](const Hit& h) { return ref::toon_radiance(m, h.frame, h.wo, hemisphere(h.frame.n), kLights); }},
  };
  return check;
}

// A ramp texture replaces the bands: the tone is the ramp at u = max(0, N.wi), decoded from
// sRGB, on the unlit side too (its first texel tints the shadow). Four texels, read with
// nearest filtering, so the tone is exactly one texel's colour away from the texel edges.
// The ramp's four texels, sRGB.
constexpr std::array<Srgb8, 4> kRamp{{{60, 50, 110}, {120, 95, 150}, {190, 150, 160}, {250, 235, 215}}};

Check toon_ramp_check() {
  const ref::Toon m{{0.8, 0.75, 0.7}, {0.25, 0.25, 0.25}, 30, 1, 0.5};
  const std::array<Srgb8, 4> texels = kRamp;
  const auto decoded = [](const Srgb8& c) {
    return Rgb(srgb_decode(c[0] / 255.0), srgb_decode(c[1] / 255.0), srgb_decode(c[2] / 255.0));
  };
  const auto texel_at = [texels](double u) {
    return texels[std::size_t(std::clamp(int(std::floor(u * 4.0)), 0, 3))];
  };
  const std::function<Rgb(double)> ramp = [=](double t) { return decoded(texel_at(t)); };
  const auto toon_ramp = [m](std::function<Rgb(double)> r) {
    return [m, r](const Hit& h) { return ref::toon_radiance(m, h.frame, h.wo, ambient_average(), kLights, r); };
  };
  const auto include = [m](const Hit& h) {
    for (const ref::Light& l : kLights) {
      const double t = glm::dot(h.frame.n, l.wi);
      if (std::abs(t) < 0.02) return false;
      if (std::abs(t * 4.0 - std::round(t * 4.0)) < 0.04) return false;
      const double spec = std::pow(std::max(0.0, glm::dot(h.frame.n, glm::normalize(l.wi + h.wo))), m.shininess);
      if (t > 0 && std::abs(spec - m.specular_threshold) < 0.06) return false;
    }
    return true;
  };
  Check check{"toon with a ramp",
              "{shading: toon, diffuse: " + rgb(m.diffuse) + ", specular: " + rgb(m.specular) +
                  ", shininess: " + yaml(m.shininess) + ", ramp: ramp, specular_threshold: " +
                  yaml(m.specular_threshold) + "}",
              toon_ramp(ramp), include, {}, 3000};
  check.mistakes = {
      {"the ramp read from its far end (1 - t)", toon_ramp([=](double t) { return ramp(1.0 - t); })},
      {"the ramp read at (N.wi + 1) / 2", toon_ramp([=](double t) { return ramp(0.5 * (t + 1.0)); })},
      {"the ramp not decoded from sRGB", toon_ramp([=](double t) {
         const Srgb8 c = texel_at(t);
         return Rgb(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
       })},
      {"the bands instead of the ramp", [m](const Hit& h) {
         ref::Toon banded = m;
         banded.bands = 4;
         return ref::toon_radiance(banded, h.frame, h.wo, ambient_average(), kLights);
       }},
  };
  return check;
}

TEST(BrdfRender, EveryAnalyticModelMatchesItsFormula) {
  const std::vector<Check> checks = {blinn_phong_check(), ggx_check(),          beckmann_check(), ward_check(),
                                     ashikhmin_shirley_check(), toon_check(), toon_ramp_check()};
  TempDir tmp;
  diff::Image ramp{4, 1, 3, {}};
  for (const Srgb8& c : kRamp)
    for (int k = 0; k < 3; ++k) ramp.pixels.push_back(static_cast<std::uint8_t>(c[k]));
  const auto written = diff::write_png(tmp / "ramp.png", ramp);
  ASSERT_TRUE(written.ok()) << diff::format_error(written.error());

  const Camera cam;
  std::vector<std::string> materials;
  for (const Check& c : checks) materials.push_back(c.material);
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(
      tmp, cam, spheres_scene(cam, materials, "textures:\n  ramp: {file: ramp.png, filter: nearest, wrap: clamp}\n"),
      img));
  for (std::size_t i = 0; i < checks.size(); ++i) run_check(img, cam, centre_of(i), checks[i]);
}

}  // namespace
}  // namespace diorama
