// The pbr model (glTF metallic-roughness) through the real compiler and player:
// - a metal and a dielectric sphere under one directional light and a uniform environment,
//   against glTF's BRDF evaluated on the CPU here (GGX D, height-correlated Smith V, Schlick F
//   with F0 = mix(0.04, base, metallic), diffuse (1 - F)(1 - metallic) base, in the catalogue's
//   units: pi f), plus the image-based terms (1 - m) base E + Lenv (F0 A + B); named pixels
//   and the whole disc within 2/255, and each usual mistake shown visible;
// - glTF files' own materials: alpha mask and blend (a generated file), the Khronos
//   TextureTransformTest and BoxTextured samples.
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

#include "compiler/image/ibl.h"
#include "diff/image.h"
#include "diff/png_io.h"
#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::q;
using testing::TempDir;
using Rgb = glm::dvec3;
using Srgb8 = std::array<int, 3>;

constexpr int kTolerance = 2;  // 8-bit sRGB steps, the issue's bound
constexpr double kPi = 3.14159265358979323846;

double srgb_decode(double e) { return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4); }
double srgb_encode(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}
Srgb8 to_srgb8(const Rgb& l) {
  return {int(std::lround(255 * srgb_encode(l.x))), int(std::lround(255 * srgb_encode(l.y))),
          int(std::lround(255 * srgb_encode(l.z)))};
}
int max_delta(const Srgb8& a, const Srgb8& b) {
  return std::max({std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2])});
}
std::string str(const Srgb8& s) {
  return "(" + std::to_string(s[0]) + ", " + std::to_string(s[1]) + ", " + std::to_string(s[2]) + ")";
}
std::string yaml(const Rgb& v) {
  std::ostringstream o;
  o.precision(17);
  o << "[" << v.x << ", " << v.y << ", " << v.z << "]";
  return o.str();
}
Srgb8 pixel(const diff::Image& img, int x, int y) {
  const std::size_t at = (static_cast<std::size_t>(y) * img.width + x) * img.channels;
  return {img.pixels[at], img.pixels[at + 1], img.pixels[at + 2]};
}

// Compiles `scene` (already written as tmp/scene.yaml's text) and plays its first frame.
void render(const TempDir& tmp, const std::string& scene, int width, int height, diff::Image& out) {
  const fs::path src = tmp.write("scene.yaml", scene);
  const fs::path pack = tmp / "scene.pack";
  const auto compiled = testing::run_program(DIORAMA_COMPILE_EXE, q(src) + " -o " + q(pack) + " -q", tmp);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err << "\n" << scene;
  const fs::path png = tmp / "frame.png";
  const auto played = testing::run_player(
      q(pack) + " --size " + std::to_string(width) + "x" + std::to_string(height) + " -o " + q(png), tmp);
  ASSERT_EQ(played.exit_code, 0) << played.err;
  auto img = diff::read_png(png);
  ASSERT_TRUE(img.ok()) << diff::format_error(img.error());
  ASSERT_EQ(img->width, width);
  ASSERT_EQ(img->height, height);
  ASSERT_GE(img->channels, 3);
  out = std::move(*img);
}

void write_solid_png(const fs::path& path, int w, int h, std::array<std::uint8_t, 4> rgba) {
  diff::Image img;
  img.width = w;
  img.height = h;
  img.channels = 4;
  for (int i = 0; i < w * h; ++i) img.pixels.insert(img.pixels.end(), rgba.begin(), rgba.end());
  ASSERT_TRUE(diff::write_png(path, img).ok());
}

// ---- The spheres ----

struct Material {
  Rgb base;
  double metallic;
  double roughness;
};

struct Options {  // the usual mistakes, each one switch
  bool f0_unmixed = false;        // F0 = 0.04 for metals too
  bool diffuse_on_metal = false;  // no (1 - metallic) on the diffuse
  bool no_pi = false;             // the lobe without the catalogue's pi
  bool alpha_is_roughness = false;
  bool fresnel_on_n = false;      // Schlick on N.wo instead of wo.h
  bool separable_v = false;       // Smith G1 G1 / (4 N.wi N.wo), not height-correlated
  bool no_ibl_specular = false;
};

const glm::dvec3 kLightWi = glm::normalize(glm::dvec3(0.5, 0.55, 0.65));
const Rgb kLight{0.9, 0.85, 0.8};
constexpr std::uint8_t kEnvByte = 96;  // the uniform environment, sRGB

