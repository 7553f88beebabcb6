// Shadow maps and spot lights, through the real compiler and player (llvmpipe, 64x64): a box
// floats over a plane, seen from straight above, lit by a tilted directional light (or a spot
// light), so its shadow falls beside it where the camera sees the plane.
//
// Each check compares named pixels with the same scene drawn another way, never with numbers
// written here: a pixel in the shadow equals the scene with the light off (ambient only), a
// pixel outside it equals the scene without shadow maps; opting out of receiving or casting
// gives the scene without shadow maps; the spot light equals a point light inside its inner
// cone, nothing outside its outer cone, and lies between at the edge. Acne: a plane alone
// under a shadowed light is nowhere darker than without the shadow map (less 1/255).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "diff/image.h"
#include "diff/png_io.h"
#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::q;
using testing::TempDir;
using Srgb8 = std::array<int, 3>;

constexpr int kSize = 64;
constexpr double kHalfView = 8.0 * 0.36397023426620234;  // camera 8 m above, fov 40: tan(20 deg)

// The camera looks straight down at the plane y = 0 with -z up the image, so pixel (x, y)
// sees the plane at world x = ndc_x * kHalfView, z = -ndc_y * kHalfView.
struct Pixel {
  int x, y;
};
Pixel at(double wx, double wz) {
  return {static_cast<int>(std::floor((wx / kHalfView + 1.0) * 0.5 * kSize)),
          static_cast<int>(std::floor((wz / kHalfView + 1.0) * 0.5 * kSize))};
}

struct Options {
  std::string light = "{type: directional, direction: [1, -1, 0], intensity: 1, shadow: true}";
  bool box = true;
  std::string plane_entity_extra;  // e.g. ", receive_shadows: false"
  std::string box_entity_extra;
  std::string plane_material_extra;
};

std::string scene(const Options& o) {
  std::string s =
      "scene: {name: shadows, duration: 1, frame_rate: 10}\n"
      "cameras:\n  top: {position: [0, 8, 0], look_at: [0, 0, 0], up: [0, 0, -1], fov: 40, near: 0.5, far: 50}\n"
      "ambient: {top: [0.2, 0.2, 0.2], bottom: [0.2, 0.2, 0.2]}\n"
      "lights:\n  key: " + o.light + "\n"
      "models:\n  ground: {primitive: {type: plane, size: 8}}\n  box: {primitive: {type: cube, size: 1}}\n"
      "materials:\n  grey: {shading: phong, diffuse: [0.6, 0.6, 0.6], specular: [0, 0, 0]" + o.plane_material_extra + "}\n"
      "  red: {shading: lambert, diffuse: [0.8, 0.2, 0.2]}\n"
      "entities:\n  ground: {model: ground, material: grey" + o.plane_entity_extra + "}\n";
  if (o.box) s += "  box: {model: box, material: red, translate: [0, 1, 0]" + o.box_entity_extra + "}\n";
  return s;
}

testing::CliRun compile(const TempDir& tmp, const std::string& text) {
  const fs::path src = tmp.write("scene.yaml", text);
  return testing::run_program(DIORAMA_COMPILE_EXE, q(src) + " -o " + q(tmp / "scene.pack") + " -q", tmp);
}

void render(const std::string& text, diff::Image& out) {
  TempDir tmp;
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

Srgb8 pixel(const diff::Image& img, Pixel p) {
  const std::size_t i = (static_cast<std::size_t>(p.y) * img.width + p.x) * img.channels;
  return {img.pixels[i], img.pixels[i + 1], img.pixels[i + 2]};
}

int distance(const Srgb8& a, const Srgb8& b) {
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a[c] - b[c]));
  return d;
}

std::string str(const Srgb8& s) {
  return "(" + std::to_string(s[0]) + ", " + std::to_string(s[1]) + ", " + std::to_string(s[2]) + ")";
}

// The light 45 degrees from straight down towards +x: the box (y 0.5..1.5) shadows x 0..2 of
// the plane, |z| < 0.5; seen from above it hides x < 0.62 itself.
const Pixel kInShadow = at(1.3, 0.0);
const Pixel kLitBeside = at(1.3, 1.6);
const Pixel kLitOtherSide = at(-1.6, 0.0);

struct Three {
  diff::Image shadowed, unshadowed, dark;
};

void render_three(Options o, Three& t, const std::string& shadowed_light, const std::string& plain_light,
                  const std::string& dark_light) {
  o.light = shadowed_light;
  ASSERT_NO_FATAL_FAILURE(render(scene(o), t.shadowed));
  o.light = plain_light;
  ASSERT_NO_FATAL_FAILURE(render(scene(o), t.unshadowed));
  o.light = dark_light;
  ASSERT_NO_FATAL_FAILURE(render(scene(o), t.dark));
}

