// What the glTF import keeps for posing: the node hierarchy, skins (joint influences folded
// to 4 per vertex, inverse bind matrices), morph targets and their default weights, every
// animation clip as authored, and the file's perspective cameras. Structural problems were
// refused by the validation (gltf_validate*.cpp); the checks here are those that need the
// data: key times, values, weights and joint indices.
#include <algorithm>
#include <cmath>
#include <set>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "compiler/import/gltf_extract.h"

namespace diorama::gltf {
namespace {

// A perspective camera without zfar has an infinite far plane; the player's projection
// needs a finite one, this many times the near plane (docs/scene-format.md says so).
constexpr double kInfiniteFarRatio = 1e4;

// `name`, or `name 2`, `name 3`, ... : the first not in `taken`, which then holds it.
std::string unique_name(const std::string& name, std::set<std::string>& taken) {
  std::string candidate = name;
  for (std::size_t k = 2; !taken.insert(candidate).second; ++k) {
    candidate = name + " " + std::to_string(k);
  }
  return candidate;
}

pack::Interpolation interpolation_of(const std::string& s) {
  if (s == "STEP") return pack::Interpolation::Step;
  if (s == "CUBICSPLINE") return pack::Interpolation::CubicSpline;
  return pack::Interpolation::Linear;
}

// Rotation and scale of a matrix's upper 3x3 (validation guarantees no shear); a mirroring
// matrix gets a negative x scale.
void split_rotation_scale(const glm::mat4& m, glm::quat& rotation, glm::vec3& scale) {
  glm::mat3 r(m);
  scale = {glm::length(r[0]), glm::length(r[1]), glm::length(r[2])};
  if (glm::determinant(r) < 0.0f) scale.x = -scale.x;
  for (int c = 0; c < 3; ++c) {
    if (scale[c] != 0.0f) r[c] /= scale[c];
  }
  // A zero scale leaves a column without direction: rebuild it from the other two.
  if (scale.x == 0.0f) r[0] = glm::normalize(glm::cross(r[1], r[2]));
  if (scale.y == 0.0f) r[1] = glm::normalize(glm::cross(r[2], r[0]));
  if (scale.z == 0.0f) r[2] = glm::normalize(glm::cross(r[0], r[1]));
  rotation = glm::normalize(glm::quat_cast(r));
  if (!std::isfinite(rotation.w)) rotation = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
}

}  // namespace

bool fold_influences(std::vector<std::pair<float, std::uint32_t>>& influences,
                     std::array<std::uint16_t, 4>& joints, std::array<float, 4>& weights,
                     bool& folded) {
  // Merge equal joints (a joint listed twice counts with both weights), then keep the largest,
  // ties going to the one listed first.
  std::vector<std::pair<float, std::uint32_t>> merged;
  for (const auto& [w, j] : influences) {
    if (w <= 0.0f) continue;
    // The joint by value: clang before 16 cannot capture a structured binding.
    const auto it = std::find_if(merged.begin(), merged.end(), [joint = j](const auto& m) { return m.second == joint; });
    if (it != merged.end()) {
      it->first += w;
    } else {
      merged.emplace_back(w, j);
    }
  }
  std::stable_sort(merged.begin(), merged.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  folded = merged.size() > 4;
  if (merged.size() > 4) merged.resize(4);
  double sum = 0.0;
  for (const auto& m : merged) sum += m.first;
  if (!(sum > 0.0)) return false;
  joints = {0, 0, 0, 0};
  weights = {0.0f, 0.0f, 0.0f, 0.0f};
  for (std::size_t k = 0; k < merged.size(); ++k) {
    joints[k] = static_cast<std::uint16_t>(merged[k].second);
    weights[k] = static_cast<float>(merged[k].first / sum);
  }
  return true;
}

const Json& Extractor::node_json(std::size_t i) const { return root_.at("nodes").at(i); }

bool Extractor::wants_nodes() const {
  if (const auto it = root_.find("animations"); it != root_.end() && !it->empty()) return true;
  if (const auto it = root_.find("nodes"); it != root_.end()) {
    for (const Json& n : *it) {
      if (n.contains("skin") || n.contains("weights")) return true;
    }
  }
  return false;
}

ImportedNode Extractor::node_record(std::size_t index, int parent) const {
  const tinygltf::Node& n = m_.nodes[index];
  ImportedNode out;
  out.name = n.name;
  out.parent = parent;
  if (n.matrix.size() == 16) {
    const glm::mat4 m = local_transform(n);
    out.translate = glm::vec3(m[3]);
    split_rotation_scale(m, out.rotation, out.scale);
  } else {
    if (n.translation.size() == 3) {
      out.translate = {static_cast<float>(n.translation[0]), static_cast<float>(n.translation[1]),
                       static_cast<float>(n.translation[2])};
    }
    if (n.rotation.size() == 4) {
      out.rotation = glm::normalize(glm::quat(
          static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
          static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2])));
    }
    if (n.scale.size() == 3) {
      out.scale = {static_cast<float>(n.scale[0]), static_cast<float>(n.scale[1]),
                   static_cast<float>(n.scale[2])};
    }
  }
  if (const auto it = node_json(index).find("weights"); it != node_json(index).end()) {
    for (const Json& w : *it) out.weights.push_back(w.get<float>());
  }
  return out;
}

