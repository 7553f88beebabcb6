// Internal to posing (pose.cpp, scene_pose.cpp): an entity's transform while its animators
// run. Not part of the player's API; pose.h states the rules this implements.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "pack/pack_contents.h"

namespace diorama::play::motion {

// The transform while the animators run, in double. `euler` is the Euler triple in degrees
// that rotate oscillators edit, present while it equals `rotation` (see pose.h).
struct State {
  glm::dvec3 translate{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 scale{1.0};
  std::optional<glm::dvec3> euler;
};

// The entity's own transform, before any animator.
State own_state(const pack::EntityRecord& e);

// std::fmod(x, y), bit for bit, faster (x finite; y > 0 takes the fast way).
double exact_fmod(double x, double y);

// Rotation by `degrees` about a unit axis.
glm::dquat axis_rotation(double degrees, const glm::dvec3& axis);

// An oscillator's value at t: amplitude * cos(2*pi*frequency*t + phase) + offset.
double oscillation(const pack::AnimatorRecord& a, double t);

// A spin's rotation at t of an entity turned by `before`, about its axis already normalised.
glm::dquat spin_rotation(const pack::AnimatorRecord& a, const glm::dvec3& unit_axis, const glm::dquat& before,
                         double t);

// T * R * S with R given as a matrix (pose_matrix's form).
glm::mat4 compose(const glm::vec3& translate, const glm::mat3& rotation, const glm::vec3& scale);

// A path animator prepared once: its tracks, its rotate keys normalised, and for each rotate
// segment what glm::slerp works out before it looks at the fraction. path_cached() gives the
// values animate() gives for that animator, bit for bit, with less work per frame.
struct PathCache {
  const pack::AnimatorRecord* animator = nullptr;
  std::span<const pack::KeyframeRecord> translate, scale, rotate;
  bool legacy_translate = true;  // Linear without easing: the version 2 code
  std::vector<glm::dquat> unit;  // per rotate key
  struct Segment {
    glm::dquat z{1.0, 0.0, 0.0, 0.0};  // the next key, negated when that is the shorter way
    bool lerp = false;                 // so close that glm::slerp mixes linearly
    double angle = 0.0;
    double sin_angle = 0.0;
  };
  std::vector<Segment> segments;  // per rotate key but the last
};
PathCache make_path_cache(const pack::PackView& pack, const pack::AnimatorRecord& a);
void path_cached(const PathCache& cache, double t, State& s);

// Runs animators [first, first + count) of `pack` (clamped to the section) in order on `s`.
void animate(const pack::PackView& pack, std::uint64_t first, std::uint64_t count, double t, State& s);

}  // namespace diorama::play::motion
