// Procedural primitives and the mesh helpers: counts, unit normals, bounds, winding that
// agrees with the normals, closed surfaces, determinism; smooth normals and triangulation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

#include "compiler/import/import.h"

namespace diorama {
namespace {

glm::vec3 v3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

PrimitiveDesc desc(PrimitiveDesc::Kind kind) {
  PrimitiveDesc d;
  d.kind = kind;
  return d;
}

struct Case {
  const char* name;
  PrimitiveDesc desc;
  std::size_t vertices, triangles;
  glm::vec3 lo, hi;
  bool closed;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  PrimitiveDesc cube = desc(PrimitiveDesc::Kind::Cube);
  cube.size = 2.0f;
  out.push_back({"cube", cube, 24, 12, glm::vec3(-1), glm::vec3(1), true});
  PrimitiveDesc plane = desc(PrimitiveDesc::Kind::Plane);
  plane.size = 3.0f;
  out.push_back({"plane", plane, 4, 2, {-1.5f, 0, -1.5f}, {1.5f, 0, 1.5f}, false});
  PrimitiveDesc sphere = desc(PrimitiveDesc::Kind::Sphere);
  sphere.radius = 2.0f;
  sphere.segments = 12;
  sphere.rings = 6;
  // (segments + 1) * (rings + 1) vertices; pole rows make one triangle per segment.
  out.push_back({"sphere", sphere, 13 * 7, 2 * 12 * 5, glm::vec3(-2), glm::vec3(2), true});
  PrimitiveDesc cyl = desc(PrimitiveDesc::Kind::Cylinder);
  cyl.radius = 1.0f;
  cyl.height = 4.0f;
  cyl.segments = 8;
  out.push_back({"cylinder", cyl, 4 * 8 + 4, 4 * 8, {-1, -2, -1}, {1, 2, 1}, true});
  PrimitiveDesc torus = desc(PrimitiveDesc::Kind::Torus);
  torus.major_radius = 2.0f;
  torus.minor_radius = 0.5f;
  torus.segments = 16;
  torus.rings = 8;
  out.push_back({"torus", torus, 17 * 9, 2 * 16 * 8, {-2.5f, -0.5f, -2.5f}, {2.5f, 0.5f, 2.5f}, true});
  return out;
}

// gtest would print a Case as its bytes, the name's pointer included, so the names ctest records
// would change from run to run.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Primitive : public ::testing::TestWithParam<Case> {};

TEST_P(Primitive, HasTheExpectedCountsAndBounds) {
  const Case& c = GetParam();
  const MeshData m = make_primitive(c.desc);
  EXPECT_EQ(m.vertices.size(), c.vertices);
  EXPECT_EQ(m.indices.size(), 3 * c.triangles);
  for (std::uint32_t i : m.indices) ASSERT_LT(i, m.vertices.size());
  glm::vec3 lo, hi;
  mesh_bounds(m, lo, hi);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(lo[k], c.lo[k], 1e-5f) << k;
    EXPECT_NEAR(hi[k], c.hi[k], 1e-5f) << k;
  }
}

TEST_P(Primitive, NormalsAreUnitAndUvsInRange) {
  const MeshData m = make_primitive(GetParam().desc);
  EXPECT_TRUE(all_finite(m));
  for (const pack::Vertex& v : m.vertices) {
    EXPECT_NEAR(glm::length(v3(v.normal)), 1.0f, 1e-5f);
    for (float t : v.uv) {
      EXPECT_GE(t, 0.0f);
      EXPECT_LE(t, 1.0f);
    }
  }
}

// Counter-clockwise seen from the front: each triangle's geometric normal agrees with its
// vertices' normals, and points away from the shape's interior.
TEST_P(Primitive, FrontFacesAreCounterClockwise) {
  const Case& c = GetParam();
  const MeshData m = make_primitive(c.desc);
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const pack::Vertex *a = &m.vertices[m.indices[t]], *b = &m.vertices[m.indices[t + 1]],
                       *d = &m.vertices[m.indices[t + 2]];
    const glm::vec3 g = glm::cross(v3(b->position) - v3(a->position), v3(d->position) - v3(a->position));
    ASSERT_GT(glm::length(g), 0.0f) << "triangle " << t / 3 << " is degenerate";
    const glm::vec3 gn = glm::normalize(g);
    for (const pack::Vertex* v : {a, b, d}) EXPECT_GT(glm::dot(gn, v3(v->normal)), 0.3f) << "triangle " << t / 3;
    const glm::vec3 centre = (v3(a->position) + v3(b->position) + v3(d->position)) / 3.0f;
    glm::vec3 inside(0.0f);  // a point the surface wraps around near this triangle
    if (std::string(c.name) == "torus") inside = 2.0f * glm::normalize(glm::vec3(centre.x, 0, centre.z));
    if (std::string(c.name) == "plane") inside = centre - glm::vec3(0, 1, 0);
    EXPECT_GT(glm::dot(gn, centre - inside), 0.0f) << "triangle " << t / 3 << " faces inwards";
  }
}

