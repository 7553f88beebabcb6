// What the glTF import keeps for posing: node hierarchies, skins, morph targets, clips, vertex
// colours and cameras, from the Khronos samples and from hand-built documents, and the located
// errors (E0302, E0308, E0309, E0310) and warnings (W0311) of broken motion data.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include <glm/gtc/matrix_transform.hpp>

#include "compiler/import/import.h"
#include "tests/gltf_test_util.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

using namespace gltf_test_util;

// An error with `code` whose message holds `text`, and no model.
void expect_refused(const Result& r, Code code, std::string_view text) {
  EXPECT_FALSE(r.model);
  bool found = false;
  for (const Diagnostic& d : r.diags.items()) {
    found = found || (d.severity == Severity::Error && d.code == code && d.message.find(text) != std::string::npos);
  }
  EXPECT_TRUE(found) << "expected " << info(code).id << " with '" << text << "'\n" << r.text();
}

// ---------------------------------------------------------------------------------------------
// Samples

TEST(GltfMotionSamples, SimpleSkinKeepsNodesSkinAndClip) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Result r = import_file(kAssets / "gltf/simple_skin/simple_skin.gltf");
  ASSERT_TRUE(r.model) << r.text();
  const ImportedModel& m = *r.model;
  ASSERT_EQ(m.nodes.size(), 3u);
  EXPECT_EQ(m.nodes[0].parent, -1);
  EXPECT_EQ(m.nodes[1].parent, 0);
  EXPECT_EQ(m.nodes[2].parent, 1);
  EXPECT_EQ(m.nodes[1].translate, glm::vec3(0, 1, 0));
  ASSERT_EQ(m.parts.size(), 1u);
  EXPECT_EQ(m.parts[0].node, 0);
  EXPECT_EQ(m.parts[0].skin, 0);
  EXPECT_EQ(m.parts[0].transform, glm::mat4(1.0f));
  ASSERT_EQ(m.skins.size(), 1u);
  EXPECT_EQ(m.skins[0].joints, (std::vector<int>{1, 2}));
  ASSERT_EQ(m.skins[0].inverse_bind.size(), 2u);
  // The file's second inverse bind matrix translates by -1 in y.
  EXPECT_FLOAT_EQ(m.skins[0].inverse_bind[1][3][1], -1.0f);
  const MeshData& mesh = m.meshes[m.parts[0].mesh];
  ASSERT_EQ(mesh.joints.size(), mesh.vertices.size());
  ASSERT_EQ(mesh.weights.size(), mesh.vertices.size());
  for (const auto& w : mesh.weights) EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0f, 1e-6f);
  ASSERT_EQ(m.clips.size(), 1u);
  EXPECT_EQ(m.clips[0].name, "animation 0");
  ASSERT_EQ(m.clips[0].channels.size(), 1u);
  const ImportedChannel& c = m.clips[0].channels[0];
  EXPECT_EQ(c.node, 2);
  EXPECT_EQ(c.path, pack::ChannelPath::Rotation);
  EXPECT_EQ(c.sampler.interpolation, pack::Interpolation::Linear);
  EXPECT_EQ(c.sampler.components, 4);
  EXPECT_EQ(c.sampler.times.size(), 12u);
  EXPECT_EQ(c.sampler.values.size(), 48u);
  EXPECT_FLOAT_EQ(c.sampler.times.back(), 5.5f);
}

