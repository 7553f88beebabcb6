// The math of the version 3 animators (player/animator_math.h) against values worked out by
// hand: ballistic flight and bounces, path interpolation and easing, orientation along a path,
// and the expression animator's non-finite rule.
#include "player/animator_math.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "pack/expression.h"

namespace diorama::play {
namespace {

using pack::AnimatorRecord;
using pack::Easing;
using pack::KeyframeRecord;
using pack::PathInterpolation;
using pack::PathMode;

::testing::AssertionResult near(const glm::dvec3& actual, const glm::dvec3& expected, double tolerance = 1e-12) {
  if (glm::all(glm::lessThanEqual(glm::abs(actual - expected), glm::dvec3(tolerance)))) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "(" << actual.x << ", " << actual.y << ", " << actual.z << ") is not ("
                                       << expected.x << ", " << expected.y << ", " << expected.z << ") within "
                                       << tolerance;
}

// ---------------------------------------------------------------------------------------------
// Ballistic

// A ball dropped from 4 m under g = 8 m/s^2: it lands at t = 1 at 8 m/s. With r = 0.5 bounce
// k leaves at 8 / 2^k m/s and lasts 2 / 2^k s (k = 1: t = 1..2, apex 1 m at 1.5; k = 2: t =
// 2..2.5, apex 0.25 m at 2.25; ...), moving along x at 1 m/s.
AnimatorRecord dropped_ball(float restitution, std::uint32_t max_bounces) {
  AnimatorRecord a{};
  a.kind = static_cast<std::uint32_t>(pack::AnimatorKind::Ballistic);
  a.velocity = {1, 0, 0};
  a.acceleration = {0, -8, 0};
  a.ground = 1;
  a.ground_height = 0;
  a.restitution = restitution;
  a.max_bounces = max_bounces;
  return a;
}
const glm::dvec3 kDropFrom(10, 4, -3);

TEST(Ballistic, WithoutGroundIsTheClosedFormForever) {
  AnimatorRecord a{};
  a.velocity = {1, 5, -2};
  a.acceleration = {0.5f, -9.81f, 0};
  a.start = 2;
  const glm::dvec3 x0(1, 2, 3);
  EXPECT_EQ(ballistic_translation(a, x0, 0), x0);  // before the start it waits
  EXPECT_EQ(ballistic_translation(a, x0, 2), x0);
  for (double t : {2.5, 3.0, 10.0, 1002.0, 1e6}) {
    const double e = t - 2;
    const glm::dvec3 expected(1 + e + 0.25 * e * e, 2 + 5 * e + double(-9.81f) / 2 * e * e, 3 - 2 * e);
    EXPECT_TRUE(near(ballistic_translation(a, x0, t), expected, 1e-12 * std::max(1.0, e * e))) << t;
  }
}

TEST(Ballistic, HandComputedBounces) {
  const AnimatorRecord a = dropped_ball(0.5f, 100);
  const auto at = [&](double t) { return ballistic_translation(a, kDropFrom, t); };
  EXPECT_TRUE(near(at(0), {10, 4, -3}));
  EXPECT_TRUE(near(at(0.5), {10.5, 3, -3}));  // 4 - 8 * 0.25 / 2
  EXPECT_TRUE(near(at(1), {11, 0, -3}));
  EXPECT_TRUE(near(at(1.5), {11.5, 1, -3}));  // apex of bounce 1: 4^2 / (2 * 8)
  EXPECT_TRUE(near(at(1.25), {11.25, 0.75, -3}));  // 4 * 0.25 - 4 * 0.0625
  EXPECT_TRUE(near(at(2), {12, 0, -3}));
  EXPECT_TRUE(near(at(2.25), {12.25, 0.25, -3}));  // apex of bounce 2
  EXPECT_TRUE(near(at(2.5), {12.5, 0, -3}));
  EXPECT_TRUE(near(at(2.625), {12.625, 0.0625, -3}));  // apex of bounce 3
}

TEST(Ballistic, ComesToRestAfterFinitelyManyBounces) {
  // Bounce k lasts 2^(1-k) s: bounce 10 (1/512 s) is the last of 1 ms or more, so the ball
  // rests where bounce 10 lands, at 1 + 2 (1 - 2^-10) s, and stays there.
  const AnimatorRecord a = dropped_ball(0.5f, 100);
  const double rest = 1 + 2 * (1 - std::ldexp(1.0, -10));
  const glm::dvec3 resting(10 + rest, 0, -3);
  for (double t : {rest, rest + 1e-4, 3.0, 10.0, 1000.0, 1e9}) {
    EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, t), resting, 1e-12)) << t;
  }
  // Bounce 10 itself still flies: its apex is (8 / 2^10)^2 / 16 = 2^-18 m.
  const double t10 = 1 + 2 * (1 - std::ldexp(1.0, -9));
  const glm::dvec3 apex = ballistic_translation(a, kDropFrom, t10 + std::ldexp(1.0, -10));
  EXPECT_NEAR(apex.y, std::ldexp(1.0, -18), 1e-15);
  EXPECT_NEAR(apex.x, 10 + t10 + std::ldexp(1.0, -10), 1e-12);
}

