// Posing: the scene clock, entity transforms, each animator against hand-computed values, their
// order, parent chains, cameras, and a compiled scene checked for the geometry it describes.
// Expected rotations are built with glm::rotate, independently of the code under test.
#include "player/pose.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <initializer_list>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "pack/expression.h"
#include "pack/pack_reader.h"
#include "player/camera.h"
#include "player/entity_motion.h"
#include "tests/test_util.h"

namespace diorama::play {
namespace {

using pack::AnimatorKind;
using pack::AnimatorRecord;
using pack::Channel;
using pack::EntityRecord;
using pack::KeyframeRecord;
using pack::kNone;
using pack::PathMode;
using pack::RotationMode;

constexpr double kPi = std::numbers::pi;
const glm::vec3 kX(1, 0, 0), kY(0, 1, 0), kZ(0, 0, 1);

// ---------------------------------------------------------------------------------------------
// Reference maths and comparisons

glm::mat4 rot(float degrees, const glm::vec3& axis) {
  return glm::rotate(glm::mat4(1.0f), glm::radians(degrees), axis);
}

// R = Rz * Ry * Rx, composed from separate axis rotations.
glm::mat4 euler_matrix(float x, float y, float z) { return rot(z, kZ) * rot(y, kY) * rot(x, kX); }

glm::quat euler_quat(float x, float y, float z) {
  return glm::normalize(glm::quat_cast(glm::mat3(euler_matrix(x, y, z))));
}

glm::vec3 point(const glm::mat4& m, const glm::vec3& p) { return glm::vec3(m * glm::vec4(p, 1.0f)); }

::testing::AssertionResult near(const glm::vec3& actual, const glm::vec3& expected, float tolerance = 1e-5f) {
  if (glm::all(glm::lessThanEqual(glm::abs(actual - expected), glm::vec3(tolerance)))) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "(" << actual.x << ", " << actual.y << ", " << actual.z << ") is not within " << tolerance
         << " of (" << expected.x << ", " << expected.y << ", " << expected.z << ")";
}

::testing::AssertionResult near(const glm::mat4& actual, const glm::mat4& expected, float tolerance = 1e-5f) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      if (std::abs(actual[c][r] - expected[c][r]) > tolerance) {
        return ::testing::AssertionFailure()
               << "element [" << c << "][" << r << "] is " << actual[c][r] << ", expected " << expected[c][r];
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// Rotations compared as what they do (q and -q are the same rotation).
::testing::AssertionResult same_rotation(const glm::quat& actual, const glm::mat4& expected,
                                         float tolerance = 1e-5f) {
  return near(glm::mat4_cast(actual), expected, tolerance);
}

// ---------------------------------------------------------------------------------------------
// Building packs in memory

EntityRecord entity(glm::vec3 translate = glm::vec3(0.0f), glm::vec3 euler = glm::vec3(0.0f),
                    glm::vec3 scale = glm::vec3(1.0f), std::uint32_t parent = kNone) {
  EntityRecord e{};
  e.parent = parent;
  e.material = kNone;
  e.rotation_mode = static_cast<std::uint32_t>(RotationMode::EulerXYZ);
  e.translate = {translate.x, translate.y, translate.z};
  e.euler_degrees = {euler.x, euler.y, euler.z};
  const glm::quat q = euler_quat(euler.x, euler.y, euler.z);
  e.rotation = {q.x, q.y, q.z, q.w};
  e.scale = {scale.x, scale.y, scale.z};
  return e;
}

EntityRecord quaternion_entity(const glm::quat& q) {
  EntityRecord e = entity();
  e.rotation_mode = static_cast<std::uint32_t>(RotationMode::Quaternion);
  e.rotation = {q.x, q.y, q.z, q.w};
  e.euler_degrees = {11, 22, 33};  // not authoritative: must be ignored
  return e;
}

AnimatorRecord oscillate(Channel channel, std::uint32_t component, float amplitude, float frequency,
                         float phase, float offset) {
  AnimatorRecord a{};
  a.kind = static_cast<std::uint32_t>(AnimatorKind::Oscillate);
  a.channel = static_cast<std::uint32_t>(channel);
  a.component = component;
  a.amplitude = amplitude;
  a.frequency = frequency;
  a.phase_radians = phase;
  a.offset = offset;
  a.track_first = {kNone, kNone, kNone};
  return a;
}

// An oscillator pinned to `value`: amplitude 0.
AnimatorRecord set(Channel channel, std::uint32_t component, float value) {
  return oscillate(channel, component, 0.0f, 1.0f, 0.0f, value);
}

AnimatorRecord spin(glm::vec3 axis, float degrees_per_second) {
  AnimatorRecord a{};
  a.kind = static_cast<std::uint32_t>(AnimatorKind::Spin);
  a.axis = {axis.x, axis.y, axis.z};
  a.degrees_per_second = degrees_per_second;
  a.track_first = {kNone, kNone, kNone};
  return a;
}

// Linear easing, no Bezier handles: what version 2 keys were.
KeyframeRecord key(float time, glm::vec3 v) {
  KeyframeRecord k{};
  k.time = time;
  k.value = {v.x, v.y, v.z, 0.0f};
  return k;
}
KeyframeRecord key(float time, const glm::quat& q) {
  KeyframeRecord k{};
  k.time = time;
  k.value = {q.x, q.y, q.z, q.w};
  return k;
}

struct Builder {
  pack::PackView view;

  std::uint32_t add(EntityRecord e, std::initializer_list<AnimatorRecord> animators = {}) {
    e.first_animator = static_cast<std::uint32_t>(view.animators.size());
    e.animator_count = static_cast<std::uint32_t>(animators.size());
    // push_back, not insert: GCC 12 at -O3 warns falsely (stringop-overflow) on insert here.
    for (const AnimatorRecord& a : animators) view.animators.push_back(a);
    view.entities.push_back(e);
    return static_cast<std::uint32_t>(view.entities.size() - 1);
  }

  // A path animator whose tracks are filled by track().
  AnimatorRecord path(PathMode mode) const {
    AnimatorRecord a{};
    a.kind = static_cast<std::uint32_t>(AnimatorKind::Path);
    a.path_mode = static_cast<std::uint32_t>(mode);
    a.track_first = {kNone, kNone, kNone};
    return a;
  }

  AnimatorRecord& track(AnimatorRecord& a, Channel channel, std::initializer_list<KeyframeRecord> keys) {
    const auto c = static_cast<std::size_t>(channel);
    a.track_first[c] = static_cast<std::uint32_t>(view.keyframes.size());
    a.track_count[c] = static_cast<std::uint32_t>(keys.size());
    for (const KeyframeRecord& k : keys) view.keyframes.push_back(k);
    return a;
  }

  EntityPose pose(std::uint32_t e, double t) const { return local_pose(view, e, t); }
};

// ---------------------------------------------------------------------------------------------
// Clock

TEST(FrameTime, IsFrameOverRateInDouble) {
  EXPECT_EQ(frame_time(0, 30.0), 0.0);
  EXPECT_EQ(frame_time(45, 30.0), 1.5);
  EXPECT_EQ(frame_time(7, 24.0), 7.0 / 24.0);
  EXPECT_EQ(frame_time(1, 3.0), 1.0 / 3.0);
  EXPECT_EQ(frame_time(-30, 30.0), -1.0);
  // Three billion frames in: a float clock would be off by minutes; double is exact here.
  EXPECT_EQ(frame_time(3'000'000'000LL, 30.0), 100'000'000.0);
  EXPECT_EQ(frame_time(3'000'000'001LL, 30.0), 3'000'000'001.0 / 30.0);
}

// ---------------------------------------------------------------------------------------------
// Entity transforms

TEST(EntityTransform, IsTranslateRotateScale) {
  Builder b;
  const auto e = b.add(entity({1, 2, 3}, {90, 0, 0}, {2, 3, 4}));
  const glm::mat4 m = pose_matrix(b.pose(e, 0.0));
  // (0, 1, 0) scaled to (0, 3, 0), rotated about x to (0, 0, 3), moved by (1, 2, 3).
  EXPECT_TRUE(near(point(m, {0, 1, 0}), {1, 2, 6}));
  EXPECT_TRUE(near(point(m, {1, 0, 0}), {3, 2, 3}));
  EXPECT_TRUE(near(
      m, glm::translate(glm::mat4(1.0f), {1, 2, 3}) * rot(90, kX) * glm::scale(glm::mat4(1.0f), {2, 3, 4})));
}

TEST(EntityTransform, PoseMatrixIsExactlyTheProductOfTranslateRotateScale) {
  // pose_matrix writes the product out; it must give the values the three matrices multiplied
  // by glm give, bit for bit (the goldens were rendered with those).
  std::uint32_t seed = 12345;
  const auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return float(seed >> 8) / float(1 << 24) * 20.0f - 10.0f;
  };
  for (int i = 0; i < 2000; ++i) {
    EntityPose p;
    p.translate = {next(), next(), next()};
    p.rotation = glm::normalize(glm::quat(next(), next(), next(), next()));
    p.scale = {next(), next(), i % 7 == 0 ? 0.0f : next()};
    const glm::mat4 expected = glm::translate(glm::mat4(1.0f), p.translate) * glm::mat4_cast(p.rotation) *
                               glm::scale(glm::mat4(1.0f), p.scale);
    ASSERT_EQ(pose_matrix(p), expected) << "case " << i;
  }
}

TEST(ExactFmod, IsStdFmodBitForBit) {
  std::uint64_t seed = 99;
  const auto bits = [&seed] {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return seed;
  };
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::vector<std::pair<double, double>> cases = {
      {0.0, 1.0}, {-0.0, 1.0}, {720.0, 360.0}, {-720.0, 360.0}, {359.99999999999994, 360.0}, {1e15, 360.0},
      {1e300, 360.0}, {-3.0, 1.0}, {0.30000000000000004, 0.1}, {5.0, 0.1}, {1e16 + 2, 3.0}, {7.5, 2.5}};
  for (int i = 0; i < 200000; ++i) {
    // Times and rates of any size, and values a hair either side of multiples of y.
    const double y = std::vector<double>{1.0, 360.0, 2.0, 0.7, 3.25, 1e-3}[bits() % 6];
    const double scale = std::ldexp(1.0, int(bits() % 80) - 20);
    double x = (double(bits() >> 11) / double(1ull << 53) - 0.5) * scale;
    if (i % 3 == 0) x = std::nextafter(std::round(x / y) * y, (bits() & 1) ? 1e308 : -1e308);
    cases.emplace_back(x, y);
  }
  for (const auto& [x, y] : cases) {
    ASSERT_TRUE(same(motion::exact_fmod(x, y), std::fmod(x, y)))
        << std::setprecision(17) << "fmod(" << x << ", " << y << ") is " << std::fmod(x, y) << ", got "
        << motion::exact_fmod(x, y);
  }
}

TEST(EntityTransform, EulerAnglesRotateAboutXThenYThenZ) {
  Builder b;
  const auto e = b.add(entity({}, {90, 90, 90}));
  // +x: x leaves it, y takes it to -z, z leaves -z alone. The reverse order would give +z.
  EXPECT_TRUE(near(b.pose(e, 0.0).rotation * kX, {0, 0, -1}));
  // +y: x takes it to +z, y to +x, z to +y.
  EXPECT_TRUE(near(b.pose(e, 0.0).rotation * kY, {0, 1, 0}));

  const auto general = b.add(entity({}, {30, 45, 60}));
  EXPECT_TRUE(same_rotation(b.pose(general, 0.0).rotation, euler_matrix(30, 45, 60)));
  EXPECT_FALSE(same_rotation(b.pose(general, 0.0).rotation, rot(30, kX) * rot(45, kY) * rot(60, kZ)));
}

TEST(EntityTransform, RotationModeSaysWhichRotationRules) {
  Builder b;
  EntityRecord euler = entity({}, {0, 90, 0});
  euler.rotation = {0, 0, 0, 1};  // stale quaternion: the Euler angles rule
  const auto by_euler = b.add(euler);
  const auto by_quaternion = b.add(quaternion_entity(glm::angleAxis(glm::radians(90.0f), kZ)));
  EXPECT_TRUE(near(b.pose(by_euler, 0.0).rotation * kX, {0, 0, -1}));
  EXPECT_TRUE(near(b.pose(by_quaternion, 0.0).rotation * kX, {0, 1, 0}));
}

TEST(EntityTransform, QuaternionsAreNormalisedAndZeroIsIdentity) {
  EXPECT_EQ(unit_quaternion({0, 0, 0, 2}), glm::dquat(1, 0, 0, 0));
  EXPECT_EQ(unit_quaternion({0, 0, 0, 0}), glm::dquat(1, 0, 0, 0));
  const glm::dquat q = unit_quaternion({0, 3, 0, 4});
  EXPECT_DOUBLE_EQ(q.y, 0.6);
  EXPECT_DOUBLE_EQ(q.w, 0.8);
  EXPECT_DOUBLE_EQ(q.x, 0.0);

  Builder b;
  EntityRecord e = quaternion_entity(glm::quat(1, 0, 0, 0));
  e.rotation = {0, 0, 0, 0};
  const auto zero = b.add(e);
  EXPECT_TRUE(same_rotation(b.pose(zero, 0.0).rotation, glm::mat4(1.0f)));
}

TEST(EntityTransform, AnIndexPastTheEndIsTheIdentity) {
  Builder b;
  b.add(entity({5, 5, 5}));
  const EntityPose p = b.pose(7, 1.0);
  EXPECT_EQ(pose_matrix(p), glm::mat4(1.0f));
}

// ---------------------------------------------------------------------------------------------
// Oscillate

TEST(Oscillate, ReplacesATranslateComponentWithTheCosine) {
  Builder b;
  const auto e = b.add(entity({7, 2, -1}), {oscillate(Channel::Translate, 1, 0.5f, 0.25f, 0.0f, 2.0f)});
  EXPECT_TRUE(near(b.pose(e, 0.0).translate, {7, 2.5f, -1}));  // starts at the top
  EXPECT_TRUE(near(b.pose(e, 1.0).translate, {7, 2.0f, -1}));  // quarter cycle
  EXPECT_TRUE(near(b.pose(e, 2.0).translate, {7, 1.5f, -1}));  // half cycle
  EXPECT_TRUE(near(b.pose(e, 4.0).translate, {7, 2.5f, -1}));  // full cycle
}

TEST(Oscillate, PhaseShiftsAndOffsetCentresTheSwing) {
  Builder b;
  const float third = static_cast<float>(kPi / 3.0);
  const auto e = b.add(entity({0, 0, 0}), {oscillate(Channel::Translate, 2, 4.0f, 1.0f, third, -3.0f)});
  EXPECT_NEAR(b.pose(e, 0.0).translate.z, -3.0f + 4.0f * 0.5f, 1e-5f);        // cos(60 deg) = 1/2
  EXPECT_NEAR(b.pose(e, 1.0 / 6.0).translate.z, -3.0f - 4.0f * 0.5f, 1e-5f);  // cos(120 deg)
  EXPECT_NEAR(b.pose(e, 1.0 / 3.0).translate.z, -3.0f - 4.0f, 1e-5f);         // cos(180 deg)
  EXPECT_EQ(b.pose(e, 0.3).translate.x, 0.0f);
}

TEST(Oscillate, ReplacesAnEulerAngleInDegrees) {
  Builder b;
  const auto e = b.add(entity({}, {10, 20, 30}), {oscillate(Channel::Rotate, 2, 45.0f, 0.5f, 0.0f, 30.0f)});
  EXPECT_TRUE(same_rotation(b.pose(e, 0.0).rotation, euler_matrix(10, 20, 75)));
  EXPECT_TRUE(same_rotation(b.pose(e, 1.0).rotation, euler_matrix(10, 20, -15)));
  EXPECT_TRUE(same_rotation(b.pose(e, 0.5).rotation, euler_matrix(10, 20, 30)));
}

TEST(Oscillate, ReplacesAScaleComponent) {
  Builder b;
  const float pi = static_cast<float>(kPi);
  const auto e = b.add(entity({}, {}, {5, 6, 7}), {oscillate(Channel::Scale, 0, 1.0f, 1.0f, pi, 2.0f)});
  EXPECT_TRUE(near(b.pose(e, 0.0).scale, {1, 6, 7}));
  EXPECT_TRUE(near(b.pose(e, 0.25).scale, {2, 6, 7}));
  EXPECT_TRUE(near(b.pose(e, 0.5).scale, {3, 6, 7}));
}

TEST(Oscillate, StaysExactLateInALongRun) {
  Builder b;
  const auto e = b.add(entity(), {oscillate(Channel::Translate, 0, 1.0f, 1.0f, 0.0f, 0.0f)});
  // 2*pi*t in float at t = 1e9 is off by tens of radians; the cycle fraction is exact.
  EXPECT_NEAR(b.pose(e, 1e9 + 0.25).translate.x, 0.0f, 1e-6f);
  EXPECT_NEAR(b.pose(e, 1e9 + 0.5).translate.x, -1.0f, 1e-6f);
}

// ---------------------------------------------------------------------------------------------
// Spin

TEST(Spin, NinetyDegreesASecondAboutYTakesXToMinusZ) {
  Builder b;
  const auto e = b.add(entity(), {spin(kY, 90.0f)});
  EXPECT_TRUE(near(b.pose(e, 1.0).rotation * kX, {0, 0, -1}));
  EXPECT_TRUE(near(b.pose(e, 2.0).rotation * kX, {-1, 0, 0}));
  EXPECT_TRUE(near(b.pose(e, 0.0).rotation * kX, kX));
  EXPECT_TRUE(near(b.pose(e, -1.0).rotation * kX, {0, 0, 1}));
}

TEST(Spin, TurnsAfterTheEntitysOwnRotationAboutTheParentsAxis) {
  Builder b;
  const auto e = b.add(entity({}, {0, 0, 90}), {spin(kX, 90.0f)});
  // Own rotation takes +x to +y, then the spin about x takes +y to +z; the other order gives +y.
  EXPECT_TRUE(near(b.pose(e, 1.0).rotation * kX, {0, 0, 1}));
  EXPECT_TRUE(same_rotation(b.pose(e, 1.0).rotation, rot(90, kX) * rot(90, kZ)));
}

TEST(Spin, AnUnnormalisedAxisIsNormalisedAndAZeroAxisDoesNotSpin) {
  Builder b;
  const auto scaled = b.add(entity(), {spin({0, 5, 0}, 90.0f)});
  const auto zero = b.add(entity({}, {0, 0, 90}), {spin({0, 0, 0}, 90.0f)});
  EXPECT_TRUE(near(b.pose(scaled, 1.0).rotation * kX, {0, 0, -1}));
  EXPECT_TRUE(same_rotation(b.pose(zero, 1.0).rotation, rot(90, kZ)));
}

TEST(Spin, StaysExactLateInALongRun) {
  Builder b;
  const auto e = b.add(entity(), {spin(kY, 90.0f)});
  // 90 * t degrees is exact in double; reduced to 90 before the radians, it stays so.
  EXPECT_TRUE(near(b.pose(e, 4e12 + 1.0).rotation * kX, {0, 0, -1}, 1e-6f));
}

// ---------------------------------------------------------------------------------------------
// Path

TEST(Path, InterpolatesTranslateAndScaleLinearly) {
  Builder b;
  AnimatorRecord a = b.path(PathMode::Once);
  b.track(a, Channel::Translate,
          {key(0, glm::vec3(0, 0, 0)), key(2, glm::vec3(4, 2, 0)), key(4, glm::vec3(4, 6, -8))});
  b.track(a, Channel::Scale, {key(1, glm::vec3(1, 1, 1)), key(3, glm::vec3(3, 2, 1))});
  const auto e = b.add(entity(), {a});
  EXPECT_TRUE(near(b.pose(e, 1.0).translate, {2, 1, 0}));
  EXPECT_TRUE(near(b.pose(e, 3.0).translate, {4, 4, -4}));
  EXPECT_TRUE(near(b.pose(e, 0.5).translate, {1, 0.5f, 0}));
  EXPECT_TRUE(near(b.pose(e, 2.0).scale, {2, 1.5f, 1}));
}

TEST(Path, ATimeOnAKeyGivesThatKeyExactly) {
  Builder b;
  AnimatorRecord a = b.path(PathMode::Once);
  const glm::quat q1 = euler_quat(10, 20, 30), q2 = euler_quat(-40, 50, 60);
  b.track(a, Channel::Translate,
          {key(0, glm::vec3(0.1f, 0.2f, 0.3f)), key(0.7f, glm::vec3(1.7f, -2.3f, 9.1f)),
           key(4, glm::vec3(1, 1, 1))});
  b.track(a, Channel::Rotate, {key(0, glm::quat(1, 0, 0, 0)), key(0.7f, q1), key(4, q2)});
  const auto e = b.add(entity(), {a});
  const EntityPose p = b.pose(e, double(0.7f));
  EXPECT_EQ(p.translate, glm::vec3(1.7f, -2.3f, 9.1f));
  EXPECT_TRUE(same_rotation(p.rotation, glm::mat4_cast(q1), 1e-6f));
  EXPECT_TRUE(near(b.pose(e, 4.0).translate, {1, 1, 1}, 0.0f));
}

TEST(Path, SlerpsRotationsAtConstantSpeed) {
  Builder b;
  AnimatorRecord a = b.path(PathMode::Once);
  b.track(a, Channel::Rotate,
          {key(0, glm::quat(1, 0, 0, 0)), key(2, glm::angleAxis(glm::radians(90.0f), kY))});
  const auto e = b.add(entity(), {a});
  const float s45 = std::sqrt(0.5f);
  EXPECT_TRUE(near(b.pose(e, 1.0).rotation * kX, {s45, 0, -s45}));
  EXPECT_NEAR(glm::degrees(glm::angle(b.pose(e, 1.0).rotation)), 45.0f, 1e-4f);
  // A quarter of the way is 22.5 degrees (normalised lerp would give about 21.6).
  const float a22 = glm::radians(22.5f);
  EXPECT_TRUE(near(b.pose(e, 0.5).rotation * kX, {std::cos(a22), 0, -std::sin(a22)}));
  // Three quarters: 67.5 degrees. With the two keys swapped, f = 0.25 gives 67.5 and f = 0.75
  // gives 22.5, so these two (unlike f = 0.5) fail on that mistake.
  const float a67 = glm::radians(67.5f);
  EXPECT_TRUE(near(b.pose(e, 1.5).rotation * kX, {std::cos(a67), 0, -std::sin(a67)}));
  EXPECT_NEAR(glm::degrees(glm::angle(b.pose(e, 0.5).rotation)), 22.5f, 1e-4f);
  EXPECT_NEAR(glm::degrees(glm::angle(b.pose(e, 1.5).rotation)), 67.5f, 1e-4f);
}

TEST(Path, SlerpTakesTheShorterArc) {
  Builder b;
  AnimatorRecord a = b.path(PathMode::Once);
  // The second key is stored as -q: the same rotation, in the far hemisphere.
  b.track(a, Channel::Rotate,
          {key(0, glm::quat(1, 0, 0, 0)), key(2, -glm::angleAxis(glm::radians(90.0f), kY))});
  const auto e = b.add(entity(), {a});
  const float s45 = std::sqrt(0.5f);
  EXPECT_TRUE(near(b.pose(e, 1.0).rotation * kX, {s45, 0, -s45}));
  // Off the midpoint, where swapped keys or a flipped first key instead of the second would show.
  for (const float f : {0.25f, 0.75f}) {
    const float angle = glm::radians(90.0f * f);
    EXPECT_TRUE(near(b.pose(e, 2.0 * f).rotation * kX, {std::cos(angle), 0, -std::sin(angle)})) << "f = " << f;
  }
}

TEST(Path, AChannelWithoutATrackIsLeftAsItIs) {
  Builder b;
  AnimatorRecord a = b.path(PathMode::Loop);
  b.track(a, Channel::Translate, {key(0, glm::vec3(0, 0, 0)), key(1, glm::vec3(1, 0, 0))});
  const auto e = b.add(entity({0, 9, 0}, {0, 0, 90}, {2, 2, 2}), {a});
  const EntityPose p = b.pose(e, 0.5);
  EXPECT_TRUE(near(p.translate, {0.5f, 0, 0}));
  EXPECT_TRUE(same_rotation(p.rotation, rot(90, kZ)));
  EXPECT_TRUE(near(p.scale, {2, 2, 2}));
}

TEST(Path, ASingleKeyIsConstant) {
  for (const PathMode mode : {PathMode::Once, PathMode::Loop, PathMode::PingPong}) {
    Builder b;
    AnimatorRecord a = b.path(mode);
    b.track(a, Channel::Translate, {key(2, glm::vec3(1, 2, 3))});
    b.track(a, Channel::Rotate, {key(2, glm::angleAxis(glm::radians(30.0f), kZ))});
    const auto e = b.add(entity(), {a});
    for (const double t : {-1.0, 0.0, 2.0, 5.0, 100.0}) {
      SCOPED_TRACE("mode " + std::to_string(a.path_mode) + ", t = " + std::to_string(t));
      EXPECT_EQ(b.pose(e, t).translate, glm::vec3(1, 2, 3));
      EXPECT_TRUE(same_rotation(b.pose(e, t).rotation, rot(30, kZ)));
    }
  }
}

struct ModeCase {
  PathMode mode;
  double t;
  float x;
};

// gtest would otherwise print a ModeCase as its bytes, padding included, so the names ctest
// records would change from run to run.
const char* mode_name(PathMode mode) {
  switch (mode) {
    case PathMode::Once: return "once";
    case PathMode::Loop: return "loop";
    case PathMode::PingPong: return "pingpong";
  }
  return "unknown";
}

void PrintTo(const ModeCase& c, std::ostream* os) {
  *os << mode_name(c.mode) << " at t = " << std::setprecision(17) << c.t << ", x = " << c.x;
}

// "t_2_5" for t = 2.5, "t_minus1" for -1: stable, and readable in a failure list.
std::string mode_case_name(const ::testing::TestParamInfo<ModeCase>& info) {
  std::ostringstream t;
  t << std::setprecision(17) << info.param.t;
  std::string name = "t_";
  for (const char ch : t.str()) {
    if (ch == '-') name += "minus";
    else if (std::isalnum(static_cast<unsigned char>(ch))) name += ch;
    else name += '_';
  }
  return name;
}

class PathModes : public ::testing::TestWithParam<ModeCase> {};

// Keys at t = 1 (x = 0) and t = 3 (x = 2): x equals the local time minus 1, so each expected
// value reads as u - 1.
TEST_P(PathModes, MapSceneTimeToLocalTime) {
  const ModeCase c = GetParam();
  Builder b;
  AnimatorRecord a = b.path(c.mode);
  b.track(a, Channel::Translate, {key(1, glm::vec3(0, 0, 0)), key(3, glm::vec3(2, 0, 0))});
  const auto e = b.add(entity(), {a});
  EXPECT_FLOAT_EQ(b.pose(e, c.t).translate.x, c.x) << "t = " << c.t;
}

INSTANTIATE_TEST_SUITE_P(Once, PathModes,
                         ::testing::Values(ModeCase{PathMode::Once, -1.0, 0},
                                           ModeCase{PathMode::Once, 1.0, 0}, ModeCase{PathMode::Once, 2.0, 1},
                                           ModeCase{PathMode::Once, 3.0, 2}, ModeCase{PathMode::Once, 4.5, 2},
                                           ModeCase{PathMode::Once, 60.0, 2}),
                         mode_case_name);
INSTANTIATE_TEST_SUITE_P(
    Loop, PathModes,
    ::testing::Values(ModeCase{PathMode::Loop, -1.0, 0}, ModeCase{PathMode::Loop, 1.0, 0},
                      ModeCase{PathMode::Loop, 2.0, 1}, ModeCase{PathMode::Loop, 2.5, 1.5f},
                      ModeCase{PathMode::Loop, 3.0, 0},  // at tn the loop has wrapped to the first key
                      ModeCase{PathMode::Loop, 4.5, 1.5f}, ModeCase{PathMode::Loop, 6.0, 1},
                      ModeCase{PathMode::Loop, 1e9 + 0.5, 1.5f}),
    mode_case_name);
INSTANTIATE_TEST_SUITE_P(
    PingPong, PathModes,
    ::testing::Values(ModeCase{PathMode::PingPong, -1.0, 0}, ModeCase{PathMode::PingPong, 1.0, 0},
                      ModeCase{PathMode::PingPong, 2.0, 1}, ModeCase{PathMode::PingPong, 3.0, 2},
                      ModeCase{PathMode::PingPong, 3.5, 1.5f},  // on the way back
                      ModeCase{PathMode::PingPong, 4.5, 0.5f}, ModeCase{PathMode::PingPong, 5.0, 0},
                      ModeCase{PathMode::PingPong, 6.0, 1}, ModeCase{PathMode::PingPong, 7.0, 2}),
    mode_case_name);

TEST(Path, EachTrackUsesItsOwnKeyTimes) {
  Builder b;
  AnimatorRecord a = b.path(PathMode::PingPong);
  b.track(a, Channel::Translate, {key(0, glm::vec3(0, 0, 0)), key(4, glm::vec3(4, 0, 0))});
  b.track(a, Channel::Scale, {key(2, glm::vec3(1, 1, 1)), key(3, glm::vec3(2, 2, 2))});
  const auto e = b.add(entity(), {a});
  const EntityPose p = b.pose(e, 3.5);  // translate: u = 3.5; scale: span 1, 1.5 in, u = 2.5
  EXPECT_FLOAT_EQ(p.translate.x, 3.5f);
  EXPECT_FLOAT_EQ(p.scale.x, 1.5f);
}

// ---------------------------------------------------------------------------------------------
// Version 3 animators: the wiring into the animator list (their math is animator_math's, tested
// in its own test). An expression's value replaces one component; one that is not finite leaves
// the component as the animators before it left it.

// 1 / sin(t), as postfix bytecode (pack/expression.h): Const 1, Time, Sin, Div.
std::vector<std::uint8_t> one_over_sin_t() {
  std::vector<std::uint8_t> code = {static_cast<std::uint8_t>(pack::ExprOp::Const)};
  const float one = 1.0f;
  std::uint32_t bits = 0;
  std::memcpy(&bits, &one, 4);
  for (int i = 0; i < 4; ++i) code.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
  for (pack::ExprOp op : {pack::ExprOp::Time, pack::ExprOp::Sin, pack::ExprOp::Div}) {
    code.push_back(static_cast<std::uint8_t>(op));
  }
  return code;
}

AnimatorRecord expression_animator(Channel channel, std::uint32_t component, std::uint32_t size) {
  AnimatorRecord a{};
  a.kind = static_cast<std::uint32_t>(AnimatorKind::Expression);
  a.channel = static_cast<std::uint32_t>(channel);
  a.component = component;
  a.expression_offset = 0;
  a.expression_size = size;
  a.track_first = {kNone, kNone, kNone};
  return a;
}

TEST(Expression, ReplacesAComponentAndANonFiniteValueLeavesItAsItWas) {
  Builder b;
  const std::vector<std::uint8_t> code = one_over_sin_t();
  b.view.expression_data = code;
  const auto size = static_cast<std::uint32_t>(code.size());
  // Before it, an oscillator sets y to 7; the expression then replaces y where it is finite.
  const auto e = b.add(entity({1, 2, 3}), {set(Channel::Translate, 1, 7.0f), expression_animator(Channel::Translate, 1, size)});
  EXPECT_TRUE(near(b.pose(e, kPi / 2).translate, {1, 1, 3}));
  EXPECT_TRUE(near(b.pose(e, kPi / 6).translate, {1, 2, 3}));
  EXPECT_TRUE(near(b.pose(e, 0.0).translate, {1, 7, 3}));  // 1 / sin(0) is infinite: y stays 7
  // On a rotation: the Euler angle in degrees, and at t = 0 the rotation the entity had.
  const auto r = b.add(entity({}, {0, 30, 0}), {expression_animator(Channel::Rotate, 2, size)});
  EXPECT_TRUE(same_rotation(b.pose(r, kPi / 2).rotation, euler_matrix(0, 30, 1)));
  EXPECT_TRUE(same_rotation(b.pose(r, 0.0).rotation, euler_matrix(0, 30, 0)));
  // Headless and live use the same Poser: its world matrix agrees at the non-finite time.
  std::vector<glm::mat4> world;
  pose_entities(b.view, 0.0, world);
  EXPECT_TRUE(near(point(world[e], {0, 0, 0}), {1, 7, 3}));
}

TEST(Ballistic, StartsFromTheTranslationBeforeItAndFollowsTheParabola) {
  Builder b;
  AnimatorRecord a{};
  a.kind = static_cast<std::uint32_t>(AnimatorKind::Ballistic);
  a.velocity = {1, 10, 0};
  a.acceleration = {0, -10, 0};
  a.start = 1.0f;
  a.track_first = {kNone, kNone, kNone};
  const auto e = b.add(entity({0, 5, 0}), {set(Channel::Translate, 2, -2.0f), a});
  EXPECT_TRUE(near(b.pose(e, 0.5).translate, {0, 5, -2}));   // before its start: where it was put
  EXPECT_TRUE(near(b.pose(e, 2.0).translate, {1, 10, -2}));  // e = 1: 5 + 10 - 5
  EXPECT_TRUE(near(b.pose(e, 3.0).translate, {2, 5, -2}));   // e = 2: 5 + 20 - 20
  // With a ground at y = 0 and no bounces allowed it lands and rests: 5 + 10e - 5e^2 = 0.
  a.ground = 1;
  a.ground_height = 0.0f;
  a.restitution = 0.5f;
  a.max_bounces = 0;
  const auto g = b.add(entity({0, 5, 0}), {a});
  const double land = 1.0 + 1.0 + std::sqrt(2.0);
  EXPECT_NEAR(b.pose(g, land + 5.0).translate.y, 0.0f, 1e-5f);
  EXPECT_NEAR(b.pose(g, land + 5.0).translate.x, float(land - 1.0), 1e-4f);
}

// ---------------------------------------------------------------------------------------------
// Animator order

TEST(AnimatorOrder, EachAppliesToTheResultOfTheOnesBefore) {
  Builder b;
  AnimatorRecord turn = b.path(PathMode::Once);
  b.track(turn, Channel::Rotate, {key(0, glm::angleAxis(glm::radians(90.0f), kZ))});
  const auto spin_then_path = b.add(entity(), {spin(kY, 90.0f), turn});
  const auto path_then_spin = b.add(entity(), {turn, spin(kY, 90.0f)});
  // The path replaces the rotation the spin made; a spin after the path turns its result.
  EXPECT_TRUE(near(b.pose(spin_then_path, 1.0).rotation * kZ, {0, 0, 1}));
  EXPECT_TRUE(near(b.pose(path_then_spin, 1.0).rotation * kZ, {1, 0, 0}));

  AnimatorRecord place = b.path(PathMode::Once);
  b.track(place, Channel::Translate, {key(0, glm::vec3(1, 2, 3))});
  const auto set_then_path = b.add(entity(), {set(Channel::Translate, 1, 7.0f), place});
  const auto path_then_set = b.add(entity(), {place, set(Channel::Translate, 1, 7.0f)});
  EXPECT_TRUE(near(b.pose(set_then_path, 0.0).translate, {1, 2, 3}));
  EXPECT_TRUE(near(b.pose(path_then_set, 0.0).translate, {1, 7, 3}));
}

// ---------------------------------------------------------------------------------------------
// Oscillating a rotation after something else set it (the rule in pose.h)

TEST(OscillateRotation, KeepsTheEntitysOwnAnglesAcrossSeveralOscillators) {
  Builder b;
  // Decomposing (10, 120, 0) would give (-170, 60, 180): replacing z in that triple differs.
  const auto e =
      b.add(entity({}, {0, 120, 0}), {set(Channel::Rotate, 0, 10.0f), set(Channel::Rotate, 2, 20.0f)});
  EXPECT_TRUE(same_rotation(b.pose(e, 0.0).rotation, euler_matrix(10, 120, 20)));
}

TEST(OscillateRotation, APathWithoutARotateTrackKeepsTheAngles) {
  Builder b;
  AnimatorRecord move = b.path(PathMode::Loop);
  b.track(move, Channel::Translate, {key(0, glm::vec3(0, 0, 0)), key(1, glm::vec3(1, 0, 0))});
  const auto e = b.add(entity({}, {0, 120, 0}), {move, set(Channel::Rotate, 0, 10.0f)});
  EXPECT_TRUE(same_rotation(b.pose(e, 0.5).rotation, euler_matrix(10, 120, 0)));
}

TEST(OscillateRotation, AfterASpinReplacesAnAngleOfTheDecomposedRotation) {
  Builder b;
  // Spun to Rz(90) at t = 1, which decomposes to (0, 0, 90); x is then set to 90.
  const auto e = b.add(entity(), {spin(kZ, 90.0f), set(Channel::Rotate, 0, 90.0f)});
  EXPECT_TRUE(same_rotation(b.pose(e, 1.0).rotation, euler_matrix(90, 0, 90)));
}

TEST(OscillateRotation, AfterARotatePathReplacesAnAngleOfTheDecomposedRotation) {
  Builder b;
  AnimatorRecord turn = b.path(PathMode::Once);
  b.track(turn, Channel::Rotate, {key(0, euler_quat(30, 40, 50))});
  const auto e = b.add(entity({}, {5, 5, 5}), {turn, set(Channel::Rotate, 1, -25.0f)});
  EXPECT_TRUE(same_rotation(b.pose(e, 0.0).rotation, euler_matrix(30, -25, 50)));
}

TEST(OscillateRotation, OnAQuaternionEntityDecomposesItsQuaternion) {
  Builder b;
  const auto e = b.add(quaternion_entity(euler_quat(30, 40, 50)), {set(Channel::Rotate, 2, 10.0f)});
  EXPECT_TRUE(same_rotation(b.pose(e, 0.0).rotation, euler_matrix(30, 40, 10)));
}

TEST(OscillateRotation, DecomposingAtGimbalLockReproducesTheRotation) {
  Builder b;
  // y = 90 leaves only x - z determined; setting y to its own value must change nothing.
  for (const glm::vec3 angles : {glm::vec3(30, 90, 0), glm::vec3(0, -90, 45), glm::vec3(-70, 90, 20)}) {
    const auto e = b.add(quaternion_entity(euler_quat(angles.x, angles.y, angles.z)),
                         {set(Channel::Rotate, 1, angles.y)});
    EXPECT_TRUE(same_rotation(b.pose(e, 0.0).rotation, euler_matrix(angles.x, angles.y, angles.z), 1e-4f))
        << angles.x << " " << angles.y << " " << angles.z;
  }
}

// ---------------------------------------------------------------------------------------------
// Parent chains

TEST(ParentChain, ComposesThreeLevels) {
  Builder b;
  const auto root = b.add(entity({1, 0, 0}, {0, 90, 0}, {2, 2, 2}));
  const auto child = b.add(entity({0, 0, -1}, {0, 0, 90}, {0.5f, 0.5f, 0.5f}, root));
  const auto grandchild = b.add(entity({1, 0, 0}, {}, {1, 1, 1}, child));
  std::vector<glm::mat4> world;
  pose_entities(b.view, 0.0, world);
  ASSERT_EQ(world.size(), 3u);
  // Root: Ry(90) takes -z to -x, doubled: the child sits at (1, 0, 0) + (-2, 0, 0).
  EXPECT_TRUE(near(point(world[child], {0, 0, 0}), {-1, 0, 0}));
  // Grandchild at child's (1, 0, 0): Rz(90) and 0.5 make it (0, 0.5, -1) in root space.
  EXPECT_TRUE(near(point(world[grandchild], {0, 0, 0}), {-1, 1, 0}));
  const glm::mat4 expected =
      pose_matrix(b.pose(root, 0.0)) * pose_matrix(b.pose(child, 0.0)) * pose_matrix(b.pose(grandchild, 0.0));
  EXPECT_TRUE(near(world[grandchild], expected));
}

TEST(ParentChain, AParentsAnimationCarriesItsChildren) {
  Builder b;
  const auto root = b.add(entity(), {spin(kY, 90.0f)});
  const auto child = b.add(entity({2, 0, 0}, {}, {1, 1, 1}, root));
  std::vector<glm::mat4> world{glm::mat4(3.0f)};  // stale contents are replaced
  pose_entities(b.view, 1.0, world);
  ASSERT_EQ(world.size(), 2u);
  EXPECT_TRUE(near(point(world[child], {0, 0, 0}), {0, 0, -2}));
}

TEST(ParentChain, AParentNotBeforeTheEntityIsIgnored) {
  Builder b;
  b.add(entity({1, 0, 0}, {}, {1, 1, 1}, 0));  // itself: never in a verified pack
  b.add(entity({0, 1, 0}, {}, {1, 1, 1}, 5));
  std::vector<glm::mat4> world;
  pose_entities(b.view, 0.0, world);
  EXPECT_TRUE(near(point(world[0], {0, 0, 0}), {1, 0, 0}));
  EXPECT_TRUE(near(point(world[1], {0, 0, 0}), {0, 1, 0}));
}

// ---------------------------------------------------------------------------------------------
// Determinism

TEST(Determinism, TheSameTimeGivesBitIdenticalMatrices) {
  Builder b;
  AnimatorRecord a = b.path(PathMode::PingPong);
  b.track(a, Channel::Translate,
          {key(0, glm::vec3(0, 0, 0)), key(1.3f, glm::vec3(1, 2, 3)), key(2.9f, glm::vec3(-1, 0, 2))});
  b.track(a, Channel::Rotate, {key(0, euler_quat(0, 0, 0)), key(2, euler_quat(30, 60, 90))});
  const auto root = b.add(entity({0.3f, 0.1f, 0}, {12, 34, 56}),
                          {oscillate(Channel::Translate, 1, 0.4f, 0.25f, 0.1f, 0.5f), spin(kY, 30)});
  b.add(entity({3.5f, 0, 0}, {}, {0.45f, 0.45f, 0.45f}, root), {a, set(Channel::Rotate, 0, 15.0f)});
  for (const double t : {0.0, 1.0 / 30.0, 3.7, 1234.5678}) {
    std::vector<glm::mat4> first, second;
    pose_entities(b.view, t, first);
    pose_entities(b.view, t, second);
    ASSERT_EQ(first.size(), second.size());
    EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(glm::mat4)), 0) << "t = " << t;
  }
}

// ---------------------------------------------------------------------------------------------
// Cameras

pack::CameraRecord camera(glm::vec3 position, const glm::quat& rotation, float yfov = 60.0f,
                          float near_plane = 0.5f, float far_plane = 50.0f) {
  pack::CameraRecord c{};
  c.position = {position.x, position.y, position.z};
  c.rotation = {rotation.x, rotation.y, rotation.z, rotation.w};
  c.yfov_degrees = yfov;
  c.near_plane = near_plane;
  c.far_plane = far_plane;
  return c;
}

glm::vec3 ndc(const CameraMatrices& m, const glm::vec3& world) {
  const glm::vec4 clip = m.projection * m.view * glm::vec4(world, 1.0f);
  return glm::vec3(clip) / clip.w;
}

TEST(Camera, LooksDownMinusZFromItsPosition) {
  const CameraMatrices m = camera_matrices(camera({0, 0, 5}, glm::quat(1, 0, 0, 0)), 2.0f);
  EXPECT_TRUE(near(m.position, {0, 0, 5}));
  EXPECT_TRUE(near(point(m.view, {0, 0, 0}), {0, 0, -5}));
  const glm::vec3 centre = ndc(m, {0, 0, 0});
  EXPECT_NEAR(centre.x, 0.0f, 1e-6f);
  EXPECT_NEAR(centre.y, 0.0f, 1e-6f);
  EXPECT_GT(centre.z, -1.0f);
  EXPECT_LT(centre.z, 1.0f);
  // OpenGL depth: the near plane maps to -1, the far plane to +1.
  EXPECT_NEAR(ndc(m, {0, 0, 5 - 0.5f}).z, -1.0f, 1e-5f);
  EXPECT_NEAR(ndc(m, {0, 0, 5 - 50.0f}).z, 1.0f, 1e-5f);
  // The vertical field of view spans y -1..1 and the aspect widens x.
  const float half = std::tan(glm::radians(30.0f));
  EXPECT_TRUE(near(ndc(m, {0, half, 4}), {0, 1, ndc(m, {0, 0, 4}).z}));
  EXPECT_TRUE(near(ndc(m, {2 * half, 0, 4}), {1, 0, ndc(m, {0, 0, 4}).z}));
}

TEST(Camera, ALookAtRotationSeesItsTargetAtTheCentre) {
  const glm::vec3 eye(3, 4, 5), target(1, -1, 2), up(0, 1, 0);
  const glm::vec3 forward = glm::normalize(target - eye);
  const CameraMatrices m = camera_matrices(camera(eye, glm::quatLookAtRH(forward, up)), 1.5f);
  EXPECT_TRUE(near(point(m.view, target), {0, 0, -glm::length(target - eye)}));
  const glm::vec3 centre = ndc(m, target);
  EXPECT_NEAR(centre.x, 0.0f, 1e-5f);
  EXPECT_NEAR(centre.y, 0.0f, 1e-5f);
  EXPECT_GT(ndc(m, target + 0.1f * up).y, 0.0f);                                       // up appears up
  EXPECT_GT(ndc(m, target + 0.1f * glm::normalize(glm::cross(forward, up))).x, 0.0f);  // right appears right
  EXPECT_TRUE(near(m.view, glm::lookAt(eye, target, up), 1e-5f));
}

TEST(Camera, AFarPlaneNearFloatsLimitStaysFinite) {
  const CameraMatrices m =
      camera_matrices(camera({0, 0, 0}, glm::quat(1, 0, 0, 0), 50.0f, 3e35f, 3e37f), 1.0f);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r)
      EXPECT_TRUE(std::isfinite(m.projection[c][r])) << "element [" << c << "][" << r << "]";
  }
  const double expected = -2.0 * 3e37 * 3e35 / (3e37 - 3e35);  // -2 * far * near / (far - near)
  EXPECT_NEAR(m.projection[3][2] / expected, 1.0, 1e-6);
}

TEST(Camera, FindsACameraByName) {
  pack::PackView view;
  std::string blob;
  pack::StringTable names(blob);
  for (const char* name : {"front", "top", "frontal"}) {
    pack::CameraRecord c = camera({0, 0, 0}, glm::quat(1, 0, 0, 0));
    c.name = names.add(name);
    view.cameras.push_back(c);
  }
  view.strings = blob;
  EXPECT_EQ(find_camera(view, "front"), 0u);
  EXPECT_EQ(find_camera(view, "top"), 1u);
  EXPECT_EQ(find_camera(view, "frontal"), 2u);
  EXPECT_EQ(find_camera(view, "fro"), std::nullopt);
  EXPECT_EQ(find_camera(view, "Top"), std::nullopt);
  EXPECT_EQ(find_camera(view, ""), std::nullopt);
  EXPECT_EQ(find_camera(pack::PackView{}, "top"), std::nullopt);
}

// ---------------------------------------------------------------------------------------------
// A compiled scene: scenes/orbit.yaml through the real compiler and reader.

class OrbitScene : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::filesystem::path exe = DIORAMA_COMPILE_EXE;
    ASSERT_TRUE(std::filesystem::exists(exe)) << exe << " is missing: build diorama-compile first";
    const auto out = tmp_ / "orbit.pack";
    const testing::CliRun r = testing::run_program(
        exe.string(), testing::q(testing::source_dir() / "scenes" / "orbit.yaml") + " -o " + testing::q(out),
        tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    bytes_ = testing::read_bytes(out);
    auto result = pack::read_pack(bytes_);
    ASSERT_TRUE(std::holds_alternative<pack::PackView>(result))
        << std::get<pack::ReadFailure>(result).message;
    view_ = std::get<pack::PackView>(std::move(result));
  }

