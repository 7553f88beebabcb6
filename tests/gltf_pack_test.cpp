// glTF motion through the whole compiler: each skinned, morphed or animated sample compiled on
// its own, and the pack's node, skin, joint, clip, channel, sampler, morph and stream records
// read back through the verifying reader. Broken motion data writes no pack.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "pack/pack_streams.h"
#include "tests/authoring_test.h"
#include "tests/gltf_test_util.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using authoring::Compiled;
using authoring::compile_scene;
using gltf_test_util::Builder;
using gltf_test_util::kAssets;
using gltf_test_util::Json;

// Compiles a model file on its own (no scene file).
Compiled compile_model(const testing::TempDir& tmp, const fs::path& model) {
  CompileOptions options;
  options.input = model;
  return compile_scene(tmp, "", options);
}

Compiled compile_text(const testing::TempDir& tmp, const std::string& gltf) {
  return compile_model(tmp, tmp.write("model.gltf", gltf));
}

std::vector<float> anim(const pack::PackView& v, std::uint32_t offset, std::uint32_t count) {
  return {v.anim_data.begin() + offset, v.anim_data.begin() + offset + count};
}

bool has_stream(const pack::PackView& v, const pack::MeshRecord& m, pack::StreamSemantic s) {
  return pack::find_stream(v.streams, m.first_stream, m.stream_count, s) != pack::kNone;
}

TEST(GltfPack, SimpleSkin) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  testing::TempDir tmp;
  const Compiled c = compile_model(tmp, kAssets / "gltf/simple_skin/simple_skin.gltf");
  ASSERT_TRUE(c.bytes) << c.messages();
  const pack::PackView v = c.view();
  ASSERT_EQ(v.models.size(), 1u);
  const pack::ModelRecord& m = v.models[0];
  ASSERT_EQ(m.node_count, 3u);
  EXPECT_EQ(v.nodes[m.first_node].parent, pack::kNone);
  EXPECT_EQ(v.nodes[m.first_node + 1].parent, m.first_node);
  EXPECT_EQ(v.nodes[m.first_node + 2].parent, m.first_node + 1);
  EXPECT_EQ(v.nodes[m.first_node + 1].translate, (std::array<float, 3>{0, 1, 0}));
  ASSERT_EQ(m.skin_count, 1u);
  const pack::SkinRecord& skin = v.skins[m.first_skin];
  ASSERT_EQ(skin.joint_count, 2u);
  EXPECT_EQ(v.joints[skin.first_joint].node, m.first_node + 1);
  EXPECT_EQ(v.joints[skin.first_joint + 1].node, m.first_node + 2);
  EXPECT_FLOAT_EQ(v.joints[skin.first_joint].inverse_bind[13], -1.0f);
  ASSERT_EQ(m.part_count, 1u);
  const pack::PartRecord& part = v.parts[m.first_part];
  EXPECT_EQ(part.node, m.first_node);
  EXPECT_EQ(part.skin, m.first_skin);
  EXPECT_TRUE(has_stream(v, v.meshes[part.mesh], pack::StreamSemantic::Joints));
  EXPECT_TRUE(has_stream(v, v.meshes[part.mesh], pack::StreamSemantic::Weights));
  EXPECT_FALSE(has_stream(v, v.meshes[part.mesh], pack::StreamSemantic::Color));
  ASSERT_EQ(m.clip_count, 1u);
  const pack::ClipRecord& clip = v.clips[m.first_clip];
  EXPECT_EQ(v.str(clip.name), "animation 0");
  EXPECT_FLOAT_EQ(clip.duration, 5.5f);
  ASSERT_EQ(clip.channel_count, 1u);
  const pack::ChannelRecord& ch = v.channels[clip.first_channel];
  EXPECT_EQ(ch.node, m.first_node + 2);
  EXPECT_EQ(ch.path, static_cast<std::uint32_t>(pack::ChannelPath::Rotation));
  const pack::SamplerRecord& s = v.samplers[ch.sampler];
  EXPECT_EQ(s.interpolation, static_cast<std::uint32_t>(pack::Interpolation::Linear));
  EXPECT_EQ(s.key_count, 12u);
  EXPECT_EQ(s.components, 4u);
  EXPECT_EQ(anim(v, s.input_offset, 3), (std::vector<float>{0.0f, 0.5f, 1.0f}));
  // The second key rotates about z by about 0.38 rad: (0, 0, 0.383, 0.924).
  EXPECT_NEAR(v.anim_data[s.output_offset + 4 + 2], 0.383f, 1e-3f);
  // Bind-pose bounds of the skinned strip: 1 wide, 2 tall.
  EXPECT_NEAR(m.bounds_max[1] - m.bounds_min[1], 2.0f, 1e-5f);
}

