// OBJ, OFF, PLY and STL: our own checked readers (mesh_formats.cpp, mesh_format_ply.cpp) read
// the whole file once into the file's own account of its vertices, faces and corner
// attributes (FileMesh); this turns it into MeshData: polygons triangulated, corners that
// agree in vertex, normal and uv shared, missing normals computed. OpenMesh's text readers,
// which these replaced, parsed every line twice through string streams and needed a second
// check of what they built; OpenMesh is kept for topology (mesh_topology.cpp).
#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>

#include "compiler/import/import.h"
#include "compiler/import/key_index.h"
#include "compiler/import/mesh_formats.h"

namespace diorama {
namespace {

using namespace mesh_io;

enum class Format { Obj, Off, Ply, Stl, Unknown };

// A corner of the output before vertices are shared: which file vertex, and the attributes
// that may split it.
struct Corner {
  std::uint32_t vertex;
  glm::vec3 normal;
  bool has_normal;
  glm::vec2 uv;
};

// What makes two corners one output vertex: the same file vertex with the same normal (or
// both without one) and uv, bit for bit.
KeyIndex<6>::Key corner_key(const Corner& c) {
  return {c.vertex,
          std::bit_cast<std::uint32_t>(c.normal.x),
          std::bit_cast<std::uint32_t>(c.normal.y),
          std::bit_cast<std::uint32_t>(c.normal.z) ^ (c.has_normal ? 0u : 0x7FC00001u),
          std::bit_cast<std::uint32_t>(c.uv.x),
          std::bit_cast<std::uint32_t>(c.uv.y)};
}

// The file's normal for a corner, or nothing when there is none or it is unusable.
bool file_normal(const FileMesh& fm, std::size_t face, std::size_t corner, glm::vec3& out) {
  std::uint32_t i = kNone;
  switch (fm.normal_binding) {
    case Binding::None: return false;
    case Binding::PerVertex: i = fm.corners[corner]; break;
    case Binding::PerCorner: i = fm.corner_normal[corner]; break;
    case Binding::PerFace: i = static_cast<std::uint32_t>(face); break;
  }
  if (i == kNone || i >= fm.normals.size()) return false;
  const glm::vec3 n = fm.normals[i];
  const float len = glm::length(n);
  if (!finite3(n) || !std::isfinite(len) || len < 1e-6f) return false;
  out = n / len;
  return true;
}

glm::vec2 file_uv(const FileMesh& fm, std::size_t corner) {
  std::uint32_t i = kNone;
  if (fm.uv_binding == Binding::PerVertex) i = fm.corners[corner];
  if (fm.uv_binding == Binding::PerCorner) i = fm.corner_uv[corner];
  return i < fm.uvs.size() ? fm.uvs[i] : glm::vec2(0.0f);
}

// Triangulates every face and shares vertices whose file vertex, normal and uv all agree. STL
// has no shared vertices of its own: corners at one position (within FLT_MIN, as OpenMesh's
// reader merged them) are one vertex. One face at a time, so no list of every corner is held.
// `face_first[f]` is set to where face f's triangles start in out.indices (one more entry ends
// the last face), for splitting the mesh by material afterwards.
void build_mesh(const FileMesh& fm, bool stl, MeshData& out, std::vector<std::uint32_t>& face_first,
                const Reporter& r) {
  // STL: each corner's shared vertex, numbered by first appearance of its position. +0.0f
  // makes -0 and +0 one key; other coordinates within FLT_MIN of each other are equal or
  // subnormal, which no real model has.
  std::vector<std::uint32_t> stl_vertex;
  std::size_t vertex_count = fm.positions.size();
  if (stl) {
    KeyIndex<3> at;
    stl_vertex.resize(fm.positions.size());
    for (std::size_t i = 0; i < fm.positions.size(); ++i) {
      const glm::vec3& p = fm.positions[i];
      stl_vertex[i] = at.insert({std::bit_cast<std::uint32_t>(p.x + 0.0f), std::bit_cast<std::uint32_t>(p.y + 0.0f),
                                 std::bit_cast<std::uint32_t>(p.z + 0.0f)})
                          .first;
    }
    vertex_count = at.size();
  }
  std::vector<Corner> corners;  // of one face
  std::vector<glm::vec3> polygon;
  std::vector<std::uint32_t> local;
  std::size_t flipped = 0;
  // Output vertices by key: most file vertices make exactly one, found through `first`
  // without hashing; only the keys of further ones (a uv seam, a hard edge) go into `others`.
  std::vector<std::uint32_t> first(vertex_count, kNone);  // output vertex, by file vertex
  KeyIndex<6> others;
  std::vector<std::uint32_t> other_output;  // by number in `others`
  std::vector<bool> computed;               // output vertices whose normal is computed below
  auto output_key = [&](std::uint32_t vertex, std::uint32_t o) {
    const pack::Vertex& v = out.vertices[o];
    return corner_key(Corner{vertex, glm::vec3(v.normal[0], v.normal[1], v.normal[2]), !computed[o],
                             glm::vec2(v.uv[0], v.uv[1])});
  };
  out.indices.reserve(3 * (fm.corners.size() - 2 * fm.face_count()));  // n - 2 triangles per face of n >= 3
  // Most meshes have about as many output vertices as file vertices (a few more at seams).
  out.vertices.reserve(vertex_count + vertex_count / 16);
  computed.reserve(vertex_count + vertex_count / 16);
  face_first.clear();
  face_first.reserve(fm.face_count() + 1);
  for (std::size_t f = 0; f < fm.face_count(); ++f) {
    face_first.push_back(static_cast<std::uint32_t>(out.indices.size()));
    const std::size_t begin = fm.face_start[f], n = fm.face_start[f + 1] - begin;
    polygon.clear();
    corners.clear();
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t c = begin + j;
      const std::uint32_t p = fm.corners[c];
      Corner corner{stl ? stl_vertex[p] : p, glm::vec3(0.0f), false, file_uv(fm, c)};
      corner.has_normal = file_normal(fm, f, c, corner.normal);
      corners.push_back(corner);
      polygon.push_back(fm.positions[p]);
    }
    // STL facet normals only restate the winding, and are often wrong (flipped, or left
    // zero); the winding rules, so a disagreeing normal is recomputed instead of used.
    if (fm.normal_binding == Binding::PerFace && corners[0].has_normal &&
        glm::dot(glm::cross(polygon[1] - polygon[0], polygon[2] - polygon[0]), corners[0].normal) <= 0.0f) {
      ++flipped;
      for (Corner& c : corners) c.has_normal = false;
    }
    // Concave polygons need ear clipping, not a fan; triangulate_polygon picks.
    local.clear();
    if (n == 3)
      local.insert(local.end(), {0u, 1u, 2u});
    else
      triangulate_polygon(polygon, local);
    for (const std::uint32_t i : local) {
      const Corner& c = corners[i];
      const KeyIndex<6>::Key key = corner_key(c);
      const auto made = static_cast<std::uint32_t>(out.vertices.size());  // if it is new
      std::uint32_t index = first[c.vertex];
      if (index == kNone) {
        index = first[c.vertex] = made;
      } else if (!KeyIndex<6>::equal(output_key(c.vertex, index), key)) {
        const auto [number, added] = others.insert(key);
        if (added) other_output.push_back(made);
        index = other_output[number];
      }
      if (index == made) {
        const glm::vec3& p = polygon[i];
        out.vertices.push_back(pack::Vertex{{p.x, p.y, p.z}, {c.normal.x, c.normal.y, c.normal.z}, {c.uv.x, c.uv.y}});
        computed.push_back(!c.has_normal);
      }
      out.indices.push_back(index);
    }
  }

