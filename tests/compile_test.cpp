// The whole pipeline, scene file to verified pack, through the library.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include <glm/gtc/quaternion.hpp>

#include "compiler/compile.h"
#include "compiler/pack_info/pack_info.h"
#include "pack/pack_reader.h"
#include "test_util.h"

namespace diorama {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

std::string messages(const Diagnostics& d) {
  std::string s;
  for (const auto& item : d.items()) s += format(item) + "\n";
  return s;
}

std::optional<std::vector<std::uint8_t>> compile_to(const fs::path& in, const fs::path& out, Diagnostics& diags) {
  CompileOptions o;
  o.input = in;
  o.output = out;
  return compile(o, diags);
}

pack::PackView view_of(const std::vector<std::uint8_t>& bytes) {
  auto r = pack::read_pack(bytes);
  EXPECT_TRUE(std::holds_alternative<pack::PackView>(r));
  return std::get<pack::PackView>(r);
}

TEST(Compile, ShowcaseAndOrbitCompileAndVerify) {
  TempDir tmp;
  for (const char* name : {"showcase", "orbit"}) {
    Diagnostics diags;
    auto bytes = compile_to(testing::source_dir() / "scenes" / (std::string(name) + ".yaml"), tmp / "out.pack", diags);
    ASSERT_TRUE(bytes) << messages(diags);
    EXPECT_FALSE(diags.has_errors());
    const auto v = view_of(*bytes);
    EXPECT_EQ(v.str(v.scene.name), name);
    EXPECT_EQ(testing::read_bytes(tmp / "out.pack"), *bytes);
    EXPECT_GE(v.entities.size(), 5u);
    if (std::string(name) == "showcase") {
      ASSERT_NE(v.scene.environment, pack::kNone);
      EXPECT_EQ(v.textures[v.scene.environment].faces, 6u);
      // One material per seed shading model, at least (unlit is not one of the four).
      std::set<std::uint32_t> shadings;
      for (const auto& m : v.materials) shadings.insert(m.shading);
      for (const pack::Shading s : {pack::Shading::Lambert, pack::Shading::Phong, pack::Shading::PhongHemisphereTexture,
                                    pack::Shading::PhongEnvironment}) {
        EXPECT_EQ(shadings.count(static_cast<std::uint32_t>(s)), 1u) << "shading " << static_cast<int>(s);
      }
    } else {
      std::set<std::uint32_t> kinds;
      for (const auto& a : v.animators) kinds.insert(a.kind);
      EXPECT_EQ(kinds.size(), 3u) << "orbit uses all three animators";
      bool chain = false;  // a parent that itself has a parent
      for (const auto& e : v.entities)
        if (e.parent != pack::kNone && v.entities[e.parent].parent != pack::kNone) chain = true;
      EXPECT_TRUE(chain);
    }
  }
}

TEST(Compile, SameInputGivesSameBytes) {
  TempDir tmp;
  Diagnostics d1, d2;
  auto a = compile_to(testing::source_dir() / "scenes" / "showcase.yaml", tmp / "a.pack", d1);
  auto b = compile_to(testing::source_dir() / "scenes" / "showcase.yaml", tmp / "b.pack", d2);
  ASSERT_TRUE(a && b) << messages(d1) << messages(d2);
  EXPECT_EQ(*a, *b);
  EXPECT_EQ(testing::read_bytes(tmp / "a.pack"), testing::read_bytes(tmp / "b.pack"));
}

// Ten entities on one model and one texture used by two materials give one mesh and one
// texture; two models that bake to the same mesh, and two textures of the same file, are
// stored once too.
TEST(Compile, IdenticalMeshesAndTexturesAreStoredOnce) {
  TempDir tmp;
  fs::copy_file(testing::source_dir() / "scenes" / "assets" / "checker.png", tmp / "checker.png");
  std::string scene = R"(
scene: { name: dedup, duration: 1, frame_rate: 30 }
models:
  box: { primitive: { type: cube, size: 1 } }
  box_again: { primitive: { type: cube, size: 1 } }
textures:
  a: { file: checker.png }
  b: { file: checker.png }
materials:
  one: { shading: phong_hemisphere_texture, diffuse_texture: a }
  two: { shading: phong_hemisphere_texture, diffuse_texture: a }
  three: { shading: phong_hemisphere_texture, diffuse_texture: b }
entities:
)";
  for (int i = 0; i < 10; ++i)
    scene += "  e" + std::to_string(i) + ": { model: box, material: " + (i % 2 ? "one" : "two") +
             ", translate: [" + std::to_string(i) + ", 0, 0] }\n";
  scene += "  other: { model: box_again, material: three }\n";
  const auto path = tmp.write("dedup.yaml", scene);
  Diagnostics diags;
  auto bytes = compile_to(path, tmp / "dedup.pack", diags);
  ASSERT_TRUE(bytes) << messages(diags);
  const auto v = view_of(*bytes);
  EXPECT_EQ(v.entities.size(), 11u);
  EXPECT_EQ(v.models.size(), 2u);
  EXPECT_EQ(v.meshes.size(), 1u);
  EXPECT_EQ(v.textures.size(), 1u);
  EXPECT_EQ(v.materials.size(), 3u);
  const auto s = summarize(v);
  EXPECT_EQ(s.shared_meshes, 1u);
  EXPECT_EQ(s.shared_textures, 1u);
  EXPECT_EQ(s.dedup_saved_bytes, 1 * (std::uint64_t(v.meshes[0].vertex_count) * 32 + v.meshes[0].index_count * 4) +
                                     2 * v.textures[0].data_size);
}

