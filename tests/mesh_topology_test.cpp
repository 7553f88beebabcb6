// The topology import options (compiler/import/mesh_topology.h): crease-angle normals split
// vertices across sharp edges only, welding merges duplicates within its tolerance,
// simplification reaches its target deterministically and keeps borders, and nonsense
// targets and animated meshes are refused with their codes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "compiler/import/import.h"
#include "compiler/import/mesh_topology.h"
#include "compiler/scene/scene_stages.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

glm::vec3 v3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

pack::Vertex vertex(glm::vec3 p, glm::vec2 uv = glm::vec2(0.0f)) {
  return pack::Vertex{{p.x, p.y, p.z}, {0, 1, 0}, {uv.x, uv.y}};
}

// A unit cube with 8 shared vertices and 12 outward triangles, smooth normals.
MeshData cube() {
  MeshData m;
  for (int i = 0; i < 8; ++i) m.vertices.push_back(vertex(glm::vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1)));
  m.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
               2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  compute_normals(m);
  return m;
}

// An n x n grid of quads in the xz plane, a gentle bump, 2 n^2 triangles, shared vertices.
MeshData grid(int n) {
  MeshData m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = float(i) / float(n), z = float(j) / float(n);
      m.vertices.push_back(vertex(glm::vec3(x, 0.1f * std::sin(3 * x) * std::cos(2 * z), z), glm::vec2(x, z)));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (n + 1) + i), b = a + 1, c = a + static_cast<std::uint32_t>(n + 1),
                 d = c + 1;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
  compute_normals(m);
  return m;
}

// The normal `m` has at the vertex at position p (the first such vertex).
glm::vec3 normal_at(const MeshData& m, const std::array<float, 3>& p) {
  for (const pack::Vertex& v : m.vertices)
    if (v.position == p) return v3(v.normal);
  ADD_FAILURE() << "no vertex at (" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return glm::vec3(0.0f);
}

void expect_valid(const MeshData& m) {
  ASSERT_FALSE(m.indices.empty());
  ASSERT_EQ(m.indices.size() % 3, 0u);
  for (const std::uint32_t i : m.indices) ASSERT_LT(i, m.vertices.size());
  for (const pack::Vertex& v : m.vertices) ASSERT_NEAR(glm::length(v3(v.normal)), 1.0f, 1e-4f);
}

TEST(CreaseNormals, ACubeSplitsAtItsEdgesAndStaysWholeAt180) {
  MeshData sharp = cube();
  crease_normals(sharp, 30.0f);
  expect_valid(sharp);
  EXPECT_EQ(sharp.vertices.size(), 24u) << "each corner of the cube on three faces, each flat";
  EXPECT_EQ(sharp.indices.size(), 36u);
  for (const pack::Vertex& v : sharp.vertices) {
    const glm::vec3 n = glm::abs(v3(v.normal));
    EXPECT_NEAR(std::max({n.x, n.y, n.z}), 1.0f, 1e-5f) << "an axis, not a diagonal";
  }
  // At 180 degrees nothing creases: the normals are compute_normals' smooth ones.
  MeshData smooth = cube();
  const MeshData expected = cube();
  crease_normals(smooth, 180.0f);
  expect_valid(smooth);
  ASSERT_EQ(smooth.vertices.size(), 8u);
  for (const pack::Vertex& v : smooth.vertices)
    EXPECT_NEAR(glm::distance(v3(v.normal), normal_at(expected, v.position)), 0.0f, 1e-5f);
}

TEST(CreaseNormals, CoplanarAndGentleFacesStaySmooth) {
  // The grid bends by a few degrees between faces: 30 degrees keeps every vertex whole, and
  // its normals are the smooth ones; 0 degrees splits the bent edges.
  MeshData g = grid(8), expected = grid(8);
  crease_normals(g, 30.0f);
  expect_valid(g);
  ASSERT_EQ(g.vertices.size(), expected.vertices.size());
  for (const pack::Vertex& v : g.vertices)
    EXPECT_NEAR(glm::distance(v3(v.normal), normal_at(expected, v.position)), 0.0f, 1e-4f);
  MeshData flat = grid(8);
  crease_normals(flat, 0.0f);
  EXPECT_GT(flat.vertices.size(), expected.vertices.size());
  // A flat quad of two triangles is coplanar: one normal per vertex even at 0 degrees.
  MeshData quad;
  for (const glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(1, 0, 1), glm::vec3(0, 0, 1)})
    quad.vertices.push_back(vertex(p));
  quad.indices = {0, 2, 1, 0, 3, 2};
  crease_normals(quad, 0.0f);
  EXPECT_EQ(quad.vertices.size(), 4u);
}

