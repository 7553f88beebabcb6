// The import stage's vertex cache and fetch optimisation (compiler/import/mesh_optimize.h):
// it lowers the cache miss ratio of a badly ordered mesh, every per-vertex stream moves with
// its vertex (synthetic meshes with every stream, and the skinned, morphed and vertex-animated
// samples), vertices no triangle uses are kept, and the result is the same on every run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "compiler/import/mesh_optimize.h"
#include "tests/gltf_test_util.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

using namespace gltf_test_util;

// An n x n vertex grid, two triangles per cell, with every optional stream holding values
// that name the vertex they belong to.
MeshData grid(std::uint32_t n) {
  MeshData m;
  for (std::uint32_t j = 0; j < n; ++j) {
    for (std::uint32_t i = 0; i < n; ++i) {
      const float id = static_cast<float>(j * n + i);
      m.vertices.push_back(pack::Vertex{{float(i), 0.0f, float(j)}, {0, 1, 0}, {id, -id}});
      m.colors.push_back({id, 1, 2, 3});
      m.tangents.push_back({1, 0, 0, id});
      m.uv1.push_back({id, id + 1});
      const auto u = static_cast<std::uint16_t>(j * n + i);
      m.joints.push_back({u, 1, 2, 3});
      m.weights.push_back({1, 0, 0, id});
    }
  }
  for (std::uint32_t j = 0; j + 1 < n; ++j) {
    for (std::uint32_t i = 0; i + 1 < n; ++i) {
      const std::uint32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
  }
  m.has_uvs = true;
  const std::size_t v = m.vertices.size();
  MeshData::MorphTarget t{"t", {}, {}, {}, 0.5f};
  for (std::size_t k = 0; k < v; ++k) {
    t.positions.push_back(glm::vec3(float(k), 1, 0));
    t.normals.push_back(glm::vec3(0, float(k), 0));
    t.tangents.push_back(glm::vec3(0, 0, float(k)));
  }
  m.morphs.push_back(t);
  MeshData::Frame f{"f", {}, {}};
  for (std::size_t k = 0; k < v; ++k) {
    f.positions.push_back(glm::vec3(float(k), 2, 0));
    f.normals.push_back(glm::vec3(0, 0, float(k)));
  }
  m.frames.push_back(f);
  return m;
}

// Shuffles the triangles (not their corners) with a fixed generator, so the cache sees no
// locality: the order an importer of a badly exported file gives.
void shuffle_triangles(MeshData& m) {
  std::uint64_t state = 12345;
  const std::size_t t = m.indices.size() / 3;
  for (std::size_t k = t - 1; k > 0; --k) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const std::size_t r = static_cast<std::size_t>((state >> 33) % (k + 1));
    for (int c = 0; c < 3; ++c) std::swap(m.indices[3 * k + c], m.indices[3 * r + c]);
  }
}

double acmr(const MeshData& m) {
  return double(vertex_cache_misses(m.indices, m.vertices.size())) / double(m.indices.size() / 3);
}

// Everything the mesh stores for vertex v, as floats.
std::vector<float> record(const MeshData& m, std::uint32_t v) {
  std::vector<float> r;
  const auto add = [&](const auto& values) { r.insert(r.end(), values.begin(), values.end()); };
  const auto add_vec = [&](const glm::vec3& x) { r.insert(r.end(), {x.x, x.y, x.z}); };
  add(m.vertices[v].position);
  add(m.vertices[v].normal);
  add(m.vertices[v].uv);
  if (!m.colors.empty()) add(m.colors[v]);
  if (!m.tangents.empty()) add(m.tangents[v]);
  if (!m.uv1.empty()) add(m.uv1[v]);
  if (!m.joints.empty()) for (std::uint16_t j : m.joints[v]) r.push_back(float(j));
  if (!m.weights.empty()) add(m.weights[v]);
  for (const auto& t : m.morphs) {
    if (!t.positions.empty()) add_vec(t.positions[v]);
    if (!t.normals.empty()) add_vec(t.normals[v]);
    if (!t.tangents.empty()) add_vec(t.tangents[v]);
  }
  for (const auto& f : m.frames) {
    add_vec(f.positions[v]);
    add_vec(f.normals[v]);
  }
  return r;
}

