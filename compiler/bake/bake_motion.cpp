// The motion records of one model: its node hierarchy, skins and joints, clips with their
// channels and samplers (keys in AnimData), and MD3 tags, laid out as pack_format.h's field
// comments say (they are the contract player/pose.h implements). Records are appended in the
// importer's order, which is the file's, so the same model always gives the same bytes.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "compiler/bake/bake_internal.h"

namespace diorama::bake_detail {
namespace {

// Offsets into AnimData and record indices are uint32; the importers' limits keep a model far
// below this, so reaching it is an importer bug, reported as one.
std::uint32_t checked_u32(std::size_t n, const char* what) {
  if (n >= pack::kNone) throw std::invalid_argument(std::string("too many ") + what + " for the pack's 32-bit indices");
  return static_cast<std::uint32_t>(n);
}

// Appends `values` to AnimData; returns the float index of the first.
std::uint32_t append(pack::PackContents& out, const float* values, std::size_t count) {
  const std::uint32_t offset = checked_u32(out.anim_data.size(), "animation values");
  checked_u32(out.anim_data.size() + count, "animation values");
  out.anim_data.insert(out.anim_data.end(), values, values + count);
  return offset;
}

glm::mat4 trs(const ImportedNode& n) {
  return glm::translate(glm::mat4(1.0f), n.translate) * glm::mat4_cast(n.rotation) * glm::scale(glm::mat4(1.0f), n.scale);
}

std::array<float, 16> column_major(const glm::mat4& m) {
  std::array<float, 16> a{};
  std::memcpy(a.data(), glm::value_ptr(m), sizeof a);
  return a;
}

// Model-from-node of every node in the bind (rest) pose; parents come first.
std::vector<glm::mat4> rest_matrices(const ImportedModel& model) {
  std::vector<glm::mat4> m(model.nodes.size());
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const int parent = model.nodes[i].parent;
    if (parent >= static_cast<int>(i)) throw std::invalid_argument("a node's parent does not come before it");
    m[i] = parent >= 0 ? m[static_cast<std::size_t>(parent)] * trs(model.nodes[i]) : trs(model.nodes[i]);
  }
  return m;
}

std::uint32_t node_ref(int node, std::uint32_t first_node, std::size_t node_count) {
  if (node < 0) return pack::kNone;
  if (static_cast<std::size_t>(node) >= node_count) throw std::out_of_range("a node index past the model's nodes");
  return first_node + static_cast<std::uint32_t>(node);
}

}  // namespace