TEST(Ballistic, MaxBouncesEndsTheBouncing) {
  const AnimatorRecord a = dropped_ball(0.5f, 2);
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 2.25), {12.25, 0.25, -3}));
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 2.5), {12.5, 0, -3}));
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 2.625), {12.5, 0, -3}));  // no bounce 3
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 100), {12.5, 0, -3}));
  const AnimatorRecord none = dropped_ball(0.5f, 0);
  EXPECT_TRUE(near(ballistic_translation(none, kDropFrom, 1.5), {11, 0, -3}));
}

TEST(Ballistic, RestitutionZeroRestsAtTheFirstImpact) {
  const AnimatorRecord a = dropped_ball(0.0f, 32);
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 0.5), {10.5, 3, -3}));
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 1.5), {11, 0, -3}));
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 50), {11, 0, -3}));
}

TEST(Ballistic, RestitutionOneBouncesForeverExactlyUntilMaxBounces) {
  // Every bounce lasts 2 s with apex 4 m: at 1000.5 s the ball is 1.5 s into bounce 500, at
  // 8 * 1.5 - 4 * 1.5^2 = 3 m, exactly as early on (no stepping, no drift).
  const AnimatorRecord a = dropped_ball(1.0f, 4000000000u);
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 2.5), {12.5, 3, -3}));
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 1000.5), {1010.5, 3, -3}, 1e-9));
  EXPECT_TRUE(near(ballistic_translation(a, kDropFrom, 1e6 + 0.5), {1e6 + 10.5, 3, -3}, 1e-6));
  const AnimatorRecord bounded = dropped_ball(1.0f, 1000);  // lands for good at 1 + 2000 s
  EXPECT_TRUE(near(ballistic_translation(bounded, kDropFrom, 1999.5), {2009.5, 3, -3}, 1e-9));
  EXPECT_TRUE(near(ballistic_translation(bounded, kDropFrom, 3000), {2011, 0, -3}, 1e-9));
}

TEST(Ballistic, ContinuousAtEveryImpactAndAtRest) {
  const AnimatorRecord a = dropped_ball(0.7f, 20);
  // Impacts: t = 1, then each bounce lasts 2 * 8 * 0.7^k / 8.
  double impact = 1;
  for (int k = 1; k <= 21; ++k) {
    const glm::dvec3 before = ballistic_translation(a, kDropFrom, impact - 1e-9);
    const glm::dvec3 after = ballistic_translation(a, kDropFrom, impact + 1e-9);
    EXPECT_TRUE(near(before, after, 1e-7)) << "impact " << k << " at " << impact;
    EXPECT_NEAR(ballistic_translation(a, kDropFrom, impact).y, 0.0, 1e-9) << k;
    impact += 2 * std::pow(double(0.7f), k);
  }
  // The 21st impact is where it rests: nothing moves after it.
  EXPECT_EQ(ballistic_translation(a, kDropFrom, impact + 1), ballistic_translation(a, kDropFrom, impact + 1000));
}