TEST(GltfMotionSamples, AnimatedMorphCubeKeepsTargetsAndWeightsClip) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Result r = import_file(kAssets / "gltf/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf");
  ASSERT_TRUE(r.model) << r.text();
  const ImportedModel& m = *r.model;
  ASSERT_EQ(m.nodes.size(), 1u);
  EXPECT_EQ(m.nodes[0].name, "AnimatedMorphCube");
  EXPECT_EQ(m.nodes[0].scale, glm::vec3(100.0f));
  ASSERT_EQ(m.parts.size(), 1u);
  const MeshData& mesh = m.meshes[m.parts[0].mesh];
  ASSERT_EQ(mesh.morphs.size(), 2u);
  for (const auto& t : mesh.morphs) {
    EXPECT_EQ(t.positions.size(), mesh.vertices.size());
    EXPECT_EQ(t.normals.size(), mesh.vertices.size());
    EXPECT_EQ(t.tangents.size(), mesh.vertices.size());
    EXPECT_EQ(t.default_weight, 0.0f);
  }
  EXPECT_EQ(mesh.tangents.size(), mesh.vertices.size());
  ASSERT_EQ(m.clips.size(), 1u);
  EXPECT_EQ(m.clips[0].name, "Square");
  ASSERT_EQ(m.clips[0].channels.size(), 1u);
  EXPECT_EQ(m.clips[0].channels[0].path, pack::ChannelPath::Weights);
  EXPECT_EQ(m.clips[0].channels[0].sampler.components, 2);
  EXPECT_EQ(m.clips[0].channels[0].sampler.times.size(), 127u);
  EXPECT_EQ(m.clips[0].channels[0].sampler.values.size(), 254u);
}

TEST(GltfMotionSamples, MorphDefaultsWithoutAnimationStayFlat) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Result r = import_file(kAssets / "gltf/MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf");
  ASSERT_TRUE(r.model) << r.text();
  // Nothing animates or skins it: parts keep fixed transforms, no nodes.
  EXPECT_TRUE(r.model->nodes.empty());
  ASSERT_EQ(r.model->parts.size(), 2u);
  for (const ImportedPart& p : r.model->parts) {
    EXPECT_EQ(p.node, -1);
    const MeshData& mesh = r.model->meshes[p.mesh];
    ASSERT_EQ(mesh.morphs.size(), 1u);
    EXPECT_FLOAT_EQ(mesh.morphs[0].default_weight, 0.5f);
    EXPECT_EQ(mesh.morphs[0].positions.size(), mesh.vertices.size());
    EXPECT_TRUE(mesh.morphs[0].normals.empty());
  }
  const Result simple = import_file(kAssets / "gltf/SimpleMorph/glTF/SimpleMorph.gltf");
  ASSERT_TRUE(simple.model) << simple.text();
  ASSERT_EQ(simple.model->clips.size(), 1u);
  EXPECT_EQ(simple.model->clips[0].channels.at(0).sampler.times.size(), 5u);
  EXPECT_FLOAT_EQ(simple.model->meshes.at(0).morphs.at(1).default_weight, 0.5f);
}

TEST(GltfMotionSamples, PerspectiveCamerasAtTheirNodes) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Result r = import_file(kAssets / "gltf/cameras/Cameras.gltf");
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->cameras.size(), 1u) << "the orthographic camera is skipped";
  const ImportedCamera& c = r.model->cameras[0];
  EXPECT_EQ(c.name, "camera 0");
  EXPECT_EQ(c.position, glm::vec3(0.5f, 0.5f, 3.0f));
  EXPECT_NEAR(c.yfov_degrees, 0.7f * 180.0f / 3.14159265f, 1e-4f);
  EXPECT_FLOAT_EQ(c.near_plane, 0.01f);
  EXPECT_FLOAT_EQ(c.far_plane, 100.0f);
  EXPECT_TRUE(r.diags.contains(Code::ModelIgnored));
}

// ---------------------------------------------------------------------------------------------
// Hand-built documents

// A triangle skinned by two joint nodes (1, 2 under node 1), weights given by the caller.
Builder skinned(const std::vector<std::uint8_t>& joints, const std::vector<float>& weights) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int j = b.accessor(joints, 5121, "VEC4", 3);
  const int w = b.accessor(weights, 5126, "VEC4", 3);
  const int mesh = b.mesh({{"POSITION", pos}, {"JOINTS_0", j}, {"WEIGHTS_0", w}});
  b.node({{"mesh", mesh}, {"skin", 0}});
  b.node({{"children", {2}}, {"name", "hip"}});
  b.node({{"name", "knee"}, {"translation", {0, 1, 0}}});
  b.doc()["skins"] = Json::array({{{"joints", {1, 2}}}});
  b.scene({0, 1});
  return b;
}

