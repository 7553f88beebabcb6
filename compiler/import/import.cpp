#include "common/extension.h"
// The import dispatcher: primitive or file, file format by extension (by content when the
// extension is not one we know), then the model's ImportOptions.
#include "compiler/import/import.h"
#include "compiler/import/mesh_optimize.h"
#include "compiler/import/mesh_topology.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <string_view>

namespace diorama {
namespace {

constexpr std::string_view kSupported = ".gltf .glb .obj .off .ply .stl .md2 .md3";

enum class Kind { Gltf, Mesh, Md2, Md3, Unknown };


Kind kind_from_extension(const std::string& ext) {
  if (ext == ".gltf" || ext == ".glb") return Kind::Gltf;
  if (ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl") return Kind::Mesh;
  if (ext == ".md2") return Kind::Md2;
  if (ext == ".md3") return Kind::Md3;
  return Kind::Unknown;
}

// Recognises the formats whose content says what they are: GLB and glTF JSON, MD2 and MD3
// ("IDP2", "IDP3"), PLY, OFF and
// STL (binary by its exact size, ASCII by "solid" ... "facet"). OBJ has no signature, so an
// OBJ file needs its extension.
Kind sniff(const std::vector<std::uint8_t>& bytes) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), std::min<std::size_t>(bytes.size(), 4096));
  if (text.starts_with("glTF")) return Kind::Gltf;
  if (text.starts_with("IDP2")) return Kind::Md2;
  if (text.starts_with("IDP3")) return Kind::Md3;
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return Kind::Unknown;
  const std::string_view body = text.substr(first);
  if (body.starts_with("{") && body.find("\"asset\"") != std::string_view::npos) return Kind::Gltf;
  if (text.starts_with("ply\n") || text.starts_with("ply\r\n")) return Kind::Mesh;
  for (std::string_view off : {"OFF", "COFF", "NOFF", "CNOFF", "STOFF", "STCOFF", "STNOFF", "STCNOFF"}) {
    if (body.starts_with(off) && body.size() > off.size() && std::isspace(static_cast<unsigned char>(body[off.size()])))
      return Kind::Mesh;
  }
  if (bytes.size() >= 84) {
    std::uint32_t n = 0;
    for (int i = 3; i >= 0; --i) n = (n << 8) | bytes[80 + static_cast<std::size_t>(i)];
    if (84 + 50 * static_cast<std::uint64_t>(n) == bytes.size()) return Kind::Mesh;
  }
  if (body.starts_with("solid") && body.find("facet") != std::string_view::npos) return Kind::Mesh;
  return Kind::Unknown;
}

// Applies scale and up axis as one model-level transform on every part, not on vertices:
// a part's own transform (a glTF node's) must be conjugated by it, and parts sharing a mesh
// keep sharing it. Scale is uniform and the rotation proper, so normals and winding carry over.
void apply_options(ImportedModel& model, const ImportOptions& options) {
  glm::mat4 m(1.0f);
  if (options.up == ImportOptions::UpAxis::Z) {
    // (x, y, z) -> (x, z, -y): the file's +z becomes +y, its +y becomes -z.
    m = glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, -1, 0), glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, 0, 1));
  }
  if (options.scale != 1.0f) m = glm::scale(glm::mat4(1.0f), glm::vec3(options.scale)) * m;
  if (m != glm::mat4(1.0f)) {
    apply_model_transform(model, m);
  }
  if (options.recompute_normals) {
    for (MeshData& mesh : model.meshes) compute_normals(mesh);
  }
}

// Copies what an importer reported, leaving out the warnings the scene silences (and the
// notes that explain them).
void forward(const Diagnostics& from, const SceneDesc& scene, Diagnostics& to) {
  bool dropped = false;
  for (const Diagnostic& d : from.items()) {
    switch (d.severity) {
      case Severity::Error: to.error(d.code, d.loc, d.message); dropped = false; break;
      case Severity::Warning:
        dropped = ignores_warning(scene, d.code);
        if (!dropped) to.warning(d.code, d.loc, d.message);
        break;
      case Severity::Note:
        if (!dropped) to.note(d.loc, d.message);
        break;
    }
  }
}

std::optional<ImportedModel> import_impl(const ModelDesc& model, const SceneDesc& scene, ImportContext& ctx);

}  // namespace

