// Texture-coordinate generation (compiler/scene/texgen.h): each mode's matrix against the mapping
// docs/rendering.md states, written out here independently of the compiler's frames.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "compiler/scene/texgen.h"

namespace diorama {
namespace {

constexpr double kPi = std::numbers::pi;

TexGenDesc desc(pack::TexGen mode, int axis = 1) {
  TexGenDesc d;
  d.mode = mode;
  d.axis = axis;
  return d;
}

glm::dvec2 uv(const TexGenDesc& d, const glm::dvec3& p) { return texgen_uv(texgen_matrix(d), d.mode, p); }

#define EXPECT_UV(got, u, v)            \
  do {                                  \
    const glm::dvec2 g_ = (got);        \
    EXPECT_NEAR(g_.x, (u), 1e-6) << #got; \
    EXPECT_NEAR(g_.y, (v), 1e-6) << #got; \
  } while (0)

// Planar from +z: x to the right, y up the image (v = 0 at the top), a unit square centred
// on the centre showing the image once.
TEST(TexGen, PlanarAlongZIsUprightAndCentred) {
  const TexGenDesc d = desc(pack::TexGen::Planar, 2);
  EXPECT_UV(uv(d, {0, 0, 0}), 0.5, 0.5);
  EXPECT_UV(uv(d, {0.5, 0.5, 3}), 1.0, 0.0);   // top right, whatever the depth
  EXPECT_UV(uv(d, {-0.5, -0.5, -1}), 0.0, 1.0);  // bottom left
}

// Seen from +y with -z up the screen (as the plane primitive lays out its uvs), and from +x
// with -z to the right (as the cube primitive's +x face).
TEST(TexGen, PlanarAlongYAndXMatchThePrimitives) {
  EXPECT_UV(uv(desc(pack::TexGen::Planar, 1), {0.5, 7, -0.5}), 1.0, 0.0);
  EXPECT_UV(uv(desc(pack::TexGen::Planar, 1), {-0.25, 0, 0.5}), 0.25, 1.0);
  EXPECT_UV(uv(desc(pack::TexGen::Planar, 0), {2, 0.5, -0.5}), 1.0, 0.0);
}

TEST(TexGen, PlanarFollowsTheCentre) {
  TexGenDesc d = desc(pack::TexGen::Planar, 2);
  d.center = {10, -2, 0};
  EXPECT_UV(uv(d, {10, -2, 0}), 0.5, 0.5);
  EXPECT_UV(uv(d, {10.5, -1.5, 0}), 1.0, 0.0);
}

// Around y: u = atan2(x, z) / 2pi + 0.5, so the front (+z) is the image's middle and u grows
// to the right seen from outside; v = 0.5 - height, so a unit-height cylinder shows it once.
TEST(TexGen, CylindricalAroundY) {
  const TexGenDesc d = desc(pack::TexGen::Cylindrical, 1);
  EXPECT_UV(uv(d, {0, 0, 2}), 0.5, 0.5);
  EXPECT_UV(uv(d, {1, 0.5, 0}), 0.75, 0.0);
  EXPECT_UV(uv(d, {-1, -0.5, 0}), 0.25, 1.0);
  for (double a : {0.1, 1.0, 2.5, -2.0}) {
    const glm::dvec3 p{std::sin(a), 0.3, std::cos(a)};
    EXPECT_UV(uv(d, p), std::atan2(p.x, p.z) / (2 * kPi) + 0.5, 0.2);
  }
}

// Around x, the frame (z, x, y): the angle runs from +y (u = 0.5) towards +z.
TEST(TexGen, CylindricalAroundXIsTheSameMappingTurned) {
  const TexGenDesc d = desc(pack::TexGen::Cylindrical, 0);
  EXPECT_UV(uv(d, {0, 0, 1}), 0.75, 0.5);
  EXPECT_UV(uv(d, {0.25, 1, 0}), 0.5, 0.25);
}

// The pole is the top of the image: v = polar angle / pi, u as cylindrical.
TEST(TexGen, SphericalHasTheNorthPoleAtTheTop) {
  TexGenDesc d = desc(pack::TexGen::Spherical, 1);
  d.center = {0, 1, 0};
  EXPECT_NEAR(uv(d, {0, 3, 0}).y, 0.0, 1e-6);
  EXPECT_NEAR(uv(d, {0, -3, 0}).y, 1.0, 1e-6);
  for (const glm::dvec3 p : {glm::dvec3(0.3, 1.4, 0.8), glm::dvec3(-0.6, 0.2, -0.1)}) {
    const glm::dvec3 r = p - glm::dvec3(0, 1, 0);
    EXPECT_UV(uv(d, p), std::atan2(r.x, r.z) / (2 * kPi) + 0.5, std::acos(r.y / glm::length(r)) / kPi);
  }
}

// A projector at +z looking at the origin: the look-at point is the image's centre, a point
// at the top of the field of view (fov/2 above the axis) is v = 0, and the image scales with
// distance (a perspective projection, not a planar one).
TEST(TexGen, ProjectorIsAPerspectiveProjection) {
  TexGenDesc d = desc(pack::TexGen::Projector);
  d.position = {0, 0, 4};
  d.look_at = {0, 0, 0};
  d.fov_degrees = 90;
  EXPECT_UV(uv(d, {0, 0, 0}), 0.5, 0.5);
  EXPECT_UV(uv(d, {0, 4, 0}), 0.5, 0.0);   // 45 degrees up at distance 4
  EXPECT_UV(uv(d, {2, -2, 2}), 1.0, 1.0);  // 45 degrees right and down at distance 2
  d.aspect = 2;
  EXPECT_UV(uv(d, {4, 0, 0}), 0.75, 0.5);  // twice as wide: 45 degrees is a quarter across
  // Behind the projector nothing is projected.
  EXPECT_UV(uv(d, {0, 0, 5}), -1.0, -1.0);
}

// Each face seen from outside is upright and not mirrored (as the cube primitive's faces),
// and the weights favour the axis the normal is closest to.
TEST(TexGen, TriplanarFacesAreUprightFromOutside) {
  const TexGenDesc d = desc(pack::TexGen::Triplanar);
  const auto m = texgen_matrix(d);
  // +x face: right is -z.
  auto t = triplanar_uv(m, {0.5, 0.5, -0.5}, {1, 0, 0});
  EXPECT_UV(t.uv[0], 1.0, 0.0);
  EXPECT_NEAR(t.weight[0], 1.0, 1e-12);
  // -x face: right is +z.
  t = triplanar_uv(m, {-0.5, 0.5, 0.5}, {-1, 0, 0});
  EXPECT_UV(t.uv[0], 1.0, 0.0);
  // +y face: right +x, up -z; -y face: up +z.
  EXPECT_UV(triplanar_uv(m, {0.5, 0.5, -0.5}, {0, 1, 0}).uv[1], 1.0, 0.0);
  EXPECT_UV(triplanar_uv(m, {0.5, -0.5, 0.5}, {0, -1, 0}).uv[1], 1.0, 0.0);
  // +z face: right +x; -z face: right -x.
  EXPECT_UV(triplanar_uv(m, {0.5, 0.5, 0.5}, {0, 0, 1}).uv[2], 1.0, 0.0);
  EXPECT_UV(triplanar_uv(m, {-0.5, 0.5, -0.5}, {0, 0, -1}).uv[2], 1.0, 0.0);
  // Weights |n|^4, normalised.
  const glm::dvec3 n = glm::normalize(glm::dvec3(1, 2, 0));
  t = triplanar_uv(m, {0, 0, 0}, n);
  EXPECT_NEAR(t.weight[0], 1.0 / 17.0, 1e-9);
  EXPECT_NEAR(t.weight[1], 16.0 / 17.0, 1e-9);
  EXPECT_NEAR(t.weight[2], 0.0, 1e-12);
}

// Scale and offset go into the uv transforms, applied before the material's own `uv:`.
TEST(TexGen, ScaleAndOffsetComeBeforeTheMaterialsUvTransform) {
  TexGenDesc d = desc(pack::TexGen::Cylindrical);
  d.scale = {4, 2};
  d.offset = {0.25, 0.5};
  // The material's own: u' = v, v' = u + 1 (a quarter turn and a shift).
  const std::array<float, 6> own = {0, 1, 0, 1, 0, 1};
  const auto t = fold_texgen_scale(d, own);
  const double u = 0.3, v = 0.7;
  const double su = 4 * u + 0.25, sv = 2 * v + 0.5;  // texgen's scale and offset first
  EXPECT_NEAR(t[0] * u + t[1] * v + t[2], sv, 1e-6);
  EXPECT_NEAR(t[3] * u + t[4] * v + t[5], su + 1, 1e-6);
  EXPECT_EQ(fold_texgen_scale(desc(pack::TexGen::None), own), own);
}

}  // namespace
}  // namespace diorama