TEST(CreaseNormals, UvSeamsDoNotCrease) {
  // The cube's vertices split by uv on one side (as an OBJ's seam is): the topology joins them
  // by position, so at 180 degrees every corner at one position has one normal.
  MeshData m = cube();
  const std::size_t n = m.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    pack::Vertex v = m.vertices[i];
    v.uv[0] = 0.5f;
    v.normal = {1, 0, 0};  // a copy's own normal, which crease_normals must replace
    m.vertices.push_back(v);
  }
  for (std::size_t t = 0; t < 6; ++t) m.indices[t] += static_cast<std::uint32_t>(n);  // two triangles use the copies
  crease_normals(m, 180.0f);
  expect_valid(m);
  for (const pack::Vertex& a : m.vertices)
    for (const pack::Vertex& b : m.vertices) {
      if (a.position == b.position) {
        EXPECT_EQ(a.normal, b.normal);
      }
    }
}

TEST(Weld, MergesDuplicatesWithinTheTolerance) {
  // Two triangles with their own copies of the shared edge's vertices, one copy 1e-4 away.
  MeshData m;
  for (const glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(1, 0, 0.0001f),
                            glm::vec3(1, 1, 0), glm::vec3(0, 1, 0)})
    m.vertices.push_back(vertex(p));
  m.indices = {0, 1, 2, 3, 4, 5};
  MeshData exact = m;
  weld_vertices(exact, 0.0f);
  EXPECT_EQ(exact.vertices.size(), 5u) << "only (0, 1, 0) is an exact duplicate";
  MeshData near = m;
  weld_vertices(near, 0.001f);
  EXPECT_EQ(near.vertices.size(), 4u);
  EXPECT_EQ(near.indices, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2}));
  EXPECT_EQ(v3(near.vertices[1].position), glm::vec3(1, 0, 0)) << "the first copy stays";
  // Different texture coordinates keep a seam.
  MeshData seam = m;
  seam.vertices[5].uv[0] = 0.5f;
  weld_vertices(seam, 0.001f);
  EXPECT_EQ(seam.vertices.size(), 5u);
  // A triangle welded to a sliver of two distinct corners is dropped.
  MeshData sliver;
  for (const glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(1, 0.0001f, 0)})
    sliver.vertices.push_back(vertex(p));
  sliver.indices = {0, 1, 2};
  weld_vertices(sliver, 0.001f);
  EXPECT_TRUE(sliver.indices.empty());
}

TEST(Simplify, ReachesItsTargetDeterministicallyAndKeepsTheBorder) {
  MeshData a = grid(20), b = grid(20);
  ASSERT_EQ(a.indices.size() / 3, 800u);
  simplify_mesh(a, 200);
  simplify_mesh(b, 200);
  expect_valid(a);
  const std::size_t left = a.indices.size() / 3;
  EXPECT_LE(left, 200u);
  EXPECT_GE(left, 150u);
  EXPECT_EQ(a.indices, b.indices);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_EQ(0, std::memcmp(a.vertices.data(), b.vertices.data(), a.vertices.size() * sizeof(pack::Vertex)));
  // The border is locked: its 80 vertices survive, so the grid keeps its square outline.
  std::size_t border = 0;
  for (const pack::Vertex& v : a.vertices)
    border += v.position[0] == 0.0f || v.position[0] == 1.0f || v.position[2] == 0.0f || v.position[2] == 1.0f;
  EXPECT_EQ(border, 80u);
  // Every triangle still faces up, and none has lost its area.
  for (std::size_t t = 0; t < a.indices.size(); t += 3) {
    const glm::vec3 p0 = v3(a.vertices[a.indices[t]].position), p1 = v3(a.vertices[a.indices[t + 1]].position),
                    p2 = v3(a.vertices[a.indices[t + 2]].position);
    EXPECT_GT(glm::cross(p1 - p0, p2 - p0).y, 0.0f) << t;
  }
}

struct Applied {
  Diagnostics diags;
  bool ok = false;
  ImportedModel model;
};

Applied apply(ImportOptions options, MeshData mesh = grid(20)) {
  Applied out;
  out.model.meshes.push_back(std::move(mesh));
  out.model.parts.push_back(ImportedPart{0, -1, glm::mat4(1.0f)});
  out.ok = apply_topology(out.model, options, "model 'm'", SourceLoc{"scene.yaml", 4, 3}, out.diags);
  return out;
}

