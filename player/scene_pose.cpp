// The scene pose (pose.h, "The scene pose"): a Poser lays out and precomputes everything that
// does not change with time once per pack, so that posing a frame is a few flat loops over
// plain arrays that never allocate.
//
// The pack has been verified, so every index below is in range; the plans are still built
// defensively (an index that is not where the format puts it is dropped, never followed), so
// the per-frame loops can trust them without checks of their own.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <glm/gtc/type_ptr.hpp>

#include "player/clip_sampling.h"
#include "player/entity_motion.h"
#include "player/pose.h"

namespace diorama::play {

using pack::kNone;

// How an entity's local matrix is made each frame. Fixed: never changes. A lone oscillator on a
// translation or scale component, a lone spin or a lone path is most of what large scenes
// animate; those run the same operations as motion::animate() on precomputed parts (so the
// same values come out) without its general state. Anything else goes through
// motion::animate().
enum class LocalKind : std::uint8_t { Fixed, Oscillate, Spin, Path, General };

// What the world pass reads for every entity, kept small: with 100,000 entities the pass is
// bound by how many bytes it touches. `payload` indexes fixed_locals_, oscillate_plans_ or
// spin_plans_ as `kind` says (General reads the EntityPlan).
struct Poser::LocalPlan {
  LocalKind kind = LocalKind::General;
  pack::AttachKind attach = pack::AttachKind::None;
  std::uint32_t parent = kNone;        // < the entity's index, or kNone
  std::uint32_t attach_index = kNone;  // Tag: index into pack.tags; Node: index into ScenePose::nodes
  std::uint32_t first_animator = 0;
  std::uint32_t animator_count = 0;
  std::uint32_t payload = 0;
};

// The entity's own parts in float, as pose_matrix sees them.
struct Poser::OscillatePlan {
  glm::vec3 translate;
  glm::vec3 scale;
  glm::mat3 rotation;
};

struct Poser::SpinPlan {
  glm::dquat rotation;  // the entity's own, in double as motion::animate() has it
  glm::dvec3 axis;      // unit
  glm::vec3 translate;
  glm::vec3 scale;
};

struct Poser::PathPlan {
  motion::State own;
  motion::PathCache cache;
};

struct Poser::EntityPlan {
  motion::State own;  // the entity's own transform, before its animators
  std::uint32_t model = kNone;         // a model with something to pose inside, or kNone
  std::uint32_t clip = kNone;          // index into clip_plans_ (== pack.clips), or kNone
  std::uint32_t fade_clip = kNone;
  double clip_start = 0.0, clip_speed = 1.0;
  pack::PathMode clip_mode = pack::PathMode::Loop;
  double fade_start = 0.0, fade_duration = 0.0, fade_speed = 1.0;
  pack::PathMode fade_mode = pack::PathMode::Loop;
  std::uint32_t weights_first = 0;  // the entity's nodes' weights in ScenePose::node_weights
  std::uint32_t first_skin_instance = 0;  // skin_instances_ [first, first + count)
  std::uint32_t skin_instance_count = 0;
};

struct Poser::SkinInstance {
  std::uint32_t skin = kNone;  // index into pack.skins
  std::uint32_t joints = 0;    // its first matrix in ScenePose::joints
};

struct Poser::ModelPlan {
  std::uint32_t first_node = 0;  // into pack.nodes
  std::uint32_t node_count = 0;
  std::uint32_t weights_first = 0;  // its nodes' default weights in default_weights_
  std::uint32_t weight_count = 0;
  std::uint32_t frame_count = 0;    // most vertex frames of its parts' meshes; 0: none
  std::uint32_t first_tag = 0;
  std::uint32_t tag_count = 0;
  bool posed = false;  // has nodes, morphs or frames: something to do every frame
};

struct Poser::ClipPlan {
  std::uint32_t first_channel = 0;  // into channel_plans_
  std::uint32_t channel_count = 0;
  double duration = 0.0;
};

struct Poser::ChannelPlan {
  clips::Keys keys;
  pack::ChannelPath path = pack::ChannelPath::Translation;
  std::uint32_t node = kNone;  // within the model (Translation, Rotation, Scale, Weights)
};

struct Poser::JointPlan {
  std::uint32_t node = kNone;  // within the skin's model
  glm::mat4 inverse_bind{1.0f};
};

struct Poser::PartWeightPlan {
  bool dynamic = false;  // ScenePose::node_weights (the part's node) or default_weights_ (fixed)
  std::uint32_t first = 0;
  std::uint32_t count = 0;
};

namespace {

bool inside(std::uint64_t first, std::uint64_t count, std::uint64_t size) {
  return first <= size && count <= size - first;
}

glm::mat4 trs_matrix(const ScenePose::Trs& p) {
  glm::mat4 m = glm::mat4_cast(p.rotation);
  m[0] *= p.scale.x;
  m[1] *= p.scale.y;
  m[2] *= p.scale.z;
  m[3] = glm::vec4(p.translate, 1.0f);
  return m;
}

float round_frame(float v, std::uint32_t frame_count) {
  const float r = std::nearbyint(v);
  return std::clamp(r, 0.0f, float(frame_count - 1));
}

// The largest |w| of the non-zero weights, at most kMaxActiveMorphTargets, as pose.h says.
ActiveMorphs active_morphs(const float* w, std::uint32_t n) {
  ActiveMorphs out;
  constexpr std::uint32_t kMax = pack::kMaxActiveMorphTargets;
  for (std::uint32_t i = 0; i < n; ++i) {
    const float m = std::abs(w[i]);
    if (!(m > 0.0f)) continue;
    // Insertion into the sorted list: equal magnitudes keep index order (the earlier stays first).
    std::uint32_t at = out.count;
    while (at > 0 && std::abs(out.weight[at - 1]) < m) --at;
    if (at >= kMax) continue;
    const std::uint32_t last = std::min(out.count, kMax - 1);
    for (std::uint32_t k = last; k > at; --k) {
      out.index[k] = out.index[k - 1];
      out.weight[k] = out.weight[k - 1];
    }
    out.index[at] = i;
    out.weight[at] = w[i];
    out.count = std::min(out.count + 1, kMax);
  }
  return out;
}

}  // namespace

Poser::~Poser() = default;
Poser::Poser(Poser&&) noexcept = default;

Poser::Poser(const pack::PackView& pack) : pack_(pack) {
  const std::uint64_t anim_size = pack.anim_data.size();
  const float* anim = pack.anim_data.data();

  // Nodes: rest TRS and parents within their model.
  rest_.resize(pack.nodes.size());
  node_parent_.assign(pack.nodes.size(), kNone);
  node_weight_layout_.assign(pack.nodes.size(), NodeWeights{});
  for (std::size_t i = 0; i < pack.nodes.size(); ++i) {
    const pack::NodeRecord& n = pack.nodes[i];
    const glm::dquat q = unit_quaternion(n.rotation);
    rest_[i] = {glm::make_vec3(n.translate.data()), glm::quat(q), glm::make_vec3(n.scale.data())};
  }

  // Models.
  model_plans_.resize(pack.models.size());
  for (std::size_t m = 0; m < pack.models.size(); ++m) {
    const pack::ModelRecord& rec = pack.models[m];
    ModelPlan& plan = model_plans_[m];
    if (inside(rec.first_node, rec.node_count, pack.nodes.size())) {
      plan.first_node = rec.first_node;
      plan.node_count = rec.node_count;
    }
    if (inside(rec.first_tag, rec.tag_count, pack.tags.size())) {
      plan.first_tag = rec.first_tag;
      plan.tag_count = rec.tag_count;
    }
    for (std::uint32_t i = 0; i < plan.node_count; ++i) {
      const std::uint32_t parent = pack.nodes[plan.first_node + i].parent;
      if (parent >= plan.first_node && parent < plan.first_node + i) node_parent_[plan.first_node + i] = parent - plan.first_node;
    }
    // Each node's weight count: the most morph targets of the meshes of the parts on it.
    std::vector<std::uint32_t> counts(plan.node_count, 0);
    bool morphs = false;
    if (inside(rec.first_part, rec.part_count, pack.parts.size())) {
      for (std::uint32_t k = 0; k < rec.part_count; ++k) {
        const pack::PartRecord& part = pack.parts[rec.first_part + k];
        if (part.mesh >= pack.meshes.size()) continue;
        const pack::MeshRecord& mesh = pack.meshes[part.mesh];
        if (mesh.morph_count > 0 && inside(mesh.first_morph, mesh.morph_count, pack.morphs.size())) morphs = true;
        if (mesh.frame_count > 0) plan.frame_count = std::max(plan.frame_count, mesh.frame_count);
        if (part.node >= plan.first_node && part.node - plan.first_node < plan.node_count &&
            mesh.morph_count <= pack::kMaxMorphTargets) {
          std::uint32_t& c = counts[part.node - plan.first_node];
          c = std::max(c, mesh.morph_count);
        }
      }
    }
    plan.weights_first = static_cast<std::uint32_t>(default_weights_.size());
    for (std::uint32_t i = 0; i < plan.node_count; ++i) {
      const std::uint32_t node = plan.first_node + i;
      const pack::NodeRecord& n = pack.nodes[node];
      const bool own = n.weight_count > 0 && n.weight_count <= pack::kMaxMorphTargets &&
                       inside(n.weights_offset, n.weight_count, anim_size);
      const std::uint32_t count = std::max(counts[i], own ? n.weight_count : 0u);
      node_weight_layout_[node] = {static_cast<std::uint32_t>(default_weights_.size()) - plan.weights_first, count};
      for (std::uint32_t w = 0; w < count; ++w) {
        float value = 0.0f;
        if (own) {
          value = w < n.weight_count ? anim[n.weights_offset + w] : 0.0f;
        } else {
          // The first part on this node whose mesh has target w gives its default.
          for (std::uint32_t k = 0; k < rec.part_count; ++k) {
            const pack::PartRecord& part = pack.parts[rec.first_part + k];
            if (part.node != node || part.mesh >= pack.meshes.size()) continue;
            const pack::MeshRecord& mesh = pack.meshes[part.mesh];
            if (w < mesh.morph_count && inside(mesh.first_morph, mesh.morph_count, pack.morphs.size())) {
              value = pack.morphs[mesh.first_morph + w].default_weight;
              break;
            }
          }
        }
        default_weights_.push_back(value);
      }
    }
    plan.weight_count = static_cast<std::uint32_t>(default_weights_.size()) - plan.weights_first;
    plan.posed = plan.node_count > 0 || morphs || plan.frame_count > 0;
    max_model_nodes_ = std::max(max_model_nodes_, plan.node_count);
    max_model_weights_ = std::max(max_model_weights_, plan.weight_count);
  }

  // Clips and their channels.
  std::vector<std::uint32_t> clip_model(pack.clips.size(), kNone);
  for (std::size_t m = 0; m < pack.models.size(); ++m) {
    const pack::ModelRecord& rec = pack.models[m];
    if (!inside(rec.first_clip, rec.clip_count, pack.clips.size())) continue;
    for (std::uint32_t c = 0; c < rec.clip_count; ++c) clip_model[rec.first_clip + c] = static_cast<std::uint32_t>(m);
  }
  clip_plans_.resize(pack.clips.size());
  std::vector<std::pair<std::size_t, std::size_t>> unit_offsets;  // channel plan, offset into unit keys
  for (std::size_t c = 0; c < pack.clips.size(); ++c) {
    const pack::ClipRecord& rec = pack.clips[c];
    ClipPlan& plan = clip_plans_[c];
    plan.first_channel = static_cast<std::uint32_t>(channel_plans_.size());
    plan.duration = std::isfinite(rec.duration) && rec.duration > 0.0f ? double(rec.duration) : 0.0;
    if (!inside(rec.first_channel, rec.channel_count, pack.channels.size())) continue;
    // Node indices are made relative to the model that owns the clip.
    const std::uint32_t owner = clip_model[c];
    const std::uint32_t model_first_node = owner != kNone ? model_plans_[owner].first_node : 0;
    const std::uint32_t model_node_count = owner != kNone ? model_plans_[owner].node_count : 0;
    for (std::uint32_t k = 0; k < rec.channel_count; ++k) {
      const pack::ChannelRecord& ch = pack.channels[rec.first_channel + k];
      if (ch.sampler >= pack.samplers.size() || ch.path >= pack::kChannelPathCount) continue;
      const pack::SamplerRecord& s = pack.samplers[ch.sampler];
      const auto path = static_cast<pack::ChannelPath>(ch.path);
      const std::uint32_t want = path == pack::ChannelPath::Rotation ? 4
                                 : path == pack::ChannelPath::VertexFrame ? 1
                                 : path == pack::ChannelPath::Weights ? s.components : 3;
      if (s.key_count == 0 || s.components != want || s.components == 0 ||
          s.components > pack::kMaxMorphTargets || s.interpolation >= pack::kInterpolationCount) {
        continue;
      }
      const auto interpolation = static_cast<pack::Interpolation>(s.interpolation);
      const std::uint64_t values = std::uint64_t(s.key_count) * s.components *
                                   (interpolation == pack::Interpolation::CubicSpline ? 3 : 1);
      if (!inside(s.input_offset, s.key_count, anim_size) || !inside(s.output_offset, values, anim_size)) continue;
      ChannelPlan plan_ch;
      plan_ch.keys = {anim + s.input_offset, anim + s.output_offset, s.key_count, s.components, interpolation};
      plan_ch.path = path;
      if (path == pack::ChannelPath::Rotation && interpolation != pack::Interpolation::CubicSpline) {
        // Normalised here once rather than twice per sample; pointed at once the copy is complete.
        unit_offsets.emplace_back(channel_plans_.size(), unit_rotation_keys_.size());
        for (std::uint32_t key = 0; key < s.key_count; ++key) {
          const float* q = anim + s.output_offset + std::size_t(key) * 4;
          const glm::quat u = glm::quat(unit_quaternion({q[0], q[1], q[2], q[3]}));
          unit_rotation_keys_.insert(unit_rotation_keys_.end(), {u.x, u.y, u.z, u.w});
        }
      }
      if (path != pack::ChannelPath::VertexFrame) {
        if (!(ch.node >= model_first_node && ch.node - model_first_node < model_node_count)) continue;
        plan_ch.node = ch.node - model_first_node;
      }
      channel_plans_.push_back(plan_ch);
    }
    plan.channel_count = static_cast<std::uint32_t>(channel_plans_.size()) - plan.first_channel;
  }

  std::vector<std::size_t> segment_offsets;
  for (const auto& [channel, offset] : unit_offsets) {
    clips::Keys& keys = channel_plans_[channel].keys;
    keys.values = unit_rotation_keys_.data() + offset;
    keys.unit = true;
    segment_offsets.push_back(rotation_segments_.size());
    if (keys.interpolation != pack::Interpolation::Linear) continue;
    for (std::uint32_t k = 0; k + 1 < keys.count; ++k) {
      const float* a = keys.values + std::size_t(k) * 4;
      const float* b = a + 4;
      const auto seg = clips::slerp_segment({a[3], a[0], a[1], a[2]}, {b[3], b[0], b[1], b[2]});
      rotation_segments_.insert(rotation_segments_.end(), seg.begin(), seg.end());
    }
  }
  for (std::size_t i = 0; i < unit_offsets.size(); ++i) {
    clips::Keys& keys = channel_plans_[unit_offsets[i].first].keys;
    if (keys.interpolation == pack::Interpolation::Linear && keys.count > 1) {
      keys.segments = rotation_segments_.data() + segment_offsets[i];
    }
  }

  // Joints, relative to their skin's model.
  joint_plans_.resize(pack.joints.size());
  for (const pack::ModelRecord& m : pack.models) {
    if (!inside(m.first_skin, m.skin_count, pack.skins.size())) continue;
    for (std::uint32_t s = 0; s < m.skin_count; ++s) {
      const pack::SkinRecord& skin = pack.skins[m.first_skin + s];
      if (!inside(skin.first_joint, skin.joint_count, pack.joints.size())) continue;
      for (std::uint32_t j = 0; j < skin.joint_count; ++j) {
        const pack::JointRecord& joint = pack.joints[skin.first_joint + j];
        JointPlan& jp = joint_plans_[skin.first_joint + j];
        jp.inverse_bind = glm::make_mat4(joint.inverse_bind.data());
        if (joint.node >= m.first_node && joint.node - m.first_node < m.node_count) jp.node = joint.node - m.first_node;
      }
    }
  }

  // Entities: their own transform, clips, and their slots in a ScenePose.
  entities_.resize(pack.entities.size());
  entity_plans_.resize(pack.entities.size());
  locals_.resize(pack.entities.size());
  std::uint32_t node_total = 0;
  for (std::size_t e = 0; e < pack.entities.size(); ++e) {
    const pack::EntityRecord& rec = pack.entities[e];
    EntityPlan& plan = entity_plans_[e];
    LocalPlan& local = locals_[e];
    EntitySlots& slots = entities_[e];
    plan.own = motion::own_state(rec);
    if (inside(rec.first_animator, rec.animator_count, pack.animators.size())) {
      local.first_animator = rec.first_animator;
      local.animator_count = rec.animator_count;
    }
    if (local.animator_count == 0) {
      local.kind = LocalKind::Fixed;
      local.payload = static_cast<std::uint32_t>(fixed_locals_.size());
      fixed_locals_.push_back(pose_matrix(local_pose(pack, static_cast<std::uint32_t>(e), 0.0)));
    } else if (local.animator_count == 1) {
      const pack::AnimatorRecord& a = pack.animators[local.first_animator];
      const auto kind = static_cast<pack::AnimatorKind>(a.kind);
      const auto channel = static_cast<pack::Channel>(a.channel);
      const glm::vec3 translate(plan.own.translate), scale(plan.own.scale);
      if (kind == pack::AnimatorKind::Oscillate && a.component <= 2 &&
          (channel == pack::Channel::Translate || channel == pack::Channel::Scale)) {
        local.kind = LocalKind::Oscillate;
        local.payload = static_cast<std::uint32_t>(oscillate_plans_.size());
        oscillate_plans_.push_back({translate, scale, glm::mat3_cast(glm::quat(plan.own.rotation))});
      } else if (kind == pack::AnimatorKind::Spin) {
        const glm::dvec3 axis(a.axis[0], a.axis[1], a.axis[2]);
        const double length = glm::length(axis);
        // A zero axis does not spin (General posing leaves the rotation); a real one takes the
        // fast way.
        if (length > 0.0) {
          local.kind = LocalKind::Spin;
          local.payload = static_cast<std::uint32_t>(spin_plans_.size());
          spin_plans_.push_back({plan.own.rotation, axis / length, translate, scale});
        }
      }
    }
    if (local.animator_count == 1 && static_cast<pack::AnimatorKind>(pack.animators[local.first_animator].kind) ==
                                         pack::AnimatorKind::Path) {
      local.kind = LocalKind::Path;
      local.payload = static_cast<std::uint32_t>(path_plans_.size());
      path_plans_.push_back({plan.own, motion::make_path_cache(pack, pack.animators[local.first_animator])});
    }
    if (local.kind == LocalKind::General) {
      local.payload = static_cast<std::uint32_t>(general_own_.size());
      general_own_.push_back(plan.own);
    }
    local.parent = rec.parent < e ? rec.parent : kNone;
    if (rec.model >= pack.models.size()) continue;
    const pack::ModelRecord& model = pack.models[rec.model];
    const ModelPlan& mplan = model_plans_[rec.model];
    slots.first_part = static_cast<std::uint32_t>(parts_.size());
    slots.part_count = inside(model.first_part, model.part_count, pack.parts.size()) ? model.part_count : 0;
    if (mplan.node_count > 0) {
      slots.first_node = node_total;
      slots.node_count = mplan.node_count;
      for (std::uint32_t i = 0; i < mplan.node_count; ++i) {
        NodeWeights w = node_weight_layout_[mplan.first_node + i];
        w.first += weight_total_;
        node_weights_.push_back(w);
      }
      node_total += mplan.node_count;
    }
    plan.weights_first = weight_total_;
    weight_total_ += mplan.weight_count;
    auto own_clip = [&](std::uint32_t clip) {
      return clip >= model.first_clip && clip - model.first_clip < model.clip_count && clip < clip_plans_.size() ? clip
                                                                                                                : kNone;
    };
    if (mplan.posed) {
      posed_entities_.push_back(static_cast<std::uint32_t>(e));
      plan.model = rec.model;
      plan.clip = own_clip(rec.clip);
      plan.fade_clip = own_clip(rec.fade_clip);
      plan.clip_start = rec.clip_start;
      plan.clip_speed = rec.clip_speed;
      plan.clip_mode = rec.clip_mode < pack::kPathModeCount ? static_cast<pack::PathMode>(rec.clip_mode) : pack::PathMode::Loop;
      plan.fade_start = rec.fade_start;
      plan.fade_duration = std::max(0.0f, rec.fade_duration);
      plan.fade_speed = rec.fade_speed;
      plan.fade_mode = rec.fade_mode < pack::kPathModeCount ? static_cast<pack::PathMode>(rec.fade_mode) : pack::PathMode::Loop;
    }
    plan.first_skin_instance = static_cast<std::uint32_t>(skin_instances_.size());
    for (std::uint32_t k = 0; k < slots.part_count; ++k) {
      const std::uint32_t p = model.first_part + k;
      const pack::PartRecord& part = pack.parts[p];
      PartSlot slot;
      slot.entity = static_cast<std::uint32_t>(e);
      slot.part = p;
      if (part.node >= mplan.first_node && part.node - mplan.first_node < mplan.node_count) {
        slot.node = slots.first_node + (part.node - mplan.first_node);
      }
      if (part.skin >= model.first_skin && part.skin - model.first_skin < model.skin_count &&
          part.skin < pack.skins.size() && mplan.node_count > 0) {
        const pack::SkinRecord& skin = pack.skins[part.skin];
        if (inside(skin.first_joint, skin.joint_count, pack.joints.size())) {
          // Parts of one entity on the same skin (a glTF mesh's primitives) share its matrices.
          const auto begin = skin_instances_.begin() + plan.first_skin_instance;
          const auto known = std::find_if(begin, skin_instances_.end(),
                                          [&](const SkinInstance& si) { return si.skin == part.skin; });
          if (known != skin_instances_.end()) {
            slot.joints = known->joints;
          } else {
            slot.joints = joint_total_;
            skin_instances_.push_back({part.skin, joint_total_});
            ++plan.skin_instance_count;
            joint_total_ += skin.joint_count;
          }
          slot.joint_count = skin.joint_count;
        }
      }
      if (part.mesh < pack.meshes.size()) {
        const pack::MeshRecord& mesh = pack.meshes[part.mesh];
        if (mesh.morph_count > 0 && mesh.morph_count <= pack::kMaxMorphTargets &&
            inside(mesh.first_morph, mesh.morph_count, pack.morphs.size())) {
          slot.morphs = morph_total_++;
          PartWeightPlan wp;
          if (slot.node != kNone) {
            const NodeWeights& nw = node_weights_[slot.node];
            wp = {true, nw.first, std::min(nw.count, mesh.morph_count)};
          } else {
            wp.first = static_cast<std::uint32_t>(default_weights_.size());
            wp.count = mesh.morph_count;
            for (std::uint32_t w = 0; w < mesh.morph_count; ++w) {
              default_weights_.push_back(pack.morphs[mesh.first_morph + w].default_weight);
            }
          }
          part_weights_.push_back(wp);
        }
        if (mesh.frame_count > 0) slot.frames = frame_total_++;
      }
      parts_.push_back(slot);
    }
  }

  // Attachments, once every entity's slots are known.
  for (std::size_t e = 0; e < pack.entities.size(); ++e) {
    const pack::EntityRecord& rec = pack.entities[e];
    LocalPlan& plan = locals_[e];
    if (plan.parent == kNone) continue;
    const std::uint32_t parent_model = pack.entities[plan.parent].model;
    if (parent_model >= pack.models.size()) continue;
    const ModelPlan& mp = model_plans_[parent_model];
    const auto kind = static_cast<pack::AttachKind>(rec.attach_kind);
    if (kind == pack::AttachKind::Tag && rec.attach_index >= mp.first_tag &&
        rec.attach_index - mp.first_tag < mp.tag_count) {
      const pack::TagRecord& tag = pack.tags[rec.attach_index];
      if (tag.frame_count > 0 && inside(tag.data_offset, std::uint64_t(tag.frame_count) * 12, anim_size)) {
        plan.attach = kind;
        plan.attach_index = rec.attach_index;
      }
    } else if (kind == pack::AttachKind::Node && rec.attach_index >= mp.first_node &&
               rec.attach_index - mp.first_node < mp.node_count) {
      plan.attach = kind;
      plan.attach_index = entities_[plan.parent].first_node + (rec.attach_index - mp.first_node);
    }
  }
}

ScenePose Poser::make_pose() const {
  ScenePose p;
  const std::size_t entities = pack_.entities.size();
  p.world.resize(entities);
  std::size_t nodes = 0;
  for (const EntitySlots& s : entities_) nodes += s.node_count;
  p.nodes.resize(nodes);
  p.joints.resize(joint_total_);
  p.morphs.resize(morph_total_);
  p.frames.resize(frame_total_);
  p.node_weights.resize(weight_total_);
  p.entity_frames.resize(entities);
  p.scratch_a.resize(max_model_nodes_);
  p.scratch_b.resize(max_model_nodes_);
  p.scratch_weights.resize(2 * std::size_t(max_model_weights_) + pack::kMaxMorphTargets);
  return p;
}

namespace {

// What one clip sample writes: node TRS, the model's node weights and its vertex frame.
struct Target {
  ScenePose::Trs* trs;
  float* weights;
  FrameBlend frame;
};

}  // namespace

glm::mat4 Poser::part_matrix(const ScenePose& pose, const PartSlot& slot) const {
  if (slot.joints != kNone) return glm::mat4(1.0f);
  const glm::mat4 transform = glm::make_mat4(pack_.parts[slot.part].transform.data());
  return slot.node != kNone ? pose.nodes[slot.node] * transform : transform;
}

glm::mat4 Poser::tag_matrix(const ScenePose& pose, std::uint32_t e, std::uint32_t tag) const {
  if (e >= pack_.entities.size() || tag >= pack_.tags.size() || e >= pose.entity_frames.size()) return glm::mat4(1.0f);
  const std::uint32_t model = pack_.entities[e].model;
  if (model >= model_plans_.size()) return glm::mat4(1.0f);
  const ModelPlan& mp = model_plans_[model];
  if (!(tag >= mp.first_tag && tag - mp.first_tag < mp.tag_count)) return glm::mat4(1.0f);
  const pack::TagRecord& rec = pack_.tags[tag];
  if (rec.frame_count == 0 || !inside(rec.data_offset, std::uint64_t(rec.frame_count) * 12, pack_.anim_data.size())) {
    return glm::mat4(1.0f);
  }
  const FrameBlend& f = pose.entity_frames[e];
  const float* a = pack_.anim_data.data() + rec.data_offset + std::size_t(std::min(f.a, rec.frame_count - 1)) * 12;
  const float* b = pack_.anim_data.data() + rec.data_offset + std::size_t(std::min(f.b, rec.frame_count - 1)) * 12;
  const auto mix3 = [&](int at) {
    const glm::vec3 x(a[at], a[at + 1], a[at + 2]), y(b[at], b[at + 1], b[at + 2]);
    return x + (y - x) * f.fraction;
  };
  const auto axis = [&](int at) {
    const glm::vec3 v = mix3(at);
    const float length = glm::length(v);
    return length > 0.0f ? v / length : v;
  };
  glm::mat4 m(1.0f);
  m[0] = glm::vec4(axis(3), 0.0f);
  m[1] = glm::vec4(axis(6), 0.0f);
  m[2] = glm::vec4(axis(9), 0.0f);
  m[3] = glm::vec4(mix3(0), 1.0f);
  return m;
}

void Poser::pose(double t, ScenePose& out) const {
  if (out.world.size() != pack_.entities.size() || out.nodes.size() != node_weights_.size() ||
      out.joints.size() != joint_total_ || out.morphs.size() != morph_total_ || out.frames.size() != frame_total_ ||
      out.node_weights.size() != weight_total_ || out.entity_frames.size() != pack_.entities.size() ||
      out.scratch_a.size() < max_model_nodes_ || out.scratch_b.size() < max_model_nodes_ ||
      out.scratch_weights.size() < 2 * std::size_t(max_model_weights_)) {
    out = make_pose();
  }
  out.time = t;

  // Clip `clip` of the model `mp` at scene time t, with its playback, into `target`.
  const auto apply_clip = [&](const ModelPlan& mp, std::uint32_t clip, double start, double speed, pack::PathMode mode,
                              Target& target) {
    const ClipPlan& cp = clip_plans_[clip];
    const double c = clips::clip_time(t, start, speed, mode, cp.duration);
    float values[pack::kMaxMorphTargets];
    for (std::uint32_t k = 0; k < cp.channel_count; ++k) {
      const ChannelPlan& ch = channel_plans_[cp.first_channel + k];
      const clips::Spot spot = clips::locate(ch.keys, c);
      switch (ch.path) {
        case pack::ChannelPath::Translation:
          clips::sample(ch.keys, spot, values);
          target.trs[ch.node].translate = glm::vec3(values[0], values[1], values[2]);
          break;
        case pack::ChannelPath::Scale:
          clips::sample(ch.keys, spot, values);
          target.trs[ch.node].scale = glm::vec3(values[0], values[1], values[2]);
          break;
        case pack::ChannelPath::Rotation:
          target.trs[ch.node].rotation = clips::sample_rotation(ch.keys, spot);
          break;
        case pack::ChannelPath::Weights: {
          const NodeWeights& layout = node_weight_layout_[mp.first_node + ch.node];
          if (layout.count == 0) break;
          clips::sample(ch.keys, spot, values);
          const std::uint32_t n = std::min(layout.count, ch.keys.components);
          std::copy(values, values + n, target.weights + layout.first);
          break;
        }
        case pack::ChannelPath::VertexFrame: {
          if (mp.frame_count == 0) break;
          const bool blend = spot.k0 != spot.k1 && ch.keys.interpolation != pack::Interpolation::Step;
          const auto frame = [&](std::uint32_t key) {
            return static_cast<std::uint32_t>(round_frame(clips::key_value(ch.keys, key, 0), mp.frame_count));
          };
          target.frame.a = frame(spot.k0);
          target.frame.b = blend ? frame(spot.k1) : target.frame.a;
          target.frame.fraction = blend ? spot.s : 0.0f;
          break;
        }
      }
    }
  };

  // Inside the models: nodes, joints, weights and frames. No world matrix is needed here, so
  // this runs before the world pass, which then finds every parent's tags and nodes posed.
  for (const std::uint32_t e : posed_entities_) {
    const EntityPlan& plan = entity_plans_[e];
    const ModelPlan& mp = model_plans_[plan.model];
    const EntitySlots& slots = entities_[e];
    Target a{out.scratch_a.data(), out.scratch_weights.data(), {}};
    std::copy_n(rest_.begin() + mp.first_node, mp.node_count, a.trs);
    std::copy_n(default_weights_.begin() + mp.weights_first, mp.weight_count, a.weights);
    double w = 0.0;
    if (plan.fade_clip != kNone && t >= plan.fade_start) {
      w = plan.fade_duration > 0.0 ? std::min(1.0, (t - plan.fade_start) / plan.fade_duration) : 1.0;
    }
    if (w < 1.0 && plan.clip != kNone) apply_clip(mp, plan.clip, plan.clip_start, plan.clip_speed, plan.clip_mode, a);
    if (w > 0.0) {
      Target b{out.scratch_b.data(), out.scratch_weights.data() + max_model_weights_, {}};
      std::copy_n(rest_.begin() + mp.first_node, mp.node_count, b.trs);
      std::copy_n(default_weights_.begin() + mp.weights_first, mp.weight_count, b.weights);
      apply_clip(mp, plan.fade_clip, plan.fade_start, plan.fade_speed, plan.fade_mode, b);
      if (w >= 1.0) {
        a = b;
      } else {
        const float f = static_cast<float>(w);
        for (std::uint32_t i = 0; i < mp.node_count; ++i) {
          ScenePose::Trs& x = a.trs[i];
          const ScenePose::Trs& y = b.trs[i];
          x.translate += (y.translate - x.translate) * f;
          x.scale += (y.scale - x.scale) * f;
          x.rotation = clips::slerp_shortest(x.rotation, y.rotation, f);
        }
        for (std::uint32_t i = 0; i < mp.weight_count; ++i) a.weights[i] += (b.weights[i] - a.weights[i]) * f;
        if (w >= 0.5) a.frame = b.frame;
      }
    }
    // Nodes: parents come before their children within a model.
    glm::mat4* nodes = out.nodes.data() + (slots.node_count > 0 ? slots.first_node : 0);
    for (std::uint32_t i = 0; i < mp.node_count; ++i) {
      const glm::mat4 local = trs_matrix(a.trs[i]);
      const std::uint32_t parent = node_parent_[mp.first_node + i];
      nodes[i] = parent != kNone ? nodes[parent] * local : local;
    }
    for (std::uint32_t k = 0; k < plan.skin_instance_count; ++k) {
      const SkinInstance& si = skin_instances_[plan.first_skin_instance + k];
      const pack::SkinRecord& skin = pack_.skins[si.skin];
      glm::mat4* joints = out.joints.data() + si.joints;
      const JointPlan* jp = joint_plans_.data() + skin.first_joint;
      for (std::uint32_t j = 0; j < skin.joint_count; ++j) {
        joints[j] = jp[j].node != kNone ? nodes[jp[j].node] * jp[j].inverse_bind : jp[j].inverse_bind;
      }
    }
    std::copy_n(a.weights, mp.weight_count, out.node_weights.begin() + plan.weights_first);
    out.entity_frames[e] = a.frame;
    for (std::uint32_t k = 0; k < slots.part_count; ++k) {
      const PartSlot& slot = parts_[slots.first_part + k];
      if (slot.morphs != kNone) {
        const PartWeightPlan& wp = part_weights_[slot.morphs];
        const float* weights = wp.dynamic ? out.node_weights.data() + wp.first : default_weights_.data() + wp.first;
        out.morphs[slot.morphs] = active_morphs(weights, wp.count);
      }
      if (slot.frames != kNone) {
        const std::uint32_t count = pack_.meshes[pack_.parts[slot.part].mesh].frame_count;
        FrameBlend f = a.frame;
        f.a = std::min(f.a, count - 1);
        f.b = std::min(f.b, count - 1);
        out.frames[slot.frames] = f;
      }
    }
  }

  // World matrices, parents first.
  for (std::size_t e = 0; e < locals_.size(); ++e) {
    const LocalPlan& plan = locals_[e];
    glm::mat4 local;
    switch (plan.kind) {
      case LocalKind::Fixed: local = fixed_locals_[plan.payload]; break;
      case LocalKind::Oscillate: {
        const OscillatePlan& o = oscillate_plans_[plan.payload];
        const pack::AnimatorRecord& a = pack_.animators[plan.first_animator];
        glm::vec3 translate = o.translate, scale = o.scale;
        const float value = static_cast<float>(motion::oscillation(a, t));
        (static_cast<pack::Channel>(a.channel) == pack::Channel::Translate ? translate : scale)[a.component] = value;
        local = motion::compose(translate, o.rotation, scale);
        break;
      }
      case LocalKind::Spin: {
        const SpinPlan& sp = spin_plans_[plan.payload];
        const pack::AnimatorRecord& a = pack_.animators[plan.first_animator];
        const glm::dquat q = motion::spin_rotation(a, sp.axis, sp.rotation, t);
        local = motion::compose(sp.translate, glm::mat3_cast(glm::quat(q)), sp.scale);
        break;
      }
      case LocalKind::Path: {
        const PathPlan& path = path_plans_[plan.payload];
        motion::State s = path.own;
        motion::path_cached(path.cache, t, s);
        local = pose_matrix(EntityPose{glm::vec3(s.translate), glm::quat(s.rotation), glm::vec3(s.scale)});
        break;
      }
      case LocalKind::General: {
        motion::State s = general_own_[plan.payload];
        motion::animate(pack_, plan.first_animator, plan.animator_count, t, s);
        local = pose_matrix(EntityPose{glm::vec3(s.translate), glm::quat(s.rotation), glm::vec3(s.scale)});
        break;
      }
    }
    if (plan.parent == kNone) {
      out.world[e] = local;
      continue;
    }
    switch (plan.attach) {
      case pack::AttachKind::None: out.world[e] = out.world[plan.parent] * local; break;
      case pack::AttachKind::Tag:
        out.world[e] = out.world[plan.parent] * tag_matrix(out, plan.parent, plan.attach_index) * local;
        break;
      case pack::AttachKind::Node: out.world[e] = out.world[plan.parent] * out.nodes[plan.attach_index] * local; break;
    }
  }
}

}  // namespace diorama::play