TEST(Ballistic, StartsOnTheGroundWhenBelowIt) {
  AnimatorRecord a = dropped_ball(0.5f, 8);
  a.velocity = {0, 4, 0};
  const glm::dvec3 below(0, -1, 0);
  EXPECT_TRUE(near(ballistic_translation(a, below, 0), {0, 0, 0}));
  EXPECT_TRUE(near(ballistic_translation(a, below, 0.5), {0, 1, 0}));  // thrown up from the ground
  EXPECT_TRUE(near(ballistic_translation(a, below, 1), {0, 0, 0}));
  EXPECT_TRUE(near(ballistic_translation(a, below, 1.25), {0, 0.25, 0}));  // 2 * 0.25 - 4 * 0.0625
  a.velocity = {0, 0, 0};  // at rest on the ground from the start
  EXPECT_TRUE(near(ballistic_translation(a, below, 3), {0, 0, 0}));
}

TEST(Ballistic, GroundHeightAndStartTime) {
  AnimatorRecord a = dropped_ball(0.5f, 8);
  a.ground_height = 2;
  a.start = 5;
  const glm::dvec3 from(0, 6, 0);  // 4 m above the ground
  EXPECT_TRUE(near(ballistic_translation(a, from, 4), from));
  EXPECT_TRUE(near(ballistic_translation(a, from, 5.5), {0.5, 5, 0}));
  EXPECT_TRUE(near(ballistic_translation(a, from, 6.5), {1.5, 3, 0}));
}

TEST(Ballistic, WithoutDownwardAccelerationABounceLastsForever) {
  AnimatorRecord a = dropped_ball(0.5f, 8);
  a.acceleration = {0, 0, 0};
  a.velocity = {0, -2, 0};
  EXPECT_TRUE(near(ballistic_translation(a, {0, 4, 0}, 1), {0, 2, 0}));
  EXPECT_TRUE(near(ballistic_translation(a, {0, 4, 0}, 2), {0, 0, 0}));  // lands at 2 s at 2 m/s
  EXPECT_TRUE(near(ballistic_translation(a, {0, 4, 0}, 3), {0, 1, 0}));  // leaves at 1 m/s
  EXPECT_TRUE(near(ballistic_translation(a, {0, 4, 0}, 100), {0, 98, 0}, 1e-9));
  a.velocity = {0, 1, 0};  // never comes down
  EXPECT_TRUE(near(ballistic_translation(a, {0, 4, 0}, 10), {0, 14, 0}));
}

