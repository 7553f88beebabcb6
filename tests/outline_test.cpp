// Toon outlines (docs/rendering.md, "Outlines"), rendered by the real compiler and player on
// llvmpipe: the inverted hull's ring must be its width in pixels at any distance and any
// resolution, an outline must change nothing away from its part, and the screen-space edge
// pass must draw both the silhouette and an inner crease of a box in its colour.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "diff/image.h"
#include "diff/png_io.h"
#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::q;
using testing::TempDir;
using Rgb8 = std::array<int, 3>;

// A bright sky, a bright unlit sphere or box, and the outline in a colour neither has.
constexpr const char* kSky = "[0.9, 0.9, 0.9]";
constexpr const char* kBody = "[0.8, 0.8, 0.8]";

struct Shot {
  double distance = 6.0;  // camera on +z looking at the origin
  int width = 128;
  int height = 96;
  std::string extra_args;  // e.g. " --msaa 4"
};

std::string scene(const Shot& shot, const std::string& models, const std::string& materials,
                  const std::string& entities) {
  std::ostringstream s;
  s << "scene: {name: outline, duration: 1, frame_rate: 10}\n"
    << "cameras:\n  front: {position: [0, 0, " << shot.distance << "], look_at: [0, 0, 0], fov: 35, near: 0.1, far: 100}\n"
    << "lights:\n  sun: {type: directional, direction: [-0.3, -0.5, -1], intensity: 1}\n"
    << "ambient: {top: [1, 1, 1], bottom: [1, 1, 1]}\n"
    << "sky: {color: " << kSky << "}\n"
    << "models:\n" << models << "materials:\n" << materials << "entities:\n" << entities;
  return s.str();
}

void render(const TempDir& tmp, const Shot& shot, const std::string& text, diff::Image& out) {
  const fs::path src = tmp.write("scene.yaml", text);
  const fs::path pack = tmp / "scene.pack";
  const auto compiled = testing::run_program(DIORAMA_COMPILE_EXE, q(src) + " -o " + q(pack) + " -q", tmp);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err << "\n" << text;
  const fs::path png = tmp / "frame.png";
  const auto played = testing::run_player(q(pack) + " --size " + std::to_string(shot.width) + "x" +
                                              std::to_string(shot.height) + shot.extra_args + " -o " + q(png),
                                          tmp);
  ASSERT_EQ(played.exit_code, 0) << played.err;
  auto img = diff::read_png(png);
  ASSERT_TRUE(img.ok()) << diff::format_error(img.error());
  ASSERT_EQ(img->width, shot.width);
  ASSERT_EQ(img->height, shot.height);
  ASSERT_GE(img->channels, 3);
  out = std::move(*img);
}

Rgb8 pixel(const diff::Image& img, int x, int y) {
  const std::size_t at = (static_cast<std::size_t>(y) * img.width + x) * img.channels;
  return {img.pixels[at], img.pixels[at + 1], img.pixels[at + 2]};
}

bool dark(const Rgb8& c) { return c[0] < 100 && c[1] < 100 && c[2] < 100; }
bool red(const Rgb8& c) { return c[0] > 180 && c[1] < 60 && c[2] < 60; }

// The dark pixels of row y on the left and the right of the image's centre column: the
// outline ring crossed by the row through the sphere's centre, one run each side.
std::array<int, 2> ring_thickness(const diff::Image& img, int y) {
  std::array<int, 2> runs{0, 0};
  for (int x = 0; x < img.width; ++x) {
    if (dark(pixel(img, x, y))) ++runs[x < img.width / 2 ? 0 : 1];
  }
  return runs;
}

const std::string kBall = "  ball: {primitive: {type: sphere, radius: 1, segments: 128, rings: 64}}\n";

std::string outline_material(const char* shading, double width, const char* mode) {
  std::ostringstream s;
  s << "  body: {shading: " << shading << ", diffuse: " << kBody << ", outline: {mode: " << mode
    << ", width: " << width << ", color: [0, 0, 0]}}\n";
  return s.str();
}

