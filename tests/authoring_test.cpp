// Authoring basics, scene file to pack records: entities without a model, emissive and unlit
// materials, uv transforms, an OBJ's .mtl materials and the automatic camera's framing.
#include <cmath>
#include <numbers>

#include <glm/gtc/quaternion.hpp>

#include "authoring_test.h"

namespace diorama {
namespace {

using authoring::compile_scene;
using authoring::Compiled;
using authoring::named;
using testing::TempDir;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Pivots and groups

TEST(Pivots, AnEntityWithoutAModelIsDrawnAsNothingAndCarriesItsChildren) {
  TempDir tmp;
  const Compiled c = compile_scene(tmp, R"(
models:
  ball: {primitive: {type: sphere}}
entities:
  pivot: {translate: [2, 0, 0], animators: [{spin: {degrees_per_second: 45}}]}
  moon: {model: ball, parent: pivot, translate: [1, 0, 0]}
)");
  ASSERT_TRUE(c.bytes) << c.messages();
  EXPECT_EQ(c.warnings(), 0u) << c.messages();
  const auto v = c.view();
  const auto* pivot = named(v, v.entities, "pivot");
  const auto* moon = named(v, v.entities, "moon");
  ASSERT_TRUE(pivot && moon);
  EXPECT_EQ(pivot->model, pack::kNone);
  EXPECT_EQ(pivot->material, pack::kNone);
  EXPECT_EQ(pivot->animator_count, 1u);
  EXPECT_EQ(moon->model, 0u);
  EXPECT_EQ(moon->parent, static_cast<std::uint32_t>(pivot - v.entities.data()));
}

// The automatic camera frames what is drawn: a pivot far away adds nothing to the bounds.
TEST(Pivots, APivotAddsNothingToTheAutomaticCamerasBounds) {
  TempDir tmp;
  const std::string models = "models:\n  box: {primitive: {type: cube}}\n";
  const Compiled with = compile_scene(tmp, models + R"(
entities:
  far_away: {translate: [500, 0, 0]}
  group: {translate: [1, 0, 0]}
  box: {model: box, parent: group}
)");
  ASSERT_TRUE(with.bytes) << with.messages();
  TempDir other;
  const Compiled without = compile_scene(other, models + "entities:\n  box: {model: box, translate: [1, 0, 0]}\n");
  ASSERT_TRUE(without.bytes) << without.messages();
  const auto a = with.view().cameras.at(0), b = without.view().cameras.at(0);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.rotation, b.rotation);
  EXPECT_EQ(a.near_plane, b.near_plane);
}

TEST(Pivots, AMaterialWithoutAModelIsRefusedWhereItIsWritten) {
  TempDir tmp;
  const Compiled c = compile_scene(tmp, R"(materials:
  red: {diffuse: [1, 0, 0]}
entities:
  pivot: {material: red}
)");
  EXPECT_FALSE(c.bytes);
  const auto errors = c.with(Code::SceneSchema);
  ASSERT_EQ(errors.size(), 1u) << c.messages();
  EXPECT_TRUE(authoring::starts_with(errors[0], (tmp / "s.yaml").string() + ":4:11: error[E0102]")) << errors[0];
  EXPECT_NE(errors[0].find("'model'"), std::string::npos) << errors[0];
}

// ---------------------------------------------------------------------------------------------
// Emissive and unlit

TEST(Materials, EmissiveAndUnlitBakeIntoTheRecord) {
  TempDir tmp;
  const Compiled c = compile_scene(tmp, R"(
models:
  ball: {primitive: {type: sphere}}
materials:
  sun: {shading: unlit, diffuse: [1, 0.9, 0.5], emissive: [0.25, 0.5, 1]}
  plain: {}
entities:
  sun: {model: ball, material: sun}
  other: {model: ball, material: plain}
)");
  ASSERT_TRUE(c.bytes) << c.messages();
  const auto v = c.view();
  const auto* sun = named(v, v.materials, "sun");
  const auto* plain = named(v, v.materials, "plain");
  ASSERT_TRUE(sun && plain);
  EXPECT_EQ(sun->shading, static_cast<std::uint32_t>(pack::Shading::Unlit));
  EXPECT_EQ(sun->diffuse, (std::array<float, 3>{1.0f, 0.9f, 0.5f}));
  EXPECT_EQ(sun->emissive, (std::array<float, 3>{0.25f, 0.5f, 1.0f}));
  EXPECT_EQ(plain->emissive, (std::array<float, 3>{0.0f, 0.0f, 0.0f}));
  EXPECT_EQ(plain->uv_transform, pack::kIdentityUvTransform);
}

TEST(Materials, NegativeEmissiveIsRefusedAtItsPlace) {
  TempDir tmp;
  const Compiled c = compile_scene(tmp, "materials:\n  m: {emissive: [0, -1, 0]}\n");
  EXPECT_FALSE(c.bytes);
  const auto errors = c.with(Code::InvalidValue);
  ASSERT_GE(errors.size(), 1u) << c.messages();
  for (const std::string& e : errors) {
    EXPECT_TRUE(authoring::starts_with(e, (tmp / "s.yaml").string() + ":2:")) << e;
    EXPECT_NE(e.find("materials.m.emissive"), std::string::npos) << e;
  }
}

// ---------------------------------------------------------------------------------------------
// uv transforms

pack::MaterialRecord material_with_uv(const std::string& uv) {
  TempDir tmp;
  fs::copy_file(testing::source_dir() / "scenes" / "assets" / "checker.png", tmp / "checker.png");
  const Compiled c = compile_scene(tmp, "models:\n  p: {primitive: {type: plane}}\ntextures:\n  t: {file: checker.png}\n"
                                        "materials:\n  m: {diffuse_texture: t, uv: " + uv + "}\n"
                                        "entities:\n  e: {model: p, material: m}\n");
  EXPECT_TRUE(c.bytes) << c.messages();
  if (!c.bytes) return {};
  return c.view().materials.at(0);
}

void expect_transform(const std::array<float, 6>& got, const std::array<float, 6>& want) {
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(got[i], want[i], 1e-6f) << "m" << i;
}

TEST(UvTransform, ScaleThenRotateThenOffset) {
  // Tiling four by two, shifted: u' = 4u + 0.5, v' = 2v.
  expect_transform(material_with_uv("{scale: [4, 2], offset: [0.5, 0]}").uv_transform, {4, 0, 0.5f, 0, 2, 0});
  // A quarter turn after scaling: u' = -3v + 0.25, v' = 2u + 0.5. With the order reversed
  // (rotate, then scale) it would be u' = -2v, v' = 3u.
  expect_transform(material_with_uv("{scale: [2, 3], offset: [0.25, 0.5], rotation: 90}").uv_transform,
                   {0, -3, 0.25f, 2, 0, 0.5f});
  const float c = std::cos(30.0f * std::numbers::pi_v<float> / 180.0f), s = 0.5f;
  expect_transform(material_with_uv("{rotation: 30}").uv_transform, {c, -s, 0, s, c, 0});
  expect_transform(material_with_uv("{}").uv_transform, pack::kIdentityUvTransform);
}

TEST(UvTransform, BadValuesAreRefusedAtTheirPlace) {
  TempDir tmp;
  fs::copy_file(testing::source_dir() / "scenes" / "assets" / "checker.png", tmp / "checker.png");
  const std::string head = "textures:\n  t: {file: checker.png}\nmaterials:\n";
  const std::string file = (tmp / "s.yaml").string();
  {
    const Compiled c = compile_scene(tmp, head + "  m: {diffuse_texture: t, uv: {scale: [0, 1]}}\n");
    EXPECT_FALSE(c.bytes);
    const auto errors = c.with(Code::InvalidValue);
    ASSERT_GE(errors.size(), 1u) << c.messages();
    for (const std::string& e : errors) {
      EXPECT_TRUE(authoring::starts_with(e, file + ":4:")) << e;
      EXPECT_NE(e.find("materials.m.uv.scale"), std::string::npos) << e;
    }
  }
  {
    const Compiled c = compile_scene(tmp, head + "  m: {uv: {scale: [2, 2]}}\n");
    const auto errors = c.with(Code::SceneSchema);
    ASSERT_EQ(errors.size(), 1u) << c.messages();
    EXPECT_TRUE(authoring::starts_with(errors[0], file + ":4:7: error[E0102]")) << errors[0];
    EXPECT_NE(errors[0].find("diffuse_texture"), std::string::npos) << errors[0];
  }
  {
    const Compiled c = compile_scene(tmp, head + "  m: {diffuse_texture: t, uv: {scale: [2]}}\n");
    EXPECT_EQ(c.with(Code::SceneSchema).size(), 1u) << c.messages();
  }
  {
    const Compiled c = compile_scene(tmp, head + "  m: {diffuse_texture: t, uv: {offset: [0, .nan]}}\n");
    EXPECT_EQ(c.with(Code::NonFinite).size(), 1u) << c.messages();
  }
}

// ---------------------------------------------------------------------------------------------
// OBJ .mtl materials

// Two faces in two materials (one with vt for the textured one), and a third with none.
const char* kTwoMaterialObj =
    "mtllib two.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "usemtl red\nf 1/1 2/2 3/3\n"
    "usemtl tex\nf 1/1 3/3 4/4\n"
    "usemtl red\nf 2/1 5/2 6/3\n";

const char* kTwoMaterialMtl =
    "# exported\n"
    "newmtl red\nKa 0.1 0.1 0.1\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 64\nillum 2\n"
    "newmtl tex\nKd 1 1 1\nmap_Kd -s 2 2 -bm 1 textures/checker.png\nd 1\nmap_Bump bump.png\n"
    "newmtl unused\nKd 0 1 0\nmap_Kd nothere.png\n";

void write_obj(const TempDir& tmp, const std::string& obj, const std::string& mtl) {
  tmp.write("m.obj", obj);
  tmp.write("two.mtl", mtl);
  fs::create_directories(tmp / "textures");
  fs::copy_file(testing::source_dir() / "scenes" / "assets" / "checker.png", tmp / "textures" / "checker.png");
}

TEST(ObjMaterials, UsemtlGroupsBecomePartsWithTheirMtlMaterials) {
  TempDir tmp;
  write_obj(tmp, kTwoMaterialObj, kTwoMaterialMtl);
  const Compiled c = compile_scene(tmp, "models:\n  m: {file: m.obj}\nentities:\n  e: {model: m}\n");
  ASSERT_TRUE(c.bytes) << c.messages();
  const auto v = c.view();
  ASSERT_EQ(v.models.size(), 1u);
  ASSERT_EQ(v.models[0].part_count, 2u);  // red (two faces), then tex
  const auto* red = named(v, v.materials, "m/red");
  const auto* tex = named(v, v.materials, "m/tex");
  ASSERT_TRUE(red && tex) << "materials are named model/mtl name";
  EXPECT_EQ(named(v, v.materials, "m/unused"), nullptr) << "a material no usemtl names is not baked";
  const auto& p0 = v.parts[v.models[0].first_part];
  const auto& p1 = v.parts[v.models[0].first_part + 1];
  EXPECT_EQ(&v.materials[p0.material], red);
  EXPECT_EQ(&v.materials[p1.material], tex);
  EXPECT_EQ(v.meshes[p0.mesh].index_count, 6u);
  EXPECT_EQ(v.meshes[p1.mesh].index_count, 3u);

  EXPECT_EQ(red->shading, static_cast<std::uint32_t>(pack::Shading::Phong));
  EXPECT_EQ(red->diffuse, (std::array<float, 3>{0.8f, 0.1f, 0.1f}));
  EXPECT_EQ(red->specular, (std::array<float, 3>{0.5f, 0.5f, 0.5f}));
  EXPECT_EQ(red->shininess, 64.0f);
  EXPECT_EQ(red->diffuse_texture, pack::kNone);

  EXPECT_EQ(tex->shading, static_cast<std::uint32_t>(pack::Shading::PhongHemisphereTexture));
  ASSERT_NE(tex->diffuse_texture, pack::kNone);
  EXPECT_EQ(v.textures[tex->diffuse_texture].width, 256u);
  // -s 2 2 in the file's v-up coordinates: u' = 2u, and in our v-down ones v' = 2v - 1.
  expect_transform(tex->uv_transform, {2, 0, 0, 0, 2, -1});

  // map_Bump, and map_Kd's -bm, have no equivalent: one W0306 for the .mtl file, naming both
  // (Ka and d 1 are read silently).
  const auto ignored = c.with(Code::ModelIgnored);
  ASSERT_EQ(ignored.size(), 1u) << c.messages();
  EXPECT_NE(ignored[0].find("two.mtl"), std::string::npos) << ignored[0];
  EXPECT_NE(ignored[0].find("'map_Bump'"), std::string::npos) << ignored[0];
  EXPECT_EQ(ignored[0].find("Ka"), std::string::npos) << ignored[0];
  EXPECT_NE(ignored[0].find("-bm"), std::string::npos) << ignored[0];
}

TEST(ObjMaterials, IllumZeroIsUnlitAndOneHasNoHighlight) {
  TempDir tmp;
  write_obj(tmp, kTwoMaterialObj,
            "newmtl red\nKd 1 0 0\nKs 1 1 1\nillum 1\nnewmtl tex\nKd 0 0 1\nKe 0.5 0.5 0\nillum 0\n");
  const Compiled c = compile_scene(tmp, "models:\n  m: {file: m.obj}\nentities:\n  e: {model: m}\n");
  ASSERT_TRUE(c.bytes) << c.messages();
  EXPECT_EQ(c.warnings(), 0u) << c.messages();
  const auto v = c.view();
  const auto* red = named(v, v.materials, "m/red");
  const auto* tex = named(v, v.materials, "m/tex");
  ASSERT_TRUE(red && tex);
  EXPECT_EQ(red->specular, (std::array<float, 3>{0, 0, 0}));
  EXPECT_EQ(tex->shading, static_cast<std::uint32_t>(pack::Shading::Unlit));
  EXPECT_EQ(tex->emissive, (std::array<float, 3>{0.5f, 0.5f, 0.0f}));
}

TEST(ObjMaterials, MapsAndLibrariesFollowTheScenesFolderRules) {
  const std::string scene = "models:\n  m: {file: m.obj}\nentities:\n  e: {model: m}\n";
  {
    TempDir tmp;
    write_obj(tmp, kTwoMaterialObj, "newmtl red\nnewmtl tex\nmap_Kd missing.png\n");
    const Compiled c = compile_scene(tmp, scene);
    EXPECT_FALSE(c.bytes);
    const auto e = c.with(Code::FileNotFound);
    ASSERT_EQ(e.size(), 1u) << c.messages();
    EXPECT_TRUE(authoring::starts_with(e[0], (tmp / "s.yaml").string() + ":2:13: error[E0200]")) << e[0];
    EXPECT_NE(e[0].find("m.obj: two.mtl: map_Kd of material 'tex'"), std::string::npos) << e[0];
  }
  {
    TempDir tmp;
    write_obj(tmp, kTwoMaterialObj, "newmtl red\nnewmtl tex\nmap_Kd ../../outside.png\n");
    const Compiled c = compile_scene(tmp, scene);
    EXPECT_FALSE(c.bytes);
    EXPECT_EQ(c.with(Code::PathEscape).size(), 1u) << c.messages();
  }
  {
    TempDir tmp;
    write_obj(tmp, std::string("mtllib nothere.mtl\n") + kTwoMaterialObj, kTwoMaterialMtl);
    const Compiled c = compile_scene(tmp, scene);
    EXPECT_FALSE(c.bytes);
    EXPECT_EQ(c.with(Code::FileNotFound).size(), 1u) << c.messages();
  }
  {
    TempDir tmp;
    write_obj(tmp, kTwoMaterialObj, "newmtl red\nKd 1 nan 0\n");
    const Compiled c = compile_scene(tmp, scene);
    EXPECT_FALSE(c.bytes);
    const auto e = c.with(Code::ModelMalformed);
    ASSERT_EQ(e.size(), 1u) << c.messages();
    EXPECT_NE(e[0].find("two.mtl: line 2"), std::string::npos) << e[0];
  }
}

// Every entity overriding the model's material: the .mtl (here broken) is never opened.
TEST(ObjMaterials, AreNotReadWhenEveryEntityOverridesThem) {
  TempDir tmp;
  write_obj(tmp, std::string("mtllib nothere.mtl\n") + kTwoMaterialObj, kTwoMaterialMtl);
  const Compiled c = compile_scene(
      tmp, "models:\n  m: {file: m.obj}\nmaterials:\n  grey: {}\nentities:\n  a: {model: m, material: grey}\n"
           "  b: {model: m, material: grey}\n");
  ASSERT_TRUE(c.bytes) << c.messages();
  EXPECT_EQ(c.warnings(), 0u) << c.messages();
  const auto v = c.view();
  EXPECT_EQ(v.models[0].part_count, 1u);
  EXPECT_EQ(v.materials.size(), 1u);
}

TEST(ObjMaterials, AUsemtlNoFileDefinesIsTheDefaultMaterialWithAWarning) {
  TempDir tmp;
  write_obj(tmp, kTwoMaterialObj, "newmtl red\nKd 1 0 0\n");
  const Compiled c = compile_scene(tmp, "models:\n  m: {file: m.obj}\nentities:\n  e: {model: m}\n");
  ASSERT_TRUE(c.bytes) << c.messages();
  const auto w = c.with(Code::ModelIgnored);
  ASSERT_EQ(w.size(), 1u) << c.messages();
  EXPECT_NE(w[0].find("usemtl 'tex'"), std::string::npos) << w[0];
  const auto v = c.view();
  EXPECT_EQ(v.parts[v.models[0].first_part + 1].material, pack::kNone);
}

// ---------------------------------------------------------------------------------------------
// The automatic camera

TEST(AutomaticCamera, IsNamedDefaultAndFramesAsTold) {
  TempDir tmp;
  const std::string scene = "models:\n  box: {primitive: {type: cube, size: 2}}\nentities:\n  box: {model: box}\n";
  CompileOptions o;
  o.framing.margin = 2.0f;
  o.framing.view_direction = {0.0f, 0.0f, -3.0f};  // looking along -z: from +z
  const Compiled c = compile_scene(tmp, scene, o);
  ASSERT_TRUE(c.bytes) << c.messages();
  const auto v = c.view();
  ASSERT_EQ(v.cameras.size(), 1u);
  EXPECT_EQ(v.str(v.cameras[0].name), "default");
  // The cube's bounding sphere has radius sqrt(3); at fov 50 it fills the view at
  // sqrt(3) / sin(25 degrees), and the margin doubles that.
  const double distance = std::sqrt(3.0) / std::sin(25.0 * std::numbers::pi / 180.0) * 2.0;
  EXPECT_NEAR(v.cameras[0].position[0], 0.0, 1e-5);
  EXPECT_NEAR(v.cameras[0].position[1], 0.0, 1e-5);
  EXPECT_NEAR(v.cameras[0].position[2], distance, 1e-4);
  const glm::quat q(v.cameras[0].rotation[3], v.cameras[0].rotation[0], v.cameras[0].rotation[1],
                    v.cameras[0].rotation[2]);
  const glm::vec3 forward = q * glm::vec3(0, 0, -1);
  EXPECT_NEAR(forward.z, -1.0f, 1e-5f);

  // The default: from the front and above, looking down at (0, -0.35, -1).
  TempDir other;
  const Compiled d = compile_scene(other, scene);
  ASSERT_TRUE(d.bytes) << d.messages();
  const auto w = d.view();
  const double near_default = std::sqrt(3.0) / std::sin(25.0 * std::numbers::pi / 180.0) * 1.1;
  const glm::vec3 p(w.cameras[0].position[0], w.cameras[0].position[1], w.cameras[0].position[2]);
  EXPECT_NEAR(glm::length(p), near_default, 1e-4);
  EXPECT_NEAR(p.y / p.z, 0.35, 1e-5);
}

TEST(AutomaticCamera, ASceneWithCamerasKeepsThem) {
  TempDir tmp;
  CompileOptions o;
  o.framing.margin = 5.0f;
  const Compiled c = compile_scene(tmp, "cameras:\n  mine: {position: [0, 1, 5]}\n", o);
  ASSERT_TRUE(c.bytes) << c.messages();
  const auto v = c.view();
  ASSERT_EQ(v.cameras.size(), 1u);
  EXPECT_EQ(v.str(v.cameras[0].name), "mine");
  EXPECT_EQ(v.cameras[0].position, (std::array<float, 3>{0, 1, 5}));
}

}  // namespace
}  // namespace diorama