std::optional<ImportedModel> import_model(const ModelDesc& model, const SceneDesc& scene, ImportContext& ctx) {
  // The model's own materials are drawn only by entities without a material override; when
  // entities use the model and every one overrides them, the file's materials and what is
  // wrong with them do not matter. (A model no entity uses is still imported in full.)
  const auto uses = [&](const EntityDesc& e) { return e.model == model.name; };
  ctx.materials_unused = std::any_of(scene.entities.begin(), scene.entities.end(), uses) &&
                         std::none_of(scene.entities.begin(), scene.entities.end(), [&](const EntityDesc& e) {
                           return uses(e) && e.material.empty();
                         });
  Diagnostics local;
  ImportContext inner{ctx.policy, ctx.image_limits, ctx.max_json_depth, ctx.at, local, ctx.materials_unused};
  std::optional<ImportedModel> result = import_impl(model, scene, inner);
  // Last of the import steps, so that everything before may reorder freely; primitives too.
  if (result) {
    for (MeshData& mesh : result->meshes) optimize_mesh_order(mesh);
  }
  try {
    forward(local, scene, ctx.diags);
  } catch (const std::bad_alloc&) {
    ctx.diags.error(Code::ModelMalformed, ctx.at, "model '" + model.name + "': not enough memory to report on it");
    return std::nullopt;
  }
  return result;
}

void report_material_warnings(ImportedModel& model, const ImportContext& ctx) {
  std::vector<std::string> said;
  for (const auto& [key, message] : model.material_warnings) {
    if (ctx.materials_unused || std::find(said.begin(), said.end(), key) != said.end()) continue;
    said.push_back(key);
    ctx.diags.warning(Code::ModelIgnored, ctx.at, message);
  }
  model.material_warnings.clear();
}

namespace {

std::optional<ImportedModel> import_impl(const ModelDesc& model, const SceneDesc& scene, ImportContext& ctx) {
  std::optional<ImportedModel> result;
  try {
    if (model.primitive) {
      ImportedModel m;
      m.meshes.push_back(make_primitive(*model.primitive));
      m.parts.push_back(ImportedPart{0, -1, glm::mat4(1.0f)});
      return m;  // primitives take no ImportOptions: the schema allows `import` only with `file`
    }
    const std::string what = "model '" + model.name + "'";
    const auto file = resolve_file(ctx.policy, scene.root, model.file, model.file_loc, what, ctx.diags);
    if (!file) return std::nullopt;
    const std::string ext = lowercase_extension(model.file);
    ctx.frame_rate = model.options.frame_rate;
    Kind kind = kind_from_extension(ext);
    if (kind == Kind::Unknown) {
      // An unknown extension may still hold a format we read (e.g. an extension-less
      // download); the bytes decide, and only a recognised signature is trusted.
      const auto bytes = read_resolved(ctx.policy, *file, ctx.at, ctx.diags);
      if (!bytes) return std::nullopt;
      kind = sniff(*bytes);
    }
    switch (kind) {
      case Kind::Gltf: result = import_gltf(*file, ctx); break;
      case Kind::Mesh: result = import_openmesh(*file, ctx); break;
      case Kind::Md2: result = import_md2(*file, ctx); break;
      case Kind::Md3: result = import_md3(*file, ctx); break;
      case Kind::Unknown:
        ctx.diags.error(Code::ModelFormat, ctx.at,
                        what + ": " +
                            (ext.empty() ? "'" + model.file + "' has no extension and its content is not a known format"
                                         : ext + " files are not supported") +
                            " (supported: " + std::string(kSupported) + ")");
        return std::nullopt;
    }
    if (!result) return std::nullopt;
    apply_options(*result, model.options);
    for (std::size_t i = 0; i < result->meshes.size(); ++i) {
      if (!all_finite(result->meshes[i])) {
        ctx.diags.error(Code::ModelMalformed, ctx.at,
                        what + ": mesh " + std::to_string(i) + " has a NaN or infinite position, normal or uv");
        return std::nullopt;
      }
    }
    // Weld, simplify, crease normals (compiler/import/mesh_topology.h); nothing without those options.
    if (!apply_topology(*result, model.options, what, ctx.at, ctx.diags)) return std::nullopt;
  } catch (const std::bad_alloc&) {
    ctx.diags.error(Code::ModelMalformed, ctx.at, "model '" + model.name + "': not enough memory to import it");
    return std::nullopt;
  } catch (const std::exception& e) {
    ctx.diags.error(Code::Internal, ctx.at, "model '" + model.name + "': unexpected error: " + e.what());
    return std::nullopt;
  }
  return result;
}

}  // namespace
}  // namespace diorama
