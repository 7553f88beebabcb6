// Posing a verified pack at a scene time: the scene clock, every entity's animators and its
// parent chain. Plain math on the pack's records; no GL.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "pack/pack_contents.h"

namespace diorama::play {

// The one clock: frame n of a scene at `frame_rate` frames per second is at n / frame_rate
// seconds, in the window and headless alike. Computed in double so long runs do not drift.
double frame_time(std::int64_t frame, double frame_rate);

// An entity's transform components after its animators ran at time t.
struct EntityPose {
  glm::vec3 translate{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // glm's (w, x, y, z) constructor order
  glm::vec3 scale{1.0f};
};

// The entity's local pose at time t: its own transform with its animators applied in order
// (see docs/scene-format.md, "Animators").
EntityPose local_pose(const pack::PackView& pack, std::uint32_t entity, double t);

// T * R * S of a pose.
glm::mat4 pose_matrix(const EntityPose& pose);

// World-from-entity matrices of every entity at time t, parents first (a verified pack lists
// parents before children). `world` is resized to the entity count.
void pose_entities(const pack::PackView& pack, double t, std::vector<glm::mat4>& world);

}  // namespace diorama::play