// Closed shapes are watertight once seams are welded by position: every edge is used by two
// triangles, once in each direction, so the winding is consistent across the whole surface.
// The plane's only one-sided edges are its four sides.
TEST_P(Primitive, SurfacesAreConsistentlyWound) {
  const Case& c = GetParam();
  const MeshData m = make_primitive(c.desc);
  using P = std::tuple<float, float, float>;
  auto key = [&](std::uint32_t i) {
    const auto& p = m.vertices[i].position;
    return P(p[0] + 0.0f, p[1] + 0.0f, p[2] + 0.0f);
  };
  std::map<std::pair<P, P>, int> directed;
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    for (int e = 0; e < 3; ++e) ++directed[{key(m.indices[t + e]), key(m.indices[t + (e + 1) % 3])}];
  }
  std::size_t one_sided = 0;
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1) << "an edge used twice in one direction";
    const auto reverse = directed.find({edge.second, edge.first});
    one_sided += reverse == directed.end();
    if (reverse != directed.end()) {
      EXPECT_EQ(reverse->second, 1);
    }
  }
  EXPECT_EQ(one_sided, c.closed ? 0u : 4u);
}

TEST_P(Primitive, IsDeterministic) {
  const MeshData a = make_primitive(GetParam().desc), b = make_primitive(GetParam().desc);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_EQ(0, std::memcmp(a.vertices.data(), b.vertices.data(), a.vertices.size() * sizeof(pack::Vertex)));
  EXPECT_EQ(a.indices, b.indices);
}

INSTANTIATE_TEST_SUITE_P(Shapes, Primitive, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& param) { return std::string(param.param.name); });

TEST(Primitives, CubeFacesAreFlatWithAFullUvSquareEach) {
  const MeshData m = make_primitive(desc(PrimitiveDesc::Kind::Cube));
  for (std::size_t f = 0; f < 6; ++f) {
    const glm::vec3 n = v3(m.vertices[4 * f].normal);
    glm::vec2 lo(1), hi(0);
    for (std::size_t k = 4 * f; k < 4 * f + 4; ++k) {
      EXPECT_EQ(v3(m.vertices[k].normal), n);
      EXPECT_FLOAT_EQ(glm::dot(v3(m.vertices[k].position), n), 0.5f) << "on the face's plane";
      lo = glm::min(lo, glm::vec2(m.vertices[k].uv[0], m.vertices[k].uv[1]));
      hi = glm::max(hi, glm::vec2(m.vertices[k].uv[0], m.vertices[k].uv[1]));
    }
    EXPECT_EQ(lo, glm::vec2(0));
    EXPECT_EQ(hi, glm::vec2(1));
  }
}

TEST(Primitives, SphereSeamIsDuplicatedAndPolesPointAlongY) {
  PrimitiveDesc d = desc(PrimitiveDesc::Kind::Sphere);
  d.segments = 8;
  d.rings = 4;
  const MeshData m = make_primitive(d);
  std::size_t seams = 0;
  for (const pack::Vertex& a : m.vertices) {
    if (a.uv[0] != 0.0f) continue;
    for (const pack::Vertex& b : m.vertices)
      if (b.uv[0] == 1.0f && a.position == b.position) ++seams;
  }
  EXPECT_EQ(seams, 3u) << "each non-pole ring repeats its first vertex with u = 1";
  EXPECT_EQ(v3(m.vertices.front().normal), glm::vec3(0, 1, 0));
  EXPECT_EQ(v3(m.vertices.back().normal), glm::vec3(0, -1, 0));
  EXPECT_FLOAT_EQ(m.vertices.front().uv[1], 0.0f) << "the north pole is the top of the texture";
}

TEST(Primitives, PlaneFacesUpWithTheTextureUpright) {
  const MeshData m = make_primitive(desc(PrimitiveDesc::Kind::Plane));
  for (const pack::Vertex& v : m.vertices) {
    EXPECT_EQ(v3(v.normal), glm::vec3(0, 1, 0));
    // Seen from above with -z up the screen: u follows +x, v follows +z.
    EXPECT_FLOAT_EQ(v.uv[0], v.position[0] + 0.5f);
    EXPECT_FLOAT_EQ(v.uv[1], v.position[2] + 0.5f);
  }
}

TEST(Primitives, OutOfRangeTessellationIsClamped) {
  PrimitiveDesc d = desc(PrimitiveDesc::Kind::Sphere);
  d.segments = 1;
  d.rings = 0;
  const MeshData m = make_primitive(d);
  EXPECT_EQ(m.vertices.size(), 4u * 3u);  // 3 segments, 2 rings
}

// ---------------------------------------------------------------------------------------------
// Mesh helpers

pack::Vertex vertex(glm::vec3 p) { return pack::Vertex{{p.x, p.y, p.z}, {0, 0, 0}, {0, 0}}; }

