// Mesh helpers shared by the importers: normals, finiteness, bounds and polygon triangulation.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

#include "compiler/import/import.h"
#include "compiler/import/key_index.h"

namespace diorama {
namespace {

glm::vec3 vec(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Twice the signed area of the 2-D triangle (a, b, c): positive when counter-clockwise.
double cross2(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

void fan(std::size_t n, std::size_t first, std::vector<std::uint32_t>& out) {
  for (std::size_t i = 1; i + 1 < n; ++i) {
    out.insert(out.end(), {static_cast<std::uint32_t>(first), static_cast<std::uint32_t>(first + i),
                           static_cast<std::uint32_t>(first + i + 1)});
  }
}

}  // namespace

void compute_normals(MeshData& mesh) {
  const std::size_t n = mesh.vertices.size();
  // Vertices at one position share one normal: importers split vertices for their uvs (and
  // for non-manifold faces), and a smooth normal must not crease along those splits.
  KeyIndex<3> groups;
  std::vector<std::uint32_t> group(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = mesh.vertices[i].position;
    // +0.0f turns -0 into +0, so the two zeros are one position.
    group[i] = groups
                   .insert({std::bit_cast<std::uint32_t>(p[0] + 0.0f), std::bit_cast<std::uint32_t>(p[1] + 0.0f),
                            std::bit_cast<std::uint32_t>(p[2] + 0.0f)})
                   .first;
  }
  std::vector<glm::vec3> sum(groups.size(), glm::vec3(0.0f));
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
    if (i0 >= n || i1 >= n || i2 >= n) continue;
    const glm::vec3 p0 = vec(mesh.vertices[i0].position);
    // The unnormalised cross product is twice the triangle's area: summing it weights each
    // face by its area, so slivers from tessellation barely tilt the result.
    const glm::vec3 c = glm::cross(vec(mesh.vertices[i1].position) - p0, vec(mesh.vertices[i2].position) - p0);
    if (!finite(c)) continue;
    sum[group[i0]] += c;
    sum[group[i1]] += c;
    sum[group[i2]] += c;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const float len = glm::length(sum[group[i]]);
    // Vertices on no triangle, or only on degenerate ones, get a fixed normal rather than
    // NaN: the pack requires unit normals.
    const glm::vec3 nrm = (std::isfinite(len) && len > 1e-30f) ? sum[group[i]] / len : glm::vec3(0, 1, 0);
    mesh.vertices[i].normal = {nrm.x, nrm.y, nrm.z};
  }
}

bool all_finite(const MeshData& mesh) {
  for (const pack::Vertex& v : mesh.vertices) {
    for (float f : v.position)
      if (!std::isfinite(f)) return false;
    for (float f : v.normal)
      if (!std::isfinite(f)) return false;
    for (float f : v.uv)
      if (!std::isfinite(f)) return false;
  }
  return true;
}

void mesh_bounds(const MeshData& mesh, glm::vec3& min, glm::vec3& max) {
  if (mesh.vertices.empty()) {
    min = max = glm::vec3(0.0f);
    return;
  }
  min = max = vec(mesh.vertices.front().position);
  for (const pack::Vertex& v : mesh.vertices) {
    min = glm::min(min, vec(v.position));
    max = glm::max(max, vec(v.position));
  }
}

void triangulate_polygon(std::span<const glm::vec3> corners, std::vector<std::uint32_t>& out) {
  const std::size_t n = corners.size();
  if (n < 3) return;
  if (n == 3) {
    out.insert(out.end(), {0u, 1u, 2u});
    return;
  }
  // Project onto the plane of the polygon's Newell normal (robust for non-planar and
  // concave polygons), dropping its largest axis.
  glm::dvec3 normal(0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 a(corners[i]), b(corners[(i + 1) % n]);
    normal += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  const glm::dvec3 m = glm::abs(normal);
  const int drop = (m.x >= m.y && m.x >= m.z) ? 0 : (m.y >= m.z ? 1 : 2);
  const int u = (drop + 1) % 3, v = (drop + 2) % 3;
  // Keep the projection counter-clockwise when the polygon is counter-clockwise around its
  // normal, so "convex corner" means a positive cross product below.
  const double flip = normal[drop] < 0 ? -1.0 : 1.0;
  std::vector<glm::dvec2> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = {double(corners[i][u]), flip * double(corners[i][v])};
  if (!(std::isfinite(normal.x) && std::isfinite(normal.y) && std::isfinite(normal.z)) || m[drop] == 0.0) {
    fan(n, 0, out);  // degenerate (zero area): nothing to get right
    return;
  }

  bool convex = true;
  for (std::size_t i = 0; i < n && convex; ++i) convex = cross2(p[(i + n - 1) % n], p[i], p[(i + 1) % n]) >= 0.0;
  if (convex) {
    fan(n, 0, out);
    return;
  }

  // Ear clipping: cut off a convex corner whose triangle holds no other remaining corner,
  // which keeps every triangle inside a simple polygon and its winding. Work is bounded so a
  // huge or self-intersecting polygon falls back to a fan of what is left instead of
  // stalling the compile.
  std::vector<std::uint32_t> ring(n);
  for (std::size_t i = 0; i < n; ++i) ring[i] = static_cast<std::uint32_t>(i);
  std::uint64_t budget = 50'000'000;
  std::size_t cursor = 0, misses = 0;
  while (ring.size() > 3) {
    const std::size_t k = ring.size();
    const std::size_t ia = (cursor + k - 1) % k, ib = cursor % k, ic = (cursor + 1) % k;
    const glm::dvec2 &a = p[ring[ia]], &b = p[ring[ib]], &c = p[ring[ic]];
    bool ear = cross2(a, b, c) > 0.0;
    for (std::size_t j = 0; ear && j < k; ++j) {
      if (j == ia || j == ib || j == ic) continue;
      const glm::dvec2& q = p[ring[j]];
      if (q == a || q == b || q == c) continue;  // a corner repeated at the same place
      ear = !(cross2(a, b, q) >= 0.0 && cross2(b, c, q) >= 0.0 && cross2(c, a, q) >= 0.0);
    }
    budget -= std::min<std::uint64_t>(budget, k);
    if (ear) {
      out.insert(out.end(), {ring[ia], ring[ib], ring[ic]});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(ib));
      cursor = ib == 0 ? 0 : ib - 1;
      misses = 0;
    } else {
      cursor = (cursor + 1) % k;
      ++misses;
    }
    if (misses > k || budget == 0) break;  // no ear left (self-intersecting) or out of time
  }
  if (ring.size() >= 3) {
    for (std::size_t i = 1; i + 1 < ring.size(); ++i) out.insert(out.end(), {ring[0], ring[i], ring[i + 1]});
  }
}

}  // namespace diorama