void Extractor::add_camera(std::size_t node, const glm::mat4& world) {
  const auto index = as_uint(node_json(node).at("camera"));
  if (!index || *index >= root_.at("cameras").size()) return;
  const Json& camera = root_.at("cameras").at(static_cast<std::size_t>(*index));
  const std::string place = item("cameras", static_cast<std::size_t>(*index));
  if (camera.value("type", "") != "perspective") {
    r_.warning_once("orthographic", place,
                    "orthographic cameras are not supported; the camera is skipped");
    return;
  }
  const Json& p = camera.at("perspective");
  ImportedCamera out;
  std::string name = camera.value("name", "");
  if (name.empty()) name = m_.nodes[node].name;
  if (name.empty()) name = "camera " + std::to_string(*index);
  out.name = unique_name(name, camera_names_);
  out.position = glm::vec3(world[3]);
  glm::vec3 scale;
  split_rotation_scale(world, out.rotation, scale);
  const double znear = p.at("znear").get<double>();
  const double zfar = p.contains("zfar") ? p.at("zfar").get<double>() : znear * kInfiniteFarRatio;
  out.yfov_degrees = static_cast<float>(p.at("yfov").get<double>() * 180.0 / 3.14159265358979323846);
  out.near_plane = static_cast<float>(znear);
  out.far_plane = static_cast<float>(zfar);
  if (!(out.yfov_degrees > 0.0f && out.yfov_degrees < 180.0f) || !(out.near_plane > 0.0f) ||
      !(out.far_plane > out.near_plane) || !std::isfinite(out.far_plane)) {
    r_.error(Code::ModelMalformed, place,
             "yfov must lie in (0, pi) and 0 < znear < zfar within float range");
    return;
  }
  out_.cameras.push_back(std::move(out));
}

