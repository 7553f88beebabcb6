// Quake 3 MD3 models: surfaces with per-frame vertices, tags (attachment points), skins from
// the surfaces' shader names or a .skin file, and clips from animation.cfg or frame names.
//
// As for MD2, every count is range-checked and every section checked to lie inside the file
// (surface sections inside their surface) before anything is read, and every index where it
// is used; errors name the byte offset and the field.
//
// Layout (little-endian): a 108-byte header (ident "IDP3", version 15, name[64], flags,
// num_frames, num_tags, num_surfaces, num_skins, ofs_frames, ofs_tags, ofs_surfaces, ofs_end);
// frames of 56 bytes (bounds, local origin, radius, name[16]); num_frames * num_tags tags of
// 112 bytes (name[64], origin, 3 axes), frame by frame; then the surfaces one after another,
// each a 108-byte header (ident, name[64], flags, num_frames, num_shaders, num_verts,
// num_triangles, then the offsets of its triangles, shaders, st and vertices, and its end, all
// from the surface's start); shaders of name[64] + int32; triangles of 3 int32; st of 2
// float; vertices of int16 x, y, z in 1/64 units and an int16 normal (latitude in the high
// byte, longitude in the low, each 256 steps to the full turn).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include "compiler/import/md3_animation_cfg.h"
#include "compiler/import/quake_common.h"

