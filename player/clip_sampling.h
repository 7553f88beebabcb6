// Internal to posing (scene_pose.cpp, and the tests): a clip's clock and its samplers. The
// rules are pose.h's ("Clips") and pack_format.h's (EntityRecord playback, SamplerRecord).
#pragma once

#include <array>
#include <cstdint>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "pack/pack_format.h"

namespace diorama::play::clips {

// Clip time at scene time t of a clip of `duration` seconds played from `start` at `speed`
// in `mode`: 0 before start; u = (t - start) * speed, then Loop wraps u into [0, duration)
// (floored: negative u wraps too), Once clamps it to [0, duration], PingPong reflects it into
// [0, duration]. 0 for a duration of 0 (or a non-finite u).
double clip_time(double t, double start, double speed, pack::PathMode mode, double duration);

// One sampler's keys: `count` strictly increasing times, and `count * components` values
// (three times as many for CubicSpline: in-tangent, value, out-tangent per key).
struct Keys {
  const float* times = nullptr;
  const float* values = nullptr;
  std::uint32_t count = 0;       // >= 1
  std::uint32_t components = 0;  // >= 1
  pack::Interpolation interpolation = pack::Interpolation::Linear;
  bool unit = false;  // rotation keys already normalised (the Poser keeps such a copy)
  // Linear unit rotation keys: per key k < count - 1, the slerp to key k + 1 worked out once
  // by slerp_segment() (3 floats), or null to work it out per sample.
  const float* segments = nullptr;
};

// The part of slerp_shortest(a, b, f) that does not depend on f: the sign b takes (+-1), the
// angle between a and that b, and 1 / sin(angle) (0 when they are so close that the blend is a
// normalised lerp).
std::array<float, 3> slerp_segment(const glm::quat& a, const glm::quat& b);

// Where clip time c falls among the keys: between key k0 and k1 = k0 + 1 at fraction s in
// [0, 1), or on one key (k1 == k0, s = 0) before the first key, at or after the last, or for a
// single key.
struct Spot {
  std::uint32_t k0 = 0;
  std::uint32_t k1 = 0;
  float s = 0.0f;
  float interval = 0.0f;  // times[k1] - times[k0]
};
Spot locate(const Keys& keys, double c);

// The value of component `i` of key `k` (for CubicSpline, the value, not a tangent).
float key_value(const Keys& keys, std::uint32_t k, std::uint32_t i);

// The sampled value at `spot`: `components` floats into `out`. Step takes key k0; Linear
// lerps; CubicSpline is glTF's Hermite spline, tangents scaled by the key interval.
void sample(const Keys& keys, const Spot& spot, float* out);

// A rotation channel (4 components, x y z w): Step k0; Linear slerps on the shorter arc;
// CubicSpline as sample(). Always normalised (a zero result is the identity).
glm::quat sample_rotation(const Keys& keys, const Spot& spot);

// Slerp on the shorter arc, normalised: the cross-fade's blend of two rotations too.
glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b, float f);

}  // namespace diorama::play::clips