Rgb environment() {
  const double l = srgb_decode(kEnvByte / 255.0);
  return {l, l, l};
}

Rgb schlick(const Rgb& f0, double c) {
  const double m = 1.0 - std::clamp(c, 0.0, 1.0);
  return f0 + (Rgb(1.0) - f0) * std::pow(m, 5.0);
}

Rgb shade(const Material& m, const glm::dvec3& n, const glm::dvec3& wo, const Options& o = {}) {
  const double r = std::clamp(m.roughness, 0.02, 1.0);
  const double a = o.alpha_is_roughness ? r : r * r;
  const double a2 = a * a;
  const Rgb f0 = o.f0_unmixed ? Rgb(0.04) : glm::mix(Rgb(0.04), m.base, m.metallic);
  const Rgb diffuse = o.diffuse_on_metal ? m.base : (1.0 - m.metallic) * m.base;
  const double n_wo = glm::dot(n, wo);
  Rgb L(0.0);
  const double n_wi = glm::dot(n, kLightWi);
  if (n_wi > 0.0) {
    const glm::dvec3 h = glm::normalize(kLightWi + wo);
    const double n_h = std::max(glm::dot(n, h), 0.0);
    const double k = n_h * n_h * (a2 - 1.0) + 1.0;
    const double D = a2 / (kPi * k * k);
    double V;
    if (o.separable_v) {
      const auto g1 = [a2](double c) { return 2.0 * c / (c + std::sqrt(a2 + (1.0 - a2) * c * c)); };
      V = g1(n_wi) * g1(n_wo) / (4.0 * n_wi * n_wo);
    } else {
      V = 0.5 / (n_wi * std::sqrt(n_wo * n_wo * (1.0 - a2) + a2) + n_wo * std::sqrt(n_wi * n_wi * (1.0 - a2) + a2));
    }
    const Rgb F = schlick(f0, o.fresnel_on_n ? n_wo : glm::dot(wo, h));
    L += kLight * ((Rgb(1.0) - F) * diffuse + F * (D * V * (o.no_pi ? 1.0 : kPi))) * n_wi;
  }
  const auto ab = env_brdf_approx(static_cast<float>(n_wo), static_cast<float>(r));
  L += diffuse * environment();
  if (!o.no_ibl_specular) L += environment() * (f0 * double(ab[0]) + Rgb(ab[1]));
  return L;
}

struct Camera {
  glm::dvec3 eye{0, 0, 7};
  double fov = 35;
  int width = 320;
  int height = 160;
  glm::dvec3 ray(int x, int y) const {
    const glm::dmat4 vp = glm::perspective(glm::radians(fov), double(width) / height, 0.1, 100.0) *
                          glm::lookAt(eye, glm::dvec3(0.0), glm::dvec3(0, 1, 0));
    const glm::dmat4 inv = glm::inverse(vp);
    const glm::dvec2 ndc(2.0 * (x + 0.5) / width - 1.0, 1.0 - 2.0 * (y + 0.5) / height);
    const glm::dvec4 a = inv * glm::dvec4(ndc, -1.0, 1.0);
    const glm::dvec4 b = inv * glm::dvec4(ndc, 1.0, 1.0);
    return glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
  }
};

struct Hit {
  int x, y;
  glm::dvec3 n, wo;
};

// Pixels of the unit sphere at `centre` well inside its outline and off the terminator.
std::vector<Hit> disc(const Camera& cam, const glm::dvec3& centre) {
  std::vector<Hit> out;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const glm::dvec3 d = cam.ray(x, y);
      const glm::dvec3 o = cam.eye - centre;
      const double b = glm::dot(o, d);
      const double disc = b * b - (glm::dot(o, o) - 1.0);
      if (disc < 0) continue;
      const glm::dvec3 p = cam.eye + (-b - std::sqrt(disc)) * d;
      const glm::dvec3 n = glm::normalize(p - centre);
      const glm::dvec3 wo = glm::normalize(cam.eye - p);
      if (glm::dot(n, wo) < 0.3 || std::abs(glm::dot(n, kLightWi)) < 0.02) continue;
      out.push_back({x, y, n, wo});
    }
  }
  return out;
}

