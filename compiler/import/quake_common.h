// What the MD2 and MD3 importers share (compiler/import/import_md2.cpp, import_md3.cpp): bounds-checked
// little-endian reads with messages that name the byte offset and the field, Quake's axes
// converted to ours, clips from frame names, and skins resolved the way Quake paths need.
// Internal to diorama_import.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "compiler/import/import.h"

namespace diorama::quake {

// Quake's axes are x forward, y left, z up; ours (glTF's) are y up with the model facing +z,
// so its left is +x. The rotation (x, y, z) -> (y, z, x) maps one onto the other: forward ->
// +z, left -> +x, up -> +y. It is a proper rotation (a cyclic permutation), so handedness,
// winding and normals carry over unchanged.
inline glm::vec3 to_y_up(glm::vec3 q) { return {q.y, q.z, q.x}; }

// Errors about one model file, each prefixed with its name and, where known, the byte offset
// and field the problem is in: "sydney.md2: byte 56 (ofs_frames): ...".
struct Reporter {
  Diagnostics& diags;
  const SourceLoc& at;
  std::string file;
  bool fail(Code code, std::string_view message) const;
  bool fail_at(Code code, std::uint64_t offset, std::string_view field, std::string_view message) const;
  void warn(std::string_view message) const;
};

// What an MD2 or MD3 reader does with a file's bytes once they are read: the model, or nullopt
// with its errors reported through `r`. `dir` is the model file's folder, where skins are found.
using QuakeBytesImporter = std::optional<ImportedModel> (*)(const std::vector<std::uint8_t>& data, const Reporter& r,
                                                            ImportContext& ctx, const std::filesystem::path& dir);

// The importers' shared entry: reads `file` under ctx's path policy, runs `import_bytes` on it,
// reports the model's material warnings, and turns running out of memory into an E0301.
std::optional<ImportedModel> import_file(const ResolvedFile& file, ImportContext& ctx, QuakeBytesImporter import_bytes);

// Little-endian reads from a buffer whose ranges the caller has checked.
struct Bytes {
  std::span<const std::uint8_t> b;
  std::uint32_t u8(std::uint64_t at) const { return b[at]; }
  std::uint32_t u16(std::uint64_t at) const { return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8; }
  std::int32_t s16(std::uint64_t at) const { return static_cast<std::int16_t>(u16(at)); }
  std::uint32_t u32(std::uint64_t at) const { return u16(at) | u16(at + 2) << 16; }
  std::int32_t s32(std::uint64_t at) const { return static_cast<std::int32_t>(u32(at)); }
  float f32(std::uint64_t at) const;
  glm::vec3 vec3(std::uint64_t at) const { return {f32(at), f32(at + 4), f32(at + 8)}; }
};

// A signed count from a header: within [min, max] or an E0303 naming the field.
bool check_count(const Reporter& r, const Bytes& bytes, std::uint64_t at, std::string_view field, std::int64_t min,
                 std::int64_t max, std::int64_t& out);

// That [offset, offset + count * size) lies inside the file and not inside its header
// (`header` bytes from `base`), or an E0303 naming the offset's field. A section with no
// elements may point anywhere. All arithmetic is 64-bit on values below 2^32.
bool check_section(const Reporter& r, std::uint64_t field_at, std::string_view field, std::uint64_t base,
                   std::int64_t offset, std::int64_t count, std::uint64_t size, std::uint64_t header,
                   std::uint64_t end, std::string_view what);

// A fixed-size name field: its text up to the first NUL, or an E0301 when it has none.
bool fixed_name(const Reporter& r, const Bytes& bytes, std::uint64_t at, std::size_t length, std::string_view field,
                std::string& out);

// The clip of frames [first, first + count) at `fps`: one VertexFrame channel with Linear keys
// at k / fps holding the frame indices. With `loop_to` >= 0 a last key at count / fps goes to
// that frame, so a looping clip blends from its last frame back to where the loop resumes.
ImportedClip vertex_clip(std::string name, std::uint32_t first, std::uint32_t count, float fps, int loop_to,
                         bool reversed = false);

// Clips from frame names: trailing digits stripped ("stand01".."stand40" -> "stand"), runs of
// consecutive frames with one name forming one looping clip. A name that comes back after
// another is a new clip, made unique with a suffix ("pain_2").
std::vector<ImportedClip> clips_from_frame_names(const std::vector<std::string>& names, float fps);

// Loads a skin named inside a model file as the model's texture, trying in turn: the name as
// a path relative to the model's folder, then the same file name next to the model, each also
// with the other image extensions Quake engines try (.tga, .jpg, .png, .pcx, .bmp), and a
// path with folders also relative to the scene's folder (a Quake tree's base). Returns
// the image's index in model.images, -1 when no candidate exists (a W0306 in
// model.material_warnings names what was tried), or -2 after an error (an image that exists
// but cannot be read or decoded).
int load_skin(ImportedModel& model, ImportContext& ctx, const Reporter& r, const std::filesystem::path& model_dir,
              std::string_view skin_name, std::string_view what);

// A material drawing `image` (white base colour), for a mesh's part.
int skin_material(ImportedModel& model, int image, std::string name);

}  // namespace diorama::quake
