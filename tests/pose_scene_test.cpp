// The scene pose (player/pose.h, Poser): clips sampled STEP / LINEAR / CUBICSPLINE, clip
// playback (loop, once, pingpong, speed, start), cross-fades, node hierarchies, skinning
// matrices, morph weights, vertex frames, attachments to tags and nodes, and that rigid scenes
// pose exactly as pose_entities() always did. Packs are built in memory record by record;
// expected values are worked out by hand or with glm, never with the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <initializer_list>
#include <string>
#include <vector>

#include "player/pose.h"

namespace diorama::play {
namespace {

using pack::ChannelPath;
using pack::Interpolation;
using pack::kNone;
using pack::PathMode;

constexpr float kTol = 1e-5f;
const glm::vec3 kX(1, 0, 0), kY(0, 1, 0), kZ(0, 0, 1);

::testing::AssertionResult near(const glm::mat4& actual, const glm::mat4& expected, float tolerance = kTol) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      if (!(std::abs(actual[c][r] - expected[c][r]) <= tolerance)) {
        return ::testing::AssertionFailure() << "element [" << c << "][" << r << "] is " << actual[c][r]
                                             << ", expected " << expected[c][r];
      }
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult near(const glm::vec3& actual, const glm::vec3& expected, float tolerance = kTol) {
  if (glm::all(glm::lessThanEqual(glm::abs(actual - expected), glm::vec3(tolerance)))) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "(" << actual.x << ", " << actual.y << ", " << actual.z << ") is not within "
                                       << tolerance << " of (" << expected.x << ", " << expected.y << ", "
                                       << expected.z << ")";
}

glm::mat4 translation(glm::vec3 v) { return glm::translate(glm::mat4(1.0f), v); }
glm::mat4 rot(float degrees, const glm::vec3& axis) { return glm::rotate(glm::mat4(1.0f), glm::radians(degrees), axis); }
glm::vec3 origin(const glm::mat4& m) { return glm::vec3(m[3]); }
glm::vec3 apply(const glm::mat4& m, glm::vec3 p) { return glm::vec3(m * glm::vec4(p, 1.0f)); }

std::array<float, 16> flat(const glm::mat4& m) {
  std::array<float, 16> out;
  std::copy_n(glm::value_ptr(m), 16, out.begin());
  return out;
}

// ---------------------------------------------------------------------------------------------
// A pack in memory, one model at a time.

struct Scene {
  pack::PackView view;
  std::string strings;
  std::vector<std::uint8_t> expressions;

  pack::StringRef name(const std::string& s) {
    const pack::StringRef r{static_cast<std::uint32_t>(strings.size()), static_cast<std::uint32_t>(s.size())};
    strings += s;
    return r;
  }

  const pack::PackView& pack() {
    view.strings = strings;
    view.expression_data = expressions;
    return view;
  }

  // Starts a model; what is added next (nodes, parts, clips, tags, skins) is its.
  std::uint32_t model(const std::string& model_name) {
    pack::ModelRecord m{};
    m.name = name(model_name);
    m.first_part = static_cast<std::uint32_t>(view.parts.size());
    m.first_node = static_cast<std::uint32_t>(view.nodes.size());
    m.first_skin = static_cast<std::uint32_t>(view.skins.size());
    m.first_clip = static_cast<std::uint32_t>(view.clips.size());
    m.first_tag = static_cast<std::uint32_t>(view.tags.size());
    view.models.push_back(m);
    return static_cast<std::uint32_t>(view.models.size() - 1);
  }
  pack::ModelRecord& current() { return view.models.back(); }

  // A node of the current model; `parent` counts within the model. Returns its index in it.
  std::uint32_t node(const std::string& node_name, std::uint32_t parent = kNone, glm::vec3 t = glm::vec3(0.0f),
                     glm::quat r = glm::quat(1, 0, 0, 0), glm::vec3 s = glm::vec3(1.0f)) {
    pack::NodeRecord n{};
    n.name = name(node_name);
    n.parent = parent == kNone ? kNone : current().first_node + parent;
    n.translate = {t.x, t.y, t.z};
    n.rotation = {r.x, r.y, r.z, r.w};
    n.scale = {s.x, s.y, s.z};
    view.nodes.push_back(n);
    return current().node_count++;
  }

  // A mesh with `morphs` targets (default weights as given) and `frames` vertex frames.
  std::uint32_t mesh(std::vector<float> morph_defaults = {}, std::uint32_t frames = 0) {
    pack::MeshRecord m{};
    m.vertex_count = 3;
    m.index_count = 3;
    m.first_morph = static_cast<std::uint32_t>(view.morphs.size());
    m.morph_count = static_cast<std::uint32_t>(morph_defaults.size());
    for (float w : morph_defaults) {
      pack::MorphTargetRecord t{};
      t.default_weight = w;
      view.morphs.push_back(t);
    }
    m.first_frame = static_cast<std::uint32_t>(view.frames.size());
    m.frame_count = frames;
    view.frames.resize(view.frames.size() + frames);
    view.meshes.push_back(m);
    return static_cast<std::uint32_t>(view.meshes.size() - 1);
  }

