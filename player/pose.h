// Posing a verified pack at a scene time: the scene clock, every entity's animators and its
// parent chain, and inside each model its clips: node hierarchies, skins, morph weights and
// vertex frames. Plain math on the pack's records; no GL. Every function is pure: the same
// pack and time give bit-identical results.
//
// Time enters in double: angles and cosines of `frequency * t` keep their precision however
// long a scene runs (the fractional cycle is taken before multiplying by 2*pi), and a clip's
// time is wrapped in double before it meets its float keys. Results are handed back in float,
// as the renderer uses them.
//
// Two layers:
//  - local_pose / pose_matrix / pose_entities: one entity's animated transform, and every
//    entity's world matrix. What rigid scenes have always used; kept bit-identical.
//  - Poser / ScenePose: everything the renderer draws with, for a whole pack, built once per
//    pack and filled per frame without allocating (see "The scene pose" below).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "pack/pack_contents.h"

namespace diorama::play {

namespace motion {
struct State;  // player/entity_motion.h
}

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
//   - an oscillator (or expression) on Rotate replaces one angle of the triple and rebuilds
//     the quaternion from it (R = Rz * Ry * Rx); the triple stays, so several rotate
//     oscillators compose as they would on the entity's own angles;
//   - a spin, a path with a rotate track or `orient: along_path`, sets a general rotation and
//     drops the triple;
//   - an oscillator on Rotate that finds no triple first decomposes the current rotation into
//     one (x and z in [-180, 180], y in [-90, 90]; at y = +-90 the split between x and z is
//     arbitrary but reproduces the rotation), then replaces the angle as above.
// So put rotate oscillators before spins and rotate paths: after one, the angles they replace
// are those of the decomposition, which need not be the ones the scene was written with.
//
// The version 3 animators follow pack_format.h's AnimatorRecord: an expression replaces one
// component like an oscillator, except that a value that is not finite (NaN or infinite, as
// 1 / sin(t) at t = 0) leaves the component as the animators before it left it; a ballistic
// animator moves the translation from where the animators before it put it; a path
// interpolates its translation track as `interpolation` says with each key's easing, and with
// orient AlongPath faces its -z along the direction of travel (y up).
//
// Quaternions from the pack (entity rotation, rotate keys) are normalised; a zero one is the
// identity. A spin axis is normalised; a zero axis does not spin.
EntityPose local_pose(const pack::PackView& pack, std::uint32_t entity, double t);

// T * R * S of a pose.
glm::mat4 pose_matrix(const EntityPose& pose);

// World-from-entity matrices of every entity at time t, parents first (a verified pack lists
// parents before children). `world` is resized to the entity count. An entity whose parent is
// not before it (never in a verified pack) is treated as a root. Attachments (tags, nodes) are
// not followed here: that needs the models' poses, which Poser computes.
void pose_entities(const pack::PackView& pack, double t, std::vector<glm::mat4>& world);

// A pack quaternion (x, y, z, w) as a unit glm quaternion; the identity when it is zero.
glm::dquat unit_quaternion(const std::array<float, 4>& xyzw);

// ---------------------------------------------------------------------------------------------
// The scene pose
//
// A Poser is built once per verified pack (it keeps a reference to the PackView, which must
// outlive it) and lays out, for every entity, where its posed data goes in a ScenePose. Then
// Poser::pose(t, pose) fills the ScenePose for scene time t, reusing its buffers: after
// make_pose() it never allocates.
//
// What a ScenePose holds at time t:
//   world   per entity: world-from-entity. world = parent_world * attach * local, where attach
//           is the identity (AttachKind None), the parent model's tag at its current vertex
//           frame (Tag), or the parent's posed node, model-from-node (Node).
//   nodes   per entity whose model has nodes, per node of that model: model-from-node, the
//           node's T * R * S (rest values, or the clips' sampled ones) times its parent's.
//   joints  per skin used by such an entity's parts (parts on one skin share a range), per
//           joint of the skin: the skinning matrix joint_model * inverse_bind, in model space.
//           A vertex is drawn at world * sum_i w_i * joints[j_i] * p (the renderer multiplies
//           by the entity's world).
//   morphs  per part whose mesh has morph targets: the active weights, at most
//           kMaxActiveMorphTargets of them, the largest in magnitude of the non-zero ones.
//   frames  per part whose mesh has vertex frames: the two frames to blend and the fraction.
//
// Clips. An entity with a clip samples it at clip time c (pack_format.h, EntityRecord): every
// channel's sampler at c, STEP, LINEAR (slerp on the shorter arc for rotations, renormalised)
// or CUBICSPLINE (glTF's Hermite form, tangents scaled by the key interval; rotations
// normalised after). Before a sampler's first key it holds the first value, after its last the
// last. A node no channel drives keeps its rest TRS; a morph weight no channel drives keeps
// the node's default weights (NodeRecord weights, else its mesh's MorphTargetRecord defaults).
//
// Cross-fade. From fade_start for fade_duration seconds the entity blends from `clip` (or the
// rest pose when it has none) to `fade_clip` with w = (t - fade_start) / fade_duration, then
// plays fade_clip alone (w = 1; a zero fade_duration switches at fade_start). Per node:
// translation and scale lerped, rotation slerped (shorter arc); morph weights lerped. Vertex
// frames cannot blend four frames on the GPU, so the frame choice (both frames and the
// fraction, and the tags with them) switches from the old clip to the new one at the fade's
// midpoint, w >= 0.5.
//
// Vertex frames. A VertexFrame channel's keys hold frame indices (rounded to the nearest
// integer and clamped to the mesh's frames). STEP gives a = b = the key's frame, fraction 0;
// LINEAR (and CUBICSPLINE, read through its values) gives a = key k's frame, b = key k+1's,
// fraction = the segment fraction; outside the keys, the first or last key's frame alone. A
// model without such a channel playing shows frame 0. A tag at the same moment is the tag's
// frame-a and frame-b transforms lerped by the fraction (origin and axes), each axis then
// normalised, as Quake 3 does: it moves with the vertices it is attached to.

// The active morph weights of one part: index[k] is a morph target within the part's mesh
// (MorphTargetRecord mesh.first_morph + index[k]) drawn with weight[k]. Sorted by decreasing
// |weight|, equal magnitudes by increasing index; entries past `count` are zero.
struct ActiveMorphs {
  std::uint32_t count = 0;
  std::array<std::uint32_t, pack::kMaxActiveMorphTargets> index{};
  std::array<float, pack::kMaxActiveMorphTargets> weight{};
};

// The vertex frames of one part: position = mix(frame a, frame b, fraction), normals alike,
// a and b counting within the part's mesh (VertexFrameRecord mesh.first_frame + a).
struct FrameBlend {
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  float fraction = 0.0f;  // [0, 1)
};

// Where one part of one entity finds its data in a ScenePose. kNone where it has none.
struct PartSlot {
  std::uint32_t entity = pack::kNone;  // index into pack.entities
  std::uint32_t part = pack::kNone;    // index into pack.parts
  // Model-from-part is ScenePose::nodes[node] * part.transform when node is set, else
  // part.transform; unused for a skinned part (its joints place it). See part_matrix().
  std::uint32_t node = pack::kNone;
  std::uint32_t joints = pack::kNone;  // first of joint_count matrices in ScenePose::joints,
                                       // shared by the entity's parts on the same skin
  std::uint32_t joint_count = 0;
  std::uint32_t morphs = pack::kNone;  // index into ScenePose::morphs
  std::uint32_t frames = pack::kNone;  // index into ScenePose::frames
};

// An entity's ranges. Its model's node i (pack.nodes[model.first_node + i]) is
// ScenePose::nodes[first_node + i]; its model's part k is Poser::parts()[first_part + k].
struct EntitySlots {
  std::uint32_t first_node = pack::kNone;
  std::uint32_t node_count = 0;
  std::uint32_t first_part = 0;
  std::uint32_t part_count = 0;  // 0 for an entity without a model
};

// Where a posed node's morph weights are: ScenePose::node_weights[first, first + count), one
// per morph target of the node's meshes (count 0 for a node without morphed parts).
struct NodeWeights {
  std::uint32_t first = 0;
  std::uint32_t count = 0;
};

struct ScenePose {
  double time = 0.0;
  std::vector<glm::mat4> world;       // per entity
  std::vector<glm::mat4> nodes;       // EntitySlots::first_node ranges
  std::vector<glm::mat4> joints;      // PartSlot::joints ranges
  std::vector<ActiveMorphs> morphs;   // PartSlot::morphs
  std::vector<FrameBlend> frames;     // PartSlot::frames
  std::vector<float> node_weights;    // every posed node's full morph weights (Poser::node_weights)
  // Tag frames chosen for each entity whose model has tags (see Poser::tag_matrix).
  std::vector<FrameBlend> entity_frames;  // per entity; a = b = 0 when it has no vertex frames

