// A model-level similarity (uniform scale times a proper rotation: ImportOptions' scale and
// up axis) applied to everything that places geometry, so a posed model moves as a whole: a
// part with a fixed transform is premultiplied, a kept hierarchy is changed at its roots
// (and in the clip keys that drive them), and cameras and tags follow. Vertices and the nodes
// below the roots are untouched, so meshes stay shared and skins stay valid (joint matrices
// all gain the same factor on the left).
#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "compiler/import/import.h"

namespace diorama {

void apply_model_transform(ImportedModel& model, const glm::mat4& m) {
  const glm::mat3 linear(m);
  const float scale = glm::length(linear[0]);
  if (!(scale > 0.0f) || !std::isfinite(scale)) return;  // the schema admits no such scale
  const glm::quat rotation = glm::normalize(glm::quat_cast(linear / scale));
  for (ImportedPart& part : model.parts) {
    if (part.node < 0) part.transform = m * part.transform;
  }
  std::vector<bool> root(model.nodes.size(), false);
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    ImportedNode& n = model.nodes[i];
    if (n.parent >= 0) continue;
    root[i] = true;
    n.translate = linear * n.translate;
    n.rotation = rotation * n.rotation;
    n.scale *= scale;
  }
  // Keys of the roots' channels, as the roots' rest values. Each map is linear, so cubic
  // spline tangents transform like the values.
  for (ImportedClip& clip : model.clips) {
    for (ImportedChannel& ch : clip.channels) {
      if (ch.node < 0 || static_cast<std::size_t>(ch.node) >= root.size() || !root[static_cast<std::size_t>(ch.node)]) {
        continue;
      }
      std::vector<float>& v = ch.sampler.values;
      switch (ch.path) {
        case pack::ChannelPath::Translation:
          for (std::size_t k = 0; k + 3 <= v.size(); k += 3) {
            const glm::vec3 t = linear * glm::vec3(v[k], v[k + 1], v[k + 2]);
            v[k] = t.x, v[k + 1] = t.y, v[k + 2] = t.z;
          }
          break;
        case pack::ChannelPath::Rotation:
          for (std::size_t k = 0; k + 4 <= v.size(); k += 4) {
            const glm::quat q = rotation * glm::quat(v[k + 3], v[k], v[k + 1], v[k + 2]);
            v[k] = q.x, v[k + 1] = q.y, v[k + 2] = q.z, v[k + 3] = q.w;
          }
          break;
        case pack::ChannelPath::Scale:
          for (float& x : v) x *= scale;
          break;
        case pack::ChannelPath::Weights:
        case pack::ChannelPath::VertexFrame: break;
      }
    }
  }
  for (ImportedCamera& c : model.cameras) {
    c.position = glm::vec3(m * glm::vec4(c.position, 1.0f));
    c.rotation = glm::normalize(rotation * c.rotation);
  }
  // A tag's origin moves with the vertices; its axes only turn, staying unit.
  const glm::mat3 turn = glm::mat3_cast(rotation);
  for (ImportedTag& tag : model.tags) {
    for (auto& f : tag.frames) {
      for (int k = 0; k < 4; ++k) {
        const glm::vec3 v(f[static_cast<std::size_t>(3 * k)], f[static_cast<std::size_t>(3 * k + 1)],
                          f[static_cast<std::size_t>(3 * k + 2)]);
        const glm::vec3 r = k == 0 ? glm::vec3(m * glm::vec4(v, 1.0f)) : turn * v;
        for (int c = 0; c < 3; ++c) f[static_cast<std::size_t>(3 * k + c)] = r[c];
      }
    }
  }
}

}  // namespace diorama