const std::string kSun = "{type: directional, direction: [1, -1, 0], intensity: 1, shadow: true}";
const std::string kSunNoShadow = "{type: directional, direction: [1, -1, 0], intensity: 1}";
const std::string kSunOff = "{type: directional, direction: [1, -1, 0], intensity: 0}";

TEST(Shadows, DirectionalShadowLeavesOnlyAmbientAndTouchesNothingElse) {
  Three t;
  ASSERT_NO_FATAL_FAILURE(render_three({}, t, kSun, kSunNoShadow, kSunOff));
  const Srgb8 in = pixel(t.shadowed, kInShadow);
  EXPECT_LE(distance(in, pixel(t.dark, kInShadow)), 1)
      << "in the shadow " << str(in) << ", ambient only " << str(pixel(t.dark, kInShadow));
  EXPECT_GT(distance(pixel(t.unshadowed, kInShadow), pixel(t.dark, kInShadow)), 20) << "the light must matter there";
  for (Pixel p : {kLitBeside, kLitOtherSide}) {
    EXPECT_LE(distance(pixel(t.shadowed, p), pixel(t.unshadowed, p)), 1)
        << "pixel (" << p.x << ", " << p.y << ") outside the shadow: " << str(pixel(t.shadowed, p)) << " against "
        << str(pixel(t.unshadowed, p));
  }
}

TEST(Shadows, SpotShadowLeavesOnlyAmbient) {
  // A spot light up and to the left of the box, pointing at the shadowed spot: its shadow
  // falls where the sun's did.
  const std::string spot = "{type: spot, position: [-3, 4.3, 0], direction: [1, -1, 0], cone: {inner: 40, outer: 50}";
  Three t;
  ASSERT_NO_FATAL_FAILURE(render_three({}, t, spot + ", shadow: {resolution: 512}}", spot + "}",
                                       spot + ", intensity: 0}"));
  const Srgb8 in = pixel(t.shadowed, kInShadow);
  EXPECT_LE(distance(in, pixel(t.dark, kInShadow)), 1) << "in the shadow " << str(in);
  EXPECT_GT(distance(pixel(t.unshadowed, kInShadow), pixel(t.dark, kInShadow)), 20);
  EXPECT_LE(distance(pixel(t.shadowed, kLitBeside), pixel(t.unshadowed, kLitBeside)), 1);
}

TEST(Shadows, ReceiveShadowsFalseLeavesTheSurfaceLit) {
  for (const char* which : {"entity", "material"}) {
    Options o;
    (std::string(which) == "entity" ? o.plane_entity_extra : o.plane_material_extra) = ", receive_shadows: false";
    diff::Image shadowed, plain;
    o.light = kSun;
    ASSERT_NO_FATAL_FAILURE(render(scene(o), shadowed));
    o.light = kSunNoShadow;
    ASSERT_NO_FATAL_FAILURE(render(scene(o), plain));
    EXPECT_LE(distance(pixel(shadowed, kInShadow), pixel(plain, kInShadow)), 1)
        << which << ": " << str(pixel(shadowed, kInShadow)) << " against " << str(pixel(plain, kInShadow));
  }
}

TEST(Shadows, CastShadowsFalseCastsNothing) {
  Options o;
  o.box_entity_extra = ", cast_shadows: false";
  diff::Image shadowed, plain;
  o.light = kSun;
  ASSERT_NO_FATAL_FAILURE(render(scene(o), shadowed));
  o.light = kSunNoShadow;
  ASSERT_NO_FATAL_FAILURE(render(scene(o), plain));
  EXPECT_LE(distance(pixel(shadowed, kInShadow), pixel(plain, kInShadow)), 1)
      << str(pixel(shadowed, kInShadow)) << " against " << str(pixel(plain, kInShadow));
}