TEST(Compile, ModelFileCompilesAsAFramedScene) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  TempDir tmp;
  Diagnostics diags;
  auto bytes = compile_to(testing::shared_assets() / "gltf" / "BoxTextured-glTF-Binary" / "BoxTextured.glb",
                          tmp / "box.pack", diags);
  ASSERT_TRUE(bytes) << messages(diags);
  const auto v = view_of(*bytes);
  ASSERT_EQ(v.entities.size(), 1u);
  ASSERT_EQ(v.cameras.size(), 1u);
  EXPECT_GE(v.lights.size(), 1u);
  EXPECT_EQ(v.textures.size(), 1u);
  // The camera sits outside the model's bounds and looks at their centre.
  const auto& m = v.models[0];
  const glm::vec3 lo(m.bounds_min[0], m.bounds_min[1], m.bounds_min[2]);
  const glm::vec3 hi(m.bounds_max[0], m.bounds_max[1], m.bounds_max[2]);
  const glm::vec3 centre = (lo + hi) * 0.5f;
  const auto& c = v.cameras[0];
  const glm::vec3 eye(c.position[0], c.position[1], c.position[2]);
  EXPECT_GT(glm::length(eye - centre), glm::length(hi - lo) * 0.5f);
  const glm::quat q(c.rotation[3], c.rotation[0], c.rotation[1], c.rotation[2]);
  const glm::vec3 forward = q * glm::vec3(0, 0, -1);
  EXPECT_GT(glm::dot(glm::normalize(centre - eye), forward), 0.999f);
}

// A model may span most of float's range; framing it must still give a finite camera.
TEST(Compile, HugeModelStillGetsAFiniteFramingCamera) {
  TempDir tmp;
  const auto obj = tmp.write("huge.obj", "v -3.4e38 0 0\nv 3.4e38 0 0\nv 0 3.4e38 0\nf 1 2 3\n");
  Diagnostics diags;
  auto bytes = compile_to(obj, tmp / "huge.pack", diags);
  ASSERT_TRUE(bytes) << messages(diags);
  const auto v = view_of(*bytes);
  ASSERT_EQ(v.cameras.size(), 1u);
  for (float x : v.cameras[0].position) EXPECT_TRUE(std::isfinite(x));
  EXPECT_LT(v.cameras[0].near_plane, v.cameras[0].far_plane);
}

TEST(Compile, FailedCompileLeavesThePreviousPackUntouched) {
  TempDir tmp;
  Diagnostics ok;
  ASSERT_TRUE(compile_to(testing::source_dir() / "scenes" / "orbit.yaml", tmp / "scene.pack", ok)) << messages(ok);
  const auto before = testing::read_bytes(tmp / "scene.pack");
  const auto broken = tmp.write("broken.yaml", "scene: { name: x, duration: 1, frame_rate: 30 }\nentities:\n  a: { model: nothing }\n");
  Diagnostics diags;
  EXPECT_FALSE(compile_to(broken, tmp / "scene.pack", diags));
  EXPECT_TRUE(diags.contains(Code::UnknownReference));
  EXPECT_EQ(testing::read_bytes(tmp / "scene.pack"), before);
  for (const auto& e : fs::directory_iterator(tmp.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Compile, EveryProblemIsReportedInOneRun) {
  TempDir tmp;
  tmp.write("outside/x.obj", "v 0 0 0\n");
  const auto path = tmp.write("scene/s.yaml", R"(scene: { name: x, duration: 1, frame_rate: 30 }
models:
  escape: { file: ../outside/x.obj }
  missing: { file: nothere.glb }
textures:
  t: { file: http://example.com/t.png }
entities:
  a: { model: escape }
)");
  Diagnostics diags;
  EXPECT_FALSE(compile_to(path, tmp / "s.pack", diags));
  EXPECT_TRUE(diags.contains(Code::PathEscape)) << messages(diags);
  EXPECT_TRUE(diags.contains(Code::FileNotFound)) << messages(diags);
  EXPECT_TRUE(diags.contains(Code::UriScheme)) << messages(diags);
  for (const auto& d : diags.items()) {
    EXPECT_EQ(d.loc.file, path.string());
    EXPECT_GT(d.loc.line, 0);
  }
  EXPECT_FALSE(fs::exists(tmp / "s.pack"));
}

TEST(Compile, BrokenModelIsAnErrorAtTheSceneLine) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  TempDir tmp;
  fs::copy_file(testing::shared_assets() / "gltf" / "IndexOutOfRange" / "IndexOutOfRange.gltf", tmp / "bad.gltf");
  fs::copy_file(testing::shared_assets() / "gltf" / "IndexOutOfRange" / "IndexOutOfRange.bin", tmp / "IndexOutOfRange.bin");
  const auto path = tmp.write("s.yaml", "scene: { name: x, duration: 1, frame_rate: 30 }\nmodels:\n  bad: { file: bad.gltf }\n"
                                        "entities:\n  a: { model: bad }\n");
  Diagnostics diags;
  EXPECT_FALSE(compile_to(path, tmp / "s.pack", diags));
  ASSERT_TRUE(diags.has_errors());
  EXPECT_TRUE(diags.contains(Code::ModelRange)) << messages(diags);
  EXPECT_EQ(diags.items()[0].loc.line, 3) << messages(diags);
}

}  // namespace
}  // namespace diorama