  // Working space of Poser::pose(), kept here so posing never allocates. Not part of the
  // result: its contents between calls mean nothing.
  struct Trs {
    glm::vec3 translate;
    glm::quat rotation;
    glm::vec3 scale;
  };
  std::vector<Trs> scratch_a, scratch_b;
  std::vector<float> scratch_weights;
};

class Poser {
 public:
  // `pack` must have passed read_pack() and outlive the Poser. Linear in the pack's size.
  explicit Poser(const pack::PackView& pack);
  ~Poser();
  Poser(Poser&&) noexcept;
  Poser(const Poser&) = delete;
  Poser& operator=(const Poser&) = delete;
  Poser& operator=(Poser&&) = delete;

  // A ScenePose with every buffer sized for this pack: pose() into it never allocates.
  ScenePose make_pose() const;

  // Fills `out` for scene time t (any finite t, negative included). `out` should come from
  // make_pose(); another one is resized first.
  void pose(double t, ScenePose& out) const;

  const EntitySlots& entity(std::uint32_t e) const { return entities_[e]; }
  std::span<const PartSlot> parts() const { return parts_; }
  // Per ScenePose::nodes entry.
  std::span<const NodeWeights> node_weights() const { return node_weights_; }

  // Model-from-part of a part slot (see PartSlot::node); the identity for a skinned part.
  glm::mat4 part_matrix(const ScenePose& pose, const PartSlot& slot) const;
  // Model-from-tag of tag `tag` (index into pack.tags, in entity e's model) at the entity's
  // current frames: columns x, y, z axes and the origin. The identity if e has no such tag.
  glm::mat4 tag_matrix(const ScenePose& pose, std::uint32_t e, std::uint32_t tag) const;