namespace diorama {
namespace {

using quake::Bytes;
using quake::Reporter;

constexpr std::uint64_t kHeader = 108;
constexpr std::uint64_t kSurfaceHeader = 108;
constexpr std::uint64_t kFrameSize = 56;
constexpr std::uint64_t kTagSize = 112;
// Generous over Quake 3's own limits (1024 frames, 16 tags, 32 surfaces, 256 shaders, 4096
// vertices and 8192 triangles per surface), as for MD2.
constexpr std::int64_t kMaxFrames = 4096;
constexpr std::int64_t kMaxTags = 256;
constexpr std::int64_t kMaxSurfaces = 256;
constexpr std::int64_t kMaxShaders = 256;
constexpr std::int64_t kMaxVerts = 65536;
constexpr std::int64_t kMaxTris = 1 << 20;
constexpr std::uint64_t kMaxVertexFrames = 1u << 23;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

glm::vec3 decode_normal(std::uint32_t packed) {
  const double step = 2.0 * std::numbers::pi / 256.0;
  const double lat = double((packed >> 8) & 255u) * step, lng = double(packed & 255u) * step;
  return glm::vec3(float(std::cos(lat) * std::sin(lng)), float(std::sin(lat) * std::sin(lng)), float(std::cos(lng)));
}

// A .skin file: "surface,path" lines (tag lines have no path). Surface names compare without
// case, as in Quake 3.
std::vector<std::pair<std::string, std::string>> parse_skin_file(std::string_view text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t e = text.find('\n', i);
    if (e == std::string_view::npos) e = text.size();
    std::string_view line = text.substr(i, e - i);
    i = e + 1;
    const std::size_t comma = line.find(',');
    if (comma == std::string_view::npos) continue;
    const auto trim = [](std::string_view s) {
      while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
      while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
      return s;
    };
    const std::string_view name = trim(line.substr(0, comma)), path = trim(line.substr(comma + 1));
    if (!name.empty() && !path.empty()) out.emplace_back(lower(std::string(name)), std::string(path));
  }
  return out;
}

struct Header {
  std::int64_t num_frames, num_tags, num_surfaces, ofs_frames, ofs_tags, ofs_surfaces, ofs_end;
};

bool read_header(const Bytes& b, const Reporter& r, Header& h) {
  const std::uint64_t size = b.b.size();
  if (size < kHeader)
    return r.fail(Code::ModelMalformed, "the file is " + std::to_string(size) + " bytes, shorter than the 108-byte MD3 header");
  if (b.u32(0) != 0x33504449u)  // "IDP3"
    return r.fail_at(Code::ModelMalformed, 0, "ident", "the file does not start with \"IDP3\"; it is not an MD3 model");
  if (b.s32(4) != 15)
    return r.fail_at(Code::ModelUnsupported, 4, "version", "version " + std::to_string(b.s32(4)) + "; MD3 files are version 15");
  std::string name;
  if (!quake::fixed_name(r, b, 8, 64, "name", name)) return false;
  std::int64_t skins = 0;
  if (!quake::check_count(r, b, 76, "num_frames", 1, kMaxFrames, h.num_frames) ||
      !quake::check_count(r, b, 80, "num_tags", 0, kMaxTags, h.num_tags) ||
      !quake::check_count(r, b, 84, "num_surfaces", 0, kMaxSurfaces, h.num_surfaces) ||
      !quake::check_count(r, b, 88, "num_skins", 0, 1 << 20, skins))
    return false;
  h.ofs_frames = b.s32(92);
  h.ofs_tags = b.s32(96);
  h.ofs_surfaces = b.s32(100);
  h.ofs_end = b.s32(104);
  if (h.ofs_end < std::int64_t(kHeader) || std::uint64_t(h.ofs_end) > size)
    return r.fail_at(Code::ModelRange, 104, "ofs_end",
                     "the header says the file is " + std::to_string(h.ofs_end) + " bytes long, but it is " +
                         std::to_string(size) + (h.ofs_end > 0 && std::uint64_t(h.ofs_end) > size ? " (truncated?)" : ""));
  const std::uint64_t end = std::uint64_t(h.ofs_end);
  return quake::check_section(r, 92, "ofs_frames", 0, h.ofs_frames, h.num_frames, kFrameSize, kHeader, end, "frames") &&
         quake::check_section(r, 96, "ofs_tags", 0, h.ofs_tags, h.num_frames * h.num_tags, kTagSize, kHeader, end, "tags") &&
         quake::check_section(r, 100, "ofs_surfaces", 0, h.ofs_surfaces, h.num_surfaces, kSurfaceHeader, kHeader, end,
                              "surface headers (at least)");
}

// Reads animation.cfg next to a player's lower or upper model into clips; false after an
// error. Leaves `clips` empty when the model is not such a part or there is no file.
bool clips_from_animation_cfg(ImportContext& ctx, const Reporter& r, const std::filesystem::path& dir,
                              std::int64_t frames, std::vector<ImportedClip>& clips) {
  const std::string stem = lower(std::filesystem::path(r.file).stem().string());
  const bool legs = stem.starts_with("lower"), torso = stem.starts_with("upper");
  if (!legs && !torso) return true;
  Diagnostics quiet;
  const auto file = resolve_file(ctx.policy, dir, "animation.cfg", ctx.at, "animation.cfg", quiet);
  if (!file) return true;
  const auto bytes = read_resolved(ctx.policy, *file, ctx.at, ctx.diags);
  if (!bytes) return false;
  std::string error;
  const auto cfg = quake::parse_animation_cfg(
      std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()), error);
  if (!cfg) return r.fail(Code::ModelMalformed, "animation.cfg: " + error);
  for (const quake::Md3Animation& a : cfg->animations) {
    const bool mine = a.name.starts_with("BOTH_") || (legs && a.name.starts_with("LEGS_")) ||
                      (torso && a.name.starts_with("TORSO_"));
    if (!mine) continue;
    if (a.first + a.count > frames)
      return r.fail(Code::ModelRange, "animation.cfg: line " + std::to_string(a.line) + ": " + a.name + " plays frames " +
                                          std::to_string(a.first) + " to " + std::to_string(a.first + a.count - 1) +
                                          ", but the model has " + std::to_string(frames));
    // The last `looping` frames repeat: the clip's last key blends to where the loop resumes.
    int loop_to = -1;
    if (a.looping > 0)
      loop_to = static_cast<int>(a.reversed ? a.first + a.looping - 1 : a.first + a.count - a.looping);
    clips.push_back(quake::vertex_clip(a.name, static_cast<std::uint32_t>(a.first), static_cast<std::uint32_t>(a.count),
                                       a.fps, loop_to, a.reversed));
  }
  return true;
}

