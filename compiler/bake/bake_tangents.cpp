// Tangents where a material needs them and the model's file has none (see tangents.h).
#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "compiler/import/tangents.h"
#include "shading/catalogue.h"

namespace diorama {

bool needs_mesh_tangents(const MaterialDesc& m) {
  if (m.texgen != pack::TexGen::None) return false;
  if ((shading::model(m.shading).needs & shading::kNeedsTangents) != 0) return true;
  return std::any_of(m.params.begin(), m.params.end(),
                     [](const ParamDesc& p) { return p.name == "normal_texture" && !p.texture.empty(); });
}

bool generate_needed_tangents(const SceneDesc& scene, std::vector<ImportedModel>& models, Diagnostics& diags) {
  std::map<std::string, std::size_t> model_index;
  for (std::size_t i = 0; i < scene.models.size() && i < models.size(); ++i) model_index.emplace(scene.models[i].name, i);
  std::map<std::string, const MaterialDesc*> materials;
  for (const MaterialDesc& m : scene.materials) materials.emplace(m.name, &m);

  const std::size_t errors_before = diags.error_count();
  std::set<std::pair<std::size_t, std::uint32_t>> done;  // (model, mesh) already given tangents
  for (const EntityDesc& e : scene.entities) {
    if (e.model.empty()) continue;
    if (e.material.empty()) {
      // The model's own materials: a glTF normal map on a mesh the file gave no TANGENT. The
      // glTF validator already refused a texture on a mesh without its TEXCOORD.
      const auto own = model_index.find(e.model);
      if (own == model_index.end()) continue;
      ImportedModel& model = models[own->second];
      for (const ImportedPart& part : model.parts) {
        if (part.material < 0 || static_cast<std::size_t>(part.material) >= model.materials.size()) continue;
        const ImportedMaterial& m = model.materials[static_cast<std::size_t>(part.material)];
        if (!m.pbr || m.unlit || m.pbr->normal.image < 0 || part.mesh >= model.meshes.size()) continue;
        MeshData& mesh = model.meshes[part.mesh];
        if (mesh.tangents.empty() && mesh.has_uvs && generate_tangents(mesh).ok()) done.insert({own->second, part.mesh});
      }
      continue;
    }
    const auto mi = model_index.find(e.model);
    const auto mat = materials.find(e.material);
    if (mi == model_index.end() || mat == materials.end() || !needs_mesh_tangents(*mat->second)) continue;
    ImportedModel& model = models[mi->second];
    for (const ImportedPart& part : model.parts) {
      if (part.mesh >= model.meshes.size() || done.count({mi->second, part.mesh}) != 0) continue;
      MeshData& mesh = model.meshes[part.mesh];
      if (!mesh.tangents.empty()) continue;
      const auto generated = generate_tangents(mesh);
      if (generated.ok()) {
        done.insert({mi->second, part.mesh});
        continue;
      }
      const MaterialDesc& m = *mat->second;
      const bool normal_map = (shading::model(m.shading).needs & shading::kNeedsTangents) == 0;
      diags.error(Code::TangentsNeedUvs, e.material_loc,
                  "entity '" + e.name + "': material '" + m.name + "' " +
                      (normal_map ? std::string("has a normal_texture")
                                  : "shades with " + std::string(shading::model(m.shading).name)) +
                      ", which needs tangents, but mesh " + std::to_string(part.mesh) + " of model '" + e.model +
                      "' has neither tangents nor texture coordinates to make them from; give the file texture "
                      "coordinates or tangents (glTF TEXCOORD_0 or TANGENT, OBJ vt), or generate coordinates "
                      "with the material's texgen");
      break;  // one error per entity is enough to act on
    }
  }
  return diags.error_count() == errors_before;
}

}  // namespace diorama
