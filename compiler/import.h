// What the importers produce: a model as meshes, materials and images in plain arrays, and
// the parts that place each mesh in the model. Importers never throw and never abort: each
// catches allocation failures and library exceptions at its boundary and reports them.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "compiler/diagnostics.h"
#include "compiler/image.h"
#include "compiler/paths.h"
#include "compiler/scene.h"
#include "pack/pack_format.h"

namespace diorama {

struct MeshData {
  std::vector<pack::Vertex> vertices;
  std::vector<std::uint32_t> indices;  // triangle list, every index < vertices.size()
  // Whether the file gave texture coordinates for every vertex (glTF TEXCOORD_n, OBJ vt,
  // PLY/OFF texture properties; primitives always have them). Without them every uv is
  // (0, 0) and a texture on the mesh would show one texel, so using one is an error (E0307).
  bool has_uvs = false;
};

struct ImportedImage {
  std::string name;  // for messages and the pack's texture name, e.g. "CesiumLogoFlat.png"
  Image image;
  pack::Wrap wrap_s = pack::Wrap::Repeat;
  pack::Wrap wrap_t = pack::Wrap::Repeat;
  pack::Filter min_filter = pack::Filter::Linear;
  pack::Filter mag_filter = pack::Filter::Linear;
};

struct ImportedMaterial {
  std::string name;
  glm::vec3 base_color{1.0f};  // linear RGB
  int texture = -1;            // index into ImportedModel::images, colour (sRGB) data
  // Formats with a Phong model of their own (OBJ's .mtl) set these; glTF's metallic-roughness
  // has no Phong highlight to map, so it leaves them unset.
  std::optional<glm::vec3> specular;
  float shininess = 32.0f;
  glm::vec3 emissive{0.0f};
  bool unlit = false;  // a constant colour (OBJ illum 0)
  std::array<float, 6> uv_transform = pack::kIdentityUvTransform;  // as pack::MaterialRecord's
};

struct ImportedPart {
  std::uint32_t mesh = 0;         // index into ImportedModel::meshes
  int material = -1;              // index into ImportedModel::materials, -1 for the default
  glm::mat4 transform{1.0f};      // model-from-mesh
};

struct ImportedModel {
  std::vector<MeshData> meshes;
  std::vector<ImportedMaterial> materials;
  std::vector<ImportedImage> images;
  std::vector<ImportedPart> parts;
  // Warnings (W0306) about the file's own materials, gathered while importing: they matter
  // only where an entity draws the model with them (see report_material_warnings).
  std::vector<std::pair<std::string, std::string>> material_warnings;  // key, full message
};

// Everything an importer needs to know besides the file: where errors go and what it may
// read. `at` is the place in the scene file that named the model.
struct ImportContext {
  const PathPolicy& policy;
  ImageLimits image_limits;
  std::size_t max_json_depth = 64;
  SourceLoc at;
  Diagnostics& diags;
  // Every entity that uses the model overrides its material: importers need not read the
  // file's materials (an OBJ's .mtl files are then not opened).
  bool materials_unused = false;
};

// Reports `model.material_warnings` (W0306, each key once) at ctx.at unless
// ctx.materials_unused, and clears them. Every importer calls it before returning a model.
void report_material_warnings(ImportedModel& model, const ImportContext& ctx);

// glTF 2.0, .gltf or .glb (compiler/import_gltf.cpp).
std::optional<ImportedModel> import_gltf(const ResolvedFile& file, ImportContext& ctx);

// OBJ, OFF, PLY, STL through OpenMesh (compiler/import_mesh.cpp).
std::optional<ImportedModel> import_openmesh(const ResolvedFile& file, ImportContext& ctx);

// Procedural primitives (compiler/primitives.cpp). Never fails for parameters the schema admits.
MeshData make_primitive(const PrimitiveDesc& desc);

// Dispatches on the file's extension and content; applies ImportOptions (scale, up axis,
// normal recomputation) afterwards (compiler/import.cpp).
std::optional<ImportedModel> import_model(const ModelDesc& model, const SceneDesc& scene,
                                          ImportContext& ctx);

// Mesh helpers (compiler/mesh_util.cpp).
// Area-weighted smooth vertex normals from the triangles, shared by vertices at one position;
// degenerate ones get (0, 1, 0).
void compute_normals(MeshData& mesh);
// True when every position, normal and uv is finite.
bool all_finite(const MeshData& mesh);
void mesh_bounds(const MeshData& mesh, glm::vec3& min, glm::vec3& max);
// Splits one polygon, corners in order, into triangles of corner indices (appended to `out`)
// with the polygon's winding: a fan when convex, ear clipping otherwise.
void triangulate_polygon(std::span<const glm::vec3> corners, std::vector<std::uint32_t>& out);

}  // namespace diorama
