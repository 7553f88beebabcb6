// Normals with a crease angle, welding and simplification: see compiler/import/mesh_topology.h.
//
// OpenMesh gives the halfedge structure (which faces share an edge) and the decimater. Its
// add_face refuses a face that would make an edge or vertex non-manifold, and says so on its
// global error stream: such faces are kept as they are, and the stream is muted for the work
// under one lock, since it is process-wide and models import in parallel. Only models that
// ask for this work take the lock.
#include "compiler/import/mesh_topology.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <algorithm>
#include <bit>
#include <cmath>
#include <mutex>
#include <numeric>

#include "compiler/import/key_index.h"

namespace diorama {
namespace {

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;
constexpr std::uint32_t kNone = 0xFFFFFFFFu;

std::mutex& openmesh_mutex() {
  static std::mutex m;
  return m;
}

// Mutes OpenMesh's omerr for one piece of work, under openmesh_mutex().
class OpenMeshSection {
 public:
  OpenMeshSection() : lock_(openmesh_mutex()), was_(::omerr().is_enabled()) { ::omerr().disable(); }
  ~OpenMeshSection() {
    if (was_) ::omerr().enable();
  }
  OpenMeshSection(const OpenMeshSection&) = delete;
  OpenMeshSection& operator=(const OpenMeshSection&) = delete;