TEST(GltfPack, MorphSamples) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  {
    testing::TempDir tmp;
    const Compiled c = compile_model(tmp, kAssets / "gltf/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf");
    ASSERT_TRUE(c.bytes) << c.messages();
    const pack::PackView v = c.view();
    const pack::ModelRecord& m = v.models.at(0);
    ASSERT_EQ(m.node_count, 1u);
    EXPECT_EQ(v.str(v.nodes[m.first_node].name), "AnimatedMorphCube");
    const pack::MeshRecord& mesh = v.meshes[v.parts[m.first_part].mesh];
    ASSERT_EQ(mesh.morph_count, 2u);
    EXPECT_EQ(v.parts[m.first_part].skin, pack::kNone);
    const pack::ClipRecord& clip = v.clips.at(m.first_clip);
    EXPECT_EQ(v.str(clip.name), "Square");
    const pack::ChannelRecord& ch = v.channels.at(clip.first_channel);
    EXPECT_EQ(ch.path, static_cast<std::uint32_t>(pack::ChannelPath::Weights));
    EXPECT_EQ(v.samplers[ch.sampler].components, 2u);
    EXPECT_EQ(v.samplers[ch.sampler].key_count, 127u);
  }
  {
    testing::TempDir tmp;
    const Compiled c = compile_model(tmp, kAssets / "gltf/SimpleMorph/glTF/SimpleMorph.gltf");
    ASSERT_TRUE(c.bytes) << c.messages();
    const pack::PackView v = c.view();
    const pack::MeshRecord& mesh = v.meshes[v.parts.at(v.models.at(0).first_part).mesh];
    ASSERT_EQ(mesh.morph_count, 2u);
    EXPECT_FLOAT_EQ(v.morphs[mesh.first_morph + 1].default_weight, 0.5f);
    EXPECT_EQ(v.samplers.at(v.channels.at(v.clips.at(0).first_channel).sampler).key_count, 5u);
  }
  {
    testing::TempDir tmp;
    const Compiled c = compile_model(tmp, kAssets / "gltf/MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf");
    ASSERT_TRUE(c.bytes) << c.messages();
    const pack::PackView v = c.view();
    const pack::ModelRecord& m = v.models.at(0);
    EXPECT_EQ(m.node_count, 0u) << "nothing animates it";
    EXPECT_EQ(m.clip_count, 0u);
    ASSERT_EQ(m.part_count, 2u);
    for (std::uint32_t k = 0; k < m.part_count; ++k) {
      EXPECT_EQ(v.parts[m.first_part + k].node, pack::kNone);
      EXPECT_EQ(v.meshes[v.parts[m.first_part + k].mesh].morph_count, 1u);
    }
  }
}

