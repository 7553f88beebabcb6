// MikkTSpace-style tangent generation (compiler/import/tangents.h): the sign conventions on quads,
// the analytic frames of the primitives, angle weighting and welding, glTF files that carry
// their own tangents, and finite output for degenerate and non-finite meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>

#include "compiler/import/tangents.h"
#include "tests/gltf_test_util.h"

namespace diorama {
namespace {

glm::vec3 v3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }
glm::vec3 xyz(const std::array<float, 4>& a) { return {a[0], a[1], a[2]}; }

float angle_degrees(const glm::vec3& a, const glm::vec3& b) {
  const float c = glm::dot(glm::normalize(a), glm::normalize(b));
  return glm::degrees(std::acos(std::clamp(c, -1.0f, 1.0f)));
}

void add(MeshData& m, glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
  m.vertices.push_back(pack::Vertex{{p.x, p.y, p.z}, {n.x, n.y, n.z}, {uv.x, uv.y}});
}

// A unit quad in the xy plane facing +z, uv (0, 0) at the top-left as an image is seen, or
// mirrored left to right.
MeshData quad(bool mirrored) {
  MeshData m;
  m.has_uvs = true;
  const glm::vec3 n{0, 0, 1};
  auto u = [&](float x) { return mirrored ? 1.0f - x : x; };
  add(m, {0, 0, 0}, n, {u(0), 1});
  add(m, {1, 0, 0}, n, {u(1), 1});
  add(m, {1, 1, 0}, n, {u(1), 0});
  add(m, {0, 1, 0}, n, {u(0), 0});
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

void expect_valid_frames(const MeshData& m) {
  ASSERT_EQ(m.tangents.size(), m.vertices.size());
  for (std::size_t i = 0; i < m.tangents.size(); ++i) {
    const auto& t = m.tangents[i];
    for (float c : t) ASSERT_TRUE(std::isfinite(c)) << "vertex " << i;
    EXPECT_NEAR(glm::length(xyz(t)), 1.0f, 1e-5f) << "vertex " << i;
    EXPECT_TRUE(t[3] == 1.0f || t[3] == -1.0f) << "vertex " << i << " w " << t[3];
    const glm::vec3 n = v3(m.vertices[i].normal);
    if (std::isfinite(glm::length(n)) && glm::length(n) > 0.5f) {
      EXPECT_NEAR(glm::dot(xyz(t), glm::normalize(n)), 0.0f, 1e-5f) << "vertex " << i;
    }
  }
}

TEST(Tangents, UvMappedQuadPointsAlongPlusXWithPositiveHandedness) {
  MeshData m = quad(false);
  ASSERT_TRUE(generate_tangents(m).ok());
  expect_valid_frames(m);
  for (const auto& t : m.tangents) {
    EXPECT_NEAR(t[0], 1.0f, 1e-6f);
    EXPECT_NEAR(t[1], 0.0f, 1e-6f);
    EXPECT_NEAR(t[2], 0.0f, 1e-6f);
    EXPECT_EQ(t[3], 1.0f);
  }
}

TEST(Tangents, MirroredUvQuadHasNegativeHandedness) {
  MeshData m = quad(true);
  ASSERT_TRUE(generate_tangents(m).ok());
  expect_valid_frames(m);
  for (const auto& t : m.tangents) {
    EXPECT_NEAR(t[0], -1.0f, 1e-6f);  // u now grows towards -x
    EXPECT_EQ(t[3], -1.0f);
    // The bitangent cross(n, t) * w still points up the image, +y.
    const glm::vec3 b = glm::cross(glm::vec3(0, 0, 1), xyz(t)) * t[3];
    EXPECT_NEAR(b.y, 1.0f, 1e-6f);
  }
}

TEST(Tangents, MeshWithoutUvsIsAnErrorAndLeftUntouched) {
  MeshData m = quad(false);
  m.has_uvs = false;
  m.tangents.assign(4, {0, 1, 0, 1});
  const auto r = generate_tangents(m);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::MissingUvs);
  EXPECT_FALSE(r.error().message.empty());
  EXPECT_EQ(m.tangents[0][1], 1.0f);
}

PrimitiveDesc primitive(PrimitiveDesc::Kind kind) {
  PrimitiveDesc d;
  d.kind = kind;
  return d;
}

// The sphere's u runs around y, counter-clockwise seen from +y (x towards -z): dP/du at the
// vertex of angle a, around_y(a) = (cos a, 0, -sin a), is (-sin a, 0, -cos a).
TEST(Tangents, SphereFramesFollowTheParameterisation) {
  PrimitiveDesc d = primitive(PrimitiveDesc::Kind::Sphere);
  d.radius = 1.5f;
  d.segments = 48;
  d.rings = 24;
  MeshData m = make_primitive(d);
  ASSERT_TRUE(generate_tangents(m).ok());
  expect_valid_frames(m);
  // The seam column's pole vertices belong to no triangle (pole rows are one vertex short).
  std::vector<bool> used(m.vertices.size(), false);
  for (std::uint32_t i : m.indices) used[i] = true;
  float worst = 0.0f;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    if (!used[i]) continue;
    const float a = 2.0f * std::numbers::pi_v<float> * m.vertices[i].uv[0];
    const glm::vec3 expected{-std::sin(a), 0.0f, -std::cos(a)};
    const float error = angle_degrees(xyz(m.tangents[i]), expected);
    // The seam's vertices (u = 0 and u = 1) each touch one column of triangles, so their
    // tangent is that column's chord: half a column (3.75 degrees) off the analytic one.
    const float u = m.vertices[i].uv[0];
    if (u == 0.0f || u == 1.0f)
      EXPECT_LT(error, 3.76f) << "seam vertex " << i;
    else
      worst = std::max(worst, error);
    EXPECT_EQ(m.tangents[i][3], 1.0f) << "vertex " << i;
  }
  EXPECT_LT(worst, 0.5f);
}