TEST(Ballistic, NeverBelowTheGroundAndAlwaysFinite) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> any(-20, 20);
  std::uniform_real_distribution<float> unit(0, 1);
  for (int i = 0; i < 300; ++i) {
    AnimatorRecord a = dropped_ball(unit(rng), rng() % 64);
    a.velocity = {any(rng), any(rng), any(rng)};
    a.acceleration = {any(rng) * 0.1f, -std::abs(any(rng)), any(rng) * 0.1f};
    a.ground_height = any(rng) * 0.1f;
    const glm::dvec3 x0(any(rng), any(rng), any(rng));
    for (double t : {0.0, 0.1, 0.7, 1.9, 5.0, 33.0, 1000.0}) {
      const glm::dvec3 p = ballistic_translation(a, x0, t);
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << i << " at " << t;
      EXPECT_GE(p.y, double(a.ground_height)) << i << " at " << t;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Paths

KeyframeRecord key(float time, glm::vec3 v, Easing easing = Easing::Linear) {
  KeyframeRecord k{};
  k.time = time;
  k.value = {v.x, v.y, v.z, 0};
  k.easing = static_cast<std::uint32_t>(easing);
  return k;
}

TEST(Paths, Easing) {
  EXPECT_EQ(ease(Easing::Linear, 0.3), 0.3);
  EXPECT_EQ(ease(Easing::EaseIn, 0.5), 0.25);
  EXPECT_EQ(ease(Easing::EaseOut, 0.5), 0.75);
  EXPECT_EQ(ease(Easing::EaseInOut, 0.25), 0.15625);
  EXPECT_EQ(ease(Easing::EaseInOut, 0.5), 0.5);
  for (Easing e : {Easing::Linear, Easing::EaseIn, Easing::EaseOut, Easing::EaseInOut}) {
    EXPECT_EQ(ease(e, 0), 0);
    EXPECT_EQ(ease(e, 1), 1);
    for (double u = 0; u < 1; u += 1.0 / 64) EXPECT_LE(ease(e, u), ease(e, u + 1.0 / 64));
  }
}

TEST(Paths, TrackTime) {
  // Keys from 1 s to 3 s.
  const auto tt = [](PathMode m, double t) { return track_time(m, 1, 3, t); };
  EXPECT_EQ(tt(PathMode::Once, 0).u, 1);
  EXPECT_EQ(tt(PathMode::Once, 2.5).u, 2.5);
  EXPECT_EQ(tt(PathMode::Once, 9).u, 3);
  EXPECT_EQ(tt(PathMode::Once, 9).direction, 1);
  EXPECT_EQ(tt(PathMode::Loop, 3.5).u, 1.5);
  EXPECT_EQ(tt(PathMode::Loop, 3.5).direction, 1);
  EXPECT_EQ(tt(PathMode::PingPong, 2.5).u, 2.5);
  EXPECT_EQ(tt(PathMode::PingPong, 2.5).direction, 1);
  EXPECT_EQ(tt(PathMode::PingPong, 3.5).u, 2.5);
  EXPECT_EQ(tt(PathMode::PingPong, 3.5).direction, -1);
  EXPECT_EQ(tt(PathMode::PingPong, 5.5).u, 1.5);
  EXPECT_EQ(tt(PathMode::PingPong, 5.5).direction, 1);
  EXPECT_EQ(tt(PathMode::PingPong, 0).u, 1);
  EXPECT_EQ(track_time(PathMode::Loop, 2, 2, 7).u, 2);  // a single key: no span to divide by
}

TEST(Paths, LinearAndStep) {
  const std::vector<KeyframeRecord> keys = {key(0, {0, 0, 0}), key(1, {2, 4, 6}), key(3, {2, 0, 6})};
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Linear, 0.5), {1, 2, 3}));
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Linear, 2), {2, 2, 6}));
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Linear, 5), {2, 0, 6}));
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Linear, -1), {0, 0, 0}));
  // Step: the key at or before u.
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Step, 0.99), {0, 0, 0}));
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Step, 1), {2, 4, 6}));
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Step, 2.9), {2, 4, 6}));
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Step, 3), {2, 0, 6}));
  // One key: constant.
  EXPECT_TRUE(near(path_translation(std::span(keys).first(1), PathInterpolation::CatmullRom, 7), {0, 0, 0}));
}

TEST(Paths, EasingIsPerSegment) {
  const std::vector<KeyframeRecord> keys = {key(0, {0, 0, 0}, Easing::EaseIn), key(1, {4, 0, 0}, Easing::EaseOut),
                                            key(2, {8, 0, 0})};
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Linear, 0.5), {1, 0, 0}));  // 4 * 0.25
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Linear, 1.5), {7, 0, 0}));  // 4 + 4 * 0.75
}