std::optional<ImportedModel> import_bytes(const std::vector<std::uint8_t>& data, const Reporter& r, ImportContext& ctx,
                                          const std::filesystem::path& dir) {
  const Bytes b{data};
  Header h{};
  if (!read_header(b, r, h)) return std::nullopt;
  const std::uint64_t end = std::uint64_t(h.ofs_end);
  ImportedModel model;

  std::vector<std::string> frame_names;
  for (std::int64_t f = 0; f < h.num_frames; ++f) {
    std::string name;
    const std::uint64_t at = std::uint64_t(h.ofs_frames) + std::uint64_t(f) * kFrameSize;
    if (!quake::fixed_name(r, b, at + 40, 16, "frame " + std::to_string(f) + " name", name)) return std::nullopt;
    frame_names.push_back(std::move(name));
  }

  for (std::int64_t t = 0; t < h.num_tags; ++t) {
    ImportedTag tag;
    for (std::int64_t f = 0; f < h.num_frames; ++f) {
      const std::uint64_t at = std::uint64_t(h.ofs_tags) + std::uint64_t(f * h.num_tags + t) * kTagSize;
      const std::string field = "frame " + std::to_string(f) + " tag " + std::to_string(t);
      std::string name;
      if (!quake::fixed_name(r, b, at, 64, field + " name", name)) return std::nullopt;
      if (f == 0) tag.name = name;
      const glm::vec3 origin = b.vec3(at + 64), ax = b.vec3(at + 76), ay = b.vec3(at + 88), az = b.vec3(at + 100);
      if (!finite(origin) || !finite(ax) || !finite(ay) || !finite(az)) {
        r.fail_at(Code::ModelMalformed, at + 64, field + " transform", "a value is NaN or infinite");
        return std::nullopt;
      }
      // The child's axes in ours: its x is Quake's y axis, y is z, z is x (see to_y_up).
      const glm::vec3 o = quake::to_y_up(origin), x = quake::to_y_up(ay), y = quake::to_y_up(az), z = quake::to_y_up(ax);
      tag.frames.push_back({o.x, o.y, o.z, x.x, x.y, x.z, y.x, y.y, y.z, z.x, z.y, z.z});
    }
    model.tags.push_back(std::move(tag));
  }

  // Skins: a <model>_default.skin beside the model maps surfaces to images, as Quake 3's
  // player models do; otherwise each surface's first shader name.
  std::vector<std::pair<std::string, std::string>> skin_map;
  if (!ctx.materials_unused) {
    Diagnostics quiet;
    const std::string skin_name = std::filesystem::path(r.file).stem().string() + "_default.skin";
    if (const auto skin_file = resolve_file(ctx.policy, dir, skin_name, ctx.at, "skin file", quiet)) {
      const auto bytes = read_resolved(ctx.policy, *skin_file, ctx.at, ctx.diags);
      if (!bytes) return std::nullopt;
      skin_map = parse_skin_file(std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()));
    }
  }

  std::uint64_t pos = std::uint64_t(h.ofs_surfaces);
  std::uint64_t vertex_frames = 0;
  for (std::int64_t s = 0; s < h.num_surfaces; ++s) {
    const std::string label = "surface " + std::to_string(s);
    if (pos + kSurfaceHeader > end) {
      r.fail_at(Code::ModelRange, pos, label, "the surface header would end past the end of the file at " + std::to_string(end));
      return std::nullopt;
    }
    if (b.u32(pos) != 0x33504449u) {
      r.fail_at(Code::ModelMalformed, pos, label + " ident", "a surface starts with \"IDP3\"");
      return std::nullopt;
    }
    std::string name;
    if (!quake::fixed_name(r, b, pos + 4, 64, label + " name", name)) return std::nullopt;
    std::int64_t frames = 0, shaders = 0, verts = 0, tris = 0;
    if (!quake::check_count(r, b, pos + 72, label + " num_frames", h.num_frames, h.num_frames, frames) ||
        !quake::check_count(r, b, pos + 76, label + " num_shaders", 0, kMaxShaders, shaders) ||
        !quake::check_count(r, b, pos + 80, label + " num_verts", 0, kMaxVerts, verts) ||
        !quake::check_count(r, b, pos + 84, label + " num_triangles", 0, kMaxTris, tris))
      return std::nullopt;
    const std::int64_t ofs_tris = b.s32(pos + 88), ofs_shaders = b.s32(pos + 92), ofs_st = b.s32(pos + 96),
                       ofs_xyz = b.s32(pos + 100), ofs_end = b.s32(pos + 104);
    if (ofs_end < std::int64_t(kSurfaceHeader) || std::uint64_t(ofs_end) > end - pos) {
      r.fail_at(Code::ModelRange, pos + 104, label + " ofs_end",
                std::to_string(ofs_end) + " puts the surface's end outside [" + std::to_string(pos + kSurfaceHeader) + ", " +
                    std::to_string(end) + "]");
      return std::nullopt;
    }
    const std::uint64_t surface_end = pos + std::uint64_t(ofs_end);
    if (!quake::check_section(r, pos + 88, label + " ofs_triangles", pos, ofs_tris, tris, 12, kSurfaceHeader, surface_end, "triangles") ||
        !quake::check_section(r, pos + 92, label + " ofs_shaders", pos, ofs_shaders, shaders, 68, kSurfaceHeader, surface_end, "shaders") ||
        !quake::check_section(r, pos + 96, label + " ofs_st", pos, ofs_st, verts, 8, kSurfaceHeader, surface_end,
                              "texture coordinates") ||
        !quake::check_section(r, pos + 100, label + " ofs_xyznormal", pos, ofs_xyz, verts * frames, 8, kSurfaceHeader,
                              surface_end, "vertices"))
      return std::nullopt;
    vertex_frames += std::uint64_t(verts) * std::uint64_t(frames);
    if (vertex_frames > kMaxVertexFrames) {
      r.fail(Code::ModelRange, "the surfaces hold more than the " + std::to_string(kMaxVertexFrames) + " vertex frames imported");
      return std::nullopt;
    }

    MeshData mesh;
    mesh.has_uvs = true;
    for (std::int64_t t = 0; t < tris; ++t) {
      const std::uint64_t at = pos + std::uint64_t(ofs_tris) + std::uint64_t(t) * 12;
      // Quake 3 draws front faces clockwise: corners reversed for counter-clockwise.
      for (int corner : {0, 2, 1}) {
        const std::int32_t v = b.s32(at + 4 * std::uint64_t(corner));
        if (v < 0 || v >= verts) {
          r.fail_at(Code::ModelRange, at + 4 * std::uint64_t(corner), label + " triangle " + std::to_string(t),
                    "vertex index " + std::to_string(v) + ", but the surface has " + std::to_string(verts) + " vertices");
          return std::nullopt;
        }
        mesh.indices.push_back(static_cast<std::uint32_t>(v));
      }
    }
    std::string shader;
    if (shaders > 0 && !quake::fixed_name(r, b, pos + std::uint64_t(ofs_shaders), 64, label + " shader 0 name", shader))
      return std::nullopt;
    mesh.vertices.resize(std::size_t(verts));
    for (std::int64_t v = 0; v < verts; ++v) {
      const std::uint64_t at = pos + std::uint64_t(ofs_st) + std::uint64_t(v) * 8;
      const float u = b.f32(at), t = b.f32(at + 4);
      if (!std::isfinite(u) || !std::isfinite(t)) {
        r.fail_at(Code::ModelMalformed, at, label + " texture coordinate " + std::to_string(v), "NaN or infinite");
        return std::nullopt;
      }
      mesh.vertices[std::size_t(v)].uv = {u, t};
    }
    mesh.frames.resize(std::size_t(frames));
    for (std::int64_t f = 0; f < frames; ++f) {
      MeshData::Frame& frame = mesh.frames[std::size_t(f)];
      frame.name = frame_names[std::size_t(f)];
      frame.positions.resize(std::size_t(verts));
      frame.normals.resize(std::size_t(verts));
      for (std::int64_t v = 0; v < verts; ++v) {
        const std::uint64_t at = pos + std::uint64_t(ofs_xyz) + std::uint64_t(f * verts + v) * 8;
        const glm::vec3 q = glm::vec3(float(b.s16(at)), float(b.s16(at + 2)), float(b.s16(at + 4))) * (1.0f / 64.0f);
        frame.positions[std::size_t(v)] = quake::to_y_up(q);
        frame.normals[std::size_t(v)] = quake::to_y_up(decode_normal(b.u16(at + 6)));
      }
    }
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      const glm::vec3 p = mesh.frames[0].positions[v], n = mesh.frames[0].normals[v];
      mesh.vertices[v].position = {p.x, p.y, p.z};
      mesh.vertices[v].normal = {n.x, n.y, n.z};
    }

    int material = -1;
    if (!ctx.materials_unused) {
      std::string skin = shader;
      for (const auto& [surface, path] : skin_map)
        if (surface == lower(name)) skin = path;
      if (!skin.empty()) {
        const int image = quake::load_skin(model, ctx, r, dir, skin, label + " (" + name + ") skin");
        if (image == -2) return std::nullopt;
        if (image >= 0) material = quake::skin_material(model, image, name);
      }
    }
    if (!mesh.indices.empty()) {
      model.parts.push_back(ImportedPart{static_cast<std::uint32_t>(model.meshes.size()), material, glm::mat4(1.0f)});
      model.meshes.push_back(std::move(mesh));
    }
    pos = surface_end;
  }
  if (model.meshes.empty()) {
    r.fail(Code::ModelEmpty, "the model has no triangles");
    return std::nullopt;
  }

  if (!clips_from_animation_cfg(ctx, r, dir, h.num_frames, model.clips)) return std::nullopt;
  if (model.clips.empty()) {
    // Frame names, when they name more than one animation; else one clip of every frame.
    model.clips = quake::clips_from_frame_names(frame_names, ctx.frame_rate);
    if (model.clips.size() == 1) model.clips[0].name = "all";
  }
  return model;
}

}  // namespace

std::optional<ImportedModel> import_md3(const ResolvedFile& file, ImportContext& ctx) {
  return quake::import_file(file, ctx, import_bytes);
}

}  // namespace diorama