  // A part of the current model; `node` and `skin` count within the model.
  void part(std::uint32_t mesh_index, std::uint32_t node_in_model = kNone, std::uint32_t skin_in_model = kNone,
            const glm::mat4& transform = glm::mat4(1.0f)) {
    pack::PartRecord p{};
    p.mesh = mesh_index;
    p.material = kNone;
    p.transform = flat(transform);
    p.node = node_in_model == kNone ? kNone : current().first_node + node_in_model;
    p.skin = skin_in_model == kNone ? kNone : current().first_skin + skin_in_model;
    view.parts.push_back(p);
    ++current().part_count;
  }

  void skin(std::initializer_list<std::pair<std::uint32_t, glm::mat4>> joints) {
    pack::SkinRecord s{};
    s.first_joint = static_cast<std::uint32_t>(view.joints.size());
    s.joint_count = static_cast<std::uint32_t>(joints.size());
    s.skeleton = kNone;
    for (const auto& [node_in_model, inverse_bind] : joints) {
      pack::JointRecord j{};
      j.node = current().first_node + node_in_model;
      j.inverse_bind = flat(inverse_bind);
      view.joints.push_back(j);
    }
    view.skins.push_back(s);
    ++current().skin_count;
  }

  struct Channel {
    ChannelPath path;
    std::uint32_t node;  // within the model; kNone for VertexFrame
    Interpolation interpolation;
    std::vector<float> times;
    std::vector<float> values;  // times.size() * components (x3 for CubicSpline)
  };

  // A clip of the current model; returns its pack index (what EntityRecord::clip holds).
  std::uint32_t clip(const std::string& clip_name, std::vector<Channel> channels) {
    pack::ClipRecord c{};
    c.name = name(clip_name);
    c.first_channel = static_cast<std::uint32_t>(view.channels.size());
    c.channel_count = static_cast<std::uint32_t>(channels.size());
    for (const Channel& ch : channels) {
      pack::SamplerRecord s{};
      s.interpolation = static_cast<std::uint32_t>(ch.interpolation);
      s.key_count = static_cast<std::uint32_t>(ch.times.size());
      s.input_offset = static_cast<std::uint32_t>(view.anim_data.size());
      view.anim_data.insert(view.anim_data.end(), ch.times.begin(), ch.times.end());
      s.output_offset = static_cast<std::uint32_t>(view.anim_data.size());
      view.anim_data.insert(view.anim_data.end(), ch.values.begin(), ch.values.end());
      const std::size_t per_key = ch.interpolation == Interpolation::CubicSpline ? 3 : 1;
      s.components = static_cast<std::uint32_t>(ch.values.size() / (ch.times.size() * per_key));
      view.samplers.push_back(s);
      pack::ChannelRecord r{};
      r.sampler = static_cast<std::uint32_t>(view.samplers.size() - 1);
      r.node = ch.node == kNone ? kNone : current().first_node + ch.node;
      r.path = static_cast<std::uint32_t>(ch.path);
      view.channels.push_back(r);
      c.duration = std::max(c.duration, ch.times.back());
    }
    view.clips.push_back(c);
    ++current().clip_count;
    return static_cast<std::uint32_t>(view.clips.size() - 1);
  }

  // A tag of the current model: per frame, an origin and the x, y, z axes.
  std::uint32_t tag(const std::string& tag_name, std::vector<std::array<float, 12>> frames) {
    pack::TagRecord t{};
    t.name = name(tag_name);
    t.data_offset = static_cast<std::uint32_t>(view.anim_data.size());
    t.frame_count = static_cast<std::uint32_t>(frames.size());
    for (const auto& f : frames) view.anim_data.insert(view.anim_data.end(), f.begin(), f.end());
    view.tags.push_back(t);
    ++current().tag_count;
    return static_cast<std::uint32_t>(view.tags.size() - 1);
  }

  std::uint32_t entity(const std::string& entity_name, std::uint32_t model_index = kNone, glm::vec3 t = glm::vec3(0.0f),
                       std::uint32_t parent = kNone) {
    pack::EntityRecord e{};
    e.name = name(entity_name);
    e.parent = parent;
    e.model = model_index;
    e.material = kNone;
    e.rotation_mode = static_cast<std::uint32_t>(pack::RotationMode::Quaternion);
    e.translate = {t.x, t.y, t.z};
    e.rotation = {0, 0, 0, 1};
    e.scale = {1, 1, 1};
    e.first_animator = static_cast<std::uint32_t>(view.animators.size());
    e.clip = kNone;
    e.clip_speed = 1.0f;
    e.fade_clip = kNone;
    e.attach_index = kNone;
    view.entities.push_back(e);
    return static_cast<std::uint32_t>(view.entities.size() - 1);
  }