  // Precomputed per entity, per model, per clip and channel (scene_pose.cpp).
  struct EntityPlan;
  struct ModelPlan;
  struct ClipPlan;
  struct ChannelPlan;
  struct JointPlan;
  struct PartWeightPlan;
  struct SkinInstance;
  struct LocalPlan;
  struct OscillatePlan;
  struct SpinPlan;
  struct PathPlan;

 private:
  const pack::PackView& pack_;
  std::vector<EntitySlots> entities_;
  std::vector<PartSlot> parts_;
  std::vector<NodeWeights> node_weights_;
  std::uint32_t joint_total_ = 0, morph_total_ = 0, frame_total_ = 0, weight_total_ = 0;
  std::uint32_t max_model_nodes_ = 0, max_model_weights_ = 0;
  std::vector<EntityPlan> entity_plans_;
  std::vector<ModelPlan> model_plans_;
  std::vector<ClipPlan> clip_plans_;
  std::vector<ChannelPlan> channel_plans_;
  std::vector<JointPlan> joint_plans_;  // per pack joint
  std::vector<ScenePose::Trs> rest_;    // per pack node: its rest T, R, S
  std::vector<std::uint32_t> node_parent_;  // per pack node: parent within its model, or kNone
  std::vector<NodeWeights> node_weight_layout_;  // per pack node, relative to its model's weights
  std::vector<float> default_weights_;  // per model, its nodes' default weights; then static parts'
  std::vector<PartWeightPlan> part_weights_;  // per part slot with morphs
  std::vector<SkinInstance> skin_instances_;  // per entity, per skin its parts use
  // The world pass's data, small and in entity order (scene_pose.cpp, LocalKind).
  std::vector<LocalPlan> locals_;
  std::vector<glm::mat4> fixed_locals_;
  std::vector<OscillatePlan> oscillate_plans_;
  std::vector<SpinPlan> spin_plans_;
  std::vector<PathPlan> path_plans_;
  std::vector<motion::State> general_own_;  // General: the entity's own transform
  std::vector<std::uint32_t> posed_entities_;  // entities with something to pose in their model
  std::vector<float> unit_rotation_keys_;      // Step and Linear rotation keys, normalised once
  std::vector<float> rotation_segments_;       // Linear ones' slerp segments (clips::slerp_segment)
};

}  // namespace diorama::play