void check_sphere(const diff::Image& img, const Camera& cam, const glm::dvec3& centre, const Material& m,
                  const std::vector<std::pair<const char*, Options>>& mistakes) {
  const std::vector<Hit> hits = disc(cam, centre);
  ASSERT_GT(hits.size(), 2000u);
  int failed = 0, worst = 0;
  std::string worst_at;
  std::size_t brightest = 0;
  std::vector<Srgb8> want(hits.size());
  for (std::size_t i = 0; i < hits.size(); ++i) {
    want[i] = to_srgb8(shade(m, hits[i].n, hits[i].wo));
    const Srgb8 got = pixel(img, hits[i].x, hits[i].y);
    const int d = max_delta(got, want[i]);
    if (d > kTolerance) ++failed;
    if (d > worst) {
      worst = d;
      worst_at = "(" + std::to_string(hits[i].x) + ", " + std::to_string(hits[i].y) + "): expected " + str(want[i]) +
                 ", got " + str(got);
    }
    if (want[i][0] + want[i][1] + want[i][2] > want[brightest][0] + want[brightest][1] + want[brightest][2])
      brightest = i;
  }
  EXPECT_EQ(failed, 0) << failed << " of " << hits.size() << " pixels off; worst by " << worst << " at " << worst_at;
  // The named pixels: the highlight, the disc's centre (facing the eye) and, per mistake, where it shows most.
  const auto named = [&](std::size_t i, const std::string& what) {
    const Srgb8 got = pixel(img, hits[i].x, hits[i].y);
    EXPECT_LE(max_delta(got, want[i]), kTolerance) << what << " at (" << hits[i].x << ", " << hits[i].y
                                                   << "): expected " << str(want[i]) << ", got " << str(got);
  };
  named(brightest, "the highlight");
  std::size_t front = 0;
  for (std::size_t i = 0; i < hits.size(); ++i)
    if (glm::dot(hits[i].n, hits[i].wo) > glm::dot(hits[front].n, hits[front].wo)) front = i;
  named(front, "facing the eye");
  for (const auto& [what, options] : mistakes) {
    std::size_t most = 0;
    int most_delta = -1, caught = 0;
    for (std::size_t i = 0; i < hits.size(); ++i) {
      const Srgb8 wrong = to_srgb8(shade(m, hits[i].n, hits[i].wo, options));
      const int d = max_delta(wrong, want[i]);
      if (d > most_delta) {
        most_delta = d;
        most = i;
      }
      if (max_delta(wrong, pixel(img, hits[i].x, hits[i].y)) > kTolerance) ++caught;
    }
    named(most, std::string("where '") + what + "' shows most");
    EXPECT_GT(most_delta, 2 * kTolerance) << "'" << what << "' is not visible here: the check cannot fail";
    EXPECT_GE(caught, 20) << "the render is within the tolerance of '" << what << "' almost everywhere";
  }
}

TEST(PbrRender, MetalAndDielectricSpheresMatchTheCpuReference) {
  TempDir tmp;
  const Camera cam;
  const Material metal{{0.95, 0.64, 0.3}, 1.0, 0.45};
  const Material dielectric{{0.55, 0.12, 0.1}, 0.0, 0.35};
  const glm::dvec3 left{-1.3, 0, 0}, right{1.3, 0, 0};
  for (const char* face : {"px", "nx", "py", "ny", "pz", "nz"})
    write_solid_png(tmp / (std::string(face) + ".png"), 8, 8, {kEnvByte, kEnvByte, kEnvByte, 255});
  // The ambient hemisphere is the environment too, so irradiance() agrees whichever it reads.
  const std::string env = yaml(environment());
  std::ostringstream s;
  s << "scene: {name: pbr, duration: 1, frame_rate: 10}\n"
    << "cameras:\n  front: {position: [0, 0, 7], look_at: [0, 0, 0], fov: 35, near: 0.1, far: 100}\n"
    << "lights:\n  key: {type: directional, direction: " << yaml(-kLightWi) << ", color: " << yaml(kLight * 0.5)
    << ", intensity: 2}\n"
    << "ambient: {top: " << env << ", bottom: " << env << "}\n"
    << "sky: {environment: {faces: {px: px.png, nx: nx.png, py: py.png, ny: ny.png, pz: pz.png, nz: nz.png}}}\n"
    << "models:\n  ball: {primitive: {type: sphere, radius: 1, segments: 192, rings: 96}}\n"
    << "materials:\n"
    << "  metal: {shading: pbr, diffuse: " << yaml(metal.base) << ", metallic: 1, roughness: 0.45}\n"
    << "  dielectric: {shading: pbr, diffuse: " << yaml(dielectric.base) << ", metallic: 0, roughness: 0.35}\n"
    << "entities:\n  a: {model: ball, material: metal, translate: " << yaml(left) << "}\n"
    << "  b: {model: ball, material: dielectric, translate: " << yaml(right) << "}\n";
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp, s.str(), cam.width, cam.height, img));
  Options f0, diffuse, pi, alpha, fresnel, ibl;
  f0.f0_unmixed = true;
  diffuse.diffuse_on_metal = true;
  pi.no_pi = true;
  alpha.alpha_is_roughness = true;
  fresnel.fresnel_on_n = true;
  ibl.no_ibl_specular = true;
  {
    SCOPED_TRACE("metal");
    check_sphere(img, cam, left, metal,
                 {{"F0 = 0.04 on a metal", f0}, {"diffuse on a metal", diffuse}, {"no pi on the lobe", pi},
                  {"alpha = roughness", alpha}, {"no specular image-based light", ibl}});
  }
  {
    SCOPED_TRACE("dielectric");
    check_sphere(img, cam, right, dielectric,
                 {{"no pi on the lobe", pi}, {"alpha = roughness", alpha}, {"Fresnel on N.wo", fresnel},
                  {"no specular image-based light", ibl}});
  }
}

