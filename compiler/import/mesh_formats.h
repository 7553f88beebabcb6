// The checked readers of the mesh importer (compiler/import/import_mesh.cpp): one pass of our own
// over OBJ, OFF, PLY and STL that validates the whole file and records its contents
// (FileMesh), which import_mesh.cpp turns into MeshData. The rules they enforce were first
// written to keep OpenMesh's text readers (used until issue 10) from misreading, crashing or
// hanging; they are kept so that every file refused before is refused now, with the same
// code. Internal to diorama_import.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "compiler/base/diagnostics.h"

namespace diorama::mesh_io {

inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;

// Where a corner's normal or uv comes from.
enum class Binding { None, PerVertex, PerCorner, PerFace };

struct Reporter {
  Diagnostics& diags;
  const SourceLoc& at;
  std::string file;  // the model file's name, prefixed to every message
  bool fail(Code code, const std::string& message) const {
    diags.error(code, at, file + ": " + message);
    return false;
  }
  void warn(const std::string& message) const { diags.warning(Code::ModelIgnored, at, file + ": " + message); }
};

// The file's own account of its contents.
struct FileMesh {
  std::vector<glm::vec3> positions;          // OBJ, OFF, PLY: the file's vertices; STL: 3 per triangle
  std::vector<std::uint32_t> face_start{0};  // faces kept, into `corners`
  std::vector<std::uint32_t> corners;        // indices into `positions`
  std::vector<glm::vec3> normals;            // as in the file, not yet normalised
  Binding normal_binding = Binding::None;    // PerFace: normals[face]
  std::vector<std::uint32_t> corner_normal;  // PerCorner: index into normals, or kNone
  std::vector<glm::vec2> uvs;                // already flipped to a top-left origin
  Binding uv_binding = Binding::None;
  std::vector<std::uint32_t> corner_uv;  // PerCorner: index into uvs, or kNone
  std::uint64_t declared_faces = 0;
  std::uint64_t degenerate = 0;  // fewer than three distinct corners: skipped
  // OBJ materials: the mtllib file names in file order, the usemtl names in order of first
  // use, and for each face kept its index into material_names (kNone before the first
  // usemtl). face_material is empty when the file has no usemtl.
  std::vector<std::string> material_libs;
  std::vector<std::string> material_names;
  std::vector<std::uint32_t> face_material;
  std::size_t face_count() const { return face_start.size() - 1; }
  void end_face() { face_start.push_back(static_cast<std::uint32_t>(corners.size())); }
};

// Each validates the whole file, fills `fm` and returns true, or reports why not and returns
// false. `text` is the file without a UTF-8 byte order mark.
bool parse_obj(std::string_view text, FileMesh& fm, const Reporter& r);
bool parse_off(std::string_view text, FileMesh& fm, const Reporter& r);
bool parse_ply(std::string_view text, FileMesh& fm, const Reporter& r);
bool parse_stl(const std::vector<std::uint8_t>& bytes, std::string_view text, FileMesh& fm, const Reporter& r);

}  // namespace diorama::mesh_io

namespace diorama {
struct ImportContext;
struct ImportedModel;
}  // namespace diorama

namespace diorama::mesh_io {

// compiler/import/obj_materials.cpp: reads the .mtl files `fm.material_libs` names (relative to
// `obj_dir`, under ctx.policy), adds a material (and its map_Kd image) to `model` for each of
// fm.material_names, and sets material_of_name[i] to its index in model.materials, or -1 for a
// name no file defines (a W0306 in model.material_warnings). False after an error.
bool load_obj_materials(const FileMesh& fm, const std::filesystem::path& obj_dir, ImportContext& ctx,
                        const Reporter& r, ImportedModel& model, std::vector<int>& material_of_name);

// Whether two STL corners are one vertex (within FLT_MIN per coordinate, as OpenMesh had it).
bool same_corner(const glm::vec3& a, const glm::vec3& b);
bool finite3(const glm::vec3& v);
std::string_view trim(std::string_view s);
void split(std::string_view s, std::vector<std::string_view>& out);  // on whitespace
std::uint32_t le32(const std::uint8_t* p);

// ---------------------------------------------------------------------------------------------
// Shared by the format readers (mesh_formats.cpp, mesh_format_ply.cpp).

// Whitespace as a classic-locale istream (OpenMesh's old tokenizer) sees it, which is also
// std::isspace in the "C" locale: a fixed test, because calling isspace for every byte of a
// large file was a tenth of the import.
constexpr bool is_space(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

glm::vec2 flip_v(float u, float v);     // to the pack's top-left uv origin
std::string quote(std::string_view s);  // for messages: quoted, cut at 40 characters

struct LineReader {
  std::string_view text;
  std::size_t pos = 0;
  int number = 0;
  bool next(std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    line = text.substr(pos, end - pos);
    pos = end + 1;
    ++number;
    return true;
  }
};

// Numbers are accepted and rounded exactly as a classic-locale istream reads them (as OpenMesh
// did), but only whole tokens: "3.1+e2" is refused where an istream would read 3.1 and go on.
// NaN, infinities and overflow are refused; an underflow is a signed zero. std::from_chars does
// the work, so the locale never matters and nothing is allocated.
class Numbers {
 public:
  bool real(std::string_view token, float& out);
  static bool integer(std::string_view token, long long& out);
};

// Whether corners [begin, end) name fewer than three distinct vertices, and whether any
// vertex repeats. `scratch` is the caller's, so that a face costs no allocation.
void distinct_corners(const std::uint32_t* begin, const std::uint32_t* end, std::vector<std::uint32_t>& scratch,
                      bool& degenerate, bool& repeats);

}  // namespace diorama::mesh_io
