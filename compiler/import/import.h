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
#include <glm/gtc/quaternion.hpp>

#include "compiler/base/diagnostics.h"
#include "compiler/image/image.h"
#include "compiler/base/paths.h"
#include "compiler/scene/scene.h"
#include "pack/pack_format.h"

namespace diorama {

struct MeshData {
  std::vector<pack::Vertex> vertices;
  std::vector<std::uint32_t> indices;  // triangle list, every index < vertices.size()
  // Whether the file gave texture coordinates for every vertex (glTF TEXCOORD_n, OBJ vt,
  // PLY/OFF texture properties; primitives always have them). Without them every uv is
  // (0, 0) and a texture on the mesh would show one texel, so using one is an error (E0307).
  bool has_uvs = false;

  // Optional streams: each is empty or holds exactly one value per vertex (the bake stage
  // checks). A mesh that has no colours stores none.
  std::vector<std::array<float, 4>> colors;    // linear RGBA, multiplies the diffuse colour
  std::vector<std::array<float, 4>> tangents;  // xyz unit, w = +-1
  std::vector<std::array<float, 2>> uv1;       // a second texture coordinate set
  // Skinning: joints index the part's ImportedSkin::joints; the 4 weights sum to 1 (importers
  // fold extra sets into the 4 largest and renormalise). Both empty or both full.
  std::vector<std::array<std::uint16_t, 4>> joints;
  std::vector<std::array<float, 4>> weights;

  // glTF morph targets: per-vertex deltas, each array empty or one per vertex.
  struct MorphTarget {
    std::string name;
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec3> tangents;
    float default_weight = 0.0f;  // the mesh's `weights`
  };
  std::vector<MorphTarget> morphs;

  // Vertex animation (MD2, MD3): absolute positions and unit normals of every frame, one per
  // vertex each. When there are frames, `vertices` holds frame 0's.
  struct Frame {
    std::string name;  // e.g. "run3"
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
  };
  std::vector<Frame> frames;

  // Vertices a simulated vertex cache transforms (mesh_optimize.h) drawing the triangles in
  // the order the importer gave, before optimize_mesh_order reordered them; 0 until then.
  // For reports only: it never reaches the pack.
  std::uint64_t imported_cache_misses = 0;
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