// Each cube face's u grows along the face's `right` direction and v up the face from its
// bottom: the tangent is the edge direction of growing u, w = +1 on every face.
TEST(Tangents, CubeFramesAreTheFaceEdgesOfGrowingU) {
  MeshData m = make_primitive(primitive(PrimitiveDesc::Kind::Cube));
  ASSERT_TRUE(generate_tangents(m).ok());
  expect_valid_frames(m);
  for (std::size_t f = 0; f < m.indices.size() / 3; ++f) {
    const auto& a = m.vertices[m.indices[3 * f]];
    const auto& b = m.vertices[m.indices[3 * f + 1]];
    const auto& c = m.vertices[m.indices[3 * f + 2]];
    // dP/du from the triangle directly (the face is flat, so every corner shares it).
    const glm::vec3 e1 = v3(b.position) - v3(a.position), e2 = v3(c.position) - v3(a.position);
    const float du1 = b.uv[0] - a.uv[0], dv1 = b.uv[1] - a.uv[1];
    const float du2 = c.uv[0] - a.uv[0], dv2 = c.uv[1] - a.uv[1];
    const glm::vec3 dpdu = (e1 * dv2 - e2 * dv1) / (du1 * dv2 - du2 * dv1);
    for (int k = 0; k < 3; ++k) {
      const auto& t = m.tangents[m.indices[3 * f + static_cast<std::size_t>(k)]];
      EXPECT_LT(angle_degrees(xyz(t), dpdu), 1e-3f) << "face " << f;
      EXPECT_EQ(t[3], 1.0f);
    }
  }
}

TEST(Tangents, EveryPrimitiveGetsValidFrames) {
  for (auto kind : {PrimitiveDesc::Kind::Plane, PrimitiveDesc::Kind::Cylinder, PrimitiveDesc::Kind::Torus}) {
    MeshData m = make_primitive(primitive(kind));
    ASSERT_TRUE(generate_tangents(m).ok());
    expect_valid_frames(m);
  }
}

// A vertex shared by a 90 degree corner whose face tangent is +x and a 30 degree corner
// whose face tangent is +y: weighting by corner angle gives atan(30/90) = 18.43 degrees from
// +x; by area (0.5 against 0.25) it would be atan(1/2) = 26.57, unweighted 45.
TEST(Tangents, CornersAreWeightedByTheirAngle) {
  MeshData m;
  m.has_uvs = true;
  const glm::vec3 n{0, 0, 1};
  add(m, {0, 0, 0}, n, {0, 0});  // the shared vertex
  // Face A: u = x, v = -y (so v' = y).
  add(m, {1, 0, 0}, n, {1, 0});
  add(m, {0, 1, 0}, n, {0, -1});
  // Face B: u = y, v = x (so v' = -x).
  const float c = std::cos(glm::radians(30.0f)), s = std::sin(glm::radians(30.0f));
  add(m, {-1, 0, 0}, n, {0, -1});
  add(m, {-c, -s, 0}, n, {-s, -c});
  m.indices = {0, 1, 2, 0, 3, 4};
  ASSERT_TRUE(generate_tangents(m).ok());
  expect_valid_frames(m);
  const glm::vec3 t = xyz(m.tangents[0]);
  EXPECT_NEAR(glm::degrees(std::atan2(t.y, t.x)), glm::degrees(std::atan2(1.0f, 3.0f)), 0.01f);
  EXPECT_EQ(m.tangents[0][3], 1.0f);
}

