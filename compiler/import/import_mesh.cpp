// OBJ, OFF, PLY and STL through OpenMesh.
//
// OpenMesh's readers trust their input: an OBJ face index past the end writes out of bounds, a
// PLY header without end_header loops forever, a list count of 2^32 allocates without end,
// and faces it cannot add are dropped with success reported. So every file first goes
// through our own pre-pass, which validates it completely and records the file's own
// account of its vertices, faces and corner attributes (FileMesh). OpenMesh then reads a
// stream that is known to be safe for it (the original bytes, or a canonical rewrite where
// its parser would misread the original), and what it built is checked against that
// account: face counts, every vertex position, every face's corners. Any disagreement is
// E0305. Corner attributes (normals, uvs) come from the pre-pass: OpenMesh's OBJ reader keeps
// them per vertex, loses per-corner splits, and leaves them unset on faces it had to
// separate as non-manifold.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <locale>
#include <map>
#include <mutex>
#include <sstream>

#include "compiler/import/import.h"
#include "compiler/import/key_index.h"
#include "compiler/import/mesh_formats.h"

namespace diorama {
namespace {

using namespace mesh_io;
using OmMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

enum class Format { Obj, Off, Ply, Stl, Unknown };

// ---------------------------------------------------------------------------------------------
// OpenMesh, and the check of what it built.

// OpenMesh's readers are process-wide singletons with mutable state (the OBJ reader's
// material table and path, the PLY reader's header, the OFF reader's options), and omerr is a
// global stream: one import at a time may use them.
std::mutex& openmesh_mutex() {
  static std::mutex m;
  return m;
}

// OpenMesh reports to its global omerr stream (standard error by default). Our pre-pass has
// already said anything it would, and a library must not print, so omerr is muted for the
// read. Muting, unlike connecting a capture stream, allocates nothing (disconnect() leaks).
class MuteOmerr {
 public:
  MuteOmerr() : was_(::omerr().is_enabled()) { ::omerr().disable(); }
  ~MuteOmerr() {
    if (was_) ::omerr().enable();
  }
  MuteOmerr(const MuteOmerr&) = delete;
  MuteOmerr& operator=(const MuteOmerr&) = delete;

