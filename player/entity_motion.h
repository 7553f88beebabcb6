// Internal to posing (pose.cpp, scene_pose.cpp): an entity's transform while its animators
// run. Not part of the player's API; pose.h states the rules this implements.
#pragma once

#include <cstdint>
#include <optional>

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

// Runs animators [first, first + count) of `pack` (clamped to the section) in order on `s`.
void animate(const pack::PackView& pack, std::uint64_t first, std::uint64_t count, double t, State& s);

}  // namespace diorama::play::motion