TEST(MeshUtil, ComputedNormalsAreAreaWeighted) {
  // Vertex 0 is shared by a large triangle facing +z and a small one facing +x.
  MeshData m;
  m.vertices = {vertex({0, 0, 0}), vertex({10, 0, 0}), vertex({0, 10, 0}), vertex({0, 1, 0}), vertex({0, 0, 1})};
  m.indices = {0, 1, 2, 0, 3, 4};
  compute_normals(m);
  const glm::vec3 n0 = v3(m.vertices[0].normal);
  EXPECT_NEAR(glm::length(n0), 1.0f, 1e-6f);
  EXPECT_GT(n0.z, 0.99f) << "100x the area dominates";
  EXPECT_GT(n0.x, 0.0f) << "but the small face still counts";
  EXPECT_EQ(v3(m.vertices[1].normal), glm::vec3(0, 0, 1));
  EXPECT_EQ(v3(m.vertices[3].normal), glm::vec3(1, 0, 0));
}

TEST(MeshUtil, DegenerateAndUnusedVerticesGetUp) {
  MeshData m;
  m.vertices = {vertex({0, 0, 0}), vertex({1, 1, 1}), vertex({2, 2, 2}), vertex({5, 5, 5})};
  m.indices = {0, 1, 2};  // collinear; vertex 3 is on no triangle
  compute_normals(m);
  for (const pack::Vertex& v : m.vertices) EXPECT_EQ(v3(v.normal), glm::vec3(0, 1, 0));
}

TEST(MeshUtil, VerticesAtOnePositionShareTheirNormal) {
  // A uv seam: vertex 1 and 3 are one point, split for their uvs, on two tilted triangles.
  MeshData m;
  m.vertices = {vertex({0, 0, 0}), vertex({1, 0, 0}), vertex({1, 1, 1}), vertex({1, 0, 0}), vertex({1, 1, -1})};
  m.vertices[3].uv = {1, 1};
  m.indices = {0, 1, 2, 0, 4, 3};
  compute_normals(m);
  EXPECT_EQ(v3(m.vertices[1].normal), v3(m.vertices[3].normal));
}

TEST(MeshUtil, AllFiniteAndBounds) {
  MeshData m;
  glm::vec3 lo(7), hi(7);
  mesh_bounds(m, lo, hi);
  EXPECT_EQ(lo, glm::vec3(0));
  EXPECT_EQ(hi, glm::vec3(0));
  m.vertices = {vertex({1, -2, 3}), vertex({-1, 2, 0})};
  mesh_bounds(m, lo, hi);
  EXPECT_EQ(lo, glm::vec3(-1, -2, 0));
  EXPECT_EQ(hi, glm::vec3(1, 2, 3));
  EXPECT_TRUE(all_finite(m));
  m.vertices[1].uv[1] = std::nanf("");
  EXPECT_FALSE(all_finite(m));
  m.vertices[1].uv[1] = 0;
  m.vertices[0].normal[2] = INFINITY;
  EXPECT_FALSE(all_finite(m));
}

double area_of(std::span<const glm::vec3> p, const std::vector<std::uint32_t>& tris, glm::dvec3& oriented) {
  double sum = 0;
  oriented = glm::dvec3(0.0);
  for (std::size_t t = 0; t < tris.size(); t += 3) {
    const glm::dvec3 a(p[tris[t]]), b(p[tris[t + 1]]), c(p[tris[t + 2]]);
    sum += 0.5 * glm::length(glm::cross(b - a, c - a));
    oriented += 0.5 * glm::cross(b - a, c - a);
  }
  return sum;
}

TEST(MeshUtil, ConcavePolygonsAreEarClipped) {
  // An L in the xz plane, counter-clockwise seen from +y; its area is 3. The fan from corner 0
  // would cover the notch.
  const std::vector<glm::vec3> l = {{0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 1}, {1, 0, 1}, {1, 0, 0}};
  for (std::size_t rot = 0; rot < l.size(); ++rot) {
    std::vector<glm::vec3> p(l.begin() + static_cast<std::ptrdiff_t>(rot), l.end());
    p.insert(p.end(), l.begin(), l.begin() + static_cast<std::ptrdiff_t>(rot));
    std::vector<std::uint32_t> tris;
    triangulate_polygon(p, tris);
    ASSERT_EQ(tris.size(), 3u * 4u);
    glm::dvec3 oriented;
    EXPECT_NEAR(area_of(p, tris, oriented), 3.0, 1e-9) << "rotation " << rot;
    EXPECT_NEAR(oriented.y, 3.0, 1e-9) << "every triangle keeps the polygon's winding";
  }
}

TEST(MeshUtil, ConvexPolygonsAreFanned) {
  const std::vector<glm::vec3> quad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<std::uint32_t> tris;
  triangulate_polygon(quad, tris);
  EXPECT_EQ(tris, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  tris.clear();
  triangulate_polygon(std::span<const glm::vec3>(quad.data(), 2), tris);
  EXPECT_TRUE(tris.empty());
}

}  // namespace
}  // namespace diorama