TEST(ApplyTopology, TargetsAreSharedOutAndNonsenseIsRefused) {
  ImportOptions ratio;
  ratio.simplify_ratio = 0.25f;
  const Applied quarter = apply(ratio);
  ASSERT_TRUE(quarter.ok);
  EXPECT_LE(quarter.model.meshes[0].indices.size() / 3, 200u);
  EXPECT_GE(quarter.model.meshes[0].indices.size() / 3, 150u);
  ImportOptions count;
  count.simplify_triangles = 300;
  const Applied three = apply(count);
  ASSERT_TRUE(three.ok);
  EXPECT_LE(three.model.meshes[0].indices.size() / 3, 300u);
  EXPECT_GE(three.model.meshes[0].indices.size() / 3, 250u);

  auto refused = [](ImportOptions o, Code code, const std::string& says, MeshData mesh = grid(20)) {
    const Applied r = apply(o, std::move(mesh));
    EXPECT_FALSE(r.ok) << says;
    ASSERT_FALSE(r.diags.items().empty()) << says;
    EXPECT_EQ(r.diags.items()[0].code, code) << says;
    EXPECT_NE(r.diags.items()[0].message.find(says), std::string::npos) << r.diags.items()[0].message;
    EXPECT_NE(r.diags.items()[0].message.find("model 'm'"), std::string::npos);
  };
  ImportOptions o;
  o.simplify_triangles = 801;
  refused(o, Code::InvalidValue, "more than the model's 800 triangles");
  o.simplify_triangles = 0;
  refused(o, Code::InvalidValue, "at least 1");
  o = {};
  o.simplify_ratio = 0.0f;
  refused(o, Code::InvalidValue, "greater than 0 and at most 1");
  o.simplify_ratio = 1.5f;
  refused(o, Code::InvalidValue, "greater than 0 and at most 1");
  o.simplify_ratio = 0.0005f;
  refused(o, Code::InvalidValue, "leaves none");
  o.simplify_triangles = 10;
  o.simplify_ratio = 0.5f;
  refused(o, Code::InvalidValue, "not both");
  o = {};
  o.crease_angle_degrees = 190.0f;
  refused(o, Code::InvalidValue, "between 0 and 180");
  o.crease_angle_degrees = 30.0f;
  MeshData skinned = grid(2);
  skinned.joints.assign(skinned.vertices.size(), {0, 0, 0, 0});
  skinned.weights.assign(skinned.vertices.size(), {1, 0, 0, 0});
  refused(o, Code::ModelUnsupported, "is skinned", skinned);
  MeshData framed = grid(2);
  framed.frames.push_back({});
  refused(o, Code::ModelUnsupported, "is vertex-animated", framed);
  // No options: nothing changes.
  const Applied none = apply({});
  EXPECT_TRUE(none.ok);
  EXPECT_EQ(none.model.meshes[0].indices, grid(20).indices);
}

TEST(ApplyTopology, WeldThenCreaseAndOtherStreamsFollowTheirVertices) {
  MeshData m = cube();
  m.colors.resize(m.vertices.size());
  for (std::size_t i = 0; i < m.colors.size(); ++i) m.colors[i] = {float(i), 0, 0, 1};
  m.tangents.assign(m.vertices.size(), {1, 0, 0, 1});
  ImportOptions o;
  o.weld_tolerance = 0.0f;
  o.crease_angle_degrees = 45.0f;
  const Applied r = apply(o, m);
  ASSERT_TRUE(r.ok);
  const MeshData& out = r.model.meshes[0];
  EXPECT_EQ(out.vertices.size(), 24u);
  ASSERT_EQ(out.colors.size(), out.vertices.size());
  for (std::size_t i = 0; i < out.vertices.size(); ++i) {
    const auto& p = out.vertices[i].position;
    const int original = int(p[0]) | int(p[1]) << 1 | int(p[2]) << 2;
    EXPECT_EQ(out.colors[i][0], float(original)) << "a colour stays with its vertex";
  }
  EXPECT_TRUE(out.tangents.empty()) << "tangents do not survive new normals; the bake stage makes them again";
}

// The scene syntax: `import:` normals, weld and simplify reach ImportOptions; nonsense is
// refused where the scene says it; and two models of one file at different targets are two
// levels of detail.
std::string grid_obj(int n) {
  std::string obj;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      obj += "v " + std::to_string(i) + " 0 " + std::to_string(j) + "\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 1, d = c + 1;
      obj += "f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(b) + "\n";
      obj += "f " + std::to_string(b) + " " + std::to_string(c) + " " + std::to_string(d) + "\n";
    }
  return obj;
}