std::string hull_material(const char* shading, double width) { return outline_material(shading, width, "hull"); }

// The ring's thickness along the centre row is the width in pixels, whether the sphere is near
// (about half the image) or far (a small disc), at 128 and 256 pixels wide.
TEST(Outline, HullRingIsItsWidthInPixelsAtAnyDistanceAndResolution) {
  TempDir tmp;
  for (const double distance : {4.0, 14.0}) {
    for (const int width : {128, 256}) {
      const Shot shot{distance, width, width * 3 / 4, ""};
      diff::Image img;
      ASSERT_NO_FATAL_FAILURE(
          render(tmp, shot, scene(shot, kBall, hull_material("unlit", 3), "  ball: {model: ball, material: body}\n"), img));
      for (const int y : {shot.height / 2 - 1, shot.height / 2}) {
        const auto runs = ring_thickness(img, y);
        for (const int r : runs) {
          EXPECT_NEAR(r, 3, 1) << "distance " << distance << ", " << width << " wide, row " << y;
        }
      }
    }
  }
}

// The screen-space line is its width too, at the same distances and sizes: inside the
// silhouette where the hull's ring is outside it.
TEST(Outline, ScreenLineIsItsWidthInPixelsAtAnyDistanceAndResolution) {
  TempDir tmp;
  for (const double distance : {4.0, 14.0}) {
    for (const int width : {128, 256}) {
      const Shot shot{distance, width, width * 3 / 4, ""};
      diff::Image img;
      ASSERT_NO_FATAL_FAILURE(render(tmp, shot,
                                     scene(shot, kBall, outline_material("unlit", 3, "screen"),
                                           "  ball: {model: ball, material: body}\n"),
                                     img));
      for (const int r : ring_thickness(img, shot.height / 2)) {
        EXPECT_NEAR(r, 3, 1) << "distance " << distance << ", " << width << " wide";
      }
    }
  }
}

// The posed path (one draw per part, matrices in uniforms) pushes the hull out the same way:
// a blended part is never instanced, and at opacity 1 over the sky it looks opaque.
TEST(Outline, HullRingOnThePosedPath) {
  TempDir tmp;
  const Shot shot{4.0, 128, 96, ""};
  const std::string material = std::string("  body: {shading: unlit, diffuse: ") + kBody +
                               ", alpha_mode: blend, opacity: 1, outline: {mode: hull, width: 3, color: [0, 0, 0]}}\n";
  diff::Image img;
  ASSERT_NO_FATAL_FAILURE(render(tmp, shot, scene(shot, kBall, material, "  ball: {model: ball, material: body}\n"), img));
  for (const int r : ring_thickness(img, shot.height / 2)) EXPECT_NEAR(r, 3, 1);
}

// An outline, of either kind, changes only the pixels near its own part: a second sphere
// without one, and the sky away from the outlined one, are exactly as with no outline at all
// (the screen pass draws every part into its target, but lines only on outlined ones).
TEST(Outline, AnOutlineChangesNothingAwayFromItsPart) {
  TempDir tmp;
  const Shot shot{8.0, 128, 96, ""};
  const std::string models = kBall;
  const std::string entities =
      "  left: {model: ball, material: body, translate: [-1.6, 0, 0]}\n"
      "  right: {model: ball, material: plain, translate: [1.6, 0, 0]}\n";
  const std::string plain = std::string("  plain: {shading: unlit, diffuse: ") + kBody + "}\n";
  diff::Image without, with;
  const std::string body = std::string("  body: {shading: unlit, diffuse: ") + kBody + "}\n";
  ASSERT_NO_FATAL_FAILURE(render(tmp, shot, scene(shot, models, body + plain, entities), without));
  for (const char* mode : {"hull", "screen"}) {
    ASSERT_NO_FATAL_FAILURE(
        render(tmp, shot, scene(shot, models, outline_material("unlit", 4, mode) + plain, entities), with));
    int changed_right = 0, changed_left = 0;
    for (int y = 0; y < shot.height; ++y) {
      for (int x = 0; x < shot.width; ++x) {
        if (pixel(without, x, y) == pixel(with, x, y)) continue;
        ++(x < shot.width / 2 ? changed_left : changed_right);
      }
    }
    EXPECT_EQ(changed_right, 0) << mode << ": pixels of the sphere without an outline changed";
    EXPECT_GT(changed_left, 0) << mode << ": the outline drew nothing";
  }
}