bool Extractor::skin_streams(const tinygltf::Primitive& p, const std::string& place,
                             const std::vector<std::uint32_t>& used, MeshData& mesh) {
  std::vector<const std::vector<float>*> joint_sets, weight_sets;
  for (std::size_t set = 0;; ++set) {
    const auto j = p.attributes.find("JOINTS_" + std::to_string(set));
    const auto w = p.attributes.find("WEIGHTS_" + std::to_string(set));
    if (j == p.attributes.end() || w == p.attributes.end()) break;
    const std::string at = member(member(place, "attributes"), w->first);
    joint_sets.push_back(decoded(j->second));
    weight_sets.push_back(decoded(w->second, Code::SkinInvalid, at));
    if (!joint_sets.back() || !weight_sets.back()) return false;
  }
  if (joint_sets.empty()) return true;  // validation refused a skin without them
  mesh.joints.resize(used.size());
  mesh.weights.resize(used.size());
  std::vector<std::pair<float, std::uint32_t>> influences;
  bool any_folded = false;
  for (std::size_t slot = 0; slot < used.size(); ++slot) {
    const std::size_t k = used[slot];
    influences.clear();
    for (std::size_t set = 0; set < joint_sets.size(); ++set) {
      if (joint_sets[set]->size() < 4 * (k + 1) || weight_sets[set]->size() < 4 * (k + 1)) {
        r_.error(Code::SkinInvalid, member(place, "attributes"),
                 "JOINTS_" + std::to_string(set) + " or WEIGHTS_" + std::to_string(set) +
                     " holds fewer elements than the primitive has vertices");
        return false;
      }
      for (std::size_t c = 0; c < 4; ++c) {
        const float w = (*weight_sets[set])[4 * k + c];
        if (w < 0.0f) {
          r_.error(Code::SkinInvalid, member(member(place, "attributes"), "WEIGHTS_" + std::to_string(set)),
                   "vertex " + std::to_string(k) + " has the negative weight " + format_number(w));
          return false;
        }
        influences.emplace_back(w, static_cast<std::uint32_t>((*joint_sets[set])[4 * k + c]));
      }
    }
    bool folded = false;
    if (!fold_influences(influences, mesh.joints[slot], mesh.weights[slot], folded)) {
      r_.error(Code::SkinInvalid, place, "vertex " + std::to_string(k) + "'s joint weights sum to 0");
      return false;
    }
    any_folded = any_folded || folded;
  }
  if (any_folded) {
    std::string sets;
    for (std::size_t set = 1; set < joint_sets.size(); ++set) {
      sets += (sets.empty() ? "" : ", ") + ("JOINTS_" + std::to_string(set)) + "/WEIGHTS_" + std::to_string(set);
    }
    r_.warning(Code::WeightsFolded, place, sets + " folded into the 4 largest weights, renormalised");
  }
  return true;
}

bool Extractor::morph_targets(const tinygltf::Primitive& p, std::size_t mesh_index,
                              const std::string& place, const std::vector<std::uint32_t>& used,
                              MeshData& mesh) {
  if (p.targets.empty()) return true;
  const tinygltf::Mesh& gm = m_.meshes[mesh_index];
  // Target names are an exporter convention (extras.targetNames), not glTF; use them when
  // they fit.
  const Json& mesh_json = root_.at("meshes").at(mesh_index);
  const Json* names = nullptr;
  if (const auto extras = mesh_json.find("extras"); extras != mesh_json.end() && extras->is_object()) {
    if (const auto t = extras->find("targetNames");
        t != extras->end() && t->is_array() && t->size() == p.targets.size()) {
      names = &*t;
    }
  }
  for (std::size_t t = 0; t < p.targets.size(); ++t) {
    MeshData::MorphTarget target;
    if (names && (*names)[t].is_string()) target.name = (*names)[t].get<std::string>();
    if (target.name.empty()) target.name = "target " + std::to_string(t);
    if (t < gm.weights.size()) target.default_weight = static_cast<float>(gm.weights[t]);
    for (const char* semantic : {"POSITION", "NORMAL", "TANGENT"}) {
      const auto it = p.targets[t].find(semantic);
      if (it == p.targets[t].end()) continue;
      const std::vector<float>* deltas = decoded(it->second);
      if (!deltas) return false;
      if (deltas->size() < 3 * (std::size_t{used.empty() ? 0 : used.back()} + 1)) {
        r_.error(Code::ModelMalformed, member(item(member(place, "targets"), t), semantic),
                 "holds fewer elements than the primitive has vertices");
        return false;
      }
      std::vector<glm::vec3>& out = semantic[0] == 'P' ? target.positions
                                    : semantic[0] == 'N' ? target.normals
                                                         : target.tangents;
      out.resize(used.size());
      for (std::size_t slot = 0; slot < used.size(); ++slot) {
        const float* d = deltas->data() + 3 * used[slot];
        out[slot] = {d[0], d[1], d[2]};
      }
    }
    mesh.morphs.push_back(std::move(target));
  }
  return true;
}