  void play(std::uint32_t e, std::uint32_t clip_index, PathMode mode = PathMode::Loop, float speed = 1.0f,
            float start = 0.0f) {
    pack::EntityRecord& r = view.entities[e];
    r.clip = clip_index;
    r.clip_mode = static_cast<std::uint32_t>(mode);
    r.clip_speed = speed;
    r.clip_start = start;
  }
};

struct Posed {
  Poser poser;
  ScenePose pose;
  explicit Posed(const pack::PackView& v) : poser(v), pose(poser.make_pose()) {}
  const ScenePose& at(double t) {
    poser.pose(t, pose);
    return pose;
  }
  // Model-from-node of node i of entity e.
  glm::mat4 node(std::uint32_t e, std::uint32_t i) const { return pose.nodes[poser.entity(e).first_node + i]; }
};

// One node of one model driven by one channel, played from 0 in a loop.
struct OneChannel {
  Scene s;
  std::uint32_t e = 0;
  explicit OneChannel(Scene::Channel channel, PathMode mode = PathMode::Loop, float speed = 1.0f, float start = 0.0f) {
    const auto m = s.model("m");
    s.node("root");
    channel.node = 0;
    const auto c = s.clip("c", {channel});
    e = s.entity("e", m);
    s.play(e, c, mode, speed, start);
  }
};

// ---------------------------------------------------------------------------------------------
// Samplers

TEST(ClipSampling, LinearTranslationLerpsAndHoldsOutsideTheKeys) {
  OneChannel f({ChannelPath::Translation, 0, Interpolation::Linear, {1, 3}, {0, 0, 0, 4, 2, -2}}, PathMode::Once);
  Posed p(f.s.pack());
  p.at(0.0);
  EXPECT_TRUE(near(origin(p.node(0, 0)), {0, 0, 0}));  // before the first key: the first value
  p.at(1.5);
  EXPECT_TRUE(near(origin(p.node(0, 0)), {1, 0.5f, -0.5f}));
  p.at(2.5);
  EXPECT_TRUE(near(origin(p.node(0, 0)), {3, 1.5f, -1.5f}));
  p.at(3.0);
  EXPECT_TRUE(near(origin(p.node(0, 0)), {4, 2, -2}));
  p.at(10.0);  // Once holds the end
  EXPECT_TRUE(near(origin(p.node(0, 0)), {4, 2, -2}));
}

TEST(ClipSampling, StepHoldsEachKeyUntilTheNext) {
  OneChannel f({ChannelPath::Translation, 0, Interpolation::Step, {0, 1, 2}, {0, 0, 0, 5, 0, 0, 9, 0, 0}},
               PathMode::Once);
  Posed p(f.s.pack());
  for (const auto& [t, x] : std::vector<std::pair<double, float>>{{0.0, 0}, {0.5, 0}, {0.999, 0}, {1.0, 5},
                                                                  {1.7, 5}, {2.0, 9}, {3.0, 9}}) {
    p.at(t);
    EXPECT_FLOAT_EQ(origin(p.node(0, 0)).x, x) << "t = " << t;
  }
}

TEST(ClipSampling, CubicSplineIsHermiteWithTangentsScaledByTheInterval) {
  // Keys at 0 and 2: values 0 and 1, out-tangent of key 0 is 3, in-tangent of key 1 is -1.
  // p(s) = (2s^3 - 3s^2 + 1) 0 + 2 (s^3 - 2s^2 + s) 3 + (-2s^3 + 3s^2) 1 + 2 (s^3 - s^2) (-1)
  // Layout per key: in-tangent, value, out-tangent (x y z each).
  OneChannel f({ChannelPath::Translation, 0, Interpolation::CubicSpline, {0, 2},
                {9, 9, 9, 0, 0, 0, 3, 0, 0, /* key 1 */ -1, 0, 0, 1, 0, 0, 7, 7, 7}},
               PathMode::Once);
  Posed p(f.s.pack());
  const auto expected = [](double s) {
    return 2 * (s * s * s - 2 * s * s + s) * 3 + (-2 * s * s * s + 3 * s * s) - 2 * (s * s * s - s * s);
  };
  for (const double t : {0.0, 0.3, 0.5, 1.0, 1.6, 2.0}) {
    p.at(t);
    EXPECT_NEAR(origin(p.node(0, 0)).x, expected(t / 2.0), 1e-5) << "t = " << t;
    EXPECT_NEAR(origin(p.node(0, 0)).y, 0.0, 1e-6) << "tangents of another component leak in at t = " << t;
  }
  // The interval (2) scales the tangents: at s = 0.5 the value is 0.5 + 2 (0.125 * 3 + 0.125 * 1)
  // = 1.5; unscaled tangents would give 0.5 + 0.375 + 0.125 = 1.
  p.at(1.0);
  EXPECT_NEAR(origin(p.node(0, 0)).x, 1.5, 1e-5);
}

TEST(ClipSampling, LinearRotationSlerpsOnTheShorterArc) {
  const glm::quat q90 = glm::angleAxis(glm::radians(90.0f), kY);
  // The second key stored as -q: the same rotation in the far hemisphere.
  OneChannel f({ChannelPath::Rotation, 0, Interpolation::Linear, {0, 1}, {0, 0, 0, 1, -q90.x, -q90.y, -q90.z, -q90.w}},
               PathMode::Once);
  Posed p(f.s.pack());
  for (const float u : {0.25f, 0.5f, 0.75f}) {
    p.at(u);
    EXPECT_TRUE(near(p.node(0, 0), rot(90.0f * u, kY))) << "u = " << u;
  }
}

TEST(ClipSampling, CubicSplineRotationsAreNormalised) {
  // Zero tangents, keys identity and 90 degrees about z: the Hermite blend of two unit
  // quaternions is shorter than one between the keys; the pose must still be a rotation.
  const glm::quat q = glm::angleAxis(glm::radians(90.0f), kZ);
  OneChannel f({ChannelPath::Rotation, 0, Interpolation::CubicSpline, {0, 1},
                {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, /* key 1 */ 0, 0, 0, 0, q.x, q.y, q.z, q.w, 0, 0, 0, 0}},
               PathMode::Once);
  Posed p(f.s.pack());
  p.at(0.5);
  const glm::mat4 m = p.node(0, 0);
  EXPECT_NEAR(glm::length(glm::vec3(m[0])), 1.0f, 1e-6f);
  // At s = 0.5 both Hermite weights are 1/2: the normalised mean of the keys, 45 degrees.
  EXPECT_TRUE(near(m, rot(45, kZ)));
}

// ---------------------------------------------------------------------------------------------
// Playback

struct PlaybackCase {
  PathMode mode;
  float speed;
  float start;
  double t;
  float x;  // the clip time, since the channel maps clip time c to x = c
};

class Playback : public ::testing::TestWithParam<PlaybackCase> {};

TEST_P(Playback, MapsSceneTimeToClipTime) {
  const PlaybackCase c = GetParam();
  OneChannel f({ChannelPath::Translation, 0, Interpolation::Linear, {0, 2}, {0, 0, 0, 2, 0, 0}}, c.mode, c.speed,
               c.start);
  Posed p(f.s.pack());
  p.at(c.t);
  EXPECT_NEAR(origin(p.node(0, 0)).x, c.x, 1e-5f);
}

INSTANTIATE_TEST_SUITE_P(
    Modes, Playback,
    ::testing::Values(PlaybackCase{PathMode::Loop, 1, 0, 0.5, 0.5f}, PlaybackCase{PathMode::Loop, 1, 0, 2.0, 0.0f},
                      PlaybackCase{PathMode::Loop, 1, 0, 2.5, 0.5f}, PlaybackCase{PathMode::Loop, 1, 0, 1e6 + 0.25, 0.25f},
                      PlaybackCase{PathMode::Loop, 1, 0, -0.5, 0.0f},   // before start: c = 0
                      PlaybackCase{PathMode::Loop, -1, 0, 0.5, 1.5f},   // backwards wraps from the end
                      PlaybackCase{PathMode::Loop, 2, 1, 1.75, 1.5f},   // speed and start
                      PlaybackCase{PathMode::Loop, 1, 3, 2.0, 0.0f},
                      PlaybackCase{PathMode::Once, 1, 0, 5.0, 2.0f}, PlaybackCase{PathMode::Once, -1, 0, 1.0, 0.0f},
                      PlaybackCase{PathMode::PingPong, 1, 0, 1.5, 1.5f},
                      PlaybackCase{PathMode::PingPong, 1, 0, 2.5, 1.5f},  // on the way back
                      PlaybackCase{PathMode::PingPong, 1, 0, 3.5, 0.5f},
                      PlaybackCase{PathMode::PingPong, 1, 0, 4.5, 0.5f},  // second trip out
                      PlaybackCase{PathMode::PingPong, 0.5f, 2, 7.0, 1.5f}));

TEST(Playback, AClipOfDurationZeroStaysAtItsOnlyKey) {
  OneChannel f({ChannelPath::Translation, 0, Interpolation::Linear, {0}, {4, 5, 6}});
  Posed p(f.s.pack());
  for (const double t : {-3.0, 0.0, 1.0, 1e9}) {
    p.at(t);
    EXPECT_TRUE(near(origin(p.node(0, 0)), {4, 5, 6})) << "t = " << t;
  }
}

// ---------------------------------------------------------------------------------------------
// Nodes, skins, morphs

TEST(ModelPose, NodesComposeWithTheirParentsAndKeepTheirRestWhereNoChannelDrivesThem) {
  Scene s;
  const auto m = s.model("arm");
  s.node("shoulder", kNone, {0, 1, 0});
  s.node("elbow", 0, {2, 0, 0}, glm::angleAxis(glm::radians(90.0f), kZ), {2, 2, 2});
  s.node("hand", 1, {1, 0, 0});
  const auto c = s.clip("wave", {{ChannelPath::Rotation, 0, Interpolation::Linear, {0, 1},
                                  {0, 0, 0, 1, 0, std::sqrt(0.5f), 0, std::sqrt(0.5f)}}});
  const auto e = s.entity("e", m, {10, 0, 0});
  s.play(e, c, PathMode::Once);
  Posed p(s.pack());
  p.at(1.0);
  const glm::mat4 shoulder = translation({0, 1, 0}) * rot(90, kY);
  const glm::mat4 elbow = shoulder * translation({2, 0, 0}) * rot(90, kZ) * glm::scale(glm::mat4(1.0f), {2, 2, 2});
  EXPECT_TRUE(near(p.node(e, 0), shoulder));
  EXPECT_TRUE(near(p.node(e, 1), elbow));
  EXPECT_TRUE(near(p.node(e, 2), elbow * translation({1, 0, 0})));
  // Nodes are in model space: the entity's own translation is not in them.
  EXPECT_TRUE(near(p.pose.world[e], translation({10, 0, 0})));
}

TEST(ModelPose, JointMatricesAreJointModelTimesInverseBind) {
  Scene s;
  const auto m = s.model("rig");
  s.node("mesh");
  s.node("hip", kNone, {0, 1, 0});
  s.node("knee", 1, {0, -0.5f, 0});
  const glm::mat4 hip_bind = glm::inverse(translation({0, 1, 0}));
  const glm::mat4 knee_bind = glm::inverse(translation({0, 0.5f, 0}));
  s.skin({{1, hip_bind}, {2, knee_bind}});
  const auto mesh = s.mesh();
  s.part(mesh, 0, 0);
  s.part(mesh, 0, 0);  // a second primitive on the same skin shares its matrices
  const auto c = s.clip("kick", {{ChannelPath::Rotation, 2, Interpolation::Step, {0},
                                  {std::sin(glm::radians(45.0f)), 0, 0, std::cos(glm::radians(45.0f))}}});
  const auto e = s.entity("e", m);
  s.play(e, c);
  Posed p(s.pack());
  p.at(0.0);
  const PartSlot& a = p.poser.parts()[p.poser.entity(e).first_part];
  const PartSlot& b = p.poser.parts()[p.poser.entity(e).first_part + 1];
  ASSERT_NE(a.joints, kNone);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.joint_count, 2u);
  EXPECT_EQ(p.pose.joints.size(), 2u);
  EXPECT_TRUE(near(p.pose.joints[a.joints], glm::mat4(1.0f)));  // the hip is where it was bound
  const glm::mat4 knee = translation({0, 1, 0}) * translation({0, -0.5f, 0}) * rot(90, kX);
  EXPECT_TRUE(near(p.pose.joints[a.joints + 1], knee * knee_bind));
  // A vertex bound at the foot, 0.5 below the knee, swings up to 0.5 behind it (-z).
  EXPECT_TRUE(near(apply(p.pose.joints[a.joints + 1], {0, 0, 0}), {0, 0.5f, -0.5f}));
  EXPECT_TRUE(near(p.poser.part_matrix(p.pose, a), glm::mat4(1.0f)));
}

TEST(ModelPose, MorphWeightsAreAnimatedDefaultedAndTheLargestEightAreActive) {
  Scene s;
  const auto m = s.model("face");
  s.node("head");
  // Ten targets; defaults give target 9 a weight, animation drives all ten.
  const auto mesh = s.mesh({0, 0, 0, 0, 0, 0, 0, 0, 0, 0.75f});
  s.part(mesh, 0);
  std::vector<float> values = {0.1f, -0.9f, 0.3f, 0, 0.5f, 0.2f, 0.6f, 0.7f, 0.3f, 0.8f,  // key 0
                               1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const auto c = s.clip("talk", {{ChannelPath::Weights, 0, Interpolation::Linear, {0, 1}, values}});
  const auto still = s.entity("still", m);
  const auto talking = s.entity("talking", m);
  s.play(talking, c, PathMode::Once);
  Posed p(s.pack());
  p.at(0.0);
  const PartSlot& quiet = p.poser.parts()[p.poser.entity(still).first_part];
  const ActiveMorphs& q = p.pose.morphs[quiet.morphs];
  ASSERT_EQ(q.count, 1u);
  EXPECT_EQ(q.index[0], 9u);
  EXPECT_FLOAT_EQ(q.weight[0], 0.75f);

  const PartSlot& loud = p.poser.parts()[p.poser.entity(talking).first_part];
  const ActiveMorphs& a = p.pose.morphs[loud.morphs];
  ASSERT_EQ(a.count, 8u);
  // By magnitude: -0.9 (1), 0.8 (9), 0.7 (7), 0.6 (6), 0.5 (4), 0.3 (2), 0.3 (8), 0.2 (5); 0.1 and 0 out.
  const std::array<std::uint32_t, 8> order = {1, 9, 7, 6, 4, 2, 8, 5};
  for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(a.index[k], order[k]) << "k = " << k;
  EXPECT_FLOAT_EQ(a.weight[0], -0.9f);
  // Halfway, every weight is half way to 1.
  p.at(0.5);
  const NodeWeights& nw = p.poser.node_weights()[p.poser.entity(talking).first_node];
  ASSERT_EQ(nw.count, 10u);
  EXPECT_NEAR(p.pose.node_weights[nw.first + 1], 0.05f, 1e-6f);
  EXPECT_NEAR(p.pose.node_weights[nw.first + 3], 0.5f, 1e-6f);
}

// ---------------------------------------------------------------------------------------------
// Vertex frames and tags

struct Quake {
  Scene s;
  std::uint32_t model = 0, body = 0, weapon = 0, run = 0, stand = 0;
  Quake() {
    model = s.model("body");
    s.part(s.mesh({}, 6));
    // Tag frames: the origin moves along x by the frame number; at frame 5 the axes turn 90
    // degrees about z (x -> y, y -> -x).
    std::vector<std::array<float, 12>> frames;
    for (int f = 0; f < 6; ++f) {
      if (f == 5) frames.push_back({5, 0, 0, 0, 1, 0, -1, 0, 0, 0, 0, 1});
      else frames.push_back({float(f), 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1});
    }
    s.tag("tag_weapon", frames);
    // run: frames 1, 2, 3 at 10 fps; stand: frames 4 then 5, held (STEP).
    run = s.clip("run", {{ChannelPath::VertexFrame, kNone, Interpolation::Linear, {0, 0.1f, 0.2f}, {1, 2, 3}}});
    stand = s.clip("stand", {{ChannelPath::VertexFrame, kNone, Interpolation::Step, {0, 1}, {4, 5}}});
    body = s.entity("body", model, {0, 0, 10});
    const auto gun = s.model("gun");
    s.part(s.mesh());
    weapon = s.entity("weapon", gun, {0, 1, 0}, body);
    s.view.entities[weapon].attach_kind = static_cast<std::uint32_t>(pack::AttachKind::Tag);
    s.view.entities[weapon].attach_index = 0;
  }
};

TEST(VertexFrames, LinearKeysBlendTwoFramesAndStepKeysHoldOne) {
  Quake q;
  q.s.play(q.body, q.run, PathMode::Once);
  Posed p(q.s.pack());
  const PartSlot& slot = p.poser.parts()[p.poser.entity(q.body).first_part];
  ASSERT_NE(slot.frames, kNone);
  p.at(0.125);
  const FrameBlend f = p.pose.frames[slot.frames];
  EXPECT_EQ(f.a, 2u);
  EXPECT_EQ(f.b, 3u);
  EXPECT_NEAR(f.fraction, 0.25f, 1e-5f);
  p.at(5.0);
  EXPECT_EQ(p.pose.frames[slot.frames].a, 3u);
  EXPECT_EQ(p.pose.frames[slot.frames].b, 3u);
  EXPECT_EQ(p.pose.frames[slot.frames].fraction, 0.0f);

  Quake held;
  held.s.play(held.body, held.stand, PathMode::Once);
  Posed h(held.s.pack());
  h.at(0.5);
  const FrameBlend g = h.pose.frames[h.poser.parts()[h.poser.entity(held.body).first_part].frames];
  EXPECT_EQ(g.a, 4u);
  EXPECT_EQ(g.b, 4u);
  EXPECT_EQ(g.fraction, 0.0f);
}

TEST(VertexFrames, FrameKeysAreRoundedAndClampedToTheMesh) {
  Scene s;
  const auto m = s.model("m");
  s.part(s.mesh({}, 3));
  const auto c = s.clip("c", {{ChannelPath::VertexFrame, kNone, Interpolation::Linear, {0, 1}, {0.6f, 40}}});
  const auto e = s.entity("e", m);
  s.play(e, c, PathMode::Once);
  Posed p(s.pack());
  p.at(0.5);
  const FrameBlend f = p.pose.frames[p.poser.parts()[p.poser.entity(e).first_part].frames];
  EXPECT_EQ(f.a, 1u);
  EXPECT_EQ(f.b, 2u);
}

TEST(Attach, ATagFollowsItsParentsFramesBlendedLikeTheVertices) {
  Quake q;
  q.s.play(q.body, q.run, PathMode::Once);
  Posed p(q.s.pack());
  // Frames 2 and 3 a quarter of the way: the tag's origin at x = 2.25 in the body's space.
  p.at(0.125);
  EXPECT_TRUE(near(p.pose.world[q.weapon], translation({0, 0, 10}) * translation({2.25f, 0, 0}) *
                                                translation({0, 1, 0})));
}

TEST(Attach, ATagsAxesTurnTheChildAndAreNormalisedWhenBlended) {
  Quake q;
  // Frames 4 -> 5 half way: the axes are (1,1,0)/sqrt2 and (-1,1,0)/sqrt2 once normalised: 45 degrees.
  pack::SamplerRecord& sampler = q.s.view.samplers[q.s.view.channels[q.s.view.clips[q.stand].first_channel].sampler];
  sampler.interpolation = static_cast<std::uint32_t>(Interpolation::Linear);
  q.s.play(q.body, q.stand, PathMode::Once);
  Posed p(q.s.pack());
  p.at(0.5);
  const glm::mat4 tag = translation({4.5f, 0, 0}) * rot(45, kZ);
  EXPECT_TRUE(near(p.pose.world[q.weapon], translation({0, 0, 10}) * tag * translation({0, 1, 0})));
  EXPECT_TRUE(near(p.poser.tag_matrix(p.pose, q.body, 0), tag));
}

TEST(Attach, ANodeAttachmentFollowsTheParentsPosedNode) {
  Scene s;
  const auto m = s.model("arm");
  s.node("shoulder", kNone, {0, 2, 0});
  s.node("hand", 0, {1, 0, 0});
  const glm::quat q = glm::angleAxis(glm::radians(90.0f), kY);
  const auto c = s.clip("turn", {{ChannelPath::Rotation, 0, Interpolation::Linear, {0, 1},
                                  {0, 0, 0, 1, q.x, q.y, q.z, q.w}}});
  const auto arm = s.entity("arm", m, {5, 0, 0});
  s.play(arm, c, PathMode::Once);
  const auto gun = s.entity("sword", kNone, {0, 0, -1}, arm);
  s.view.entities[gun].attach_kind = static_cast<std::uint32_t>(pack::AttachKind::Node);
  s.view.entities[gun].attach_index = 1;  // the hand
  Posed p(s.pack());
  p.at(1.0);
  const glm::mat4 hand = translation({0, 2, 0}) * rot(90, kY) * translation({1, 0, 0});
  EXPECT_TRUE(near(p.pose.world[gun], translation({5, 0, 0}) * hand * translation({0, 0, -1})));
  // The hand turned from +x to -z of the shoulder, and the sword's -1 along z to -1 along x.
  EXPECT_TRUE(near(origin(p.pose.world[gun]), {5 - 1, 2, -1}));
}

// ---------------------------------------------------------------------------------------------
// Cross-fade

TEST(CrossFade, BlendsTranslationLinearlyAndRotationBySlerpThenPlaysTheNewClip) {
  Scene s;
  const auto m = s.model("m");
  s.node("root");
  const glm::quat q = glm::angleAxis(glm::radians(90.0f), kY);
  const auto a = s.clip("a", {{ChannelPath::Translation, 0, Interpolation::Step, {0}, {0, 0, 0}}});
  const auto b = s.clip("b", {{ChannelPath::Translation, 0, Interpolation::Linear, {0, 10}, {4, 0, 0, 14, 0, 0}},
                              {ChannelPath::Rotation, 0, Interpolation::Step, {0}, {q.x, q.y, q.z, q.w}}});
  const auto e = s.entity("e", m);
  s.play(e, a);
  pack::EntityRecord& r = s.view.entities[e];
  r.fade_clip = b;
  r.fade_start = 2.0f;
  r.fade_duration = 1.0f;
  r.fade_speed = 1.0f;
  r.fade_mode = static_cast<std::uint32_t>(PathMode::Once);
  Posed p(s.pack());
  p.at(1.0);  // before the fade: clip a alone
  EXPECT_TRUE(near(p.node(e, 0), glm::mat4(1.0f)));
  p.at(2.25);  // a quarter in: b is at c = 0.25, x = 4.25; the mix is a quarter of it
  EXPECT_TRUE(near(p.node(e, 0), translation({0.25f * 4.25f, 0, 0}) * rot(22.5f, kY)));
  p.at(2.5);
  EXPECT_TRUE(near(p.node(e, 0), translation({0.5f * 4.5f, 0, 0}) * rot(45, kY)));
  p.at(4.0);  // after the fade: b alone, on its own clock from 2 s
  EXPECT_TRUE(near(p.node(e, 0), translation({6, 0, 0}) * rot(90, kY)));
}

TEST(CrossFade, FromTheRestPoseAndWithAZeroDurationSwitchesAtOnce) {
  Scene s;
  const auto m = s.model("m");
  s.node("root", kNone, {1, 0, 0});
  const auto b = s.clip("b", {{ChannelPath::Translation, 0, Interpolation::Step, {0}, {3, 0, 0}}});
  const auto e = s.entity("e", m);  // plays nothing: its rest pose
  pack::EntityRecord& r = s.view.entities[e];
  r.fade_clip = b;
  r.fade_start = 1.0f;
  r.fade_duration = 0.0f;
  r.fade_speed = 1.0f;
  Posed p(s.pack());
  p.at(0.999);
  EXPECT_TRUE(near(origin(p.node(e, 0)), {1, 0, 0}));
  p.at(1.0);
  EXPECT_TRUE(near(origin(p.node(e, 0)), {3, 0, 0}));
}

TEST(CrossFade, VertexFramesSwitchAtTheMidpoint) {
  Quake q;
  q.s.play(q.body, q.run);
  pack::EntityRecord& r = q.s.view.entities[q.body];
  r.fade_clip = q.stand;
  r.fade_start = 1.0f;
  r.fade_duration = 1.0f;
  r.fade_speed = 1.0f;
  r.fade_mode = static_cast<std::uint32_t>(PathMode::Once);
  Posed p(q.s.pack());
  const std::uint32_t slot = p.poser.parts()[p.poser.entity(q.body).first_part].frames;
  p.at(1.49);  // run at c = 1.49 mod 0.2 = 0.09: frames 1 and 2
  EXPECT_EQ(p.pose.frames[slot].a, 1u);
  EXPECT_EQ(p.pose.frames[slot].b, 2u);
  p.at(1.5);  // stand at c = 0.5: frame 4 held
  EXPECT_EQ(p.pose.frames[slot].a, 4u);
  EXPECT_EQ(p.pose.frames[slot].b, 4u);
}

// ---------------------------------------------------------------------------------------------
// Rigid scenes and the buffers

TEST(ScenePoseRigid, WorldMatricesEqualPoseEntitiesExactly) {
  Scene s;
  const auto root = s.entity("root", kNone, {1, 2, 3});
  const auto child = s.entity("child", kNone, {0, 1, 0}, root);
  s.entity("grandchild", kNone, {0.5f, 0, 0}, child);
  pack::EntityRecord& r = s.view.entities[root];
  r.rotation_mode = static_cast<std::uint32_t>(pack::RotationMode::EulerXYZ);
  r.euler_degrees = {10, 20, 30};
  pack::AnimatorRecord spin{};
  spin.kind = static_cast<std::uint32_t>(pack::AnimatorKind::Spin);
  spin.axis = {0, 1, 0};
  spin.degrees_per_second = 37;
  pack::AnimatorRecord bob{};
  bob.kind = static_cast<std::uint32_t>(pack::AnimatorKind::Oscillate);
  bob.channel = static_cast<std::uint32_t>(pack::Channel::Translate);
  bob.component = 1;
  bob.amplitude = 0.3f;
  bob.frequency = 0.7f;
  pack::AnimatorRecord grow = bob;
  grow.channel = static_cast<std::uint32_t>(pack::Channel::Scale);
  grow.component = 2;
  grow.offset = 1.5f;
  pack::AnimatorRecord zero_spin = spin;
  zero_spin.axis = {0, 0, 0};
  std::vector<pack::AnimatorRecord> paths;
  s.view.animators = {spin, bob, spin, bob, grow, zero_spin};
  s.view.entities[child].first_animator = 0;
  s.view.entities[child].animator_count = 2;
  // Lone paths: translate, scale and rotate tracks, rotate keys on both sides of the sphere and
  // two so close that glm::slerp mixes them linearly; one path eases, one loops.
  const auto key = [](float time, glm::vec4 v) {
    pack::KeyframeRecord k{};
    k.time = time;
    k.value = {v.x, v.y, v.z, v.w};
    return k;
  };
  const glm::quat q1 = glm::angleAxis(glm::radians(100.0f), glm::normalize(glm::vec3(1, 2, 3)));
  const glm::quat q2 = -glm::angleAxis(glm::radians(170.0f), kY);
  const glm::quat q3 = glm::angleAxis(glm::radians(170.01f), kY);
  s.view.keyframes = {key(0, {0, 0, 0, 0}), key(1.5f, {2, 1, 0, 0}), key(4, {-1, 3, 2, 0}),  // translate 0-2
                      key(0.5f, {1, 1, 1, 0}), key(2, {2, 0.5f, 1, 0}),                     // scale 3-4
                      key(0, {0, 0, 0, 1}), key(1, {q1.x, q1.y, q1.z, q1.w}), key(2.5f, {q2.x, q2.y, q2.z, q2.w}),
                      key(3, {q3.x, q3.y, q3.z, q3.w})};  // rotate 5-8
  s.view.keyframes[1].easing = static_cast<std::uint32_t>(pack::Easing::EaseInOut);
  for (const auto mode : {PathMode::PingPong, PathMode::Loop}) {
    pack::AnimatorRecord path{};
    path.kind = static_cast<std::uint32_t>(pack::AnimatorKind::Path);
    path.path_mode = static_cast<std::uint32_t>(mode);
    path.track_first = {0, 5, 3};
    path.track_count = {3, 4, 2};
    if (mode == PathMode::Loop) path.track_first[0] = kNone, path.track_count[0] = 0;
    const auto e = s.entity("path", kNone, {0, 0, 0}, mode == PathMode::Loop ? root : kNone);
    s.view.entities[e].first_animator = static_cast<std::uint32_t>(6 + paths.size());
    s.view.entities[e].animator_count = 1;
    paths.push_back(path);
  }
  // One animator each: the ways the Poser takes for lone oscillators and spins.
  for (std::uint32_t a = 2; a < 6; ++a) {
    const auto e = s.entity("lone" + std::to_string(a), kNone, {0.25f * float(a), 0, 1}, a % 2 ? root : kNone);
    pack::EntityRecord& lone = s.view.entities[e];
    lone.rotation_mode = static_cast<std::uint32_t>(a == 3 ? pack::RotationMode::EulerXYZ : pack::RotationMode::Quaternion);
    lone.euler_degrees = {5, -40, 75};
    lone.rotation = {0.2f, 0.4f, 0.1f, 0.9f};
    lone.scale = {1, 2, 0.5f};
    lone.first_animator = a;
    lone.animator_count = 1;
  }
  for (const auto& path : paths) s.view.animators.push_back(path);
  Posed p(s.pack());
  std::vector<glm::mat4> expected;
  for (const double t : {0.0, 0.1, 1.0 / 3.0, 1.0, 2.5, 2.75, 2.9999, 3.7, 12345.678, 1e6 + 0.125}) {
    pose_entities(s.pack(), t, expected);
    p.at(t);
    ASSERT_EQ(p.pose.world.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(p.pose.world[i], expected[i]) << "entity " << i;
  }
}

TEST(ScenePoseRigid, PosingIntoAMadePoseKeepsItsBuffers) {
  Quake q;
  q.s.play(q.body, q.run);
  Posed p(q.s.pack());
  const glm::mat4* world = p.pose.world.data();
  const FrameBlend* frames = p.pose.frames.data();
  for (int i = 0; i < 10; ++i) p.at(i * 0.05);
  EXPECT_EQ(p.pose.world.data(), world);
  EXPECT_EQ(p.pose.frames.data(), frames);
  // A default-constructed pose is sized on first use.
  ScenePose fresh;
  p.poser.pose(0.125, fresh);
  EXPECT_EQ(fresh.world.size(), q.s.view.entities.size());
  EXPECT_EQ(fresh.world[q.weapon], p.at(0.125).world[q.weapon]);
}

}  // namespace
}  // namespace diorama::play