TEST(GltfPack, ColoursMakeAColourStreamAndPlainMeshesNone) {
  testing::TempDir tmp;
  Builder b = gltf_test_util::triangle();
  b.doc()["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] =
      b.accessor(std::vector<float>{1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1}, 5126, "VEC4", 3);
  const Compiled c = compile_text(tmp, b.text());
  ASSERT_TRUE(c.bytes) << c.messages();
  const pack::PackView v = c.view();
  EXPECT_TRUE(has_stream(v, v.meshes.at(0), pack::StreamSemantic::Color));
  EXPECT_EQ(v.models.at(0).node_count, 0u);
  EXPECT_EQ(v.parts.at(0).node, pack::kNone);
  EXPECT_EQ(v.parts.at(0).skin, pack::kNone);

  testing::TempDir plain_dir;
  const Compiled plain = compile_text(plain_dir, gltf_test_util::triangle().text());
  ASSERT_TRUE(plain.bytes) << plain.messages();
  EXPECT_FALSE(has_stream(plain.view(), plain.view().meshes.at(0), pack::StreamSemantic::Color));
}

TEST(GltfPack, SameModelSameBytes) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  testing::TempDir a, b;
  const Compiled first = compile_model(a, kAssets / "gltf/simple_skin/quad_skin.glb");
  const Compiled second = compile_model(b, kAssets / "gltf/simple_skin/quad_skin.glb");
  ASSERT_TRUE(first.bytes && second.bytes) << first.messages();
  EXPECT_EQ(*first.bytes, *second.bytes);
  EXPECT_GT(first.view().models.at(0).clip_count + first.view().models.at(0).skin_count, 0u);
}

// Vertex-frame clips (MD2) go through the same baking: one VertexFrame channel per clip, on no
// node, keys holding frame indices within the mesh's frames, at the clip's frame rate.
TEST(MotionPack, VertexFrameClips) {
  DIORAMA_NEED_SHARED_ASSETS("md2");
  testing::TempDir tmp;
  const Compiled c = compile_model(tmp, kAssets / "md2/faerie.md2");
  ASSERT_TRUE(c.bytes) << c.messages();
  const pack::PackView v = c.view();
  const pack::ModelRecord& m = v.models.at(0);
  EXPECT_EQ(m.node_count, 0u);
  ASSERT_GT(m.clip_count, 0u);
  const pack::MeshRecord& mesh = v.meshes.at(v.parts.at(m.first_part).mesh);
  ASSERT_GT(mesh.frame_count, 1u);
  for (std::uint32_t k = 0; k < m.clip_count; ++k) {
    const pack::ClipRecord& clip = v.clips[m.first_clip + k];
    EXPECT_GT(clip.frame_rate, 0.0f) << v.str(clip.name);
    ASSERT_EQ(clip.channel_count, 1u) << v.str(clip.name);
    const pack::ChannelRecord& ch = v.channels[clip.first_channel];
    EXPECT_EQ(ch.path, static_cast<std::uint32_t>(pack::ChannelPath::VertexFrame));
    EXPECT_EQ(ch.node, pack::kNone);
    const pack::SamplerRecord& s = v.samplers[ch.sampler];
    EXPECT_EQ(s.components, 1u);
    EXPECT_FLOAT_EQ(clip.duration, v.anim_data[s.input_offset + s.key_count - 1]);
    for (float f : anim(v, s.output_offset, s.key_count)) {
      EXPECT_GE(f, 0.0f);
      EXPECT_LT(f, static_cast<float>(mesh.frame_count));
    }
  }
}

TEST(GltfPack, BrokenMotionWritesNothing) {
  testing::TempDir tmp;
  Builder b = gltf_test_util::triangle();
  const int in = b.accessor(std::vector<float>{0, 1, 0.5f}, 5126, "SCALAR", 3, {{"min", {0}}, {"max", {1}}});
  const int out = b.accessor(std::vector<float>(9, 0.0f), 5126, "VEC3", 3);
  b.doc()["animations"] = Json::array(
      {{{"samplers", Json::array({{{"input", in}, {"output", out}}})},
        {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}})}}});
  const Compiled c = compile_text(tmp, b.text());
  EXPECT_FALSE(c.bytes);
  EXPECT_FALSE(fs::exists(tmp / "out.pack"));
  ASSERT_EQ(c.with(Code::AnimationInvalid).size(), 1u) << c.messages();
  EXPECT_NE(c.with(Code::AnimationInvalid)[0].find("model.gltf: animations[0].samplers[0]: input times do not strictly increase"),
            std::string::npos)
      << c.messages();
}

