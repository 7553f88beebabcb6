// The validating pre-pass of the OpenMesh importer (compiler/import_mesh.cpp): our own reading
// of OBJ, OFF, PLY and STL, which refuses what OpenMesh would misread, crash or hang on,
// records the file's own account of its contents, and prepares the stream OpenMesh reads.
// Internal to diorama_import.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "compiler/diagnostics.h"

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
  std::vector<std::uint32_t> face_start{0};  // faces given to OpenMesh, into `corners`
  std::vector<std::uint32_t> corners;        // indices into `positions`
  std::vector<glm::vec3> normals;            // as in the file, not yet normalised
  Binding normal_binding = Binding::None;    // PerFace: normals[face]
  std::vector<std::uint32_t> corner_normal;  // PerCorner: index into normals, or kNone
  std::vector<glm::vec2> uvs;                // already flipped to a top-left origin
  Binding uv_binding = Binding::None;
  std::vector<std::uint32_t> corner_uv;  // PerCorner: index into uvs, or kNone
  std::uint64_t declared_faces = 0;
  std::uint64_t degenerate = 0;  // fewer than three distinct corners: skipped, not given to OpenMesh
  std::string om_input;          // what OpenMesh reads
  bool om_binary = false;        // STL: OpenMesh is told the encoding, it does not detect it
  std::size_t face_count() const { return face_start.size() - 1; }
  void end_face() { face_start.push_back(static_cast<std::uint32_t>(corners.size())); }
};

// Each validates the whole file, fills `fm` and returns true, or reports why not and returns
// false. `text` is the file without a UTF-8 byte order mark.
bool parse_obj(std::string_view text, FileMesh& fm, const Reporter& r);
bool parse_off(std::string_view text, FileMesh& fm, const Reporter& r);
bool parse_ply(std::string_view text, FileMesh& fm, const Reporter& r);
bool parse_stl(const std::vector<std::uint8_t>& bytes, std::string_view text, FileMesh& fm, const Reporter& r);

// Whether two STL corners are one vertex to OpenMesh (within FLT_MIN per coordinate).
bool same_corner(const glm::vec3& a, const glm::vec3& b);
bool finite3(const glm::vec3& v);
std::string_view trim(std::string_view s);
void split(std::string_view s, std::vector<std::string_view>& out);  // on whitespace
std::uint32_t le32(const std::uint8_t* p);

}  // namespace diorama::mesh_io