// Vertices equal in position, normal and uv are welded, as MikkTSpace welds them: a smooth
// surface split along an edge without need keeps one frame across the split.
TEST(Tangents, IdenticalVerticesShareOneFrame) {
  PrimitiveDesc d = primitive(PrimitiveDesc::Kind::Sphere);
  d.segments = 8;
  d.rings = 6;
  const MeshData whole = [&] {
    MeshData m = make_primitive(d);
    EXPECT_TRUE(generate_tangents(m).ok());
    return m;
  }();
  // Unshare every vertex: three copies per triangle.
  MeshData split = make_primitive(d);
  std::vector<pack::Vertex> vs;
  std::vector<std::uint32_t> from;
  for (std::uint32_t i : split.indices) {
    vs.push_back(split.vertices[i]);
    from.push_back(i);
  }
  split.vertices = vs;
  for (std::size_t k = 0; k < split.indices.size(); ++k) split.indices[k] = static_cast<std::uint32_t>(k);
  ASSERT_TRUE(generate_tangents(split).ok());
  for (std::size_t k = 0; k < from.size(); ++k) {
    EXPECT_LT(angle_degrees(xyz(split.tangents[k]), xyz(whole.tangents[from[k]])), 1e-3f) << k;
    EXPECT_EQ(split.tangents[k][3], whole.tangents[from[k]][3]);
  }
}

TEST(Tangents, DegenerateInputGivesFiniteDeterministicFrames) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  MeshData m;
  m.has_uvs = true;
  const glm::vec3 up{0, 1, 0};
  // 0-2: zero uv area (all uvs equal); 3-5: zero position area with fine uvs; 6-8: a
  // repeated index; 9-11: NaN position and infinite uv; 12: zero normal; 13: NaN normal;
  // 14: never used by a triangle.
  add(m, {0, 0, 0}, up, {0.5f, 0.5f});
  add(m, {1, 0, 0}, up, {0.5f, 0.5f});
  add(m, {0, 0, 1}, up, {0.5f, 0.5f});
  add(m, {2, 0, 0}, up, {0, 0});
  add(m, {2, 0, 0}, up, {1, 0});
  add(m, {2, 0, 0}, up, {0, 1});
  add(m, {3, 0, 0}, up, {0, 0});
  add(m, {4, 0, 0}, up, {1, 0});
  add(m, {3, 0, 1}, up, {0, 1});
  add(m, {nan, 0, 0}, up, {0, 0});
  add(m, {5, 0, 0}, up, {inf, 0});
  add(m, {5, 0, 1}, up, {0, 1});
  add(m, {6, 0, 0}, {0, 0, 0}, {0, 0});
  add(m, {7, 0, 0}, {nan, 1, 0}, {1, 0});
  add(m, {8, 0, 0}, {0, 0, -1}, {0, 0});
  m.indices = {0, 1, 2, 3, 4, 5, 6, 6, 7, 9, 10, 11, 12, 13, 8};
  MeshData again = m;
  ASSERT_TRUE(generate_tangents(m).ok());
  expect_valid_frames(m);
  ASSERT_TRUE(generate_tangents(again).ok());
  ASSERT_EQ(std::memcmp(m.tangents.data(), again.tangents.data(), m.tangents.size() * sizeof(m.tangents[0])), 0);
  // The fallback is the axis least aligned with the normal, made perpendicular: +x for +y
  // and for -z normals, with w = +1.
  for (std::size_t i : {0u, 3u, 14u}) {
    EXPECT_EQ(xyz(m.tangents[i]), glm::vec3(1, 0, 0)) << i;
    EXPECT_EQ(m.tangents[i][3], 1.0f);
  }
}

TEST(Tangents, OutOfRangeIndicesAreIgnoredNotRead) {
  MeshData m = quad(false);
  m.indices.insert(m.indices.end(), {0, 1, 99});
  ASSERT_TRUE(generate_tangents(m).ok());
  expect_valid_frames(m);
  EXPECT_NEAR(m.tangents[0][0], 1.0f, 1e-6f);
}

// glTF files that carry TANGENT with TEXCOORD_0: the file's tangents (from the exporter's
// MikkTSpace) against ours, vertex by vertex.
TEST(Tangents, AgreeWithTangentsThatGltfFilesCarry) {
  namespace fs = std::filesystem;
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const fs::path root = gltf_test_util::kAssets / "gltf";
  std::size_t compared = 0, close = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const fs::path& p = entry.path();
    if (p.extension() != ".gltf" && p.extension() != ".glb") continue;
    const auto r = gltf_test_util::import_file(p);
    if (!r.model) continue;
    for (const MeshData& mesh : r.model->meshes) {
      if (!mesh.has_uvs || mesh.tangents.empty()) continue;
      MeshData ours = mesh;
      ASSERT_TRUE(generate_tangents(ours).ok()) << p;
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        ++compared;
        if (angle_degrees(xyz(ours.tangents[i]), xyz(mesh.tangents[i])) < 5.0f &&
            ours.tangents[i][3] == mesh.tangents[i][3])
          ++close;
      }
    }
  }
  if (compared == 0)
    GTEST_SKIP() << "no glTF file under " << root
                 << " has both TANGENT and TEXCOORD_0 (NormalTangentTest and NormalTangentMirrorTest "
                    "are not among the shared assets; AnimatedMorphCube has tangents but no uvs)";
  EXPECT_GE(static_cast<double>(close), 0.95 * static_cast<double>(compared)) << close << " of " << compared;
}

}  // namespace
}  // namespace diorama