bool Extractor::build_skins() {
  std::map<std::size_t, int> skin_index;  // glTF skin -> out_.skins
  for (const SkinnedPart& sp : skinned_parts_) {
    const std::string place = item("skins", sp.skin);
    const Json& skin = root_.at("skins").at(sp.skin);
    const Json& joints = skin.at("joints");
    ImportedPart& part = out_.parts[sp.part];
    if (max_joint_[part.mesh] >= static_cast<int>(joints.size())) {
      r_.error(Code::SkinInvalid, item("nodes", sp.node),
               "its mesh uses joint " + std::to_string(max_joint_[part.mesh]) + ", but " + place +
                   " has " + std::to_string(joints.size()) + " joints");
      return false;
    }
    if (const auto it = skin_index.find(sp.skin); it != skin_index.end()) {
      part.skin = it->second;
      continue;
    }
    ImportedSkin out;
    out.name = skin.value("name", "");
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const auto node = as_uint(joints[k]);
      if (!node || *node >= node_index_.size() || node_index_[*node] < 0) {
        r_.error(Code::SkinInvalid, item(member(place, "joints"), k),
                 "is not a node of the scene that shows the skinned mesh");
        return false;
      }
      out.joints.push_back(node_index_[*node]);
    }
    if (const auto s = skin.find("skeleton"); s != skin.end()) {
      const auto node = as_uint(*s);
      if (node && *node < node_index_.size()) out.skeleton = node_index_[*node];
    }
    out.inverse_bind.assign(joints.size(), glm::mat4(1.0f));
    if (const auto ibm = skin.find("inverseBindMatrices"); ibm != skin.end()) {
      const auto accessor = as_uint(*ibm);
      const std::vector<float>* m =
          accessor ? decoded(static_cast<int>(*accessor), Code::SkinInvalid,
                             member(place, "inverseBindMatrices"))
                   : nullptr;
      if (!m) return false;
      if (m->size() < 16 * joints.size()) {
        r_.error(Code::SkinInvalid, member(place, "inverseBindMatrices"),
                 "holds fewer matrices than the skin has joints");
        return false;
      }
      for (std::size_t k = 0; k < joints.size(); ++k) {
        out.inverse_bind[k] = glm::make_mat4(m->data() + 16 * k);
      }
    }
    part.skin = static_cast<int>(out_.skins.size());
    skin_index[sp.skin] = part.skin;
    out_.skins.push_back(std::move(out));
  }
  return true;
}