TEST(Paths, CatmullRomPassesThroughEveryKey) {
  const std::vector<KeyframeRecord> keys = {key(0, {0, 0, 0}), key(1, {1, 0, 0}), key(2, {2, 1, 0}),
                                            key(4, {0, 3, -1}), key(5, {-2, 0, 1})};
  for (const KeyframeRecord& k : keys) {
    const glm::dvec3 expected(k.value[0], k.value[1], k.value[2]);
    EXPECT_TRUE(near(path_translation(keys, PathInterpolation::CatmullRom, k.time), expected)) << k.time;
    EXPECT_TRUE(near(path_translation(keys, PathInterpolation::CatmullRom, k.time + 1e-9), expected, 1e-7));
    EXPECT_TRUE(near(path_translation(keys, PathInterpolation::CatmullRom, k.time - 1e-9), expected, 1e-7));
  }
  // Hand-computed, uniform Catmull-Rom with the first key repeated: segment 0 at s = 1/2 has
  // p1 = (0,0,0), p2 = (1,0,0), tangents (1,0,0)/2 and (2,1,0)/2, so 0.125 m1 + 0.5 p2 - 0.125 m2.
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::CatmullRom, 0.5), {0.4375, -0.0625, 0}));
  // Segment 1 at s = 1/2: p1 = (1,0,0), p2 = (2,1,0), m1 = (1,0.5,0), m2 = (-0.5,1.5,-0.5).
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::CatmullRom, 1.5), {1.6875, 0.375, 0.0625}));
}

TEST(Paths, BezierEndpointsHandlesAndStraightLines) {
  std::vector<KeyframeRecord> keys = {key(0, {0, 0, 0}), key(2, {3, 0, 0})};
  // Zero handles: every point lies on the straight line between the keys.
  for (double u = 0; u <= 2; u += 0.125) {
    const glm::dvec3 p = path_translation(keys, PathInterpolation::Bezier, u);
    EXPECT_EQ(p.y, 0);
    EXPECT_EQ(p.z, 0);
    EXPECT_GE(p.x, 0);
    EXPECT_LE(p.x, 3);
  }
  keys[0].handle_out = {0, 3, 0};
  keys[1].handle_in = {0, 3, 0};
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Bezier, 0), {0, 0, 0}));
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Bezier, 2), {3, 0, 0}));
  // Control points (0,0,0), (0,3,0), (3,3,0), (3,0,0) at s = 1/2: (1.5, 2.25, 0).
  EXPECT_TRUE(near(path_translation(keys, PathInterpolation::Bezier, 1), {1.5, 2.25, 0}));
}

// The entity's forward (+z, a model's front) and x axes under a rotation.
glm::dvec3 forward(const glm::dquat& q) { return q * glm::dvec3(0, 0, 1); }
glm::dvec3 right(const glm::dquat& q) { return q * glm::dvec3(1, 0, 0); }

TEST(Paths, OrientFacesTheDirectionOfTravel) {
  const std::vector<KeyframeRecord> keys = {key(0, {0, 0, 0}), key(1, {2, 0, 0}), key(2, {2, 2, 2}),
                                            key(3, {2, 2, -1})};
  const auto face = [&](double u, double direction = 1, PathInterpolation i = PathInterpolation::Linear) {
    const auto q = path_orientation(keys, i, u, direction);
    EXPECT_TRUE(q.has_value());
    return q.value_or(glm::dquat(1, 0, 0, 0));
  };
  EXPECT_TRUE(near(forward(face(0.5)), {1, 0, 0}, 1e-12));
  const double s = std::sqrt(0.5);
  EXPECT_TRUE(near(forward(face(1.5)), {0, s, s}, 1e-12));
  EXPECT_TRUE(near(forward(face(2.5)), {0, 0, -1}, 1e-12));
  EXPECT_TRUE(near(forward(face(2.5, -1)), {0, 0, 1}, 1e-12));  // on the way back of a pingpong
  EXPECT_TRUE(near(forward(face(0.5, -1)), {-1, 0, 0}, 1e-12));
  EXPECT_TRUE(near(forward(face(9)), {0, 0, -1}, 1e-12));  // after the end: the last segment's way
  // No roll: the right axis stays horizontal.
  for (double u = 0; u <= 3; u += 0.25) EXPECT_NEAR(right(face(u, 1, PathInterpolation::CatmullRom)).y, 0, 1e-12) << u;
  // Catmull-Rom: the tangent of the curve, (2,0,0)/2 = +x at the first key (first key repeated).
  EXPECT_TRUE(near(forward(face(0, 1, PathInterpolation::CatmullRom)), {1, 0, 0}, 1e-12));
  // Step has no tangent: the segment's chord.
  EXPECT_TRUE(near(forward(face(0.5, 1, PathInterpolation::Step)), {1, 0, 0}, 1e-12));
}