// A glTF material becomes a pbr material with its factors, textures, alpha mode and sidedness;
// one image read as base colour (sRGB) and as metallic-roughness and normal data (linear) is
// stored once in each colour space; KHR_texture_transform lands on the texture it is on.
TEST(GltfPack, MetallicRoughnessMaterialBecomesPbr) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  testing::TempDir tmp;
  const fs::path dir = kAssets / "gltf/BoxTextured-glTF";
  for (const char* f : {"BoxTextured0.bin", "CesiumLogoFlat.png"}) fs::copy_file(dir / f, tmp / f);
  Json j = Json::parse(std::ifstream(dir / "BoxTextured.gltf"));
  Json& m = j["materials"][0];
  m["pbrMetallicRoughness"]["metallicFactor"] = 0.25;
  m["pbrMetallicRoughness"]["roughnessFactor"] = 0.75;
  m["pbrMetallicRoughness"]["baseColorFactor"] = {1.0, 0.5, 0.25, 0.6};
  m["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}};
  m["normalTexture"] = {{"index", 0}, {"scale", 0.5},
                        {"extensions", {{"KHR_texture_transform", {{"offset", {0.25, 0.5}}, {"scale", {2.0, 3.0}}}}}}};
  m["alphaMode"] = "MASK";
  m["alphaCutoff"] = 0.3;
  m["doubleSided"] = true;
  j["extensionsUsed"] = {"KHR_texture_transform"};
  const Compiled c = compile_text(tmp, j.dump());
  ASSERT_TRUE(c.bytes) << c.messages();
  EXPECT_EQ(c.messages().find("KHR_texture_transform"), std::string::npos) << c.messages();
  const pack::PackView v = c.view();
  ASSERT_EQ(v.models.size(), 1u);
  const pack::MaterialRecord& mat = v.materials[v.parts[v.models[0].first_part].material];
  EXPECT_EQ(mat.shading, static_cast<std::uint32_t>(pack::Shading::Pbr));
  EXPECT_EQ(mat.alpha_mode, static_cast<std::uint32_t>(pack::AlphaMode::Mask));
  EXPECT_FLOAT_EQ(mat.alpha_cutoff, 0.3f);
  EXPECT_NE(mat.flags & pack::kMaterialDoubleSided, 0u);
  EXPECT_EQ(mat.diffuse, (std::array<float, 3>{1.0f, 0.5f, 0.25f}));
  ASSERT_NE(mat.diffuse_texture, pack::kNone);
  EXPECT_EQ(v.textures[mat.diffuse_texture].color_space, static_cast<std::uint32_t>(pack::ColorSpace::Srgb));
  std::map<std::string, pack::ParamRecord> params;
  for (std::uint32_t i = 0; i < mat.param_count; ++i) params[std::string(v.str(v.params[mat.first_param + i].name))] = v.params[mat.first_param + i];
  EXPECT_FLOAT_EQ(params.at("metallic").value[0], 0.25f);
  EXPECT_FLOAT_EQ(params.at("roughness").value[0], 0.75f);
  EXPECT_FLOAT_EQ(params.at("opacity").value[0], 0.6f);
  EXPECT_FLOAT_EQ(params.at("normal_scale").value[0], 0.5f);
  const pack::ParamRecord& mr = params.at("metallic_roughness_texture");
  const pack::ParamRecord& normal = params.at("normal_texture");
  ASSERT_NE(mr.texture, pack::kNone);
  EXPECT_EQ(v.textures[mr.texture].color_space, static_cast<std::uint32_t>(pack::ColorSpace::Linear));
  EXPECT_EQ(normal.texture, mr.texture);  // the one linear copy
  EXPECT_NE(mr.texture, mat.diffuse_texture);
  EXPECT_EQ(normal.uv_transform, (std::array<float, 6>{2, 0, 0.25f, 0, 3, 0.5f}));
  EXPECT_EQ(mr.uv_transform, pack::kIdentityUvTransform);
  EXPECT_EQ(v.textures.size(), 2u);
  // The normal map on a mesh without TANGENT: tangents generated.
  EXPECT_TRUE(has_stream(v, v.meshes[v.parts[v.models[0].first_part].mesh], pack::StreamSemantic::Tangent));
}

}  // namespace
}  // namespace diorama
