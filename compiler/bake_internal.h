// Shared between the two halves of the bake stage: bake.cpp stores content (meshes,
// textures, materials, models) and bake_scene.cpp lays out the scene records (cameras,
// lights, sky, entities, animators) that refer to it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "compiler/diagnostics.h"
#include "compiler/scene.h"
#include "pack/pack_contents.h"

namespace diorama::bake_detail {

// Model-space bounds of each model, indexed like SceneDesc::models; used to frame cameras.
struct Bounds {
  glm::vec3 min{0.0f};
  glm::vec3 max{0.0f};
  bool empty = true;

  // Grows the box to hold the box [lo, hi] after `transform` (all eight corners, so a
  // rotated box is still covered).
  void add_transformed(const glm::mat4& transform, const glm::vec3& lo, const glm::vec3& hi) {
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec3 p((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y, (corner & 4) ? hi.z : lo.z);
      const glm::vec3 w = glm::vec3(transform * glm::vec4(p, 1.0f));
      min = empty ? w : glm::min(min, w);
      max = empty ? w : glm::max(max, w);
      empty = false;
    }
  }
};

// Fills cameras, lights, the scene record (sky fields except the environment texture, which
// the caller sets), entities, animators and keyframes. `material_index` maps scene material
// names to record indices; `model_bounds` is indexed like scene.models.
void bake_scene_records(const SceneDesc& scene, const std::map<std::string, std::uint32_t>& material_index,
                        const std::vector<Bounds>& model_bounds, pack::PackContents& out,
                        pack::StringTable& strings, Diagnostics& diags);

// World-from-local of a scene entity at t = 0 (animators not applied), composing parents.
glm::mat4 local_matrix(const EntityDesc& e);
glm::quat to_quat(const Rotation& r);

}  // namespace diorama::bake_detail