 private:
  std::lock_guard<std::mutex> lock_;
  bool was_;
};

glm::vec3 position(const MeshData& mesh, std::uint32_t v) {
  const auto& p = mesh.vertices[v].position;
  return {p[0], p[1], p[2]};
}

KeyIndex<3>::Key position_key(const glm::vec3& p) {
  // +0.0f: -0 and +0 are one position.
  return {std::bit_cast<std::uint32_t>(p.x + 0.0f), std::bit_cast<std::uint32_t>(p.y + 0.0f),
          std::bit_cast<std::uint32_t>(p.z + 0.0f)};
}

// The mesh rebuilt from `source` (for each new vertex, the old one it copies) and new indices.
// Streams that belong to a vertex follow it; tangents do not survive a change of normals and
// are dropped (the bake stage generates them where a material needs them).
void rebuild(MeshData& mesh, const std::vector<std::uint32_t>& source, std::vector<std::uint32_t> indices) {
  std::vector<pack::Vertex> vertices(source.size());
  for (std::size_t i = 0; i < source.size(); ++i) vertices[i] = mesh.vertices[source[i]];
  auto follow = [&](auto& stream) {
    if (stream.empty()) return;
    std::remove_reference_t<decltype(stream)> out(source.size());
    for (std::size_t i = 0; i < source.size(); ++i) out[i] = stream[source[i]];
    stream = std::move(out);
  };
  follow(mesh.colors);
  follow(mesh.uv1);
  mesh.tangents.clear();
  mesh.vertices = std::move(vertices);
  mesh.indices = std::move(indices);
}

// Keeps the triangles whose corners, mapped through `to`, are three distinct vertices, and
// numbers the vertices they use in order of first use.
void compact(MeshData& mesh, const std::vector<std::uint32_t>& to, const std::vector<bool>* keep_triangle) {
  std::vector<std::uint32_t> number(mesh.vertices.size(), kNone), source, indices;
  indices.reserve(mesh.indices.size());
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    if (keep_triangle && !(*keep_triangle)[t / 3]) continue;
    const std::uint32_t a = to[mesh.indices[t]], b = to[mesh.indices[t + 1]], c = to[mesh.indices[t + 2]];
    if (a == b || b == c || a == c) continue;
    for (const std::uint32_t v : {a, b, c}) {
      if (number[v] == kNone) {
        number[v] = static_cast<std::uint32_t>(source.size());
        source.push_back(v);
      }
      indices.push_back(number[v]);
    }
  }
  rebuild(mesh, source, std::move(indices));
}

// Union-find over corners, with path halving.
std::uint32_t root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

void crease_normals(MeshData& mesh, float crease_degrees) {
  const std::size_t triangles = mesh.indices.size() / 3;
  // One topology vertex per position, so uv seams and earlier splits do not crease.
  KeyIndex<3> positions;
  std::vector<std::uint32_t> at(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    at[v] = positions.insert(position_key(position(mesh, static_cast<std::uint32_t>(v)))).first;
  std::vector<glm::vec3> area(triangles), unit(triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    const glm::vec3 p0 = position(mesh, mesh.indices[3 * t]);
    area[t] = glm::cross(position(mesh, mesh.indices[3 * t + 1]) - p0, position(mesh, mesh.indices[3 * t + 2]) - p0);
    const float len = glm::length(area[t]);
    unit[t] = std::isfinite(len) && len > 1e-30f ? area[t] / len : glm::vec3(0.0f);
    if (!(std::isfinite(len) && len > 1e-30f)) area[t] = glm::vec3(0.0f);
  }
  std::vector<std::uint32_t> parent(3 * triangles);
  std::iota(parent.begin(), parent.end(), 0u);
  // Coplanar faces must stay smooth at 0 degrees despite rounding in their normals.
  const float min_dot = std::cos(glm::radians(std::clamp(crease_degrees, 0.0f, 180.0f))) - 1e-6f;
  {
    const OpenMeshSection section;
    TriMesh om;
    om.reserve(positions.size(), 3 * triangles / 2 + 16, triangles);
    for (std::size_t v = 0; v < positions.size(); ++v) om.add_vertex(TriMesh::Point(0, 0, 0));
    std::vector<std::uint32_t> triangle_of(triangles, kNone);  // by OpenMesh face
    for (std::size_t t = 0; t < triangles; ++t) {
      const std::uint32_t a = at[mesh.indices[3 * t]], b = at[mesh.indices[3 * t + 1]], c = at[mesh.indices[3 * t + 2]];
      if (a == b || b == c || a == c) continue;
      const auto f = om.add_face(OpenMesh::VertexHandle(static_cast<int>(a)), OpenMesh::VertexHandle(static_cast<int>(b)),
                                 OpenMesh::VertexHandle(static_cast<int>(c)));
      if (f.is_valid()) triangle_of[static_cast<std::size_t>(f.idx())] = static_cast<std::uint32_t>(t);
    }
    auto corner = [&](std::uint32_t t, int v) {
      for (std::uint32_t k = 0; k < 3; ++k)
        if (at[mesh.indices[3 * t + k]] == static_cast<std::uint32_t>(v)) return 3 * t + k;
      return kNone;
    };
    for (const auto e : om.edges()) {
      if (om.is_boundary(e)) continue;
      const auto h0 = om.halfedge_handle(e, 0), h1 = om.halfedge_handle(e, 1);
      const std::uint32_t t0 = triangle_of[static_cast<std::size_t>(om.face_handle(h0).idx())];
      const std::uint32_t t1 = triangle_of[static_cast<std::size_t>(om.face_handle(h1).idx())];
      // A face without area has no direction to crease against.
      const bool flat = unit[t0] == glm::vec3(0.0f) || unit[t1] == glm::vec3(0.0f);
      if (!flat && glm::dot(unit[t0], unit[t1]) < min_dot) continue;
      for (const auto v : {om.from_vertex_handle(h0), om.to_vertex_handle(h0)}) {
        const std::uint32_t c0 = corner(t0, v.idx()), c1 = corner(t1, v.idx());
        if (c0 != kNone && c1 != kNone) parent[root(parent, c0)] = root(parent, c1);
      }
    }
  }
  std::vector<glm::vec3> sum(3 * triangles, glm::vec3(0.0f));
  for (std::uint32_t c = 0; c < 3 * triangles; ++c) sum[root(parent, c)] += area[c / 3];
  // New vertices: the old vertex with its corner's normal, shared where both agree.
  KeyIndex<4> made;
  std::vector<std::uint32_t> source, indices;
  std::vector<glm::vec3> normal;
  indices.reserve(3 * triangles);
  for (std::uint32_t c = 0; c < 3 * triangles; ++c) {
    const glm::vec3 s = sum[root(parent, c)];
    const float len = glm::length(s);
    glm::vec3 n = std::isfinite(len) && len > 1e-30f ? s / len : unit[c / 3];
    if (n == glm::vec3(0.0f)) n = glm::vec3(0, 1, 0);
    const std::uint32_t v = mesh.indices[c];
    const auto [number, added] = made.insert({v, std::bit_cast<std::uint32_t>(n.x), std::bit_cast<std::uint32_t>(n.y),
                                              std::bit_cast<std::uint32_t>(n.z)});
    if (added) {
      source.push_back(v);
      normal.push_back(n);
    }
    indices.push_back(number);
  }
  rebuild(mesh, source, std::move(indices));
  for (std::size_t i = 0; i < normal.size(); ++i) mesh.vertices[i].normal = {normal[i].x, normal[i].y, normal[i].z};
}

void weld_vertices(MeshData& mesh, float tolerance) {
  const std::size_t n = mesh.vertices.size();
  std::vector<std::uint32_t> to(n);
  if (!(tolerance > 0.0f)) {
    KeyIndex<5> same;
    std::vector<std::uint32_t> first;
    for (std::size_t v = 0; v < n; ++v) {
      const auto p = position_key(position(mesh, static_cast<std::uint32_t>(v)));
      const auto& uv = mesh.vertices[v].uv;
      const auto [number, added] =
          same.insert({p[0], p[1], p[2], std::bit_cast<std::uint32_t>(uv[0] + 0.0f), std::bit_cast<std::uint32_t>(uv[1] + 0.0f)});
      if (added) first.push_back(static_cast<std::uint32_t>(v));
      to[v] = first[number];
    }
  } else {
    // A grid of cells the tolerance wide: a vertex's match, if any, is in its own cell or one
    // of the 26 around it. Each cell lists the vertices that stayed (a chain through `next`).
    KeyIndex<3> cells;
    std::vector<std::uint32_t> head, next(n, kNone);
    const double inv = 1.0 / double(tolerance);
    auto cell_of = [&](const glm::vec3& p, int k) {
      return static_cast<std::int32_t>(std::clamp(std::floor(double(p[k]) * inv), -1e9, 1e9));
    };
    for (std::size_t v = 0; v < n; ++v) {
      const glm::vec3 p = position(mesh, static_cast<std::uint32_t>(v));
      const auto& uv = mesh.vertices[v].uv;
      const std::int32_t c[3] = {cell_of(p, 0), cell_of(p, 1), cell_of(p, 2)};
      std::uint32_t match = kNone;
      for (int dz = -1; dz <= 1 && match == kNone; ++dz)
        for (int dy = -1; dy <= 1 && match == kNone; ++dy)
          for (int dx = -1; dx <= 1 && match == kNone; ++dx) {
            const std::uint32_t cell = cells.find({std::bit_cast<std::uint32_t>(c[0] + dx), std::bit_cast<std::uint32_t>(c[1] + dy),
                                                   std::bit_cast<std::uint32_t>(c[2] + dz)});
            if (cell == KeyIndex<3>::kMissing) continue;
            for (std::uint32_t w = head[cell]; w != kNone && match == kNone; w = next[w]) {
              const auto& wuv = mesh.vertices[w].uv;
              if (glm::distance(position(mesh, w), p) <= tolerance && std::fabs(wuv[0] - uv[0]) <= tolerance &&
                  std::fabs(wuv[1] - uv[1]) <= tolerance)
                match = w;
            }
          }
      if (match != kNone) {
        to[v] = match;
        continue;
      }
      to[v] = static_cast<std::uint32_t>(v);
      const auto [cell, added] =
          cells.insert({std::bit_cast<std::uint32_t>(c[0]), std::bit_cast<std::uint32_t>(c[1]), std::bit_cast<std::uint32_t>(c[2])});
      if (added) head.push_back(kNone);
      next[v] = head[cell];
      head[cell] = static_cast<std::uint32_t>(v);
    }
  }
  compact(mesh, to, nullptr);
}

void simplify_mesh(MeshData& mesh, std::uint32_t target) {
  const std::size_t triangles = mesh.indices.size() / 3;
  if (triangles <= target) return;
  std::vector<bool> keep(triangles, false);
  {
    const OpenMeshSection section;
    TriMesh om;
    om.reserve(mesh.vertices.size(), 3 * triangles / 2 + 16, triangles);
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      const glm::vec3 p = position(mesh, static_cast<std::uint32_t>(v));
      om.add_vertex(TriMesh::Point(p.x, p.y, p.z));
    }
    om.request_vertex_status();
    om.request_edge_status();
    om.request_face_status();
    om.request_face_normals();
    std::vector<int> face_of(triangles, -1);
    std::vector<std::uint32_t> rejected;  // triangles OpenMesh could not add: kept as they are
    for (std::size_t t = 0; t < triangles; ++t) {
      const std::uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
      if (a == b || b == c || a == c) continue;  // no area: dropped
      const auto f = om.add_face(OpenMesh::VertexHandle(static_cast<int>(a)), OpenMesh::VertexHandle(static_cast<int>(b)),
                                 OpenMesh::VertexHandle(static_cast<int>(c)));
      if (f.is_valid())
        face_of[t] = f.idx();
      else
        rejected.push_back(static_cast<std::uint32_t>(t));
    }
    // Borders and uv seams (where the file split a vertex, the mesh has a border) keep their
    // vertices, so the simplified mesh does not open cracks; so do the corners of the faces
    // kept as they are, which would otherwise lose a vertex under them.
    for (const auto v : om.vertices())
      if (om.is_boundary(v)) om.status(v).set_locked(true);
    for (const std::uint32_t t : rejected)
      for (std::uint32_t k = 0; k < 3; ++k)
        om.status(OpenMesh::VertexHandle(static_cast<int>(mesh.indices[3 * t + k]))).set_locked(true);
    om.update_face_normals();
    OpenMesh::Decimater::DecimaterT<TriMesh> decimater(om);
    OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
    // Refuses collapses that would turn a face over or on its side (a fold in the surface).
    OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle no_flips;
    decimater.add(quadric);
    decimater.add(no_flips);
    // The quadric ranks collapses only; without a bound on the error it never refuses one.
    decimater.module(quadric).unset_max_err();
    // At 90 degrees (OpenMesh's default) a face may still turn on its side along a border.
    decimater.module(no_flips).set_max_normal_deviation(60.0);
    if (decimater.initialize()) {
      const std::size_t removable = triangles - rejected.size();
      const std::size_t keep_faces = target > rejected.size() ? target - rejected.size() : 0;
      if (keep_faces < removable) decimater.decimate_to_faces(0, keep_faces);
    }
    // A collapse moves one vertex onto the other (both already in the mesh) and renames it in
    // the faces around it: each remaining face's corners are vertices of the input.
    std::vector<std::uint32_t> indices;
    for (std::size_t t = 0; t < triangles; ++t) {
      if (face_of[t] < 0) continue;
      const OpenMesh::FaceHandle f(face_of[t]);
      if (om.status(f).deleted()) continue;
      std::uint32_t k = 0;
      for (const auto v : om.fv_range(f)) mesh.indices[3 * t + k++] = static_cast<std::uint32_t>(v.idx());
      // Collapses next to a locked border can leave a face of three border vertices on one
      // line: it covers nothing, and the border it lies on is still whole without it.
      const glm::vec3 p0 = position(mesh, mesh.indices[3 * t]);
      keep[t] = glm::cross(position(mesh, mesh.indices[3 * t + 1]) - p0, position(mesh, mesh.indices[3 * t + 2]) - p0) !=
                glm::vec3(0.0f);
    }
    for (const std::uint32_t t : rejected) keep[t] = true;
  }
  std::vector<std::uint32_t> to(mesh.vertices.size());
  std::iota(to.begin(), to.end(), 0u);
  compact(mesh, to, &keep);
}

bool apply_topology(ImportedModel& model, const ImportOptions& options, const std::string& what, const SourceLoc& at,
                    Diagnostics& diags) {
  const bool simplify = options.simplify_triangles || options.simplify_ratio;
  if (!options.crease_angle_degrees && !options.weld_tolerance && !simplify) return true;
  auto fail = [&](Code code, const std::string& message) {
    diags.error(code, at, what + ": " + message);
    return false;
  };
  // The schema refuses these already; the API may be called without it.
  if (options.simplify_triangles && options.simplify_ratio)
    return fail(Code::InvalidValue, "import.simplify takes either triangles or ratio, not both");
  if (options.simplify_ratio && !(*options.simplify_ratio > 0.0f && *options.simplify_ratio <= 1.0f))
    return fail(Code::InvalidValue, "import.simplify.ratio must be greater than 0 and at most 1, found " +
                                        std::to_string(*options.simplify_ratio));
  if (options.simplify_triangles && *options.simplify_triangles == 0)
    return fail(Code::InvalidValue, "import.simplify.triangles must be at least 1");
  if (options.crease_angle_degrees && !(*options.crease_angle_degrees >= 0.0f && *options.crease_angle_degrees <= 180.0f))
    return fail(Code::InvalidValue, "import.normals.crease_angle must be between 0 and 180 degrees, found " +
                                        std::to_string(*options.crease_angle_degrees));
  if (options.weld_tolerance && !(*options.weld_tolerance >= 0.0f && std::isfinite(*options.weld_tolerance)))
    return fail(Code::InvalidValue, "import.weld.tolerance must be 0 or more");
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < model.meshes.size(); ++i) {
    const MeshData& m = model.meshes[i];
    const char* kind = !m.joints.empty()   ? "is skinned"
                       : !m.morphs.empty() ? "has morph targets"
                       : !m.frames.empty() ? "is vertex-animated"
                                           : nullptr;
    if (kind)
      return fail(Code::ModelUnsupported, "mesh " + std::to_string(i) + " " + kind +
                                              ": the import options normals, weld and simplify change its vertices, "
                                              "which its animation would not follow");
    total += m.indices.size() / 3;
  }
  // The model's target, shared out between its meshes in proportion to their triangles.
  double keep = 1.0;
  if (options.simplify_triangles) {
    if (*options.simplify_triangles > total)
      return fail(Code::InvalidValue, "import.simplify.triangles is " + std::to_string(*options.simplify_triangles) +
                                          ", more than the model's " + std::to_string(total) + " triangles");
    keep = double(*options.simplify_triangles) / double(total);
  } else if (options.simplify_ratio) {
    keep = double(*options.simplify_ratio);
    if (std::llround(keep * double(total)) < 1)
      return fail(Code::InvalidValue, "import.simplify.ratio " + std::to_string(keep) + " of the model's " +
                                          std::to_string(total) + " triangles leaves none");
  }
  std::uint64_t reached = 0, wanted = 0;
  for (MeshData& mesh : model.meshes) {
    if (options.weld_tolerance) {
      weld_vertices(mesh, *options.weld_tolerance);
      if (!options.crease_angle_degrees) compute_normals(mesh);
    }
    if (simplify) {
      const std::uint64_t tris = mesh.indices.size() / 3;
      const auto target = static_cast<std::uint32_t>(std::max<std::int64_t>(1, std::llround(keep * double(tris))));
      simplify_mesh(mesh, target);
      wanted += target;
      reached += mesh.indices.size() / 3;
    }
    if (options.crease_angle_degrees) crease_normals(mesh, *options.crease_angle_degrees);
  }
  if (simplify && reached > wanted + wanted / 20)
    diags.warning(Code::ModelIgnored, at,
                  what + ": simplify reached " + std::to_string(reached) + " triangles, not " + std::to_string(wanted) +
                      ": the rest would break the mesh's borders, seams or topology");
  return true;
}

}  // namespace diorama