TEST(Shadows, SpotConeIsFullInsideNoneOutsideAndBetweenAtTheEdge) {
  // Straight down from 4 m: the plane at radius r is atan(r / 4) off the axis.
  Options o;
  o.box = false;
  const std::string where = "position: [0, 4, 0], direction: [0, -1, 0]";
  diff::Image spot, point, dark;
  o.light = "{type: spot, " + where + ", cone: {inner: 20, outer: 30}}";
  ASSERT_NO_FATAL_FAILURE(render(scene(o), spot));
  o.light = "{type: point, position: [0, 4, 0]}";
  ASSERT_NO_FATAL_FAILURE(render(scene(o), point));
  o.light = "{type: point, position: [0, 4, 0], intensity: 0}";
  ASSERT_NO_FATAL_FAILURE(render(scene(o), dark));
  const auto radius = [](double degrees) { return 4.0 * std::tan(degrees * 3.14159265358979 / 180.0); };
  const Pixel inside = at(radius(15), 0.0), outside = at(0.0, radius(35)), edge = at(-radius(25), 0.0);
  EXPECT_LE(distance(pixel(spot, inside), pixel(point, inside)), 1) << str(pixel(spot, inside));
  EXPECT_LE(distance(pixel(spot, outside), pixel(dark, outside)), 1) << str(pixel(spot, outside));
  const int e = pixel(spot, edge)[0], lo = pixel(dark, edge)[0], hi = pixel(point, edge)[0];
  EXPECT_GT(e, lo + 5) << "edge " << e << " between " << lo << " and " << hi;
  EXPECT_LT(e, hi - 5) << "edge " << e << " between " << lo << " and " << hi;
}

TEST(Shadows, NoAcneOnAPlaneFacingTheLightAtDefaultSettings) {
  for (const std::string direction : {"[0, -1, 0]", "[1, -1, 0]", "[2, -1, 1]"}) {
    Options o;
    o.box = false;
    diff::Image shadowed, plain;
    o.light = "{type: directional, direction: " + direction + ", shadow: true}";
    ASSERT_NO_FATAL_FAILURE(render(scene(o), shadowed));
    o.light = "{type: directional, direction: " + direction + "}";
    ASSERT_NO_FATAL_FAILURE(render(scene(o), plain));
    int darker = 0;
    for (int y = 0; y < kSize; ++y) {
      for (int x = 0; x < kSize; ++x) {
        const Srgb8 a = pixel(shadowed, {x, y}), b = pixel(plain, {x, y});
        for (int c = 0; c < 3; ++c) darker += a[c] < b[c] - 1 ? 1 : 0;
      }
    }
    EXPECT_EQ(darker, 0) << "light along " << direction << ": " << darker << " channels darker than without the map";
  }
  // A spot light's perspective map, at an angle.
  Options o;
  o.box = false;
  diff::Image shadowed, plain;
  const std::string spot = "{type: spot, position: [-2, 3, 0], direction: [1, -1, 0], cone: {inner: 45, outer: 60}";
  o.light = spot + ", shadow: true}";
  ASSERT_NO_FATAL_FAILURE(render(scene(o), shadowed));
  o.light = spot + "}";
  ASSERT_NO_FATAL_FAILURE(render(scene(o), plain));
  int darker = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const Srgb8 a = pixel(shadowed, {x, y}), b = pixel(plain, {x, y});
      for (int c = 0; c < 3; ++c) darker += a[c] < b[c] - 1 ? 1 : 0;
    }
  }
  EXPECT_EQ(darker, 0) << "spot light: " << darker << " channels darker than without the map";
}

TEST(Shadows, TheCompilerRefusesShadowsAndConesWhereTheyDoNotApply) {
  struct Case {
    std::string light, says;
  };
  for (const Case& c : {Case{"{type: point, position: [0, 2, 0], shadow: true}", "only allowed when 'type' is 'directional' or 'spot'"},
                        Case{"{type: directional, cone: {inner: 10, outer: 20}}", "only allowed when 'type' is 'spot'"},
                        Case{"{type: spot, cone: {inner: 40, outer: 30}}", "must not be more than outer"},
                        Case{"{type: directional, shadow: {resolution: 32}}", "must be from 64 to 8192"}}) {
    TempDir tmp;
    Options o;
    o.light = c.light;
    const auto r = compile(tmp, scene(o));
    EXPECT_NE(r.exit_code, 0) << c.light;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.light << "\n" << r.err;
    EXPECT_FALSE(fs::exists(tmp / "scene.pack")) << c.light;
  }
}

TEST(Shadows, ThePlayerRefusesMoreShadowMapsThanItHas) {
  TempDir tmp;
  Options o;
  std::string text = scene(o);
  std::string lights;
  for (int i = 0; i < 5; ++i) lights += "  extra" + std::to_string(i) + ": {type: directional, intensity: 0.1, shadow: true}\n";
  text.replace(text.find("models:"), 0, lights);
  const auto compiled = compile(tmp, text);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err;
  const auto played = testing::run_player(q(tmp / "scene.pack") + " --size 16x16 -o " + q(tmp / "f.png"), tmp);
  EXPECT_NE(played.exit_code, 0);
  EXPECT_NE(played.err.find("shadow maps"), std::string::npos) << played.err;
  EXPECT_FALSE(fs::exists(tmp / "f.png"));
}

}  // namespace
}  // namespace diorama
