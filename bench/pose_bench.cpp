// pose-bench: what posing one frame costs on one core (issue 8: under 2 ms per frame each for
// 100,000 rigid animated entities and for 1,000 skinned characters of about 20 joints).
//
//   build/release/bench/pose-bench [--benchmark_filter=Rigid]
//
// Packs are built in memory, as the reader would hand them over; a Poser is built once and
// Poser::pose() runs once per iteration at the next frame's time (30 fps), so every frame
// samples new keys. Not a test: numbers depend on the machine.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "player/pose.h"

namespace {

using namespace diorama;
using pack::kNone;

pack::EntityRecord entity(std::uint32_t parent, glm::vec3 t) {
  pack::EntityRecord e{};
  e.parent = parent;
  e.model = kNone;
  e.material = kNone;
  e.rotation_mode = static_cast<std::uint32_t>(pack::RotationMode::EulerXYZ);
  e.translate = {t.x, t.y, t.z};
  e.euler_degrees = {0, 15, 0};
  e.rotation = {0, 0, 0, 1};
  e.scale = {1, 1, 1};
  e.clip = kNone;
  e.clip_speed = 1.0f;
  e.fade_clip = kNone;
  e.attach_index = kNone;
  return e;
}

pack::KeyframeRecord key(float time, glm::vec4 v) {
  pack::KeyframeRecord k{};
  k.time = time;
  k.value = {v.x, v.y, v.z, v.w};
  return k;
}

// 100,000 entities in groups of ten (a root and nine children), each with one animator: a
// third oscillate, a third spin, a third follow a path with translate and rotate tracks.
pack::PackView rigid_scene(std::uint32_t count) {
  pack::PackView v;
  v.entities.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint32_t root = i - i % 10;
    pack::EntityRecord e = entity(i == root ? kNone : root, {float(i % 100), float(i / 100 % 100), 0.0f});
    e.first_animator = static_cast<std::uint32_t>(v.animators.size());
    e.animator_count = 1;
    pack::AnimatorRecord a{};
    a.track_first = {kNone, kNone, kNone};
    switch (i % 3) {
      case 0:
        a.kind = static_cast<std::uint32_t>(pack::AnimatorKind::Oscillate);
        a.channel = static_cast<std::uint32_t>(pack::Channel::Translate);
        a.component = 1;
        a.amplitude = 0.5f;
        a.frequency = 0.25f + 0.001f * float(i % 97);
        a.offset = 1.0f;
        break;
      case 1:
        a.kind = static_cast<std::uint32_t>(pack::AnimatorKind::Spin);
        a.axis = {0, 1, 0};
        a.degrees_per_second = 10.0f + float(i % 50);
        break;
      default: {
        a.kind = static_cast<std::uint32_t>(pack::AnimatorKind::Path);
        a.path_mode = static_cast<std::uint32_t>(pack::PathMode::Loop);
        a.track_first[0] = static_cast<std::uint32_t>(v.keyframes.size());
        a.track_count[0] = 4;
        for (int k = 0; k < 4; ++k) v.keyframes.push_back(key(float(k), {float(k % 2), 0, float(k), 0}));
        a.track_first[1] = static_cast<std::uint32_t>(v.keyframes.size());
        a.track_count[1] = 2;
        const glm::quat q = glm::angleAxis(glm::radians(120.0f), glm::vec3(0, 1, 0));
        v.keyframes.push_back(key(0, {0, 0, 0, 1}));
        v.keyframes.push_back(key(3, {q.x, q.y, q.z, q.w}));
        break;
      }
    }
    v.animators.push_back(a);
    v.entities.push_back(e);
  }
  return v;
}

