// Warnings for likely mistakes, each with its code and place, given exactly when they apply:
// colours that look like 0-255 values (W0120), zero scales (W0121), textures on meshes without
// texture coordinates (E0307, an error), W0306 about materials no entity draws, the scene's
// ignore list, and --werror.
#include "authoring_test.h"

namespace diorama {
namespace {

using authoring::compile_scene;
using authoring::Compiled;
using authoring::starts_with;
using testing::TempDir;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// W0120: colours above 1.5

TEST(ColorWarning, NamesTheComponentAtItsPlace) {
  TempDir tmp;
  const Compiled c = compile_scene(tmp, "materials:\n  red: {diffuse: [0.5, 255, 20]}\n");
  ASSERT_TRUE(c.bytes) << c.messages();
  const auto w = c.with(Code::ColorRange);
  ASSERT_EQ(w.size(), 1u) << c.messages();  // one per colour, at its first large component
  EXPECT_TRUE(starts_with(w[0], (tmp / "s.yaml").string() + ":2:24: warning[W0120]: materials.red.diffuse[1] is 255"))
      << w[0];
  EXPECT_NE(w[0].find("ignore_warnings"), std::string::npos) << "says how to silence it: " << w[0];
}

TEST(ColorWarning, CoversEveryColourAndOnlyAboveTheThreshold) {
  TempDir tmp;
  const Compiled c = compile_scene(tmp, R"(
ambient: {top: [2, 0, 0], bottom: [1.5, 1.5, 1.5]}
sky: {color: [0, 0, 100]}
lights:
  l: {type: point, color: [1, 1.6, 1], intensity: 50}
materials:
  m: {shading: phong, diffuse: [1, 1, 1], specular: [0, 0, 3], emissive: [200, 0, 0]}
)");
  ASSERT_TRUE(c.bytes) << c.messages();
  const auto w = c.with(Code::ColorRange);
  ASSERT_EQ(w.size(), 5u) << c.messages();
  const std::string f = (tmp / "s.yaml").string();
  EXPECT_TRUE(starts_with(w[0], f + ":2:17: warning[W0120]: ambient.top[0] is 2")) << w[0];
  EXPECT_TRUE(starts_with(w[1], f + ":3:21: warning[W0120]: sky.color[2] is 100")) << w[1];
  EXPECT_TRUE(starts_with(w[2], f + ":5:31: warning[W0120]: lights.l.color[1] is 1.6")) << w[2];
  EXPECT_TRUE(starts_with(w[3], f + ":7:60: warning[W0120]: materials.m.specular[2] is 3")) << w[3];
  EXPECT_TRUE(starts_with(w[4], f + ":7:75: warning[W0120]: materials.m.emissive[0] is 200")) << w[4];
}

TEST(ColorWarning, IsSilencedByTheScenesIgnoreList) {
  TempDir tmp;
  const Compiled c =
      compile_scene(tmp, "materials:\n  red: {diffuse: [255, 0, 0]}\nscene: {ignore_warnings: [W0120]}\n");
  ASSERT_TRUE(c.bytes) << c.messages();
  EXPECT_EQ(c.warnings(), 0u) << c.messages();
}

TEST(IgnoreList, AcceptsOnlyWarningCodes) {
  TempDir tmp;
  const std::string f = (tmp / "s.yaml").string();
  {
    const Compiled c = compile_scene(tmp, "scene: {ignore_warnings: [W0999]}\n");
    const auto e = c.with(Code::InvalidValue);
    ASSERT_EQ(e.size(), 1u) << c.messages();
    EXPECT_TRUE(starts_with(e[0], f + ":1:27: error[E0109]")) << e[0];
    EXPECT_NE(e[0].find("W0120"), std::string::npos) << "lists the warnings: " << e[0];
  }
  {
    const Compiled c = compile_scene(tmp, "scene: {ignore_warnings: [E0104]}\n");
    EXPECT_FALSE(c.bytes);
    EXPECT_EQ(c.with(Code::SceneSchema).size(), 1u) << c.messages();
  }
}

// ---------------------------------------------------------------------------------------------
// W0121: zero scales

TEST(ZeroScale, WarnsForEntitiesAndKeyframesAtTheZero) {
  TempDir tmp;
  const Compiled c = compile_scene(tmp, R"(models:
  box: {primitive: {type: cube}}
entities:
  flat: {model: box, scale: [1, 0, 1]}
  gone: {model: box, scale: 0}
  fine: {model: box, scale: [0.001, 2, 1]}
  keyed:
    model: box
    animators:
      - path: {keys: [{time: 0, scale: 1}, {time: 1, scale: [0, 1, 1]}]}
)");
  ASSERT_TRUE(c.bytes) << c.messages();
  const auto w = c.with(Code::ZeroScale);
  ASSERT_EQ(w.size(), 3u) << c.messages();
  const std::string f = (tmp / "s.yaml").string();
  EXPECT_TRUE(starts_with(w[0], f + ":4:33: warning[W0121]: entities.flat.scale[1] is 0")) << w[0];
  EXPECT_TRUE(starts_with(w[1], f + ":5:29: warning[W0121]: entities.gone.scale is 0")) << w[1];
  EXPECT_TRUE(starts_with(w[2], f + ":10:62: warning[W0121]: entities.keyed.animators[0].path.keys[1].scale[0] is 0"))
      << w[2];
  EXPECT_NE(w[0].find("W0121 to scene.ignore_warnings"), std::string::npos) << w[0];
}

// ---------------------------------------------------------------------------------------------
// E0307: a texture on a mesh without texture coordinates

const char* kNoUvObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const char* kUvObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";

std::string textured_scene(const std::string& model_file) {
  return "models:\n  m: {file: " + model_file + "}\ntextures:\n  t: {file: checker.png}\n"
         "materials:\n  wood: {diffuse_texture: t}\n  plain: {}\nentities:\n  e: {model: m, material: wood}\n";
}

void copy_checker(const TempDir& tmp, const std::string& to = "checker.png") {
  fs::create_directories((tmp / to).parent_path());
  fs::copy_file(testing::source_dir() / "scenes" / "assets" / "checker.png", tmp / to);
}

TEST(MissingUvs, ASceneTextureOnAModelWithoutUvsIsAnError) {
  TempDir tmp;
  copy_checker(tmp);
  tmp.write("flat.obj", kNoUvObj);
  tmp.write("uv.obj", kUvObj);
  const Compiled bad = compile_scene(tmp, textured_scene("flat.obj"));
  EXPECT_FALSE(bad.bytes);
  const auto e = bad.with(Code::MissingUvs);
  ASSERT_EQ(e.size(), 1u) << bad.messages();
  EXPECT_TRUE(starts_with(e[0], (tmp / "s.yaml").string() + ":9:27: error[E0307]: entity 'e': material 'wood'")) << e[0];
  const Compiled good = compile_scene(tmp, textured_scene("uv.obj"));
  EXPECT_TRUE(good.bytes) << good.messages();
  // A material without a texture needs no uvs.
  const Compiled plain =
      compile_scene(tmp, "models:\n  m: {file: flat.obj}\nmaterials:\n  p: {}\nentities:\n  e: {model: m, material: p}\n");
  EXPECT_TRUE(plain.bytes) << plain.messages();
}

// PLY says so by its vertex properties; STL never has texture coordinates.
TEST(MissingUvs, PlyWithTextureCoordinatesIsFineAndStlIsNot) {
  TempDir tmp;
  copy_checker(tmp);
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\n";
  tmp.write("uv.ply", header + "property float s\nproperty float t\nelement face 1\n"
                               "property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n");
  tmp.write("flat.ply", header + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                 "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  tmp.write("t.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                     "endfacet\nendsolid t\n");
  const Compiled uv = compile_scene(tmp, textured_scene("uv.ply"));
  EXPECT_TRUE(uv.bytes) << uv.messages();
  for (const char* file : {"flat.ply", "t.stl"}) {
    const Compiled c = compile_scene(tmp, textured_scene(file));
    EXPECT_FALSE(c.bytes) << file;
    EXPECT_EQ(c.with(Code::MissingUvs).size(), 1u) << file << "\n" << c.messages();
  }
}

TEST(MissingUvs, PrimitivesHaveUvs) {
  TempDir tmp;
  copy_checker(tmp);
  const Compiled c = compile_scene(tmp, "models:\n  m: {primitive: {type: torus}}\ntextures:\n  t: {file: checker.png}\n"
                                        "materials:\n  wood: {diffuse_texture: t}\nentities:\n  e: {model: m, material: wood}\n");
  EXPECT_TRUE(c.bytes) << c.messages();
}

TEST(MissingUvs, AModelsOwnTexturedMaterialWithoutUvsIsAnErrorWhereTheModelIsNamed) {
  TempDir tmp;
  copy_checker(tmp, "textures/checker.png");
  tmp.write("m.obj", std::string("mtllib m.mtl\nusemtl t\n") + kNoUvObj);
  tmp.write("m.mtl", "newmtl t\nmap_Kd textures/checker.png\n");
  const Compiled c = compile_scene(tmp, "models:\n  m: {file: m.obj}\nentities:\n  e: {model: m}\n");
  EXPECT_FALSE(c.bytes);
  const auto e = c.with(Code::MissingUvs);
  ASSERT_EQ(e.size(), 1u) << c.messages();
  EXPECT_TRUE(starts_with(e[0], (tmp / "s.yaml").string() + ":2:13: error[E0307]: model 'm'")) << e[0];
  // Overridden on every entity, the model's material is never drawn.
  const Compiled o = compile_scene(
      tmp, "models:\n  m: {file: m.obj}\nmaterials:\n  p: {}\nentities:\n  e: {model: m, material: p}\n");
  EXPECT_TRUE(o.bytes) << o.messages();
}

// A glTF triangle with POSITION only and a material with an extension the importer ignores. (A glTF material whose texture
// reads a TEXCOORD the primitive lacks is refused by the glTF validator itself, E0301.)
std::string gltf_without_uvs() {
  return R"({"asset": {"version": "2.0"},
 "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
 "bufferViews": [{"buffer": 0, "byteLength": 36}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
 "materials": [{"alphaMode": "BLEND", "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2}}}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
 "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
}

TEST(MissingUvs, ASceneTextureOnAGltfWithoutTexcoordIsAnError) {
  TempDir tmp;
  copy_checker(tmp);
  tmp.write("tri.gltf", gltf_without_uvs());
  const Compiled c = compile_scene(tmp, textured_scene("tri.gltf"));
  EXPECT_FALSE(c.bytes);
  EXPECT_EQ(c.with(Code::MissingUvs).size(), 1u) << c.messages();
}

// ---------------------------------------------------------------------------------------------
// W0306 about materials only where the model's materials are drawn

TEST(MaterialWarnings, AreNotGivenWhenEveryEntityOverridesTheMaterial) {
  TempDir tmp;
  copy_checker(tmp);
  tmp.write("tri.gltf", gltf_without_uvs());
  const std::string head = "models:\n  m: {file: tri.gltf}\nmaterials:\n  p: {}\nentities:\n";
  const Compiled all = compile_scene(tmp, head + "  a: {model: m, material: p}\n  b: {model: m, material: p}\n");
  ASSERT_TRUE(all.bytes) << all.messages();
  EXPECT_EQ(all.warnings(), 0u) << all.messages();
  // One entity drawing the model's own material: its extension's warning is given, once.
  const Compiled one = compile_scene(tmp, head + "  a: {model: m, material: p}\n  b: {model: m}\n  c: {model: m}\n");
  ASSERT_TRUE(one.bytes) << one.messages();
  const auto w = one.with(Code::ModelIgnored);
  ASSERT_EQ(w.size(), 1u) << one.messages();
  EXPECT_NE(w[0].find("'KHR_materials_emissive_strength' is ignored"), std::string::npos) << w[0];
}

TEST(MaterialWarnings, AreSilencedByTheIgnoreList) {
  TempDir tmp;
  tmp.write("m.obj", std::string("usemtl nowhere\n") + kNoUvObj);
  const std::string scene = "models:\n  m: {file: m.obj}\nentities:\n  e: {model: m}\n";
  const Compiled loud = compile_scene(tmp, scene);
  ASSERT_TRUE(loud.bytes) << loud.messages();
  EXPECT_EQ(loud.with(Code::ModelIgnored).size(), 1u) << loud.messages();
  const Compiled quiet = compile_scene(tmp, scene + "scene: {ignore_warnings: [W0306]}\n");
  ASSERT_TRUE(quiet.bytes) << quiet.messages();
  EXPECT_EQ(quiet.warnings(), 0u) << quiet.messages();
}

// ---------------------------------------------------------------------------------------------
// --werror

TEST(Werror, TurnsAWarningIntoExitOneAndWritesNothing) {
  TempDir tmp;
  const auto scene = tmp.write("w.yaml", "materials:\n  red: {diffuse: [255, 0, 0]}\n");
  const auto clean = tmp.write("c.yaml", "materials:\n  red: {diffuse: [1, 0, 0]}\n");
  const auto ignored = tmp.write("i.yaml", "scene: {ignore_warnings: [W0120]}\nmaterials:\n  red: {diffuse: [255, 0, 0]}\n");
  const std::string exe = DIORAMA_COMPILE_EXE;
  auto run = [&](const fs::path& in, const std::string& flags) {
    fs::remove(tmp / "o.pack");
    return testing::run_program(exe, "'" + in.string() + "' -o '" + (tmp / "o.pack").string() + "' -q " + flags, tmp);
  };
  const auto plain = run(scene, "");
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NE(plain.err.find("warning[W0120]"), std::string::npos) << plain.err;
  EXPECT_TRUE(fs::exists(tmp / "o.pack"));
  for (const char* flag : {"--werror", "-Werror"}) {
    const auto strict = run(scene, flag);
    EXPECT_EQ(strict.exit_code, 1) << flag << strict.err;
    EXPECT_NE(strict.err.find("warning[W0120]"), std::string::npos) << strict.err;
    EXPECT_NE(strict.err.find("--werror"), std::string::npos) << strict.err;
    EXPECT_FALSE(fs::exists(tmp / "o.pack")) << flag;
  }
  EXPECT_EQ(run(clean, "--werror").exit_code, 0);
  EXPECT_EQ(run(ignored, "--werror").exit_code, 0);
}

TEST(FramingFlags, BadValuesAreUsageErrors) {
  TempDir tmp;
  const auto scene = tmp.write("c.yaml", "{}\n");
  const std::string exe = DIORAMA_COMPILE_EXE;
  auto run = [&](const std::string& flags) {
    return testing::run_program(exe, "'" + scene.string() + "' -o '" + (tmp / "o.pack").string() + "' -q " + flags, tmp)
        .exit_code;
  };
  EXPECT_EQ(run("--frame-margin 1.2 --view-direction -1,-0.5,-1"), 0);
  EXPECT_EQ(run("--frame-margin 0"), 2);
  EXPECT_EQ(run("--frame-margin x"), 2);
  EXPECT_EQ(run("--frame-margin"), 2);
  EXPECT_EQ(run("--view-direction 0,0,0"), 2);
  EXPECT_EQ(run("--view-direction 1,2"), 2);
  EXPECT_EQ(run("--view-direction 1,2,3,4"), 2);
}

}  // namespace
}  // namespace diorama
