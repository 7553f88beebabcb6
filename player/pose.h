// Posing a verified pack at a scene time: the scene clock, every entity's animators and its
// parent chain. Plain math on the pack's records; no GL. Every function is pure: the same
// pack and time give bit-identical results.
//
// Time enters in double: angles and cosines of `frequency * t` keep their precision however
// long a scene runs (the fractional cycle is taken before multiplying by 2*pi). Results are
// handed back in float, as the renderer uses them.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "pack/pack_contents.h"

namespace diorama::play {

// The one clock: frame n of a scene at `frame_rate` frames per second is at n / frame_rate
// seconds, in the window and headless alike. Computed in double so long runs do not drift.
// `frame_rate` > 0, as a verified pack's is.
double frame_time(std::int64_t frame, double frame_rate);

// An entity's transform components after its animators ran at time t.
struct EntityPose {
  glm::vec3 translate{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // glm's (w, x, y, z) constructor order
  glm::vec3 scale{1.0f};
};

// The entity's local pose at time t: its own transform with its animators applied in order
// (see docs/scene-format.md, "Animators"). `entity` indexes pack.entities; an index past the
// end gives the identity pose.
//
// The entity's own rotation is its Euler angles when rotation_mode is EulerXYZ (the stored
// quaternion is then ignored) and its quaternion otherwise.
//
// Oscillating a rotation (channel Rotate) replaces one Euler angle, so the pose carries an
// Euler triple beside its quaternion:
//   - an EulerXYZ entity starts with its own euler_degrees; a Quaternion entity with none;
//   - an oscillator on Rotate replaces one angle of the triple and rebuilds the quaternion
//     from it (R = Rz * Ry * Rx); the triple stays, so several rotate oscillators compose as
//     they would on the entity's own angles;
//   - a spin, or a path with a rotate track, sets a general rotation and drops the triple;
//   - an oscillator on Rotate that finds no triple first decomposes the current rotation into
//     one (x and z in [-180, 180], y in [-90, 90]; at y = +-90 the split between x and z is
//     arbitrary but reproduces the rotation), then replaces the angle as above.
// So put rotate oscillators before spins and rotate paths: after one, the angles they replace
// are those of the decomposition, which need not be the ones the scene was written with.
//
// Quaternions from the pack (entity rotation, rotate keys) are normalised; a zero one is the
// identity. A spin axis is normalised; a zero axis does not spin.
EntityPose local_pose(const pack::PackView& pack, std::uint32_t entity, double t);

// T * R * S of a pose.
glm::mat4 pose_matrix(const EntityPose& pose);

// World-from-entity matrices of every entity at time t, parents first (a verified pack lists
// parents before children). `world` is resized to the entity count. An entity whose parent is
// not before it (never in a verified pack) is treated as a root.
void pose_entities(const pack::PackView& pack, double t, std::vector<glm::mat4>& world);

// A pack quaternion (x, y, z, w) as a unit glm quaternion; the identity when it is zero.
glm::dquat unit_quaternion(const std::array<float, 4>& xyzw);

}  // namespace diorama::play