  face_first.push_back(static_cast<std::uint32_t>(out.indices.size()));
  if (flipped)
    r.warn(std::to_string(flipped) +
           " facet normals disagree with their triangle's winding; normals are computed instead");
  // Corners without a usable file normal get smooth ones, from every triangle around them.
  // When that is every vertex (a file without normals), they are computed in place rather
  // than on a copy of the whole mesh.
  if (std::find(computed.begin(), computed.end(), false) == computed.end()) {
    compute_normals(out);
  } else if (std::find(computed.begin(), computed.end(), true) != computed.end()) {
    MeshData smooth = out;
    compute_normals(smooth);
    for (std::size_t i = 0; i < out.vertices.size(); ++i)
      if (computed[i]) out.vertices[i].normal = smooth.vertices[i].normal;
  }
}

Format format_of(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return Format::Obj;
  if (ext == ".off") return Format::Off;
  if (ext == ".ply") return Format::Ply;
  if (ext == ".stl") return Format::Stl;
  // Not one of ours by name: the content may still say what it is (OBJ has no signature).
  const std::string_view head(reinterpret_cast<const char*>(bytes.data()), std::min<std::size_t>(bytes.size(), 512));
  const std::string_view body = trim(head);
  if (head.starts_with("ply\n") || head.starts_with("ply\r\n")) return Format::Ply;
  std::vector<std::string_view> tok;
  split(body.substr(0, body.find('\n')), tok);
  if (!tok.empty() && tok[0].ends_with("OFF") && tok[0].size() <= 7) return Format::Off;
  if (bytes.size() >= 84) {
    std::uint32_t n = 0;
    for (int i = 3; i >= 0; --i) n = (n << 8) | bytes[80 + static_cast<std::size_t>(i)];
    if (84 + 50 * static_cast<std::uint64_t>(n) == bytes.size()) return Format::Stl;
  }
  if (body.starts_with("solid")) return Format::Stl;
  return Format::Unknown;
}

// Whether every corner of face f has a texture coordinate from the file.
bool face_has_uvs(const FileMesh& fm, std::size_t f) {
  if (fm.uv_binding == Binding::None) return false;
  if (fm.uv_binding != Binding::PerCorner) return true;
  for (std::size_t c = fm.face_start[f]; c < fm.face_start[f + 1]; ++c)
    if (fm.corner_uv[c] == kNone) return false;
  return true;
}

// One mesh and part per material, in the order the file first uses them. Each keeps its
// triangles in file order and its vertices in first-use order, so a file with one material
// gives exactly the mesh it gave before materials were read.
void split_by_material(const MeshData& whole, const FileMesh& fm, const std::vector<std::uint32_t>& face_first,
                       const std::vector<int>& material_of_name, ImportedModel& model) {
  std::vector<int> group_material;
  std::vector<std::vector<std::uint32_t>> group_faces;
  std::map<int, std::size_t> group_of;
  for (std::size_t f = 0; f < fm.face_count(); ++f) {
    const std::uint32_t name = f < fm.face_material.size() ? fm.face_material[f] : kNone;
    const int material = name == kNone ? -1 : material_of_name[name];
    const auto [it, added] = group_of.try_emplace(material, group_material.size());
    if (added) {
      group_material.push_back(material);
      group_faces.emplace_back();
    }
    group_faces[it->second].push_back(static_cast<std::uint32_t>(f));
  }
  std::vector<std::uint32_t> remap(whole.vertices.size(), kNone);
  for (std::size_t g = 0; g < group_faces.size(); ++g) {
    MeshData mesh;
    mesh.has_uvs = true;
    std::vector<std::uint32_t> touched;
    for (const std::uint32_t f : group_faces[g]) {
      mesh.has_uvs = mesh.has_uvs && face_has_uvs(fm, f);
      for (std::uint32_t i = face_first[f]; i < face_first[f + 1]; ++i) {
        const std::uint32_t v = whole.indices[i];
        if (remap[v] == kNone) {
          remap[v] = static_cast<std::uint32_t>(mesh.vertices.size());
          mesh.vertices.push_back(whole.vertices[v]);
          touched.push_back(v);
        }
        mesh.indices.push_back(remap[v]);
      }
    }
    for (const std::uint32_t v : touched) remap[v] = kNone;
    model.parts.push_back(ImportedPart{static_cast<std::uint32_t>(model.meshes.size()), group_material[g], glm::mat4(1.0f)});
    model.meshes.push_back(std::move(mesh));
  }
}

// `bytes` is released once read, so that the file and the mesh made from it are not held at once.
std::optional<ImportedModel> import_bytes(std::vector<std::uint8_t>& bytes, Format format, const Reporter& r,
                                          ImportContext& ctx, const std::filesystem::path& dir) {
  if (bytes.empty()) {
    r.fail(Code::ModelEmpty, "the file is empty");
    return std::nullopt;
  }
  std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const bool text_format = format != Format::Stl && format != Format::Ply;
  if (text.starts_with("\xFF\xFE") || text.starts_with("\xFE\xFF")) {
    r.fail(Code::ModelUnsupported, std::string("the file is UTF-16 (") + (text[0] == '\xFF' ? "little" : "big") +
                                       "-endian) text; save it as UTF-8 or ASCII");
    return std::nullopt;
  }
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
  if (text_format && text.find('\0') != std::string_view::npos) {
    r.fail(Code::ModelMalformed, "the file contains NUL bytes; it is not text (UTF-16 without a byte order mark?)");
    return std::nullopt;
  }
  FileMesh fm;
  bool ok = false;
  switch (format) {
    case Format::Obj: ok = parse_obj(text, fm, r); break;
    case Format::Off: ok = parse_off(text, fm, r); break;
    case Format::Ply: ok = parse_ply(text, fm, r); break;
    case Format::Stl: ok = parse_stl(bytes, text, fm, r); break;
    case Format::Unknown: break;
  }
  if (!ok) return std::nullopt;
  std::vector<std::uint8_t>().swap(bytes);
  if (fm.face_count() == 0) {
    r.fail(Code::ModelEmpty,
           fm.declared_faces ? "every face is degenerate (fewer than three distinct corners)" : "no faces");
    return std::nullopt;
  }
  if (fm.degenerate)
    r.warn(std::to_string(fm.degenerate) + " degenerate faces (fewer than three distinct corners) are skipped");
  ImportedModel model;
  MeshData whole;
  std::vector<std::uint32_t> face_first;
  build_mesh(fm, format == Format::Stl, whole, face_first, r);
  whole.has_uvs = true;
  for (std::size_t f = 0; f < fm.face_count() && whole.has_uvs; ++f) whole.has_uvs = face_has_uvs(fm, f);
  // An OBJ's materials, unless no entity draws the model with them (then its .mtl files are
  // not even opened).
  if (format == Format::Obj && !ctx.materials_unused && (!fm.material_names.empty() || !fm.material_libs.empty())) {
    std::vector<int> material_of_name;
    if (!load_obj_materials(fm, dir, ctx, r, model, material_of_name)) return std::nullopt;
    if (!fm.face_material.empty()) {
      split_by_material(whole, fm, face_first, material_of_name, model);
      return model;
    }
  }
  model.meshes.push_back(std::move(whole));
  model.parts.push_back(ImportedPart{0, -1, glm::mat4(1.0f)});
  return model;
}

}  // namespace

std::optional<ImportedModel> import_openmesh(const ResolvedFile& file, ImportContext& ctx) {
  const Reporter r{ctx.diags, ctx.at, file.path.filename().string()};
  try {
    auto bytes = read_resolved(ctx.policy, file, ctx.at, ctx.diags);
    if (!bytes) return std::nullopt;
    const Format format = format_of(file.path, *bytes);
    if (format == Format::Unknown) {
      r.fail(Code::ModelFormat,
             "neither the name nor the content says which format this is (supported: .obj .off .ply .stl)");
      return std::nullopt;
    }
    std::optional<ImportedModel> model = import_bytes(*bytes, format, r, ctx, file.path.parent_path());
    if (model) report_material_warnings(*model, ctx);
    return model;
  } catch (const std::bad_alloc&) {
    r.fail(Code::FileTooLarge, "not enough memory to import the file");
  } catch (const std::exception& e) {
    r.fail(Code::Internal, std::string("unexpected error while importing: ") + e.what());
  }
  return std::nullopt;
}

}  // namespace diorama