// 1,000 characters sharing one model of 20 nodes (a spine of 5, two arms and two legs of 4
// nodes from the spine, legs of 4 and 3 from the root), one skin over all 20, and a 1 s clip of 31 keys: a rotation
// channel on every joint and a translation on the root, linear. Each character starts its clip
// at its own time, so no two sample the same keys.
pack::PackView skinned_scene(std::uint32_t count) {
  pack::PackView v;
  constexpr std::uint32_t kJoints = 20;
  constexpr std::uint32_t kKeys = 31;
  pack::ModelRecord m{};
  m.first_node = 0;
  m.node_count = kJoints;
  m.first_skin = 0;
  m.skin_count = 1;
  m.first_clip = 0;
  m.clip_count = 1;
  m.first_part = 0;
  m.part_count = 1;
  v.models.push_back(m);
  for (std::uint32_t j = 0; j < kJoints; ++j) {
    pack::NodeRecord n{};
    // 0-4 spine; 5-8 left arm from 4; 9-12 right arm from 4; 13-16 left leg from 0; 17-19 right leg from 0.
    n.parent = j == 0 ? kNone : (j == 5 || j == 9) ? 4 : (j == 13 || j == 17) ? 0 : j - 1;
    n.translate = {0.0f, 0.2f, 0.0f};
    n.rotation = {0, 0, 0, 1};
    n.scale = {1, 1, 1};
    v.nodes.push_back(n);
  }
  pack::SkinRecord skin{};
  skin.first_joint = 0;
  skin.joint_count = kJoints;
  skin.skeleton = 0;
  v.skins.push_back(skin);
  for (std::uint32_t j = 0; j < kJoints; ++j) {
    pack::JointRecord joint{};
    joint.node = j;
    joint.inverse_bind = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -0.2f * float(j), 0, 1};
    v.joints.push_back(joint);
  }
  pack::MeshRecord mesh{};
  mesh.vertex_count = 3;
  mesh.index_count = 3;
  v.meshes.push_back(mesh);
  pack::PartRecord part{};
  part.mesh = 0;
  part.material = kNone;
  part.node = kNone;
  part.skin = 0;
  v.parts.push_back(part);

  pack::ClipRecord clip{};
  clip.duration = 1.0f;
  clip.first_channel = 0;
  auto add_channel = [&](std::uint32_t node, pack::ChannelPath path, std::uint32_t components, auto value) {
    pack::SamplerRecord s{};
    s.interpolation = static_cast<std::uint32_t>(pack::Interpolation::Linear);
    s.key_count = kKeys;
    s.components = components;
    s.input_offset = static_cast<std::uint32_t>(v.anim_data.size());
    for (std::uint32_t k = 0; k < kKeys; ++k) v.anim_data.push_back(float(k) / float(kKeys - 1));
    s.output_offset = static_cast<std::uint32_t>(v.anim_data.size());
    for (std::uint32_t k = 0; k < kKeys; ++k) {
      const glm::vec4 x = value(float(k) / float(kKeys - 1));
      for (std::uint32_t c = 0; c < components; ++c) v.anim_data.push_back(x[c]);
    }
    v.samplers.push_back(s);
    pack::ChannelRecord ch{};
    ch.sampler = static_cast<std::uint32_t>(v.samplers.size() - 1);
    ch.node = node;
    ch.path = static_cast<std::uint32_t>(path);
    v.channels.push_back(ch);
    ++clip.channel_count;
  };
  add_channel(0, pack::ChannelPath::Translation, 3,
              [](float u) { return glm::vec4(0, 0.05f * std::sin(6.2831853f * u), 0, 0); });
  for (std::uint32_t j = 0; j < kJoints; ++j) {
    add_channel(j, pack::ChannelPath::Rotation, 4, [j](float u) {
      const glm::quat q = glm::angleAxis(0.6f * std::sin(6.2831853f * u + float(j)), glm::normalize(glm::vec3(1, float(j % 3), 0.5f)));
      return glm::vec4(q.x, q.y, q.z, q.w);
    });
  }
  v.clips.push_back(clip);
  for (std::uint32_t i = 0; i < count; ++i) {
    pack::EntityRecord e = entity(kNone, {float(i % 40), 0.0f, float(i / 40)});
    e.model = 0;
    e.clip = 0;
    e.clip_mode = static_cast<std::uint32_t>(pack::PathMode::Loop);
    e.clip_start = -0.37f * float(i);
    v.entities.push_back(e);
  }
  return v;
}

void run(benchmark::State& state, const pack::PackView& v) {
  const play::Poser poser(v);
  play::ScenePose pose = poser.make_pose();
  std::int64_t frame = 12345;  // well into the scene: no key or angle is at a trivial value
  for (auto _ : state) {
    poser.pose(play::frame_time(frame++, 30.0), pose);
    benchmark::DoNotOptimize(pose.world.data());
    benchmark::DoNotOptimize(pose.joints.data());
    benchmark::ClobberMemory();
  }
  state.counters["entities"] = double(v.entities.size());
  state.counters["joint_matrices"] = double(pose.joints.size());
}

void BM_PoseRigid100k(benchmark::State& state) {
  static const pack::PackView v = rigid_scene(100'000);
  run(state, v);
}

void BM_PoseSkinned1000x20(benchmark::State& state) {
  static const pack::PackView v = skinned_scene(1000);
  run(state, v);
}

// The rigid layer alone, as the renderer called it before the Poser existed: for comparison.
void BM_PoseEntitiesRigid100k(benchmark::State& state) {
  static const pack::PackView v = rigid_scene(100'000);
  std::vector<glm::mat4> world;
  std::int64_t frame = 12345;  // well into the scene: no key or angle is at a trivial value
  for (auto _ : state) {
    play::pose_entities(v, play::frame_time(frame++, 30.0), world);
    benchmark::DoNotOptimize(world.data());
  }
}

BENCHMARK(BM_PoseRigid100k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseSkinned1000x20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseEntitiesRigid100k)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