 private:
  bool was_;
};

// `vertices`: how many vertices OpenMesh will make, as far as the pre-pass can tell.
bool read_with_openmesh(FileMesh& fm, const char* ext, std::size_t vertices, OmMesh& mesh, const Reporter& r) {
  OpenMesh::IO::Options opt;
  if (fm.om_binary) opt += OpenMesh::IO::Options::Binary;
  std::istringstream in(std::move(fm.om_input), std::ios::in | std::ios::binary);
  in.imbue(std::locale::classic());
  // The pre-pass knows about how much OpenMesh will build: sized up front, its element and
  // property arrays are not regrown while it reads. Edges are a guess: a closed mesh has half
  // as many as corners, an open one a few more.
  mesh.reserve(vertices, fm.corners.size() / 2 + fm.corners.size() / 8, fm.face_count());
  bool ok = false;
  {
    const std::lock_guard<std::mutex> lock(openmesh_mutex());
    const MuteOmerr mute;
    // Not cleared first: the mesh is new, and clearing would give up the reservation.
    ok = OpenMesh::IO::read_mesh(mesh, in, ext, opt, false);
  }
  fm.om_input = std::string();
  if (!ok) return r.fail(Code::ModelMalformed, "OpenMesh could not read the file");
  if (mesh.n_faces() != fm.face_count()) {
    std::string skipped = fm.degenerate ? " (" + std::to_string(fm.degenerate) + " degenerate ones skipped)" : "";
    return r.fail(Code::ModelDropped, "the file has " + std::to_string(fm.declared_faces) + " faces" + skipped +
                                          ", OpenMesh imported " + std::to_string(mesh.n_faces()));
  }
  return true;
}

std::string text(const glm::vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", double(p.x), double(p.y), double(p.z));
  return buf;
}

// A corner of the output before vertices are shared: which OpenMesh vertex, and the
// attributes that may split it.
struct Corner {
  std::uint32_t vertex;
  glm::vec3 normal;
  bool has_normal;
  glm::vec2 uv;
};

// What makes two corners one output vertex: the same OpenMesh vertex with the same normal
// (or both without one) and uv, bit for bit.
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

// Matches OpenMesh's faces to the file's, corner by corner, then triangulates and shares
// vertices whose position, normal and uv all agree. One face at a time: the output is the
// same as triangulating every face first and sharing afterwards, without holding every corner.
// `face_first[f]` is set to where face f's triangles start in out.indices (one more entry ends
// the last face), for splitting the mesh by material afterwards.
bool convert(const OmMesh& mesh, const FileMesh& fm, bool stl, MeshData& out, std::vector<std::uint32_t>& face_first,
             const Reporter& r) {
  const std::size_t file_vertices = fm.positions.size();
  auto point = [&](OpenMesh::VertexHandle v) {
    const auto& p = mesh.point(v);
    return glm::vec3(p[0], p[1], p[2]);
  };
  if (!stl) {
    if (mesh.n_vertices() < file_vertices)
      return r.fail(Code::ModelDropped, "the file has " + std::to_string(file_vertices) +
                                            " vertices, OpenMesh imported " + std::to_string(mesh.n_vertices()));
    for (std::size_t i = 0; i < file_vertices; ++i) {
      const glm::vec3 p = point(OpenMesh::VertexHandle(static_cast<int>(i)));
      if (p != fm.positions[i])
        return r.fail(Code::ModelDropped, "OpenMesh read vertex " + std::to_string(i) + " as " + text(p) +
                                              ", the file says " + text(fm.positions[i]));
    }
  }
  std::vector<Corner> corners;  // of one face
  std::vector<OpenMesh::VertexHandle> ring;
  std::vector<glm::vec3> polygon;
  std::vector<std::uint32_t> local;
  std::size_t flipped = 0;
  // Output vertices by key: most OpenMesh vertices make exactly one, found through `first`
  // without hashing; only the keys of further ones (a uv seam, a hard edge) go into `others`.
  std::vector<std::uint32_t> first(mesh.n_vertices(), kNone);  // output vertex, by OpenMesh vertex
  KeyIndex<6> others;
  std::vector<std::uint32_t> other_output;  // by number in `others`
  std::vector<bool> computed;               // output vertices whose normal is computed below
  auto output_key = [&](std::uint32_t vertex, std::uint32_t o) {
    const pack::Vertex& v = out.vertices[o];
    return corner_key(Corner{vertex, glm::vec3(v.normal[0], v.normal[1], v.normal[2]), !computed[o],
                             glm::vec2(v.uv[0], v.uv[1])});
  };
  out.indices.reserve(3 * (fm.corners.size() - 2 * fm.face_count()));  // n - 2 triangles per face of n >= 3
  face_first.clear();
  face_first.reserve(fm.face_count() + 1);
  for (std::size_t f = 0; f < fm.face_count(); ++f) {
    face_first.push_back(static_cast<std::uint32_t>(out.indices.size()));
    const std::size_t begin = fm.face_start[f], n = fm.face_start[f + 1] - begin;
    ring.clear();
    for (const auto v : mesh.fv_range(OpenMesh::FaceHandle(static_cast<int>(f)))) ring.push_back(v);
    auto where = [f] { return "face " + std::to_string(f) + ": "; };
    if (ring.size() != n)
      return r.fail(Code::ModelDropped,
                    where() + "OpenMesh has " + std::to_string(ring.size()) + " corners, the file " + std::to_string(n));
    // OpenMesh keeps the corner order but may start the loop elsewhere. A vertex it split off
    // a non-manifold face was appended in corner order, so the smallest one is corner 0.
    std::size_t start = n;
    const auto v0 = static_cast<std::uint32_t>(ring[0].idx());
    for (std::size_t j = 0; j < n && start == n; ++j) {
      const glm::vec3 p = fm.positions[fm.corners[begin + j]];
      if (stl ? same_corner(p, point(ring[0])) : (v0 < file_vertices && fm.corners[begin + j] == v0)) start = j;
    }
    if (!stl && v0 >= file_vertices) {
      std::uint32_t lowest = v0;
      for (const auto v : ring) lowest = std::min(lowest, static_cast<std::uint32_t>(v.idx()));
      start = v0 - lowest;
    }
    polygon.clear();
    corners.clear();
    if (start >= n) return r.fail(Code::ModelDropped, where() + "OpenMesh's corners are not the file's");
    // In the file's corner order, so a fan starts where the file's face does.
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t c = begin + j;
      const OpenMesh::VertexHandle vh = ring[(j + n - start) % n];
      const glm::vec3 p = point(vh), expected = fm.positions[fm.corners[c]];
      if (stl ? !same_corner(p, expected) : p != expected)
        return r.fail(Code::ModelDropped,
                      where() + "OpenMesh's corner " + text(p) + " is not the file's " + text(expected));
      Corner out_corner{static_cast<std::uint32_t>(vh.idx()), glm::vec3(0.0f), false, file_uv(fm, c)};
      out_corner.has_normal = file_normal(fm, f, c, out_corner.normal);
      corners.push_back(out_corner);
      polygon.push_back(p);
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
        const glm::vec3 p = point(OpenMesh::VertexHandle(static_cast<int>(c.vertex)));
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
  return true;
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

std::optional<ImportedModel> import_bytes(const std::vector<std::uint8_t>& bytes, Format format, const Reporter& r,
                                          ImportContext& ctx, const std::filesystem::path& dir) {
  static constexpr const char* kExt[] = {".obj", ".off", ".ply", ".stl"};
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
  if (fm.face_count() == 0) {
    r.fail(Code::ModelEmpty,
           fm.declared_faces ? "every face is degenerate (fewer than three distinct corners)" : "no faces");
    return std::nullopt;
  }
  if (fm.degenerate)
    r.warn(std::to_string(fm.degenerate) + " degenerate faces (fewer than three distinct corners) are skipped");
  OmMesh mesh;
  // STL corners are each a vertex of the pre-pass; OpenMesh merges them into far fewer.
  const std::size_t vertices = format == Format::Stl ? 0 : fm.positions.size();
  if (!read_with_openmesh(fm, kExt[static_cast<int>(format)], vertices, mesh, r)) return std::nullopt;
  ImportedModel model;
  MeshData whole;
  std::vector<std::uint32_t> face_first;
  if (!convert(mesh, fm, format == Format::Stl, whole, face_first, r)) return std::nullopt;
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
    const auto bytes = read_resolved(ctx.policy, file, ctx.at, ctx.diags);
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
    r.fail(Code::Internal, std::string("unexpected error from OpenMesh: ") + e.what());
  }
  return std::nullopt;
}

}  // namespace diorama