TEST(Paths, OrientAgreesWithTheCurveItself) {
  // The forward axis is the finite-difference direction of path_translation, easing or not.
  std::vector<KeyframeRecord> keys = {key(0, {0, 0, 0}, Easing::EaseInOut), key(1, {3, 1, 0}, Easing::EaseIn),
                                      key(2.5f, {1, 2, -4}), key(4, {-2, 0, -1})};
  keys[1].handle_in = {-1, 0, 1};
  keys[1].handle_out = {1, 0, -1};
  keys[2].handle_in = {0, 2, 0};
  for (PathInterpolation interpolation : {PathInterpolation::Linear, PathInterpolation::CatmullRom,
                                          PathInterpolation::Bezier}) {
    for (double u : {0.2, 0.45, 0.8, 1.3, 1.7, 2.2, 2.8, 3.3, 3.9}) {  // inside segments, away from corners
      const glm::dvec3 delta = path_translation(keys, interpolation, u + 1e-6) - path_translation(keys, interpolation, u - 1e-6);
      const auto q = path_orientation(keys, interpolation, u, 1);
      ASSERT_TRUE(q.has_value());
      EXPECT_TRUE(near(forward(*q), glm::normalize(delta), 1e-4)) << int(interpolation) << " at " << u;
    }
  }
}

TEST(Paths, OrientWhenTheDirectionIsZeroOrVertical) {
  // A zero-length first segment borrows the next segment's chord.
  const std::vector<KeyframeRecord> pause = {key(0, {1, 0, 0}), key(1, {1, 0, 0}), key(2, {1, 0, 5})};
  EXPECT_TRUE(near(forward(*path_orientation(pause, PathInterpolation::Linear, 0.5, 1)), {0, 0, 1}, 1e-12));
  // Bezier with zero handles has no tangent at its ends: the chord.
  const std::vector<KeyframeRecord> line = {key(0, {0, 0, 0}), key(1, {0, 0, -4})};
  EXPECT_TRUE(near(forward(*path_orientation(line, PathInterpolation::Bezier, 0, 1)), {0, 0, -1}, 1e-12));
  EXPECT_TRUE(near(forward(*path_orientation(line, PathInterpolation::Bezier, 1, 1)), {0, 0, -1}, 1e-12));
  // Straight up after moving along +x: faces up, keeping the yaw of the +x segment, so its
  // up axis points back along -x.
  const std::vector<KeyframeRecord> climb = {key(0, {0, 0, 0}), key(1, {1, 0, 0}), key(2, {1, 3, 0})};
  const glm::dquat up = *path_orientation(climb, PathInterpolation::Linear, 1.5, 1);
  EXPECT_TRUE(near(forward(up), {0, 1, 0}, 1e-12));
  EXPECT_TRUE(near(up * glm::dvec3(0, 1, 0), {-1, 0, 0}, 1e-12));
  // Only vertical: yaw 0, so straight up is a quarter turn about x.
  const std::vector<KeyframeRecord> lift = {key(0, {0, 0, 0}), key(1, {0, 2, 0})};
  const glm::dquat q = *path_orientation(lift, PathInterpolation::Linear, 0.5, 1);
  EXPECT_TRUE(near(forward(q), {0, 1, 0}, 1e-12));
  EXPECT_TRUE(near(right(q), {1, 0, 0}, 1e-12));
  // Going down it faces down.
  EXPECT_TRUE(near(forward(*path_orientation(lift, PathInterpolation::Linear, 0.5, -1)), {0, -1, 0}, 1e-12));
  // Nowhere to face: the rotation is left alone.
  const std::vector<KeyframeRecord> still = {key(0, {1, 2, 3}), key(1, {1, 2, 3})};
  EXPECT_FALSE(path_orientation(still, PathInterpolation::CatmullRom, 0.5, 1).has_value());
  EXPECT_FALSE(path_orientation(std::span(still).first(1), PathInterpolation::Linear, 0.5, 1).has_value());
}