namespace diorama {
namespace {

// The example scene of these features compiles without a warning, and uses each of them.
TEST(ExampleScene, SunsetUsesPivotsAnUnlitSunAndATiledFloor) {
  Compiled c;
  CompileOptions o;
  o.input = testing::source_dir() / "scenes" / "sunset.yaml";
  testing::TempDir tmp;
  o.output = tmp / "sunset.pack";
  c.bytes = compile(o, c.diags);
  ASSERT_TRUE(c.bytes) << c.messages();
  EXPECT_EQ(c.warnings(), 0u) << c.messages();
  const auto v = c.view();
  std::size_t pivots = 0;
  for (const auto& e : v.entities) pivots += e.model == pack::kNone;
  EXPECT_EQ(pivots, 2u);
  const auto* sun = named(v, v.materials, "sun");
  const auto* floor = named(v, v.materials, "floor");
  ASSERT_TRUE(sun && floor);
  EXPECT_EQ(sun->shading, static_cast<std::uint32_t>(pack::Shading::Unlit));
  EXPECT_NE(floor->uv_transform, pack::kIdentityUvTransform);
}

}  // namespace
}  // namespace diorama

namespace diorama {
namespace {

// With no camera marked default, the first in the file is; a marked one wins wherever it is.
TEST(Cameras, TheFirstIsTheDefaultUnlessOneIsMarked) {
  testing::TempDir tmp;
  const std::string three = "cameras:\n  a: {position: [0, 0, 5]}\n  b: {position: [0, 0, 6]}\n  c: {position: [0, 0, 7]}\n";
  const Compiled unmarked = compile_scene(tmp, three);
  ASSERT_TRUE(unmarked.bytes) << unmarked.messages();
  const auto u = unmarked.view();
  EXPECT_EQ(u.str(u.cameras.at(u.scene.default_camera).name), "a");
  const Compiled marked = compile_scene(tmp, three + "  d: {default: true}\n");
  ASSERT_TRUE(marked.bytes) << marked.messages();
  const auto m = marked.view();
  EXPECT_EQ(m.str(m.cameras.at(m.scene.default_camera).name), "d");
}

}  // namespace
}  // namespace diorama