bool Extractor::read_sampler(const Json& sampler, const std::string& place,
                             std::size_t components, bool rotation, ImportedSampler& out) {
  constexpr Code kBad = Code::AnimationInvalid;
  out.interpolation = interpolation_of(sampler.value("interpolation", "LINEAR"));
  out.components = static_cast<int>(components);
  const auto input = as_uint(sampler.at("input"));
  const auto output = as_uint(sampler.at("output"));
  if (!input || !output) return false;
  const std::vector<float>* times = decoded(static_cast<int>(*input), kBad, member(place, "input"));
  const std::vector<float>* values = decoded(static_cast<int>(*output), kBad, member(place, "output"));
  if (!times || !values) return false;
  if (times->empty()) {
    r_.error(kBad, member(place, "input"), "has no keys");
    return false;
  }
  for (std::size_t k = 0; k < times->size(); ++k) {
    const float t = (*times)[k];
    if (t < 0.0f) {
      r_.error(kBad, place,
               "input time of key " + std::to_string(k) + " is " + format_number(t) +
                   " s; times must not be negative");
      return false;
    }
    if (k > 0 && !(t > (*times)[k - 1])) {
      r_.error(kBad, place,
               "input times do not strictly increase (key " + std::to_string(k) + " at " +
                   format_number(t) + " s after " + format_number((*times)[k - 1]) + " s)");
      return false;
    }
  }
  const bool cubic = out.interpolation == pack::Interpolation::CubicSpline;
  const std::size_t expected = times->size() * components * (cubic ? 3 : 1);
  if (values->size() != expected) {
    r_.error(kBad, place,
             "output holds " + std::to_string(values->size()) + " values for " +
                 std::to_string(times->size()) + " keys of " + std::to_string(components) +
                 " components; " + std::to_string(expected) + " expected");
    return false;
  }
  out.times = *times;
  out.values = *values;
  if (rotation && !cubic) {
    // Slerp needs unit quaternions; glTF requires them, within rounding, which normalising
    // removes. Cubic spline values and tangents are used as authored (the player normalises).
    for (std::size_t k = 0; k < times->size(); ++k) {
      float* q = out.values.data() + 4 * k;
      const float length = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (!(std::abs(length - 1.0f) < 0.01f)) {
        r_.error(kBad, member(place, "output"),
                 "rotation key " + std::to_string(k) + " is not a unit quaternion (length " +
                     format_number(length) + ")");
        return false;
      }
      for (int c = 0; c < 4; ++c) q[c] /= length;
    }
  }
  return true;
}

bool Extractor::build_clips() {
  const auto animations = root_.find("animations");
  if (animations == root_.end()) return true;
  std::set<std::string> names;
  for (std::size_t i = 0; i < animations->size(); ++i) {
    const Json& a = (*animations)[i];
    const std::string place = item("animations", i);
    ImportedClip clip;
    const std::string name = a.value("name", "");
    clip.name = unique_name(name.empty() ? "animation " + std::to_string(i) : name, names);
    const Json& channels = a.at("channels");
    const Json& samplers = a.at("samplers");
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const Json& ch = channels[c];
      const Json& target = ch.at("target");
      const auto node = as_uint(target.value("node", Json()));
      const std::string path = target.value("path", "");
      // A channel without a node (an extension's) or on a node outside the scene animates
      // nothing that is drawn.
      if (!node || *node >= node_index_.size() || node_index_[*node] < 0) continue;
      ImportedChannel out;
      out.node = node_index_[*node];
      std::size_t components = 0;
      if (path == "translation") {
        out.path = pack::ChannelPath::Translation;
        components = 3;
      } else if (path == "rotation") {
        out.path = pack::ChannelPath::Rotation;
        components = 4;
      } else if (path == "scale") {
        out.path = pack::ChannelPath::Scale;
        components = 3;
      } else if (path == "weights") {
        out.path = pack::ChannelPath::Weights;
        const int mesh = m_.nodes[*node].mesh;
        if (mesh >= 0 && static_cast<std::size_t>(mesh) < m_.meshes.size() &&
            !m_.meshes[static_cast<std::size_t>(mesh)].primitives.empty()) {
          components = m_.meshes[static_cast<std::size_t>(mesh)].primitives[0].targets.size();
        }
        if (components == 0) {
          r_.error(Code::AnimationInvalid, member(item(member(place, "channels"), c), "target"),
                   "nodes[" + std::to_string(*node) + "] has no morph targets to weight");
          return false;
        }
      } else {
        continue;  // validation warned
      }
      const auto s = as_uint(ch.at("sampler"));
      if (!s || *s >= samplers.size()) return false;
      const std::string sampler_place = item(member(place, "samplers"), static_cast<std::size_t>(*s));
      if (!read_sampler(samplers.at(static_cast<std::size_t>(*s)), sampler_place, components,
                        out.path == pack::ChannelPath::Rotation, out.sampler)) {
        return false;
      }
      clip.channels.push_back(std::move(out));
    }
    out_.clips.push_back(std::move(clip));
  }
  return true;
}

}  // namespace diorama::gltf