// The mesh's triangles as what their corners store, each rotated to start at its smallest
// corner (a rotation keeps the winding), sorted: equal when the same triangles are drawn
// with the same data, whatever the order of triangles and vertices.
std::vector<std::vector<float>> triangles(const MeshData& m) {
  std::vector<std::vector<float>> out;
  for (std::size_t k = 0; k + 2 < m.indices.size(); k += 3) {
    std::vector<float> c[3] = {record(m, m.indices[k]), record(m, m.indices[k + 1]), record(m, m.indices[k + 2])};
    const int first = int(std::min_element(c, c + 3) - c);
    std::vector<float> t;
    for (int i = 0; i < 3; ++i) t.insert(t.end(), c[(first + i) % 3].begin(), c[(first + i) % 3].end());
    out.push_back(std::move(t));
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every vertex's record, sorted: the vertex set is kept, used or not.
std::vector<std::vector<float>> vertex_set(const MeshData& m) {
  std::vector<std::vector<float>> out;
  for (std::uint32_t v = 0; v < m.vertices.size(); ++v) out.push_back(record(m, v));
  std::sort(out.begin(), out.end());
  return out;
}

void expect_same_drawing(const MeshData& before, const MeshData& after) {
  ASSERT_EQ(after.vertices.size(), before.vertices.size());
  ASSERT_EQ(after.indices.size(), before.indices.size());
  EXPECT_TRUE(triangles(after) == triangles(before)) << "a triangle lost or changed a corner's data";
  EXPECT_TRUE(vertex_set(after) == vertex_set(before)) << "a vertex was lost or changed";
}

TEST(MeshOptimize, LowersTheCacheMissRatioOfAShuffledGrid) {
  MeshData m = grid(64);
  shuffle_triangles(m);
  const double before = acmr(m);
  optimize_mesh_order(m);
  const double after = acmr(m);
  EXPECT_GT(before, 2.0);  // shuffled: almost no reuse
  EXPECT_LT(after, 0.8);   // a grid allows about 0.6 with 16 entries
  EXPECT_EQ(m.imported_cache_misses, static_cast<std::uint64_t>(std::llround(before * double(m.indices.size() / 3))));
}

TEST(MeshOptimize, VerticesFollowFirstUse) {
  MeshData m = grid(16);
  shuffle_triangles(m);
  optimize_mesh_order(m);
  // Fetch order: the k-th new vertex a triangle uses for the first time is vertex k.
  std::uint32_t next = 0;
  std::vector<bool> seen(m.vertices.size());
  for (std::uint32_t i : m.indices) {
    if (seen[i]) continue;
    seen[i] = true;
    EXPECT_EQ(i, next++);
  }
}

TEST(MeshOptimize, EveryStreamStaysWithItsVertex) {
  MeshData m = grid(24);
  shuffle_triangles(m);
  const MeshData before = m;
  optimize_mesh_order(m);
  EXPECT_NE(m.indices, before.indices);
  expect_same_drawing(before, m);
}

TEST(MeshOptimize, KeepsUnusedVerticesAfterTheUsedOnes) {
  MeshData m = grid(8);
  shuffle_triangles(m);
  // Two vertices no triangle uses: the last row's ends are still used, so add fresh ones.
  for (int k = 0; k < 2; ++k) {
    const float id = 1000.0f + float(k);
    m.vertices.push_back(pack::Vertex{{id, 0, 0}, {0, 1, 0}, {id, id}});
    m.colors.push_back({id, 0, 0, 0});
    m.tangents.push_back({1, 0, 0, 1});
    m.uv1.push_back({id, 0});
    m.joints.push_back({0, 0, 0, 0});
    m.weights.push_back({1, 0, 0, 0});
    m.morphs[0].positions.push_back(glm::vec3(id));
    m.morphs[0].normals.push_back(glm::vec3(id));
    m.morphs[0].tangents.push_back(glm::vec3(id));
    m.frames[0].positions.push_back(glm::vec3(id));
    m.frames[0].normals.push_back(glm::vec3(id));
  }
  const MeshData before = m;
  optimize_mesh_order(m);
  expect_same_drawing(before, m);
  const std::size_t n = m.vertices.size();
  EXPECT_EQ(m.vertices[n - 2].position[0], 1000.0f);
  EXPECT_EQ(m.vertices[n - 1].position[0], 1001.0f);
}

TEST(MeshOptimize, IsDeterministic) {
  MeshData a = grid(40);
  shuffle_triangles(a);
  MeshData b = a;
  optimize_mesh_order(a);
  optimize_mesh_order(b);
  EXPECT_EQ(a.indices, b.indices);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_EQ(std::memcmp(a.vertices.data(), b.vertices.data(), a.vertices.size() * sizeof(pack::Vertex)), 0);
  EXPECT_TRUE(triangles(a) == triangles(b));
}

TEST(MeshOptimize, LeavesMismatchedStreamsForTheBakeStage) {
  MeshData m = grid(4);
  m.colors.pop_back();  // an importer bug the bake stage reports (E-code there), not ours
  const MeshData before = m;
  optimize_mesh_order(m);
  EXPECT_EQ(m.indices, before.indices);
  EXPECT_EQ(m.colors.size(), before.colors.size());
}

// Real files: a skinned glTF, a morphed one and an MD2's vertex frames draw and pose the
// same triangles with the same data (posing reads only per-vertex data and the triangles).
void expect_file_keeps_drawing(const std::optional<ImportedModel>& model) {
  ASSERT_TRUE(model);
  for (const MeshData& mesh : model->meshes) {
    // Shuffled first, so that the vertices surely move (a small file may be in order).
    MeshData before = mesh;
    shuffle_triangles(before);
    MeshData m = before;
    optimize_mesh_order(m);
    bool moved = false;
    for (std::uint32_t v = 0; v < m.vertices.size(); ++v) moved = moved || record(m, v) != record(before, v);
    EXPECT_TRUE(moved);
    expect_same_drawing(before, m);
  }
}

TEST(MeshOptimize, SkinnedGltfKeepsJointsAndWeights) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Result r = import_file(kAssets / "gltf/simple_skin/simple_skin.gltf");
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_FALSE(r.model->meshes.at(0).joints.empty());
  expect_file_keeps_drawing(r.model);
}

TEST(MeshOptimize, MorphedGltfKeepsItsDeltas) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Result r = import_file(kAssets / "gltf/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf");
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_FALSE(r.model->meshes.at(0).morphs.empty());
  expect_file_keeps_drawing(r.model);
}

TEST(MeshOptimize, Md2KeepsItsFrames) {
  DIORAMA_NEED_SHARED_ASSETS("md2");
  const fs::path file = kAssets / "md2/faerie.md2";
  Diagnostics diags;
  const PathPolicy policy{fs::canonical(file.parent_path())};
  const ResolvedFile resolved{fs::canonical(file), fs::file_size(file)};
  ImportContext ctx{policy, ImageLimits{}, 64, SourceLoc{"scene.yaml", 3, 5}, diags};
  const auto model = import_md2(resolved, ctx);
  ASSERT_TRUE(model);
  ASSERT_GT(model->meshes.at(0).frames.size(), 1u);
  expect_file_keeps_drawing(model);
}

}  // namespace
}  // namespace diorama