TEST(GltfMotion, SkinWithoutInverseBindMatricesUsesIdentity) {
  Builder b = skinned({0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->skins.size(), 1u);
  EXPECT_EQ(r.model->skins[0].inverse_bind, (std::vector<glm::mat4>(2, glm::mat4(1.0f))));
  EXPECT_EQ(r.model->nodes.at(1).name, "hip");
  EXPECT_EQ(r.model->nodes.at(2).name, "knee");
  EXPECT_EQ(r.model->nodes.at(2).parent, 1);
  const MeshData& mesh = r.model->meshes.at(0);
  EXPECT_EQ(mesh.joints.at(0), (std::array<std::uint16_t, 4>{0, 1, 0, 0}));
  EXPECT_EQ(mesh.weights.at(0), (std::array<float, 4>{0.5f, 0.5f, 0, 0}));
  EXPECT_EQ(mesh.joints.at(1), (std::array<std::uint16_t, 4>{1, 0, 0, 0}));
}

TEST(GltfMotion, NormalizedWeightsAreDecodedAndRenormalised) {
  Builder b = skinned({0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  // Replace WEIGHTS_0 with UNSIGNED_BYTE normalized: 100/255 and 155/255 sum to 1 exactly,
  // 1/255 and 1/255 do not (renormalised to halves).
  const int w = b.accessor(std::vector<std::uint8_t>{100, 155, 0, 0, 1, 1, 0, 0, 255, 0, 0, 0}, 5121, "VEC4", 3,
                           {{"normalized", true}});
  b.doc()["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = w;
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  const MeshData& mesh = r.model->meshes.at(0);
  EXPECT_NEAR(mesh.weights.at(0)[0], 155.0f / 255.0f, 1e-6f);  // largest first
  EXPECT_EQ(mesh.joints.at(0)[0], 1);
  EXPECT_NEAR(mesh.weights.at(1)[0], 0.5f, 1e-6f);
  EXPECT_NEAR(mesh.weights.at(1)[1], 0.5f, 1e-6f);
}

TEST(GltfMotion, ExtraWeightSetsFoldIntoTheFourLargest) {
  Builder b = skinned({0, 1, 2, 3, 0, 1, 0, 0, 0, 1, 0, 0}, {0.1f, 0.2f, 0.05f, 0.05f, 1, 0, 0, 0, 1, 0, 0, 0});
  b.doc()["skins"][0]["joints"] = {1, 2, 3, 4, 5, 6};
  for (int i = 0; i < 4; ++i) b.doc()["nodes"][2]["children"].push_back(b.node(Json::object()));
  // Vertex 0: joints 0..5 with weights .1 .2 .05 .05 | .4 .2: keeps .4 .2 .2 .1 (the first .2
  // listed first), renormalised by 0.9.
  const int j1 = b.accessor(std::vector<std::uint8_t>{4, 5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, 5121, "VEC4", 3);
  const int w1 = b.accessor(std::vector<float>{0.4f, 0.2f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, 5126, "VEC4", 3);
  b.doc()["meshes"][0]["primitives"][0]["attributes"]["JOINTS_1"] = j1;
  b.doc()["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_1"] = w1;
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  const MeshData& mesh = r.model->meshes.at(0);
  EXPECT_EQ(mesh.joints.at(0), (std::array<std::uint16_t, 4>{4, 1, 5, 0}));
  EXPECT_NEAR(mesh.weights.at(0)[0], 0.4f / 0.9f, 1e-6f);
  EXPECT_NEAR(mesh.weights.at(0)[1], 0.2f / 0.9f, 1e-6f);
  EXPECT_NEAR(mesh.weights.at(0)[3], 0.1f / 0.9f, 1e-6f);
  EXPECT_TRUE(r.diags.contains(Code::WeightsFolded)) << r.text();
  EXPECT_TRUE(r.message_contains("meshes[0].primitives[0]: JOINTS_1/WEIGHTS_1 folded into the 4 largest weights"))
      << r.text();
}

TEST(GltfMotion, SkinErrorsAreLocated) {
  expect_refused(import_text(skinned({0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}).text()),
                 Code::SkinInvalid, "model.gltf: nodes[0]: its mesh uses joint 2, but skins[0] has 2 joints");
  expect_refused(import_text(skinned({0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0}).text()),
                 Code::SkinInvalid, "model.gltf: meshes[0].primitives[0]: vertex 1's joint weights sum to 0");
  expect_refused(import_text(skinned({0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {0.5f, NAN, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}).text()),
                 Code::SkinInvalid, "meshes[0].primitives[0].attributes.WEIGHTS_0: accessors[2] component 1 is not a finite float");
  expect_refused(import_text(skinned({0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {1.5f, -0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}).text()),
                 Code::SkinInvalid, "vertex 0 has the negative weight -0.5");

  Builder missing = skinned({0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  missing.doc()["skins"][0]["joints"] = {1, 9};
  expect_refused(import_text(missing.text()), Code::SkinInvalid,
                 "model.gltf: skins[0].joints[1]: refers to nodes[9], but the file has 3 nodes");

  Builder big = skinned({0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  std::vector<int> joints = {1, 2};
  for (std::uint32_t i = 0; i < pack::kMaxSkinJoints - 1; ++i) {
    const int n = big.node(Json::object());
    big.doc()["nodes"][2]["children"].push_back(n);
    joints.push_back(n);
  }
  big.doc()["skins"][0]["joints"] = joints;
  expect_refused(import_text(big.text()), Code::SkinLimit, "model.gltf: skins[0]: has 257 joints; the player supports at most 256");

  Builder loop = skinned({0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  loop.doc()["nodes"][2]["children"] = {1};
  expect_refused(import_text(loop.text()), Code::SkinInvalid, "skins[0].joints[0]: nodes[1] is part of a node loop");
}

// A skin poses every primitive of its mesh: one without JOINTS/WEIGHTS cannot be posed.
TEST(GltfMotion, EveryPrimitiveOfASkinnedMeshHasTheSameJointSets) {
  Builder b = skinned({0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  b.doc()["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}});
  expect_refused(import_text(b.text()), Code::ModelMalformed,
                 "model.gltf: meshes[0].primitives[1]: has 0 JOINTS sets, other primitives 1");
}

// A triangle whose node 0 is animated by one sampler; the caller fills in the keys.
Builder animated(const std::vector<float>& times, const std::vector<float>& values, const std::string& type,
                 const std::string& path, const std::string& interpolation = "LINEAR") {
  Builder b = triangle();
  const auto [lo, hi] = std::minmax_element(times.begin(), times.end());
  Json bounds = Json::object();
  if (!times.empty() && !std::isnan(*lo) && !std::isnan(*hi)) bounds = {{"min", {*lo}}, {"max", {*hi}}};
  else bounds = {{"min", {0}}, {"max", {0}}};
  const int in = b.accessor(times, 5126, "SCALAR", static_cast<int>(times.size()), bounds);
  const int comps = type == "VEC3" ? 3 : type == "VEC4" ? 4 : type == "VEC2" ? 2 : 1;
  const int out = b.accessor(values, 5126, type, static_cast<int>(values.size()) / comps);
  b.doc()["animations"] = Json::array(
      {{{"name", "walk"},
        {"samplers", Json::array({{{"input", in}, {"output", out}, {"interpolation", interpolation}}})},
        {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", path}}}}})}}});
  return b;
}

TEST(GltfMotion, ClipsKeepInterpolationAndKeysAsAuthored) {
  const Result step = import_text(animated({0, 0.5f, 2}, {0, 0, 0, 1, 0, 0, 2, 0, 0}, "VEC3", "translation", "STEP").text());
  ASSERT_TRUE(step.model) << step.text();
  ASSERT_EQ(step.model->clips.size(), 1u);
  EXPECT_EQ(step.model->clips[0].name, "walk");
  const ImportedSampler& s = step.model->clips[0].channels.at(0).sampler;
  EXPECT_EQ(s.interpolation, pack::Interpolation::Step);
  EXPECT_EQ(s.times, (std::vector<float>{0, 0.5f, 2}));
  EXPECT_EQ(s.values, (std::vector<float>{0, 0, 0, 1, 0, 0, 2, 0, 0}));
  // The animated node is kept and its part hangs from it.
  ASSERT_EQ(step.model->nodes.size(), 1u);
  EXPECT_EQ(step.model->parts.at(0).node, 0);

  const Result cubic = import_text(
      animated({0, 1}, {0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0, 2, 2, 2, 0, 0, 0}, "VEC3", "scale", "CUBICSPLINE").text());
  ASSERT_TRUE(cubic.model) << cubic.text();
  const ImportedSampler& c = cubic.model->clips[0].channels.at(0).sampler;
  EXPECT_EQ(c.interpolation, pack::Interpolation::CubicSpline);
  EXPECT_EQ(c.values.size(), 18u) << "in-tangent, value and out-tangent per key";
  EXPECT_EQ(cubic.model->clips[0].channels[0].path, pack::ChannelPath::Scale);
}

TEST(GltfMotion, NormalizedRotationKeysAreDecoded) {
  Builder b = animated({0, 1}, {0, 0, 0, 1, 0, 0, 0, 1}, "VEC4", "rotation");
  // SHORT normalized: 32767 is 1.0, -32767 is -1.0.
  const int out = b.accessor(std::vector<std::int16_t>{0, 0, 0, 32767, 0, -32767, 0, 0}, 5122, "VEC4", 2,
                             {{"normalized", true}});
  b.doc()["animations"][0]["samplers"][0]["output"] = out;
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->clips.size(), 1u);
  ASSERT_EQ(r.model->clips[0].channels.size(), 1u);
  EXPECT_EQ(r.model->clips[0].channels[0].sampler.values, (std::vector<float>{0, 0, 0, 1, 0, -1, 0, 0}));
}

TEST(GltfMotion, ClipNamesAreUnique) {
  Builder b = animated({0, 1}, {0, 0, 0, 1, 0, 0}, "VEC3", "translation");
  Json a = b.doc()["animations"][0];
  b.doc()["animations"].push_back(a);
  a.erase("name");
  b.doc()["animations"].push_back(a);
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->clips.size(), 3u);
  EXPECT_EQ(r.model->clips[0].name, "walk");
  EXPECT_EQ(r.model->clips[1].name, "walk 2");
  EXPECT_EQ(r.model->clips[2].name, "animation 2");
}

TEST(GltfMotion, AnimationErrorsAreLocated) {
  expect_refused(import_text(animated({0, 0.75f, 0.5f}, std::vector<float>(9, 0.0f), "VEC3", "translation").text()),
                 Code::AnimationInvalid,
                 "model.gltf: animations[0].samplers[0]: input times do not strictly increase (key 2 at 0.5 s after 0.75 s)");
  expect_refused(import_text(animated({-1, 1}, std::vector<float>(6, 0.0f), "VEC3", "translation").text()),
                 Code::AnimationInvalid, "animations[0].samplers[0]: input time of key 0 is -1 s");
  expect_refused(import_text(animated({0, NAN}, std::vector<float>(6, 0.0f), "VEC3", "translation").text()),
                 Code::AnimationInvalid, "animations[0].samplers[0].input: accessors[1] component 1 is not a finite float");
  expect_refused(import_text(animated({0, 1}, {0, 0, 0, INFINITY, 0, 0}, "VEC3", "translation").text()),
                 Code::AnimationInvalid, "animations[0].samplers[0].output: accessors[2] component 3 is not a finite float");
  expect_refused(import_text(animated({0, 1}, std::vector<float>(9, 0.0f), "VEC3", "translation").text()),
                 Code::AnimationInvalid, "animations[0].samplers[0]: output accessors[2] holds 3 elements for 2 input keys; 2 expected");
  expect_refused(import_text(animated({0, 1}, std::vector<float>(6, 0.0f), "VEC3", "translation", "CUBICSPLINE").text()),
                 Code::AnimationInvalid, "holds 2 elements for 2 input keys; 6 expected");
  expect_refused(import_text(animated({0, 1}, std::vector<float>(4, 0.0f), "VEC2", "translation").text()),
                 Code::AnimationInvalid, "animations[0].samplers[0]: output accessors[2] is {VEC2, FLOAT}, which cannot animate translation");
  expect_refused(import_text(animated({0, 1}, std::vector<float>(2, 0.0f), "SCALAR", "weights").text()),
                 Code::AnimationInvalid, "animations[0].channels[0].target: nodes[0] has no morph targets to weight");
  expect_refused(import_text(animated({0, 1}, {0, 0, 0, 1, 0, 0, 0, 0}, "VEC4", "rotation").text()),
                 Code::AnimationInvalid, "animations[0].samplers[0].output: rotation key 1 is not a unit quaternion");
  Builder far = animated({0, 1}, std::vector<float>(6, 0.0f), "VEC3", "translation");
  far.doc()["animations"][0]["channels"][0]["target"]["node"] = 7;
  expect_refused(import_text(far.text()), Code::AnimationInvalid,
                 "animations[0].channels[0].target.node: 7 is not a node: the file has 1 nodes");
}

TEST(GltfMotion, TooManyMorphTargetsAreUnsupported) {
  Builder b = triangle();
  const int delta = b.positions(std::vector<float>(9, 0.0f));
  Json targets = Json::array();
  for (std::uint32_t i = 0; i <= pack::kMaxMorphTargets; ++i) targets.push_back({{"POSITION", delta}});
  b.doc()["meshes"][0]["primitives"][0]["targets"] = targets;
  expect_refused(import_text(b.text()), Code::ModelUnsupported,
                 "model.gltf: meshes[0].primitives[0].targets: 65 morph targets; the player supports at most 64");
}

TEST(GltfMotion, NodeWeightsOverrideTheMeshDefaults) {
  Builder b = triangle();
  const int delta = b.positions({0, 0, 1, 0, 0, 1, 0, 0, 1});
  b.doc()["meshes"][0]["primitives"][0]["targets"] = Json::array({{{"POSITION", delta}}});
  b.doc()["meshes"][0]["weights"] = {0.25};
  b.doc()["nodes"][0]["weights"] = {0.75};
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->nodes.size(), 1u);
  EXPECT_EQ(r.model->nodes[0].weights, (std::vector<float>{0.75f}));
  EXPECT_FLOAT_EQ(r.model->meshes.at(0).morphs.at(0).default_weight, 0.25f);
  EXPECT_EQ(r.model->meshes[0].morphs[0].positions.at(2), glm::vec3(0, 0, 1));
}

TEST(GltfMotion, VertexColoursInEveryFormat) {
  struct Case {
    Json (*make)(Builder&);
    std::array<float, 4> first;
  };
  const Case cases[] = {
      {[](Builder& b) { return Json(b.accessor(std::vector<float>{0.5f, 0.25f, 1, 0, 0, 0, 0, 0, 0}, 5126, "VEC3", 3)); },
       {0.5f, 0.25f, 1.0f, 1.0f}},
      {[](Builder& b) {
         return Json(b.accessor(std::vector<std::uint8_t>{255, 0, 51, 102, 0, 0, 0, 0, 0, 0, 0, 0}, 5121, "VEC4", 3,
                                {{"normalized", true}}));
       },
       {1.0f, 0.0f, 0.2f, 0.4f}},
      {[](Builder& b) {
         // 6-byte elements: vertex data needs a 4-byte stride.
         const int a = b.accessor(std::vector<std::uint16_t>{65535, 0, 13107, 0, 0, 0, 0, 0, 0, 0, 0, 0}, 5123,
                                  "VEC3", 3, {{"normalized", true}});
         b.doc()["bufferViews"].back()["byteStride"] = 8;
         return Json(a);
       },
       {1.0f, 0.0f, 0.2f, 1.0f}},
  };
  for (const Case& c : cases) {
    Builder b = triangle();
    b.doc()["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = c.make(b);
    const Result r = import_text(b.text());
    ASSERT_TRUE(r.model) << r.text();
    EXPECT_FALSE(r.diags.contains(Code::ModelIgnored)) << r.text();
    const MeshData& mesh = r.model->meshes.at(0);
    ASSERT_EQ(mesh.colors.size(), 3u);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(mesh.colors[0][k], c.first[k], 1e-6f) << k;
  }
  // A mesh without colours stores none.
  const Result plain = import_text(triangle().text());
  ASSERT_TRUE(plain.model) << plain.text();
  EXPECT_TRUE(plain.model->meshes.at(0).colors.empty());
}

TEST(GltfMotion, KeptMatrixNodesAreDecomposed) {
  Builder b = animated({0, 1}, std::vector<float>(6, 0.0f), "VEC3", "translation");
  // Node 1, a child of the animated node: a matrix of scale 2, a quarter turn about z, and a
  // translation (1, 2, 3).
  const int child = b.node({{"matrix", {0, 2, 0, 0, -2, 0, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1}}, {"mesh", 0}});
  b.doc()["nodes"][0]["children"] = {child};
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->nodes.size(), 2u);
  const ImportedNode& n = r.model->nodes[1];
  EXPECT_EQ(n.parent, 0);
  EXPECT_EQ(n.translate, glm::vec3(1, 2, 3));
  EXPECT_NEAR(n.scale.x, 2.0f, 1e-6f);
  EXPECT_NEAR(n.scale.z, 2.0f, 1e-6f);
  EXPECT_NEAR(std::abs(n.rotation.z), std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(std::abs(n.rotation.w), std::sqrt(0.5f), 1e-6f);
  ASSERT_EQ(r.model->parts.size(), 2u);
  EXPECT_EQ(r.model->parts[1].node, 1);
}

// What the import reads from the JSON itself is type-checked first, with a located error.
TEST(GltfMotion, NamesAndWeightsOfTheWrongTypeAreLocated) {
  Builder cam = triangle();
  cam.doc()["cameras"] = Json::array({{{"name", 7}, {"type", "perspective"}, {"perspective", {{"yfov", 1}, {"znear", 0.1}}}}});
  cam.doc()["nodes"].push_back({{"camera", 0}});
  cam.doc()["scenes"][0]["nodes"].push_back(1);
  expect_refused(import_text(cam.text()), Code::ModelMalformed, "model.gltf: cameras[0].name: must be a string");

  Builder w = triangle();
  w.doc()["meshes"][0]["primitives"][0]["targets"] = Json::array({{{"POSITION", 0}}});
  w.doc()["nodes"][0]["weights"] = {"heavy"};
  expect_refused(import_text(w.text()), Code::ModelMalformed, "model.gltf: nodes[0].weights[0]: must be a number");
}

// A camera without zfar has an infinite far plane: it gets 10^4 times its near plane.
TEST(GltfMotion, InfiniteFarPlaneBecomesFinite) {
  Builder b = triangle();
  b.doc()["cameras"] = Json::array({{{"name", "eye"}, {"type", "perspective"}, {"perspective", {{"yfov", 1}, {"znear", 0.5}}}}});
  b.doc()["nodes"].push_back({{"camera", 0}, {"translation", {0, 0, 4}}});
  b.doc()["scenes"][0]["nodes"].push_back(1);
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->cameras.size(), 1u);
  EXPECT_EQ(r.model->cameras[0].name, "eye");
  EXPECT_FLOAT_EQ(r.model->cameras[0].far_plane, 5000.0f);
  EXPECT_EQ(r.model->cameras[0].position, glm::vec3(0, 0, 4));
}

// The fuzzers' glTF seeds reach the motion code only while they import: the skinned, morphed
// and animated ones must stay valid (the truncated ones are meant to fail).
TEST(GltfMotion, FuzzSeedsWithMotionImport) {
  std::size_t seen = 0;
  for (const char* dir : {"fuzz/corpus/fuzz_model_gltf", "fuzz/corpus/fuzz_model_glb"}) {
    for (const auto& e : fs::directory_iterator(fs::path(DIORAMA_SOURCE_DIR) / dir)) {
      if (e.path().filename().string().find("truncated") != std::string::npos) continue;
      // The fuzz target hands the bytes over as model.gltf / model.glb alone in a folder.
      TempDir tmp;
      const fs::path copy = tmp.scene() / ("model" + e.path().extension().string());
      fs::copy_file(e.path(), copy);
      const Result r = import_at(copy, tmp.scene());
      EXPECT_TRUE(r.model) << e.path() << "\n" << r.text();
      if (r.model && (!r.model->clips.empty() || !r.model->skins.empty())) ++seen;
    }
  }
  EXPECT_GE(seen, 5u) << "the skinned and morphed seeds are missing";
}

// ImportOptions' scale and up axis on a posed model: the roots and their keys change, nothing
// below them, and fixed parts, cameras and tags follow.
TEST(ModelTransform, MovesRootsKeysCamerasAndTags) {
  ImportedModel m;
  m.nodes.push_back({"root", -1, {1, 0, 0}, glm::quat(1, 0, 0, 0), glm::vec3(1.0f), {}});
  m.nodes.push_back({"child", 0, {0, 1, 0}, glm::quat(1, 0, 0, 0), glm::vec3(1.0f), {}});
  ImportedPart fixed;
  fixed.transform = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 1));
  ImportedPart hung;
  hung.node = 1;
  m.parts = {fixed, hung};
  ImportedClip clip;
  clip.channels.push_back({0, pack::ChannelPath::Translation, {pack::Interpolation::Linear, {0}, {0, 0, 1}, 3}});
  clip.channels.push_back({0, pack::ChannelPath::Scale, {pack::Interpolation::Step, {0}, {1, 2, 3}, 3}});
  clip.channels.push_back({1, pack::ChannelPath::Translation, {pack::Interpolation::Linear, {0}, {0, 0, 1}, 3}});
  m.clips.push_back(clip);
  m.cameras.push_back({"cam", {0, 0, 1}, glm::quat(1, 0, 0, 0), 50, 0.1f, 100});
  m.tags.push_back({"tag_weapon", {{0, 0, 1, 1, 0, 0, 0, 1, 0, 0, 0, 1}}});
  // Z up to Y up ((x, y, z) -> (x, z, -y)), then scale 2.
  const glm::mat4 zup(glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, -1, 0), glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, 0, 1));
  apply_model_transform(m, glm::scale(glm::mat4(1.0f), glm::vec3(2.0f)) * zup);
  auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-6f; };
  EXPECT_TRUE(near(m.nodes[0].translate, {2, 0, 0}));
  EXPECT_TRUE(near(m.nodes[0].scale, glm::vec3(2.0f)));
  EXPECT_TRUE(near(glm::mat3_cast(m.nodes[0].rotation) * glm::vec3(0, 0, 1), {0, 1, 0}));
  EXPECT_TRUE(near(m.nodes[1].translate, {0, 1, 0})) << "below the roots nothing changes";
  EXPECT_TRUE(near(glm::vec3(m.parts[0].transform[3]), {0, 2, 0}));
  EXPECT_EQ(m.parts[1].transform, glm::mat4(1.0f));
  const auto& keys = m.clips[0].channels;
  EXPECT_TRUE(near({keys[0].sampler.values[0], keys[0].sampler.values[1], keys[0].sampler.values[2]}, {0, 2, 0}));
  EXPECT_EQ(keys[1].sampler.values, (std::vector<float>{2, 4, 6}));
  EXPECT_EQ(keys[2].sampler.values, (std::vector<float>{0, 0, 1}));
  EXPECT_TRUE(near(m.cameras[0].position, {0, 2, 0}));
  const auto& f = m.tags[0].frames[0];
  EXPECT_TRUE(near({f[0], f[1], f[2]}, {0, 2, 0}));
  EXPECT_TRUE(near({f[9], f[10], f[11]}, {0, 1, 0})) << "the z axis turns to +y and stays unit";
}

}  // namespace
}  // namespace diorama