// ---------------------------------------------------------------------------------------------
// Expressions

std::vector<std::uint8_t> op(pack::ExprOp o) { return {static_cast<std::uint8_t>(o)}; }
std::vector<std::uint8_t> constant(float v) {
  const auto bits = std::bit_cast<std::uint32_t>(v);
  return {0, std::uint8_t(bits), std::uint8_t(bits >> 8), std::uint8_t(bits >> 16), std::uint8_t(bits >> 24)};
}
std::vector<std::uint8_t> cat(std::initializer_list<std::vector<std::uint8_t>> parts) {
  std::vector<std::uint8_t> all;
  for (const auto& p : parts) all.insert(all.end(), p.begin(), p.end());
  return all;
}

TEST(ExpressionAnimator, ValueAndTheNonFiniteRule) {
  using pack::ExprOp;
  // A blob of three expressions: 2 t + 1, 1 / t, t * 1e30.
  const auto a = cat({op(ExprOp::Time), constant(2), op(ExprOp::Mul), constant(1), op(ExprOp::Add)});
  const auto b = cat({constant(1), op(ExprOp::Time), op(ExprOp::Div)});
  const auto c = cat({op(ExprOp::Time), constant(1e30f), op(ExprOp::Mul)});
  const auto blob = cat({a, b, c});
  AnimatorRecord r{};
  r.kind = static_cast<std::uint32_t>(pack::AnimatorKind::Expression);
  r.expression_offset = 0;
  r.expression_size = std::uint32_t(a.size());
  EXPECT_EQ(expression_value(r, blob, 3), 7);
  r.expression_offset = std::uint32_t(a.size());
  r.expression_size = std::uint32_t(b.size());
  EXPECT_EQ(expression_value(r, blob, 4), 0.25);
  EXPECT_FALSE(expression_value(r, blob, 0).has_value());  // 1/0: infinite, the component stays
  r.expression_offset = std::uint32_t(a.size() + b.size());
  r.expression_size = std::uint32_t(c.size());
  EXPECT_EQ(expression_value(r, blob, 1e-30), 1e-30 * double(1e30f));
  EXPECT_FALSE(expression_value(r, blob, 1e20).has_value());  // 1e50: finite, but no float holds it
  // Code outside the blob gives no value, whatever the offsets add up to.
  r.expression_offset = std::uint32_t(blob.size());
  r.expression_size = 1;
  EXPECT_FALSE(expression_value(r, blob, 1).has_value());
  r.expression_offset = 0xFFFFFFF0u;
  r.expression_size = 0x20;
  EXPECT_FALSE(expression_value(r, blob, 1).has_value());
  // NaN: log of a negative time.
  const auto log_t = cat({op(ExprOp::Time), op(ExprOp::Log)});
  r.expression_offset = 0;
  r.expression_size = std::uint32_t(log_t.size());
  EXPECT_FALSE(expression_value(r, log_t, -1).has_value());
  EXPECT_EQ(expression_value(r, log_t, 1), 0);
}

}  // namespace
}  // namespace diorama::play