// Toon bands and a hull outline together: the outline ring is there and the body keeps its
// bands (more than one tone inside the disc).
TEST(Outline, ToonWithHullOutline) {
  TempDir tmp;
  const Shot shot{5.0, 128, 96, ""};
  diff::Image img;
  // Dark enough that ambient plus the light does not saturate every band to white.
  const std::string material =
      "  body: {shading: toon, diffuse: [0.3, 0.3, 0.3], bands: 3, outline: {mode: hull, width: 3, color: [0, 0, 0]}}\n";
  ASSERT_NO_FATAL_FAILURE(render(tmp, shot, scene(shot, kBall, material, "  ball: {model: ball, material: body}\n"), img));
  const int y = shot.height / 2;
  const auto runs = ring_thickness(img, y);
  for (const int r : runs) EXPECT_NEAR(r, 3, 1);
  std::vector<Rgb8> tones;
  for (int x = 0; x < img.width; ++x) {
    const Rgb8 c = pixel(img, x, y);
    if (dark(c) || c == pixel(img, 0, y)) continue;  // the ring, the sky
    if (std::find(tones.begin(), tones.end(), c) == tones.end()) tones.push_back(c);
  }
  EXPECT_GE(tones.size(), 2u) << "the toon bands are gone under the outline";
  EXPECT_LE(tones.size(), 4u) << "more tones than toon's bands on the row: not flat bands";
}

// The screen-space pass draws at the silhouette and at the inner crease of a box turned to show
// three faces, in its own colour; the faces' middles stay the box's colour.
TEST(Outline, ScreenEdgesAtSilhouetteAndCrease) {
  for (const char* msaa : {"", " --msaa 4"}) {
    TempDir tmp;
    const Shot shot{5.0, 160, 120, msaa};
    const std::string models = "  box: {primitive: {type: cube, size: 1.6}}\n";
    const std::string material = std::string("  body: {shading: unlit, diffuse: ") + kBody +
                                 ", outline: {mode: screen, width: 2, color: [1, 0, 0]}}\n";
    diff::Image img;
    ASSERT_NO_FATAL_FAILURE(render(tmp, shot, scene(shot, models, material,
                                                    "  box: {model: box, material: body, rotate: [30, 45, 0]}\n"),
                                   img));
    // The centre row from the left: sky, then the silhouette's line, then the left face.
    const int y = shot.height / 2 + 8;
    int first_red = -1;
    for (int x = 0; x < shot.width / 2 && first_red < 0; ++x) {
      if (red(pixel(img, x, y))) first_red = x;
    }
    ASSERT_GE(first_red, 0) << "no silhouette line on row " << y << msaa;
    EXPECT_FALSE(red(pixel(img, first_red - 2, y))) << "the line spills into the sky" << msaa;
    // The crease between the two side faces is the vertical line through the image's centre
    // (the box turned 45 degrees about y): a red pixel within a few pixels of it on the row.
    int crease = 0;
    for (int x = shot.width / 2 - 4; x <= shot.width / 2 + 4; ++x) crease += red(pixel(img, x, y)) ? 1 : 0;
    EXPECT_GE(crease, 1) << "no line at the crease" << msaa;
    EXPECT_LE(crease, 4) << "the crease line is wider than twice its width" << msaa;
    // Between the silhouette and the crease, the face itself.
    const int mid = (first_red + shot.width / 2) / 2;
    EXPECT_FALSE(red(pixel(img, mid, y))) << "the face's middle is drawn as a line" << msaa;
  }
}

}  // namespace
}  // namespace diorama
