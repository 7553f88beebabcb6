// The compile stage that gives meshes tangents where their materials need them
// (generate_needed_tangents, compiler/import/tangents.h): which materials, which meshes, what is kept,
// and E0312 where there is nothing to make tangents from.
#include <gtest/gtest.h>

#include <string>

#include "compiler/import/tangents.h"

namespace diorama {
namespace {

void add(MeshData& m, glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
  m.vertices.push_back(pack::Vertex{{p.x, p.y, p.z}, {n.x, n.y, n.z}, {uv.x, uv.y}});
}

// A unit quad in the xy plane facing +z, uv (0, 0) at the top-left as an image is seen.
MeshData quad() {
  MeshData m;
  m.has_uvs = true;
  const glm::vec3 n{0, 0, 1};
  add(m, {0, 0, 0}, n, {0, 1});
  add(m, {1, 0, 0}, n, {1, 1});
  add(m, {1, 1, 0}, n, {1, 0});
  add(m, {0, 1, 0}, n, {0, 0});
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

struct StageCase {
  SceneDesc scene;
  std::vector<ImportedModel> models;
};

// One model of one mesh (a quad, with or without uvs), drawn by entity 'e' with material
// 'm' of the given shading; a second entity 'plain' draws the same model with a lambert.
StageCase stage_case(pack::Shading shading, bool uvs) {
  StageCase c;
  ModelDesc md;
  md.name = "quad";
  c.scene.models.push_back(md);
  MaterialDesc m;
  m.name = "m";
  m.shading = shading;
  c.scene.materials.push_back(m);
  MaterialDesc plain;
  plain.name = "plain";
  c.scene.materials.push_back(plain);
  EntityDesc e;
  e.name = "e";
  e.model = "quad";
  e.material = "m";
  e.material_loc = {"scene.yaml", 9, 17};
  c.scene.entities.push_back(e);
  ImportedModel model;
  model.meshes.push_back(quad());
  model.meshes[0].has_uvs = uvs;
  model.parts.push_back(ImportedPart{});
  c.models.push_back(model);
  return c;
}

std::string messages(const Diagnostics& d) {
  std::string s;
  for (const auto& item : d.items()) s += format(item) + "\n";
  return s;
}

TEST(TangentStage, AnisotropicModelsGetTangentsOthersDoNot) {
  for (const auto& [shading, wanted] : {std::pair{pack::Shading::Ward, true}, std::pair{pack::Shading::AshikhminShirley, true},
                                       std::pair{pack::Shading::Lambert, false}, std::pair{pack::Shading::CookTorrance, false}}) {
    StageCase c = stage_case(shading, true);
    Diagnostics diags;
    EXPECT_TRUE(generate_needed_tangents(c.scene, c.models, diags)) << messages(diags);
    EXPECT_EQ(c.models[0].meshes[0].tangents.size(), wanted ? 4u : 0u) << static_cast<int>(shading);
  }
}

TEST(TangentStage, ANormalTextureNeedsTangentsOnAnyModel) {
  StageCase c = stage_case(pack::Shading::Lambert, true);
  ParamDesc normal;
  normal.name = "normal_texture";
  normal.type = pack::ParamType::Texture;
  normal.texture = "bumps";
  c.scene.materials[0].params.push_back(normal);
  Diagnostics diags;
  EXPECT_TRUE(generate_needed_tangents(c.scene, c.models, diags)) << messages(diags);
  ASSERT_EQ(c.models[0].meshes[0].tangents.size(), 4u);
  EXPECT_NEAR(c.models[0].meshes[0].tangents[0][0], 1.0f, 1e-6f);
}

TEST(TangentStage, TheFilesOwnTangentsAreKept) {
  StageCase c = stage_case(pack::Shading::Ward, true);
  c.models[0].meshes[0].tangents.assign(4, {0, 1, 0, -1});
  Diagnostics diags;
  EXPECT_TRUE(generate_needed_tangents(c.scene, c.models, diags));
  EXPECT_EQ(c.models[0].meshes[0].tangents[2], (std::array<float, 4>{0, 1, 0, -1}));
}

TEST(TangentStage, NoUvsAndNoTangentsIsE0312AtTheEntitysMaterial) {
  StageCase c = stage_case(pack::Shading::Ward, false);
  Diagnostics diags;
  EXPECT_FALSE(generate_needed_tangents(c.scene, c.models, diags));
  ASSERT_EQ(diags.error_count(), 1u) << messages(diags);
  const Diagnostic& d = diags.items()[0];
  EXPECT_EQ(d.code, Code::TangentsNeedUvs);
  EXPECT_EQ(d.loc.line, 9);
  EXPECT_EQ(d.loc.column, 17);
  for (const char* part : {"entity 'e'", "material 'm'", "ward", "mesh 0", "model 'quad'", "texgen"})
    EXPECT_NE(d.message.find(part), std::string::npos) << part << " in: " << d.message;
  EXPECT_TRUE(c.models[0].meshes[0].tangents.empty());
}

// With texgen the coordinates, and so the frame, come from the shader: no mesh tangents, and
// a mesh without uvs is fine.
TEST(TangentStage, TexgenMaterialsNeedNoMeshTangents) {
  StageCase c = stage_case(pack::Shading::Ward, false);
  c.scene.materials[0].texgen = pack::TexGen::Spherical;
  Diagnostics diags;
  EXPECT_TRUE(generate_needed_tangents(c.scene, c.models, diags)) << messages(diags);
  EXPECT_TRUE(c.models[0].meshes[0].tangents.empty());
}

}  // namespace
}  // namespace diorama