// ---- glTF files' own materials ----

// The frame, kept in the build folder for a person to look at (tests/pbr_<name>.png).
void keep_for_eyes(const diff::Image& img, const std::string& name) {
  EXPECT_TRUE(diff::write_png(fs::path(DIORAMA_BINARY_DIR) / "tests" / ("pbr_" + name + ".png"), img).ok());
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

template <class T>
void append(std::vector<std::uint8_t>& b, const std::vector<T>& v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
  b.insert(b.end(), p, p + v.size() * sizeof(T));
}

// Two unit quads facing +z, at x = -0.6 (MASK, cutoff 0.5) and x = +0.6 (BLEND), each with a
// texture whose left half is transparent (alpha 0) and right half red (mask) or green at alpha
// 0.5 (blend). KHR_materials_unlit, so the expected colours need no lighting model.
std::string quads_gltf(const fs::path& dir, const std::string& materials);
std::string alpha_gltf(const fs::path& dir) {
  return quads_gltf(dir, R"(
   {"alphaMode": "MASK", "alphaCutoff": 0.5, "extensions": {"KHR_materials_unlit": {}},
    "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1], "baseColorTexture": {"index": 0}}},
   {"alphaMode": "BLEND", "extensions": {"KHR_materials_unlit": {}},
    "pbrMetallicRoughness": {"baseColorFactor": [0, 1, 0, 0.5], "baseColorTexture": {"index": 0}}})");
}

// The same two quads, pbr with a black base colour, rough, and emissive through half.png: the
// left one (1, 0.5, 0) times the texture, the right one the factor alone.
std::string emissive_gltf(const fs::path& dir) {
  return quads_gltf(dir, R"(
   {"emissiveFactor": [1, 0.5, 0], "emissiveTexture": {"index": 0},
    "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0, "roughnessFactor": 1}},
   {"emissiveFactor": [1, 0.5, 0],
    "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0, "roughnessFactor": 1}})");
}

std::string quads_gltf(const fs::path& dir, const std::string& materials) {
  diff::Image tex;
  tex.width = 4;
  tex.height = 1;
  tex.channels = 4;
  tex.pixels = {0, 0, 0, 0, 0, 0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255};
  EXPECT_TRUE(diff::write_png(dir / "half.png", tex).ok());
  std::vector<float> pos = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
  std::vector<float> uv = {0, 1, 1, 1, 1, 0, 0, 0};
  std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 3};
  std::vector<std::uint8_t> buf;
  append(buf, pos);
  append(buf, uv);
  append(buf, idx);
  return R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_materials_unlit"],
 "buffers": [{"byteLength": )" + std::to_string(buf.size()) + R"(, "uri": "data:application/octet-stream;base64,)" +
         base64(buf) + R"("}],
 "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                 {"buffer": 0, "byteOffset": 80, "byteLength": 24}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, -0.5, 0], "max": [0.5, 0.5, 0]},
               {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
               {"bufferView": 2, "componentType": 5125, "count": 6, "type": "SCALAR"}],
 "images": [{"uri": "half.png"}], "samplers": [{"magFilter": 9728, "minFilter": 9728}],
 "textures": [{"source": 0, "sampler": 0}],
 "materials": [)" + materials + R"(],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]},
            {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 1}]}],
 "nodes": [{"mesh": 0, "translation": [-0.6, 0, 0]}, {"mesh": 1, "translation": [0.6, 0, 0]}],
 "scenes": [{"nodes": [0, 1]}], "scene": 0})";
}