struct Loaded {
  Diagnostics diags;
  std::optional<SceneDesc> scene;
  bool has(Code code) const {
    for (const Diagnostic& d : diags.items())
      if (d.code == code) return true;
    return false;
  }
};

Loaded load(const testing::TempDir& dir, const std::string& models) {
  Loaded out;
  out.scene = load_and_validate(dir.write("scene.yaml", "models:\n" + models + "entities:\n  e: {model: near}\n"), {},
                                out.diags);
  return out;
}

TEST(TopologyScene, OptionsParseAndLevelsOfDetailImport) {
  const testing::TempDir dir;
  dir.write("grid.obj", grid_obj(16));  // 512 triangles
  const Loaded r = load(dir,
                        "  near: {file: grid.obj, import: {normals: {crease_angle: 30}}}\n"
                        "  mid: {file: grid.obj, import: {weld: true, simplify: {ratio: 0.5}}}\n"
                        "  far: {file: grid.obj, import: {weld: {tolerance: 0.01}, simplify: {triangles: 100}}}\n");
  ASSERT_TRUE(r.scene);
  ASSERT_EQ(r.scene->models.size(), 3u);
  const ImportOptions& near = r.scene->models[0].options;
  const ImportOptions& mid = r.scene->models[1].options;
  const ImportOptions& far = r.scene->models[2].options;
  EXPECT_EQ(near.crease_angle_degrees, 30.0f);
  EXPECT_FALSE(near.weld_tolerance);
  EXPECT_FALSE(near.simplify_triangles || near.simplify_ratio);
  EXPECT_EQ(mid.weld_tolerance, 0.0f);
  EXPECT_EQ(mid.simplify_ratio, 0.5f);
  EXPECT_EQ(far.weld_tolerance, 0.01f);
  EXPECT_EQ(far.simplify_triangles, 100u);
  std::size_t triangles[3] = {};
  for (std::size_t i = 0; i < 3; ++i) {
    Diagnostics diags;
    const PathPolicy policy = policy_for_scene(r.scene->file);
    ImportContext ctx{policy, {}, 64, r.scene->models[i].loc, diags};
    const std::optional<ImportedModel> m = import_model(r.scene->models[i], *r.scene, ctx);
    ASSERT_TRUE(m) << i;
    triangles[i] = m->meshes.at(0).indices.size() / 3;
  }
  EXPECT_EQ(triangles[0], 512u);
  EXPECT_LE(triangles[1], 256u);
  EXPECT_GT(triangles[1], 100u);
  EXPECT_LE(triangles[2], 100u);
}

TEST(TopologyScene, NonsenseIsRefusedWhereTheSceneSaysIt) {
  const testing::TempDir dir;
  dir.write("grid.obj", grid_obj(4));  // 32 triangles
  for (const char* options : {"{simplify: {ratio: 0}}", "{simplify: {ratio: 1.5}}", "{simplify: {triangles: 0}}",
                              "{simplify: {triangles: 10, ratio: 0.5}}", "{simplify: {}}", "{normals: {crease_angle: 181}}",
                              "{normals: {crease_angle: -1}}", "{weld: {tolerance: -1}}", "{weld: 3}"}) {
    const Loaded r = load(dir, std::string("  near: {file: grid.obj, import: ") + options + "}\n");
    EXPECT_FALSE(r.scene) << options;
    EXPECT_TRUE(r.has(Code::SceneSchema) || r.has(Code::InvalidValue)) << options;
  }
  // A target the scene cannot know is wrong until the mesh is read.
  const Loaded r = load(dir, "  near: {file: grid.obj, import: {simplify: {triangles: 33}}}\n");
  ASSERT_TRUE(r.scene);
  Diagnostics diags;
  const PathPolicy policy = policy_for_scene(r.scene->file);
  ImportContext ctx{policy, {}, 64, r.scene->models[0].loc, diags};
  EXPECT_FALSE(import_model(r.scene->models[0], *r.scene, ctx));
  ASSERT_FALSE(diags.items().empty());
  EXPECT_EQ(diags.items()[0].code, Code::InvalidValue);
  EXPECT_NE(diags.items()[0].message.find("more than the model's 32 triangles"), std::string::npos)
      << diags.items()[0].message;
  EXPECT_EQ(diags.items()[0].loc.line, 2) << "the model's line in the scene";
}

}  // namespace
}  // namespace diorama