  // glTF's metallic-roughness material (the `pbr` model), set by the glTF importer only; other
  // formats keep the fields above and their seed models. Texture images are read with the
  // mesh's one uv set, each through its own KHR_texture_transform.
  struct TextureRef {
    int image = -1;  // index into ImportedModel::images, -1: none
    std::array<float, 6> uv_transform = pack::kIdentityUvTransform;
  };
  struct Pbr {
    float metallic = 1.0f;
    float roughness = 1.0f;
    float opacity = 1.0f;  // baseColorFactor's alpha
    TextureRef metallic_roughness;  // linear data
    TextureRef normal;              // linear data
    float normal_scale = 1.0f;
    TextureRef occlusion;           // linear data
    float occlusion_strength = 1.0f;
    TextureRef emissive;            // colour (sRGB) data
  };
  std::optional<Pbr> pbr;
  pack::AlphaMode alpha_mode = pack::AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
};

struct ImportedPart {
  std::uint32_t mesh = 0;         // index into ImportedModel::meshes
  int material = -1;              // index into ImportedModel::materials, -1 for the default
  // Model-from-mesh. With a node, the part is at node_model * transform (transform then being
  // the identity for glTF); a skinned part (skin >= 0) is placed by its joints alone.
  glm::mat4 transform{1.0f};
  int node = -1;                  // index into ImportedModel::nodes, or -1: fixed
  int skin = -1;                  // index into ImportedModel::skins, or -1
};

// A node of the model's own hierarchy, kept when anything animates or skins it.
struct ImportedNode {
  std::string name;
  int parent = -1;  // index into ImportedModel::nodes, always smaller than this node's
  glm::vec3 translate{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // glm order (w, x, y, z)
  glm::vec3 scale{1.0f};
  std::vector<float> weights;  // the node's own default morph weights; empty: its meshes'
};

struct ImportedSkin {
  std::string name;
  std::vector<int> joints;                 // indices into ImportedModel::nodes
  std::vector<glm::mat4> inverse_bind;     // one per joint (identity when the file has none)
  int skeleton = -1;                       // a node, or -1
};

// One channel's keys, as authored: no resampling. `values` holds times.size() * components
// floats (three times as many for CubicSpline: in-tangent, value, out-tangent per key).
struct ImportedSampler {
  pack::Interpolation interpolation = pack::Interpolation::Linear;
  std::vector<float> times;  // strictly increasing, >= 0, finite
  std::vector<float> values;
  int components = 0;
};

struct ImportedChannel {
  int node = -1;  // index into ImportedModel::nodes; -1 for VertexFrame
  pack::ChannelPath path = pack::ChannelPath::Translation;
  ImportedSampler sampler;
};

struct ImportedClip {
  std::string name;  // unique within the model
  std::vector<ImportedChannel> channels;
  float frame_rate = 0.0f;  // vertex-frame clips: the rate their keys were built at
};

// An MD3 tag: one transform per vertex frame, origin then the x, y, z axes (12 floats).
struct ImportedTag {
  std::string name;
  std::vector<std::array<float, 12>> frames;
};

// A camera the file defines (glTF), placed where its node is in the bind pose.
struct ImportedCamera {
  std::string name;
  glm::vec3 position{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // world-from-camera; looks down -z
  float yfov_degrees = 50.0f;
  float near_plane = 0.1f;
  float far_plane = 1000.0f;
};

struct ImportedModel {
  std::vector<MeshData> meshes;
  std::vector<ImportedMaterial> materials;
  std::vector<ImportedImage> images;
  std::vector<ImportedPart> parts;
  std::vector<ImportedNode> nodes;   // parents before children
  std::vector<ImportedSkin> skins;
  std::vector<ImportedClip> clips;   // in file order; the first plays when the model is compiled alone
  std::vector<ImportedTag> tags;
  std::vector<ImportedCamera> cameras;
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
  // Vertex-frame models (MD2, and MD3 without animation.cfg): frames per second of the clips
  // made from frame names (ImportOptions::frame_rate; import_model sets it from the model).
  float frame_rate = 10.0f;
};

// Reports `model.material_warnings` (W0306, each key once) at ctx.at unless
// ctx.materials_unused, and clears them. Every importer calls it before returning a model.
void report_material_warnings(ImportedModel& model, const ImportContext& ctx);

// glTF 2.0, .gltf or .glb (compiler/import/import_gltf.cpp).
std::optional<ImportedModel> import_gltf(const ResolvedFile& file, ImportContext& ctx);

// OBJ, OFF, PLY, STL through our checked readers (compiler/import/import_mesh.cpp); the name is historical.
std::optional<ImportedModel> import_openmesh(const ResolvedFile& file, ImportContext& ctx);

// Quake 2 MD2 (compiler/import/import_md2.cpp) and Quake 3 MD3 (compiler/import/import_md3.cpp): vertex
// frames, clips from frame names or animation.cfg, skins, and (MD3) tags.
std::optional<ImportedModel> import_md2(const ResolvedFile& file, ImportContext& ctx);
std::optional<ImportedModel> import_md3(const ResolvedFile& file, ImportContext& ctx);

// Procedural primitives (compiler/import/primitives.cpp). Never fails for parameters the schema admits.
MeshData make_primitive(const PrimitiveDesc& desc);

// Dispatches on the file's extension and content; applies ImportOptions (scale, up axis,
// normal recomputation) afterwards (compiler/import/import.cpp).
std::optional<ImportedModel> import_model(const ModelDesc& model, const SceneDesc& scene,
                                          ImportContext& ctx);

// Applies a model-level similarity m (uniform scale times a proper rotation, no translation:
// ImportOptions' scale and up axis) to what places geometry: fixed part transforms, the
// hierarchy's root nodes and the clip keys that drive them, cameras and tags; vertices and
// skins are left alone (compiler/import/model_transform.cpp).
void apply_model_transform(ImportedModel& model, const glm::mat4& m);

// Mesh helpers (compiler/import/mesh_util.cpp).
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