void bake_motion(const ImportedModel& model, pack::ModelRecord& record, pack::PackContents& out,
                 pack::StringTable& strings, Bounds& bounds) {
  // Nodes.
  record.first_node = checked_u32(out.nodes.size(), "nodes");
  record.node_count = checked_u32(model.nodes.size(), "nodes");
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const ImportedNode& n = model.nodes[i];
    pack::NodeRecord r{};
    r.name = strings.add(n.name);
    if (n.parent >= static_cast<int>(i)) throw std::invalid_argument("a node's parent does not come before it");
    r.parent = node_ref(n.parent, record.first_node, model.nodes.size());
    r.translate = {n.translate.x, n.translate.y, n.translate.z};
    r.rotation = {n.rotation.x, n.rotation.y, n.rotation.z, n.rotation.w};
    r.scale = {n.scale.x, n.scale.y, n.scale.z};
    r.weight_count = checked_u32(n.weights.size(), "node weights");
    r.weights_offset = n.weights.empty() ? 0 : append(out, n.weights.data(), n.weights.size());
    out.nodes.push_back(r);
  }

  // Skins and their joints.
  record.first_skin = checked_u32(out.skins.size(), "skins");
  record.skin_count = checked_u32(model.skins.size(), "skins");
  for (const ImportedSkin& s : model.skins) {
    if (s.joints.empty() || s.joints.size() > pack::kMaxSkinJoints || s.inverse_bind.size() != s.joints.size()) {
      throw std::invalid_argument("a skin with no joints, too many, or a matrix per joint missing");
    }
    pack::SkinRecord r{};
    r.name = strings.add(s.name);
    r.first_joint = checked_u32(out.joints.size(), "joints");
    r.joint_count = static_cast<std::uint32_t>(s.joints.size());
    r.skeleton = node_ref(s.skeleton, record.first_node, model.nodes.size());
    for (std::size_t j = 0; j < s.joints.size(); ++j) {
      pack::JointRecord jr{};
      jr.node = node_ref(s.joints[j], record.first_node, model.nodes.size());
      if (jr.node == pack::kNone) throw std::out_of_range("a joint without a node");
      jr.inverse_bind = column_major(s.inverse_bind[j]);
      out.joints.push_back(jr);
    }
    out.skins.push_back(r);
  }

  // Clips: one sampler per channel, keys as authored.
  record.first_clip = checked_u32(out.clips.size(), "clips");
  record.clip_count = checked_u32(model.clips.size(), "clips");
  for (const ImportedClip& c : model.clips) {
    pack::ClipRecord r{};
    r.name = strings.add(c.name);
    r.first_channel = checked_u32(out.channels.size(), "channels");
    r.channel_count = checked_u32(c.channels.size(), "channels");
    r.frame_rate = c.frame_rate;
    float duration = 0.0f;
    for (const ImportedChannel& ch : c.channels) {
      const ImportedSampler& s = ch.sampler;
      const std::size_t per_key = static_cast<std::size_t>(s.components) *
                                  (s.interpolation == pack::Interpolation::CubicSpline ? 3 : 1);
      if (s.times.empty() || s.components <= 0 || s.values.size() != s.times.size() * per_key) {
        throw std::invalid_argument("a sampler whose values do not match its keys");
      }
      pack::SamplerRecord sr{};
      sr.interpolation = static_cast<std::uint32_t>(s.interpolation);
      sr.key_count = checked_u32(s.times.size(), "keys");
      sr.components = static_cast<std::uint32_t>(s.components);
      sr.input_offset = append(out, s.times.data(), s.times.size());
      sr.output_offset = append(out, s.values.data(), s.values.size());
      duration = std::max(duration, s.times.back());
      pack::ChannelRecord cr{};
      cr.sampler = checked_u32(out.samplers.size(), "samplers");
      cr.path = static_cast<std::uint32_t>(ch.path);
      cr.node = ch.path == pack::ChannelPath::VertexFrame ? pack::kNone
                                                         : node_ref(ch.node, record.first_node, model.nodes.size());
      if (ch.path != pack::ChannelPath::VertexFrame && cr.node == pack::kNone) {
        throw std::out_of_range("a node channel without a node");
      }
      out.samplers.push_back(sr);
      out.channels.push_back(cr);
    }
    r.duration = duration;
    out.clips.push_back(r);
  }

  // Tags: 12 floats per vertex frame.
  record.first_tag = checked_u32(out.tags.size(), "tags");
  record.tag_count = checked_u32(model.tags.size(), "tags");
  for (const ImportedTag& t : model.tags) {
    pack::TagRecord r{};
    r.name = strings.add(t.name);
    r.frame_count = checked_u32(t.frames.size(), "tag frames");
    r.data_offset = static_cast<std::uint32_t>(out.anim_data.size());
    for (const auto& f : t.frames) append(out, f.data(), f.size());
    out.tags.push_back(r);
  }

  // Parts: their node and skin, and the bind-pose bounds they give the model.
  if (record.first_part + std::size_t{record.part_count} > out.parts.size() || record.part_count != model.parts.size()) {
    throw std::out_of_range("the model's parts are not the last ones baked");
  }
  const std::vector<glm::mat4> rest = rest_matrices(model);
  Bounds b;
  for (std::size_t k = 0; k < model.parts.size(); ++k) {
    const ImportedPart& part = model.parts[k];
    pack::PartRecord& pr = out.parts[record.first_part + k];
    pr.node = node_ref(part.node, record.first_node, model.nodes.size());
    pr.skin = part.skin < 0 ? pack::kNone : record.first_skin + checked_u32(static_cast<std::size_t>(part.skin), "skins");
    if (part.skin >= static_cast<int>(model.skins.size())) throw std::out_of_range("a part's skin past the model's skins");
    const MeshData& mesh = model.meshes.at(part.mesh);
    if (part.skin >= 0) {
      // Skinned: each vertex where its joints put it in the bind pose.
      const ImportedSkin& skin = model.skins[static_cast<std::size_t>(part.skin)];
      std::vector<glm::mat4> joint(skin.joints.size());
      for (std::size_t j = 0; j < joint.size(); ++j) {
        joint[j] = rest.at(static_cast<std::size_t>(skin.joints[j])) * skin.inverse_bind[j];
      }
      for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
        glm::mat4 m(0.0f);
        for (int i = 0; i < 4; ++i) m += mesh.weights.at(v)[static_cast<std::size_t>(i)] * joint.at(mesh.joints.at(v)[static_cast<std::size_t>(i)]);
        const auto& p = mesh.vertices[v].position;
        const glm::vec3 q(p[0], p[1], p[2]);
        b.add_transformed(m, q, q);
      }
      continue;
    }
    const pack::MeshRecord& mr = out.meshes.at(pr.mesh);
    const glm::mat4 place = part.node >= 0 ? rest[static_cast<std::size_t>(part.node)] * part.transform : part.transform;
    b.add_transformed(place, glm::vec3(mr.bounds_min[0], mr.bounds_min[1], mr.bounds_min[2]),
                      glm::vec3(mr.bounds_max[0], mr.bounds_max[1], mr.bounds_max[2]));
  }
  bounds = b;
}

}  // namespace diorama::bake_detail
