// MikkTSpace-style tangent generation (see tangents.h for the contract). Arithmetic is in
// double so that the frames of a finely tessellated mesh, whose edges are short, keep their
// precision; only the results are rounded to float.
#include "compiler/import/tangents.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <tuple>

#include <glm/glm.hpp>

namespace diorama {
namespace {

using dvec3 = glm::dvec3;

bool finite(const dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

dvec3 to_d(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

// The vertex normal as a unit vector, or zero when it has no direction.
dvec3 unit_normal(const pack::Vertex& v) {
  const dvec3 n = to_d(v.normal);
  const double len = glm::length(n);
  if (!finite(n) || !std::isfinite(len) || len < 1e-12) return dvec3(0.0);
  return n / len;
}

// `v` with its component along unit `n` removed, normalised; zero when nothing is left of it
// (relative to its own length, so a tiny but well-defined direction survives).
dvec3 in_plane(const dvec3& v, const dvec3& n) {
  const dvec3 p = v - n * glm::dot(n, v);
  const double len = glm::length(p);
  const double scale = glm::length(v);
  if (!std::isfinite(len) || !(len > 1e-9 * scale) || len == 0.0) return dvec3(0.0);
  return p / len;
}

// A tangent for a vertex no triangle gave one: Gram-Schmidt of the axis least aligned with
// the normal, so it is well away from parallel and the choice depends on the normal alone.
std::array<float, 4> fallback_tangent(const dvec3& n) {
  if (n == dvec3(0.0)) return {1.0f, 0.0f, 0.0f, 1.0f};
  const dvec3 a = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z) ? dvec3(1, 0, 0)
                  : std::abs(n.y) <= std::abs(n.z)                                ? dvec3(0, 1, 0)
                                                                                  : dvec3(0, 0, 1);
  const dvec3 t = glm::normalize(a - n * glm::dot(n, a));
  return {static_cast<float>(t.x), static_cast<float>(t.y), static_cast<float>(t.z), 1.0f};
}

// For each vertex, the lowest index of the vertices equal to it in position, normal and uv
// bit for bit: MikkTSpace welds such vertices before accumulating, so a mesh that splits a
// vertex without need (as some exporters do) still gets one smooth frame there.
std::vector<std::uint32_t> weld_groups(const std::vector<pack::Vertex>& vs) {
  using Key = std::array<std::uint32_t, 8>;
  auto key = [&](std::uint32_t i) {
    const pack::Vertex& v = vs[i];
    return Key{std::bit_cast<std::uint32_t>(v.position[0]), std::bit_cast<std::uint32_t>(v.position[1]),
               std::bit_cast<std::uint32_t>(v.position[2]), std::bit_cast<std::uint32_t>(v.normal[0]),
               std::bit_cast<std::uint32_t>(v.normal[1]),   std::bit_cast<std::uint32_t>(v.normal[2]),
               std::bit_cast<std::uint32_t>(v.uv[0]),       std::bit_cast<std::uint32_t>(v.uv[1])};
  };
  std::vector<std::uint32_t> order(vs.size());
  std::iota(order.begin(), order.end(), 0u);
  // Ties broken by index, so each group's first element is its lowest index.
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return std::tuple(key(a), a) < std::tuple(key(b), b);
  });
  std::vector<std::uint32_t> group(vs.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const bool same = k > 0 && key(order[k]) == key(order[k - 1]);
    group[order[k]] = same ? group[order[k - 1]] : order[k];
  }
  return group;
}

}  // namespace

Result<Ok, TangentError> generate_tangents(MeshData& mesh) {
  if (!mesh.has_uvs) {
    return TangentError{Code::MissingUvs,
                        "tangents need texture coordinates and the mesh has none"};
  }
  const std::vector<pack::Vertex>& vs = mesh.vertices;
  const std::size_t n = vs.size();
  const std::vector<std::uint32_t> group = weld_groups(vs);
  std::vector<dvec3> acc_t(n, dvec3(0.0)), acc_b(n, dvec3(0.0));

  const std::size_t triangles = mesh.indices.size() / 3;
  for (std::size_t f = 0; f < triangles; ++f) {
    const std::uint32_t idx[3] = {mesh.indices[3 * f], mesh.indices[3 * f + 1], mesh.indices[3 * f + 2]};
    if (idx[0] >= n || idx[1] >= n || idx[2] >= n) continue;
    dvec3 p[3];
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = to_d(vs[idx[k]].position);
      u[k] = vs[idx[k]].uv[0];
      v[k] = -static_cast<double>(vs[idx[k]].uv[1]);  // v' = 1 - v, differences only
    }
    const dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double du1 = u[1] - u[0], dv1 = v[1] - v[0], du2 = u[2] - u[0], dv2 = v[2] - v[0];
    const double det = du1 * dv2 - du2 * dv1;
    // Zero signed uv area, exactly or up to the rounding of the two products: no derivative.
    if (!std::isfinite(det) || !(std::abs(det) > 1e-12 * (std::abs(du1 * dv2) + std::abs(du2 * dv1))))
      continue;
    // dP/du and dP/dv' up to the common positive factor 1/|det|: only directions are used.
    const double s = det > 0.0 ? 1.0 : -1.0;
    const dvec3 face_t = s * (e1 * dv2 - e2 * dv1);
    const dvec3 face_b = s * (e2 * du1 - e1 * du2);
    if (!finite(face_t) || !finite(face_b)) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = idx[k];
      const dvec3 nrm = unit_normal(vs[i]);
      if (nrm == dvec3(0.0)) continue;
      const dvec3 t = in_plane(face_t, nrm);
      const dvec3 b = in_plane(face_b, nrm);
      const dvec3 a = in_plane(p[(k + 1) % 3] - p[k], nrm);
      const dvec3 c = in_plane(p[(k + 2) % 3] - p[k], nrm);
      if (t == dvec3(0.0) || a == dvec3(0.0) || c == dvec3(0.0)) continue;
      const double angle = std::acos(std::clamp(glm::dot(a, c), -1.0, 1.0));
      acc_t[group[i]] += t * angle;
      acc_b[group[i]] += b * angle;
    }
  }

  std::vector<std::array<float, 4>> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const dvec3 nrm = unit_normal(vs[i]);
    const dvec3 t = nrm == dvec3(0.0) ? dvec3(0.0) : in_plane(acc_t[group[i]], nrm);
    if (t == dvec3(0.0) || !finite(t)) {
      out[i] = fallback_tangent(nrm);
      continue;
    }
    const float w = glm::dot(glm::cross(nrm, t), acc_b[group[i]]) < 0.0 ? -1.0f : 1.0f;
    out[i] = {static_cast<float>(t.x), static_cast<float>(t.y), static_cast<float>(t.z), w};
  }
  mesh.tangents = std::move(out);
  return Ok{};
}

}  // namespace diorama
