// Quake 2 MD2 models: vertex frames, texture coordinates, skins and clips from frame names.
//
// Every count in the header is range-checked and every section checked to lie inside the file
// (and not inside the header) before anything is read from it, then every index (skin, frame,
// vertex, texture coordinate, normal) is checked where it is used. Errors name the byte offset
// and the field: "sydney.md2: byte 56 (ofs_frames): ...".
//
// Layout (all little-endian): a 68-byte header of 17 int32 (ident "IDP2", version 8,
// skinwidth, skinheight, framesize, num_skins, num_xyz, num_st, num_tris, num_glcmds,
// num_frames, ofs_skins, ofs_st, ofs_tris, ofs_frames, ofs_glcmds, ofs_end); skins of 64-byte
// names; st pairs of int16 texel coordinates; triangles of 3 uint16 vertex and 3 uint16 st
// indices; frames of framesize bytes: float scale[3], translate[3], char name[16], then
// num_xyz of (uint8 x, y, z, normal index). The GL command list is not read (it holds the
// same triangles as strips and fans), but its range is checked like every other section.
#include <cmath>
#include <unordered_map>

#include "compiler/import/md2_normals.h"
#include "compiler/import/quake_common.h"

namespace diorama {
namespace {

using quake::Bytes;
using quake::Reporter;

constexpr std::uint64_t kHeader = 68;
constexpr std::uint64_t kFrameHeader = 40;
// Far above what Quake 2 itself allows (32 skins, 2048 vertices, 4096 triangles, 512 frames),
// so that every real file passes, yet small enough that no product of them overflows or asks
// for memory the file could not justify.
constexpr std::int64_t kMaxSkins = 256;
constexpr std::int64_t kMaxXyz = 65536;      // triangles index them with uint16
constexpr std::int64_t kMaxSt = 65536;
constexpr std::int64_t kMaxTris = 1 << 20;
constexpr std::int64_t kMaxGlcmds = 1 << 24;
constexpr std::int64_t kMaxFrames = 4096;
constexpr std::int64_t kMaxSkinEdge = 1 << 16;
// Decoded vertices times frames: each costs 24 bytes of positions and normals.
constexpr std::uint64_t kMaxVertexFrames = 1u << 23;

struct Header {
  std::int64_t skin_w, skin_h, framesize, num_skins, num_xyz, num_st, num_tris, num_glcmds, num_frames;
  std::int64_t ofs_skins, ofs_st, ofs_tris, ofs_frames, ofs_glcmds, ofs_end;
};

bool read_header(const Bytes& b, const Reporter& r, Header& h) {
  const std::uint64_t size = b.b.size();
  if (size < kHeader)
    return r.fail(Code::ModelMalformed, "the file is " + std::to_string(size) + " bytes, shorter than the 68-byte MD2 header");
  if (b.u32(0) != 0x32504449u)  // "IDP2"
    return r.fail_at(Code::ModelMalformed, 0, "ident", "the file does not start with \"IDP2\"; it is not an MD2 model");
  if (b.s32(4) != 8)
    return r.fail_at(Code::ModelUnsupported, 4, "version", "version " + std::to_string(b.s32(4)) + "; MD2 files are version 8");
  bool ok = quake::check_count(r, b, 8, "skinwidth", 0, kMaxSkinEdge, h.skin_w) &&
            quake::check_count(r, b, 12, "skinheight", 0, kMaxSkinEdge, h.skin_h) &&
            quake::check_count(r, b, 20, "num_skins", 0, kMaxSkins, h.num_skins) &&
            quake::check_count(r, b, 24, "num_xyz", 1, kMaxXyz, h.num_xyz) &&
            quake::check_count(r, b, 28, "num_st", 0, kMaxSt, h.num_st) &&
            quake::check_count(r, b, 32, "num_tris", 0, kMaxTris, h.num_tris) &&
            quake::check_count(r, b, 36, "num_glcmds", 0, kMaxGlcmds, h.num_glcmds) &&
            quake::check_count(r, b, 40, "num_frames", 1, kMaxFrames, h.num_frames);
  if (!ok) return false;
  const std::int64_t min_frame = std::int64_t(kFrameHeader) + 4 * h.num_xyz;
  if (!quake::check_count(r, b, 16, "framesize", min_frame, min_frame + (1 << 20), h.framesize)) return false;
  h.ofs_skins = b.s32(44);
  h.ofs_st = b.s32(48);
  h.ofs_tris = b.s32(52);
  h.ofs_frames = b.s32(56);
  h.ofs_glcmds = b.s32(60);
  h.ofs_end = b.s32(64);
  // ofs_end is where the file says it ends: a shorter file was cut off.
  if (h.ofs_end < std::int64_t(kHeader) || std::uint64_t(h.ofs_end) > size)
    return r.fail_at(Code::ModelRange, 64, "ofs_end",
                     "the header says the file is " + std::to_string(h.ofs_end) + " bytes long, but it is " +
                         std::to_string(size) + (std::uint64_t(h.ofs_end) > size && h.ofs_end > 0 ? " (truncated?)" : ""));
  const std::uint64_t end = std::uint64_t(h.ofs_end);
  return quake::check_section(r, 44, "ofs_skins", 0, h.ofs_skins, h.num_skins, 64, kHeader, end, "skin names") &&
         quake::check_section(r, 48, "ofs_st", 0, h.ofs_st, h.num_st, 4, kHeader, end, "texture coordinates") &&
         quake::check_section(r, 52, "ofs_tris", 0, h.ofs_tris, h.num_tris, 12, kHeader, end, "triangles") &&
         quake::check_section(r, 56, "ofs_frames", 0, h.ofs_frames, h.num_frames, std::uint64_t(h.framesize), kHeader, end,
                              "frames") &&
         quake::check_section(r, 60, "ofs_glcmds", 0, h.ofs_glcmds, h.num_glcmds, 4, kHeader, end, "GL commands");
}

std::optional<ImportedModel> import_bytes(const std::vector<std::uint8_t>& data, const Reporter& r, ImportContext& ctx,
                                          const std::filesystem::path& dir) {
  const Bytes b{data};
  Header h{};
  if (!read_header(b, r, h)) return std::nullopt;
  if (h.num_tris == 0) {
    r.fail(Code::ModelEmpty, "the model has no triangles (byte 32, num_tris, is 0)");
    return std::nullopt;
  }
  if (h.num_st == 0) {
    r.fail_at(Code::ModelRange, 28, "num_st", "0 texture coordinates, but every triangle needs three");
    return std::nullopt;
  }
  if (h.skin_w == 0 || h.skin_h == 0) {
    r.fail_at(Code::ModelRange, h.skin_w == 0 ? 8 : 12, h.skin_w == 0 ? "skinwidth" : "skinheight",
              "0; texture coordinates are divided by the skin's size");
    return std::nullopt;
  }

  // Triangles: unique (vertex, st) pairs become our vertices. Quake 2 draws front faces
  // clockwise, so each triangle's corners are reversed to make them counter-clockwise.
  MeshData mesh;
  mesh.has_uvs = true;
  std::vector<std::uint32_t> xyz_of, st_of;  // per output vertex
  std::unordered_map<std::uint32_t, std::uint32_t> made;
  mesh.indices.reserve(std::size_t(h.num_tris) * 3);
  for (std::int64_t t = 0; t < h.num_tris; ++t) {
    const std::uint64_t at = std::uint64_t(h.ofs_tris) + std::uint64_t(t) * 12;
    for (int corner : {0, 2, 1}) {
      const std::uint32_t xyz = b.u16(at + 2 * std::uint64_t(corner)), st = b.u16(at + 6 + 2 * std::uint64_t(corner));
      const std::string field = "triangle " + std::to_string(t) + " corner " + std::to_string(corner);
      if (xyz >= h.num_xyz) {
        r.fail_at(Code::ModelRange, at + 2 * std::uint64_t(corner), field + " vertex",
                  "index " + std::to_string(xyz) + ", but the model has " + std::to_string(h.num_xyz) + " vertices");
        return std::nullopt;
      }
      if (st >= h.num_st) {
        r.fail_at(Code::ModelRange, at + 6 + 2 * std::uint64_t(corner), field + " texture coordinate",
                  "index " + std::to_string(st) + ", but the model has " + std::to_string(h.num_st));
        return std::nullopt;
      }
      const auto [it, added] = made.try_emplace(xyz << 16 | st, static_cast<std::uint32_t>(xyz_of.size()));
      if (added) {
        xyz_of.push_back(xyz);
        st_of.push_back(st);
      }
      mesh.indices.push_back(it->second);
    }
  }
  const std::uint64_t vertex_frames = std::uint64_t(xyz_of.size()) * std::uint64_t(h.num_frames);
  if (vertex_frames > kMaxVertexFrames) {
    r.fail(Code::ModelRange, std::to_string(xyz_of.size()) + " vertices in " + std::to_string(h.num_frames) +
                                 " frames is more than the " + std::to_string(kMaxVertexFrames) + " vertex frames imported");
    return std::nullopt;
  }

  mesh.vertices.resize(xyz_of.size());
  for (std::size_t v = 0; v < xyz_of.size(); ++v) {
    const std::uint64_t at = std::uint64_t(h.ofs_st) + std::uint64_t(st_of[v]) * 4;
    // Texel coordinates from the skin's top-left corner, which is also where our uvs start.
    mesh.vertices[v].uv = {float(b.s16(at)) / float(h.skin_w), float(b.s16(at + 2)) / float(h.skin_h)};
  }

  std::vector<std::string> names;
  mesh.frames.resize(std::size_t(h.num_frames));
  for (std::int64_t f = 0; f < h.num_frames; ++f) {
    const std::uint64_t at = std::uint64_t(h.ofs_frames) + std::uint64_t(f) * std::uint64_t(h.framesize);
    const std::string field = "frame " + std::to_string(f);
    const glm::vec3 scale = b.vec3(at), translate = b.vec3(at + 12);
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(scale[i]) || !std::isfinite(translate[i])) {
        r.fail_at(Code::ModelMalformed, at, field + " scale and translate", "a value is NaN or infinite");
        return std::nullopt;
      }
    }
    MeshData::Frame& frame = mesh.frames[std::size_t(f)];
    if (!quake::fixed_name(r, b, at + 24, 16, field + " name", frame.name)) return std::nullopt;
    names.push_back(frame.name);
    frame.positions.resize(xyz_of.size());
    frame.normals.resize(xyz_of.size());
    for (std::size_t v = 0; v < xyz_of.size(); ++v) {
      const std::uint64_t vat = at + kFrameHeader + std::uint64_t(xyz_of[v]) * 4;
      const std::uint32_t normal = b.u8(vat + 3);
      if (normal >= md2::kNormals.size()) {
        r.fail_at(Code::ModelRange, vat + 3, field + " vertex " + std::to_string(xyz_of[v]) + " normal",
                  "index " + std::to_string(normal) + ", but the normal table has 162 entries");
        return std::nullopt;
      }
      const glm::vec3 q = glm::vec3(float(b.u8(vat)), float(b.u8(vat + 1)), float(b.u8(vat + 2))) * scale + translate;
      const auto& n = md2::kNormals[normal];
      frame.positions[v] = quake::to_y_up(q);
      frame.normals[v] = quake::to_y_up(glm::vec3(n[0], n[1], n[2]));
    }
  }
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const glm::vec3 p = mesh.frames[0].positions[v], n = mesh.frames[0].normals[v];
    mesh.vertices[v].position = {p.x, p.y, p.z};
    mesh.vertices[v].normal = {n.x, n.y, n.z};
  }

  ImportedModel model;
  int material = -1;
  if (!ctx.materials_unused) {
    // Skin names, each checked; the first one found is the model's texture (the others are
    // alternatives a game would switch to, which a scene cannot select).
    std::vector<std::string> skins;
    for (std::int64_t s = 0; s < h.num_skins; ++s) {
      std::string name;
      const std::uint64_t at = std::uint64_t(h.ofs_skins) + std::uint64_t(s) * 64;
      if (!quake::fixed_name(r, b, at, 64, "skin " + std::to_string(s), name)) return std::nullopt;
      skins.push_back(std::move(name));
    }
    int image = -1;
    if (!skins.empty() && !skins[0].empty()) {
      image = quake::load_skin(model, ctx, r, dir, skins[0], "skin 0");
      if (image == -2) return std::nullopt;
    } else if (skins.empty()) {
      // Many MD2 files name no skin and ship it beside the model under the model's own name
      // (sydney.md2 and sydney.bmp): used when there, silently absent when not.
      const std::string stem = std::filesystem::path(r.file).stem().string();
      for (const char* ext : {".pcx", ".bmp", ".tga", ".png", ".jpg"}) {
        Diagnostics quiet;
        if (!resolve_file(ctx.policy, dir, stem + ext, ctx.at, "skin", quiet)) continue;
        image = quake::load_skin(model, ctx, r, dir, stem + ext, "skin");
        if (image == -2) return std::nullopt;
        break;
      }
    }
    if (image >= 0) material = quake::skin_material(model, image, model.images[std::size_t(image)].name);
  }
  model.clips = quake::clips_from_frame_names(names, ctx.frame_rate);
  model.meshes.push_back(std::move(mesh));
  model.parts.push_back(ImportedPart{0, material, glm::mat4(1.0f)});
  return model;
}

}  // namespace

std::optional<ImportedModel> import_md2(const ResolvedFile& file, ImportContext& ctx) {
  return quake::import_file(file, ctx, import_bytes);
}

}  // namespace diorama