std::string flat_scene(const std::string& model_file, const std::string& camera, const std::string& sky) {
  return "scene: {name: gltf, duration: 1, frame_rate: 10}\n"
         "cameras:\n  front: {" + camera + ", near: 0.1, far: 100}\n"
         "lights:\n  key: {type: directional, direction: [0, 0, -1], color: [1, 1, 1], intensity: 1}\n"
         "ambient: {top: [0.2, 0.2, 0.2], bottom: [0.2, 0.2, 0.2]}\n"
         "sky: " + sky + "\n"
         "models:\n  m: {file: " + model_file + "}\n"
         "entities:\n  e: {model: m}\n";
}

TEST(PbrGltf, AlphaMaskAndBlendShowTheBackgroundWhereAlphaIsZero) {
  TempDir tmp;
  tmp.write("alpha.gltf", alpha_gltf(tmp.path()));
  // The sky blue, (0, 0, 1) linear: 255 in sRGB.
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp,
                                 flat_scene("alpha.gltf", "position: [0, 0, 2.4], look_at: [0, 0, 0], fov: 40",
                                            "{color: [0, 0, 1]}"),
                                 200, 100, img));
  keep_for_eyes(img, "alpha");
  // Project a quad's texel centre: the camera's frustum at z = 0 spans 2 * 2.4 tan(20 deg) high.
  const double half_h = 2.4 * std::tan(glm::radians(20.0));
  const auto at = [&](double x, double y) {
    const int px = int(std::floor((x / (half_h * 4.0) + 0.5) * 200));  // aspect 2
    const int py = int(std::floor((0.5 - y / (half_h * 2.0)) * 100));
    return pixel(img, px, py);
  };
  // Mask quad (centre x = -0.6): its left half (u < 0.5) is cut away, its right half red.
  EXPECT_LE(max_delta(at(-0.6 - 0.3, 0.0), {0, 0, 255}), kTolerance) << str(at(-0.9, 0.0));
  EXPECT_LE(max_delta(at(-0.6 + 0.3, 0.0), {255, 0, 0}), kTolerance) << str(at(-0.3, 0.0));
  // Blend quad: alpha 0 shows the sky; alpha 0.5 green over blue, blended in linear light
  // (the framebuffer is sRGB): (0, 0.5, 0.5) linear.
  EXPECT_LE(max_delta(at(0.6 - 0.3, 0.0), {0, 0, 255}), kTolerance) << str(at(0.3, 0.0));
  const Srgb8 half = to_srgb8({0.0, 0.5, 0.5});
  EXPECT_LE(max_delta(at(0.6 + 0.3, 0.0), half), kTolerance) << str(at(0.9, 0.0));
}

TEST(PbrGltf, EmissiveTextureTimesFactorIsAdded) {
  TempDir tmp;
  tmp.write("emissive.gltf", emissive_gltf(tmp.path()));
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp,
                                 flat_scene("emissive.gltf", "position: [0, 0, 2.4], look_at: [0, 0, 0], fov: 40",
                                            "{color: [0, 0, 0]}"),
                                 200, 100, img));
  keep_for_eyes(img, "emissive");
  const double half_h = 2.4 * std::tan(glm::radians(20.0));
  const auto at = [&](double x) { return pixel(img, int(std::floor((x / (half_h * 4.0) + 0.5) * 200)), 50); };
  // Besides the emission, the one light's dielectric highlight at roughness 1 facing the eye:
  // pi D V F = pi (1/pi) (0.5 / 2) 0.04 = 0.01; no diffuse (black base), no environment.
  const Rgb gloss(0.01);
  EXPECT_LE(max_delta(at(-0.9), to_srgb8(gloss)), kTolerance) << str(at(-0.9));
  EXPECT_LE(max_delta(at(-0.3), to_srgb8(gloss + Rgb(1, 0.5, 0))), kTolerance) << str(at(-0.3));
  EXPECT_LE(max_delta(at(0.3), to_srgb8(gloss + Rgb(1, 0.5, 0))), kTolerance) << str(at(0.3));
}