  std::uint32_t entity(std::string_view name) const {
    for (std::size_t i = 0; i < view_.entities.size(); ++i) {
      if (view_.str(view_.entities[i].name) == name) return static_cast<std::uint32_t>(i);
    }
    ADD_FAILURE() << "no entity " << name;
    return 0;
  }

  glm::vec3 origin(double t, std::string_view name) const {
    std::vector<glm::mat4> world;
    pose_entities(view_, t, world);
    return point(world.at(entity(name)), {0, 0, 0});
  }

  testing::TempDir tmp_;
  std::vector<std::uint8_t> bytes_;
  pack::PackView view_;
};

TEST_F(OrbitScene, TheSunBobsAndCarriesThePlanetAndMoon) {
  for (const double t : {0.0, 0.6, 1.0 / 30.0, 3.1, 7.25, 11.9}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    const glm::vec3 sun = origin(t, "sun"), planet = origin(t, "planet"), moon = origin(t, "moon");
    EXPECT_TRUE(near(sun, {0, static_cast<float>(0.5 + 0.4 * std::cos(2 * kPi * 0.25 * t)), 0}));
    EXPECT_NEAR(glm::length(planet - sun), 3.5f, 1e-5f);
    EXPECT_NEAR(planet.y, sun.y, 1e-5f);
    EXPECT_NEAR(glm::length(moon - planet), 2.2f * 0.45f, 1e-5f);
    // Sun and planet spin about y at 30 and 120 degrees a second: the moon's offset turns at 150.
    const double a = glm::radians(150.0 * t);
    EXPECT_TRUE(near(moon - planet, glm::vec3(0.99 * std::cos(a), 0.0, -0.99 * std::sin(a))));
  }
  // 0.6 s: the sun has turned 18 degrees, the moon's offset 90, to -z.
  EXPECT_TRUE(near(origin(0.6, "moon") - origin(0.6, "planet"), {0, 0, -0.99f}));
}

TEST_F(OrbitScene, TheCometPingPongsAlongItsKeys) {
  EXPECT_TRUE(near(origin(2.0, "comet"), {0, 3.2f, -3}));
  EXPECT_TRUE(near(origin(8.0, "comet"), {4, 2.5f, -2}));        // on the way back: u = 4
  EXPECT_TRUE(near(origin(13.0, "comet"), {-2, 2.85f, -2.5f}));  // second trip out: u = 1
  std::vector<glm::mat4> world;
  pose_entities(view_, 13.0, world);
  // The scale track runs from 4 s to 6 s on its own clock: at 13 s it is at u = 5.
  EXPECT_NEAR(glm::length(glm::vec3(world[entity("comet")][0])), 0.4f, 1e-5f);
  pose_entities(view_, 5.5, world);
  EXPECT_NEAR(glm::length(glm::vec3(world[entity("comet")][0])), 0.45f, 1e-5f);
}

}  // namespace
}  // namespace diorama::play