// The Khronos TextureTransformTest's three arrow quads (Rotation, Scale, All: rotation, scale,
// and offset with rotation and scale). Each pixel of a quad is classified dark or bright and
// compared with Arrow.png read at the uv KHR_texture_transform gives (glTF's T * R * S,
// R = [cos sin; -sin cos]); the same with the rotation's sign flipped (the usual mistake) must
// agree clearly less. The marker quads in front of each arrow quad are left out.
struct ArrowQuad {
  const char* name;
  glm::dvec2 centre;
  glm::dvec2 offset, scale;
  double rotation;
  std::vector<glm::dvec3> markers;  // (x, y, half size) in the quad's space
};

std::array<double, 6> gltf_transform(const ArrowQuad& a, double sign) {
  const double c = std::cos(a.rotation), s = sign * std::sin(a.rotation);
  return {c * a.scale.x, s * a.scale.y, a.offset.x, -s * a.scale.x, c * a.scale.y, a.offset.y};
}

TEST(PbrGltf, TextureTransformTestArrowsFollowTheTransform) {
  DIORAMA_NEED_SHARED_ASSETS("gltf/textureTransform");
  TempDir tmp;
  const fs::path dir = testing::shared_assets() / "gltf/textureTransform";
  for (const auto& f : fs::directory_iterator(dir)) fs::copy_file(f.path(), tmp / f.path().filename());
  auto arrow = diff::read_png(dir / "Arrow.png");
  ASSERT_TRUE(arrow.ok());
  const int w = 480, h = 360;
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp,
                                 flat_scene("TextureTransformTest.gltf",
                                            "position: [0, 0, 3.2], look_at: [0, 0, 0], fov: 45", "{color: [0, 0, 0]}"),
                                 w, h, img));
  keep_for_eyes(img, "texture_transform");
  const std::vector<ArrowQuad> quads = {
      {"Rotation", {-1.1, -0.55}, {0, 0}, {1, 1}, 0.39269908169872415,
       {{-0.079, -0.516, 0.075}, {0.278, -0.278, 0.075}, {0.516, 0.079, 0.075}}},
      {"Scale", {0, -0.55}, {0, 0}, {1.5, 1.5}, 0.0, {{0.0185, -0.0185, 0.05}, {0.278, -0.278, 0.075}}},
      {"All", {1.1, -0.55}, {-0.2, -0.1}, {1.5, 1.5}, 0.3, {{-0.07, -0.25, 0.05}}},
  };
  const Camera cam{{0, 0, 3.2}, 45, w, h};
  for (const ArrowQuad& a : quads) {
    SCOPED_TRACE(a.name);
    int total = 0, agree = 0, agree_mirrored = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const glm::dvec3 d = cam.ray(x, y);
        const glm::dvec3 p = cam.eye + (-cam.eye.z / d.z) * d;
        const glm::dvec2 l = glm::dvec2(p) - a.centre;
        if (std::abs(l.x) > 0.45 || std::abs(l.y) > 0.45) continue;
        bool hidden = false;
        for (const glm::dvec3& m : a.markers)
          hidden = hidden || (std::abs(l.x - m.x) < m.z + 0.03 && std::abs(l.y - m.y) < m.z + 0.03);
        if (hidden) continue;
        const double u = l.x + 0.5, v = 0.5 - l.y;  // the quad's TEXCOORD_0
        const auto dark_at = [&](double sign) {
          const auto t = gltf_transform(a, sign);
          const double tu = std::clamp(t[0] * u + t[1] * v + t[2], 0.0, 1.0);
          const double tv = std::clamp(t[3] * u + t[4] * v + t[5], 0.0, 1.0);
          const int ix = std::min(arrow->width - 1, int(tu * arrow->width));
          const int iy = std::min(arrow->height - 1, int(tv * arrow->height));
          return arrow->pixels[(std::size_t(iy) * arrow->width + ix) * arrow->channels + 1] < 128;
        };
        const bool dark = pixel(img, x, y)[1] < 128;
        ++total;
        agree += dark == dark_at(1.0);
        agree_mirrored += dark == dark_at(-1.0);
      }
    }
    ASSERT_GT(total, 2000);
    EXPECT_GT(agree, total * 95 / 100) << agree << " of " << total;
    if (a.rotation != 0.0) {
      EXPECT_LT(agree_mirrored, agree - total * 3 / 100) << agree_mirrored << " and " << agree << " of " << total;
    }
  }
}

}  // namespace
}  // namespace diorama
