// The OBJ/OFF/PLY/STL importer and the import dispatcher: every shared OBJ/OFF/PLY/STL asset
// imports or is refused with its own code, counts match the files, corner attributes split
// vertices, hostile files are refused quickly, and ImportOptions transform the model.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <locale>
#include <map>
#include <optional>
#include <random>
#include <sstream>

#include "compiler/import/import.h"
#include "compiler/import/key_index.h"
#include "compiler/import/mesh_formats.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using diorama::testing::TempDir;

struct Imported {
  Diagnostics diags;
  std::optional<ImportedModel> model;
  const MeshData& mesh() const { return model->meshes.at(0); }
  std::string messages() const {
    std::string s;
    for (const Diagnostic& d : diags.items()) s += format(d) + "\n";
    return s;
  }
};

// Imports `file` (relative to `dir`) through the dispatcher, as a scene in `dir` would.
Imported import_file(const fs::path& dir, const std::string& file, ImportOptions options = {}) {
  Imported out;
  SceneDesc scene;
  scene.file = dir / "scene.yaml";
  scene.root = dir;
  ModelDesc model;
  model.name = "m";
  model.file = file;
  model.file_loc = {"scene.yaml", 3, 5};
  model.options = options;
  const PathPolicy policy = policy_for_scene(scene.file);
  ImportContext ctx{policy, {}, 64, model.file_loc, out.diags};
  out.model = import_model(model, scene, ctx);
  return out;
}

glm::vec3 v3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

// Every index in range, whole triangles, unit normals, finite values, and each triangle
// facing the way its vertex normals say (for meshes whose normals are smooth or flat).
void expect_well_formed(const MeshData& m, bool check_facing = true) {
  ASSERT_FALSE(m.indices.empty());
  ASSERT_EQ(m.indices.size() % 3, 0u);
  EXPECT_TRUE(all_finite(m));
  for (std::uint32_t i : m.indices) ASSERT_LT(i, m.vertices.size());
  for (const pack::Vertex& v : m.vertices) ASSERT_NEAR(glm::length(v3(v.normal)), 1.0f, 1e-4f);
  if (!check_facing) return;
  std::size_t agree = 0, total = 0;
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const glm::vec3 a = v3(m.vertices[m.indices[t]].position), b = v3(m.vertices[m.indices[t + 1]].position),
                    c = v3(m.vertices[m.indices[t + 2]].position);
    const glm::vec3 g = glm::cross(b - a, c - a);
    if (glm::length(g) < 1e-12f) continue;
    const glm::vec3 n = v3(m.vertices[m.indices[t]].normal) + v3(m.vertices[m.indices[t + 1]].normal) +
                        v3(m.vertices[m.indices[t + 2]].normal);
    ++total;
    agree += glm::dot(g, n) > 0.0f;
  }
  EXPECT_GE(agree * 10, total * 9) << agree << " of " << total << " triangles face their normals";
}

std::size_t triangles(const MeshData& m) { return m.indices.size() / 3; }

// ---------------------------------------------------------------------------------------------
// Every shared asset: imported, or refused with a specific code and a message naming the file.

fs::path meshes_dir() { return diorama::testing::shared_assets() / "meshes"; }

// nullopt: imports cleanly. Every mesh file in the folder must be listed here, so a new asset
// gets a decision instead of passing unnoticed.
const std::map<std::string, std::optional<Code>>& expectations() {
  static const std::map<std::string, std::optional<Code>> kExpected = {
      {"OBJ/box.obj", std::nullopt},
      {"OBJ/box_UTF16BE.obj", Code::ModelUnsupported},  // UTF-16 text
      {"OBJ/box_longline.obj", std::nullopt},           // one face of 936 repeated corners
      {"OBJ/box_mat_with_spaces.obj", std::nullopt},
      {"OBJ/box_without_lineending.obj", std::nullopt},
      {"OBJ/concave_polygon.obj", std::nullopt},
      {"OBJ/cube_mtllib_after_g.obj", Code::FileNotFound},  // its mtllib names a .mat file that is not there
      {"OBJ/cube_usemtl.obj", std::nullopt},
      {"OBJ/cube_with_vertexcolors.obj", std::nullopt},
      {"OBJ/cube_with_vertexcolors_uni.obj", std::nullopt},
      {"OBJ/empty_mat.obj", std::nullopt},
      {"OBJ/mtl_different_folder.obj", Code::FileNotFound},  // its .mtl's map_Kd image.jpg is not there
      {"OBJ/multiple_spaces.obj", std::nullopt},
      {"OBJ/number_formats.obj", Code::ModelMalformed},  // "3.1+e2" is not a number
      {"OBJ/only_a_part_of_vertexcolors.obj", std::nullopt},
      {"OBJ/point_cloud.obj", Code::ModelEmpty},
      {"OBJ/regr01.obj", std::nullopt},
      {"OBJ/regr_3429812.obj", std::nullopt},  // non-manifold: OpenMesh splits vertices
      {"OBJ/space_in_material_name.obj", std::nullopt},
      {"OBJ/spider.obj", std::nullopt},
      {"OBJ/testline.obj", Code::ModelEmpty},
      {"OBJ/testmixed.obj", std::nullopt},  // faces kept, points and lines ignored
      {"OBJ/testpoints.obj", Code::ModelEmpty},
      {"OFF/Cube.off", std::nullopt},
      {"OFF/formatDetection", std::nullopt},  // no extension: recognised by content
      {"OFF/invalid.off", Code::ModelMalformed},
      {"PLY/cube.ply", std::nullopt},
      {"PLY/cube_binary.ply", std::nullopt},
      {"PLY/cube_binary_header_with_RN_newline.ply", std::nullopt},
      {"PLY/cube_binary_starts_with_nl.ply", std::nullopt},
      {"PLY/cube_uv.ply", std::nullopt},
      {"PLY/float-color.ply", std::nullopt},
      {"PLY/issue623.ply", Code::ModelUnsupported},  // a list property on the vertex element
      {"PLY/payload_JVN42386607", Code::ModelMalformed},
      {"PLY/points.ply", Code::ModelEmpty},
      {"STL/3DSMaxExport.STL", std::nullopt},
      {"STL/Spider_ascii.stl", std::nullopt},
      {"STL/Spider_binary.stl", std::nullopt},
      {"STL/formatDetection", std::nullopt},
      {"STL/sphereWithHole.stl", std::nullopt},
      {"STL/triangle.stl", std::nullopt},
      {"STL/triangle_with_empty_solid.stl", std::nullopt},
      {"STL/triangle_with_two_solids.stl", std::nullopt},
  };
  return kExpected;
}

std::vector<std::string> asset_listing() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const char* folder : {"OBJ", "OFF", "PLY", "STL"}) {
    for (const auto& entry : fs::directory_iterator(meshes_dir() / folder, ec)) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || ext == ".mtl" || ext == ".jpg") continue;
      out.push_back(std::string(folder) + "/" + entry.path().filename().string());
    }
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) out.push_back("(no shared assets)");
  return out;
}

class SharedMeshAsset : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedMeshAsset, ImportsOrIsRefusedWithItsCode) {
  const std::string& rel = GetParam();
  DIORAMA_NEED_SHARED_ASSETS("meshes");
  const auto it = expectations().find(rel);
  ASSERT_NE(it, expectations().end()) << rel << " has no expectation: decide whether it should import";
  const fs::path path = meshes_dir() / rel;
  const Imported r = import_file(path.parent_path(), path.filename().string());
  if (!it->second) {
    ASSERT_TRUE(r.model) << r.messages();
    EXPECT_FALSE(r.diags.has_errors()) << r.messages();
    // One mesh and part per material an OBJ's usemtl lines use; one for every other file.
    ASSERT_GE(r.model->meshes.size(), 1u);
    ASSERT_EQ(r.model->parts.size(), r.model->meshes.size());
    MeshData all;  // the parts together face their normals as the whole file does
    for (std::size_t i = 0; i < r.model->parts.size(); ++i) {
      EXPECT_EQ(r.model->parts[i].mesh, i);
      EXPECT_LT(r.model->parts[i].material, static_cast<int>(r.model->materials.size()));
      const MeshData& m = r.model->meshes[i];
      expect_well_formed(m, false);
      for (const std::uint32_t index : m.indices) all.indices.push_back(index + static_cast<std::uint32_t>(all.vertices.size()));
      all.vertices.insert(all.vertices.end(), m.vertices.begin(), m.vertices.end());
    }
    expect_well_formed(all, rel.find("regr_3429812") == std::string::npos);  // its faces overlap
    if (rel.starts_with("OBJ/") && std::string_view(rel).find("usemtl") != std::string_view::npos) {
      EXPECT_FALSE(r.model->materials.empty()) << rel << " names materials";
    }
  } else {
    EXPECT_FALSE(r.model);
    EXPECT_EQ(r.diags.error_count(), 1u) << r.messages();
    ASSERT_TRUE(r.diags.contains(*it->second)) << "expected " << info(*it->second).id << ", got:\n" << r.messages();
    for (const Diagnostic& d : r.diags.items()) {
      if (d.severity != Severity::Error) continue;
      EXPECT_NE(d.message.find(path.filename().string()), std::string::npos) << d.message;
      EXPECT_EQ(d.loc.line, 3);  // reported where the scene names the model
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Assets, SharedMeshAsset, ::testing::ValuesIn(asset_listing()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string name = param.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

class SharedMeshes : public ::testing::Test {
 protected:
  void SetUp() override {
    DIORAMA_NEED_SHARED_ASSETS("meshes");
  }
  Imported get(const std::string& rel) {
    const fs::path path = meshes_dir() / rel;
    Imported r = import_file(path.parent_path(), path.filename().string());
    EXPECT_TRUE(r.model) << r.messages();
    return r;
  }
};

TEST_F(SharedMeshes, QuadCubesTriangulateToTwelveTriangles) {
  for (const char* rel : {"PLY/cube.ply", "PLY/cube_binary.ply", "PLY/cube_binary_header_with_RN_newline.ply",
                          "PLY/cube_binary_starts_with_nl.ply", "OFF/Cube.off", "OBJ/box.obj"}) {
    const Imported r = get(rel);
    if (!r.model) continue;
    EXPECT_EQ(triangles(r.mesh()), 12u) << rel;
    EXPECT_EQ(r.mesh().vertices.size(), 8u) << rel << ": no attributes to split the 8 corners";
    glm::vec3 lo, hi;
    mesh_bounds(r.mesh(), lo, hi);
    EXPECT_NEAR(hi.x - lo.x, 1.0f, 1e-6f) << rel;
  }
}

TEST_F(SharedMeshes, BinaryStlKeepsTheHeadersTriangleCount) {
  const auto bytes = diorama::testing::read_bytes(meshes_dir() / "STL/3DSMaxExport.STL");
  ASSERT_GE(bytes.size(), 84u);
  std::uint32_t n = 0;
  for (int i = 3; i >= 0; --i) n = (n << 8) | bytes[80 + static_cast<std::size_t>(i)];
  ASSERT_EQ(84 + 50 * std::uint64_t(n), bytes.size());
  const Imported r = get("STL/3DSMaxExport.STL");
  ASSERT_TRUE(r.model);
  EXPECT_EQ(triangles(r.mesh()), n);
}

TEST_F(SharedMeshes, AsciiAndBinaryStlOfOneModelAgree) {
  const Imported a = get("STL/Spider_ascii.stl"), b = get("STL/Spider_binary.stl");
  ASSERT_TRUE(a.model && b.model);
  EXPECT_EQ(triangles(a.mesh()), triangles(b.mesh()));
  EXPECT_TRUE(a.diags.contains(Code::ModelIgnored)) << "the spider's degenerate facets are reported";
  glm::vec3 alo, ahi, blo, bhi;
  mesh_bounds(a.mesh(), alo, ahi);
  mesh_bounds(b.mesh(), blo, bhi);
  EXPECT_LT(glm::length(alo - blo) + glm::length(ahi - bhi), 1e-3f);
}

TEST_F(SharedMeshes, PlyNormalsAndUvsComeFromTheFile) {
  const Imported r = get("PLY/cube_uv.ply");
  ASSERT_TRUE(r.model);
  EXPECT_EQ(r.mesh().vertices.size(), 24u);
  for (const pack::Vertex& v : r.mesh().vertices) {
    const glm::vec3 n = v3(v.normal);
    EXPECT_NEAR(std::max({std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)}), 1.0f, 1e-5f) << "an axis normal";
    // The face's normal points where its vertices are: out of the cube.
    EXPECT_GT(glm::dot(n, v3(v.position)), 0.5f);
    EXPECT_GE(v.uv[0], 0.0f);
    EXPECT_LE(v.uv[1], 1.0f);
  }
  // The file's first vertex has (s, t) = (0, 0): bottom-left, so v flips to 1.
  EXPECT_FLOAT_EQ(r.mesh().vertices[0].uv[1], 1.0f);
}

// Twice the area of each triangle, summed: a fan over a concave polygon overlaps itself and
// covers more than the polygon; ear clipping covers it exactly.
TEST_F(SharedMeshes, ConcavePolygonIsTriangulatedInsideItsOutline) {
  const Imported r = get("OBJ/concave_polygon.obj");
  ASSERT_TRUE(r.model);
  const MeshData& m = r.mesh();
  double triangle_area = 0;
  glm::dvec3 oriented(0.0);
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const glm::dvec3 a(v3(m.vertices[m.indices[t]].position)), b(v3(m.vertices[m.indices[t + 1]].position)),
        c(v3(m.vertices[m.indices[t + 2]].position));
    triangle_area += 0.5 * glm::length(glm::cross(b - a, c - a));
    oriented += 0.5 * glm::cross(b - a, c - a);
  }
  // All triangles wind one way: their oriented areas add up to their total area.
  EXPECT_NEAR(glm::length(oriented), triangle_area, 1e-6 * triangle_area);
}

// ---------------------------------------------------------------------------------------------
// Hand-written files for the cases the shared assets do not cover.

class MeshFiles : public ::testing::Test {
 protected:
  Imported run(const std::string& name, const std::string& content, ImportOptions options = {}) {
    dir_.write(name, content);
    return import_file(dir_.path(), name, options);
  }
  TempDir dir_;
};

TEST_F(MeshFiles, ObjCornerAttributesSplitVertices) {
  // Two triangles share the edge 1-3, but with different uvs on each side.
  const Imported r = run("seam.obj",
                         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                         "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\n"
                         "vn 0 0 1\n"
                         "f 1/1/1 2/2/1 3/3/1\nf 1/4/1 3/4/1 4/1/1\n");
  ASSERT_TRUE(r.model) << r.messages();
  const MeshData& m = r.mesh();
  EXPECT_EQ(triangles(m), 2u);
  EXPECT_EQ(m.vertices.size(), 6u) << "vertices 1 and 3 split by their uvs, 2 and 4 not shared";
  // vt 0 0 is the image's bottom-left; the pack's origin is top-left.
  EXPECT_FLOAT_EQ(m.vertices[0].uv[0], 0.0f);
  EXPECT_FLOAT_EQ(m.vertices[0].uv[1], 1.0f);
  for (const pack::Vertex& v : m.vertices) EXPECT_EQ(v3(v.normal), glm::vec3(0, 0, 1));
}

TEST_F(MeshFiles, ObjCornerNormalsGiveHardEdges) {
  // A roof: two quads meeting at a ridge, each corner with its face's normal.
  const Imported r = run("roof.obj",
                         "v 0 0 0\nv 0 0 1\nv 1 1 0\nv 1 1 1\nv 2 0 0\nv 2 0 1\n"
                         "vn -1 1 0\nvn 1 1 0\n"
                         "f 1//1 2//1 4//1 3//1\nf 3//2 4//2 6//2 5//2\n");
  ASSERT_TRUE(r.model) << r.messages();
  EXPECT_EQ(r.mesh().vertices.size(), 8u) << "the ridge's two vertices split by normal";
  expect_well_formed(r.mesh());
  for (const pack::Vertex& v : r.mesh().vertices) EXPECT_NEAR(std::fabs(v.normal[0]), std::sqrt(0.5f), 1e-6f);
}

TEST_F(MeshFiles, ObjIndicesOutOfRangeAreRefused) {
  for (const char* face : {"f 1 2 9", "f 0 1 2", "f -5 1 2", "f 1/7 2/1 3/1", "f 99999999999999999999 1 2"}) {
    const Imported r = run("bad.obj", std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n") + face + "\n");
    EXPECT_FALSE(r.model) << face;
    EXPECT_TRUE(r.diags.contains(Code::ModelRange) || r.diags.contains(Code::ModelMalformed)) << face << r.messages();
    EXPECT_NE(r.messages().find("bad.obj: line 5"), std::string::npos) << r.messages();
  }
  const Imported rel = run("rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
  ASSERT_TRUE(rel.model) << rel.messages();
  EXPECT_EQ(triangles(rel.mesh()), 1u);
}

TEST_F(MeshFiles, ObjMaterialFilesKeepToTheSceneFolder) {
  // The material file would escape the scene folder: refused like any path, never read.
  const Imported r = run("mat.obj", "mtllib ../../../etc/passwd\nusemtl x\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.diags.contains(Code::PathEscape)) << r.messages();
  EXPECT_NE(r.messages().find("mat.obj: mtllib"), std::string::npos) << r.messages();
}

TEST_F(MeshFiles, NonFiniteAndMalformedNumbersAreRefused) {
  EXPECT_TRUE(run("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").diags.contains(Code::ModelMalformed));
  EXPECT_TRUE(run("inf.obj", "v 1e39 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").diags.contains(Code::ModelMalformed));
  // OpenMesh would read the 4 after the '#' as a fourth corner.
  EXPECT_TRUE(
      run("hash.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3 # 4\n").diags.contains(Code::ModelMalformed));
  EXPECT_TRUE(run("note.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 # a note\n").model);
  EXPECT_TRUE(run("nan.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n").diags.contains(Code::ModelMalformed));
  EXPECT_TRUE(run("inf.stl",
                  "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex inf 0 0\nvertex 0 1 0\n"
                  "endloop\nendfacet\nendsolid\n")
                  .diags.contains(Code::ModelMalformed));
}

TEST_F(MeshFiles, NonManifoldFacesAreKept) {
  // Three triangles on one edge: OpenMesh can add only two and splits the third off.
  const Imported r = run("fin.obj", "v 0 0 0\nv 0 1 0\nv 1 0 0\nv -1 0 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  ASSERT_TRUE(r.model) << r.messages();
  EXPECT_EQ(triangles(r.mesh()), 3u);
  expect_well_formed(r.mesh(), false);
}

TEST_F(MeshFiles, NonManifoldFacesShareTheFileVertices) {
  // OpenMesh's reader split the third face's two vertices off (7 vertices); the file has 5 and
  // no attribute splits them, so the mesh has 5, smooth across the fin.
  const Imported r = run("fin.obj", "v 0 0 0\nv 0 1 0\nv 1 0 0\nv -1 0 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  ASSERT_TRUE(r.model) << r.messages();
  EXPECT_EQ(r.mesh().vertices.size(), 5u);
  EXPECT_EQ(triangles(r.mesh()), 3u);
}

TEST_F(MeshFiles, DegenerateFacesAreSkippedWithAWarning) {
  const Imported r = run("deg.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 1 3\n");
  ASSERT_TRUE(r.model) << r.messages();
  EXPECT_EQ(triangles(r.mesh()), 1u);
  EXPECT_TRUE(r.diags.contains(Code::ModelIgnored));
  // A face that repeats a vertex but still has three others is one OpenMesh would drop.
  const Imported rep = run("rep.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n5 0 1 3 1 2\n");
  EXPECT_TRUE(rep.diags.contains(Code::ModelDropped)) << rep.messages();
}

TEST_F(MeshFiles, HugePlyCountsAreRefusedBeforeAllocating) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 2147483648\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const Imported r = run("huge.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_TRUE(r.diags.contains(Code::ModelMalformed)) << r.messages();
  EXPECT_NE(r.messages().find("2147483648"), std::string::npos);
  // A binary face claiming 255 corners with 8 bytes left.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  bin += std::string(36, '\0') + "\xFF" + std::string(8, '\0');
  EXPECT_TRUE(run("short.ply", bin).diags.contains(Code::ModelMalformed));
}

TEST_F(MeshFiles, MalformedPlyHeadersAreRefused) {
  // Each of these makes OpenMesh's own header parser loop forever or read out of bounds.
  const char* kHeaders[] = {
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n",          // no end_header
      "ply\nproperty float x\nelement vertex 3\nend_header\n",                // property first
      "ply\nformat ascii\nelement vertex 3\nproperty float x\nend_header\n",  // no version
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",  // no z
  };
  for (const char* h : kHeaders) {
    const Imported r = run("h.ply", h);
    EXPECT_FALSE(r.model) << h;
    EXPECT_TRUE(r.diags.contains(Code::ModelMalformed)) << h << r.messages();
  }
}

TEST_F(MeshFiles, PlyFaceIndexOutOfRangeIsRefused) {
  const Imported r =
      run("oob.ply",
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  EXPECT_TRUE(r.diags.contains(Code::ModelRange)) << r.messages();
}

TEST_F(MeshFiles, BigEndianPlyWithDoublesAndExtraProperties) {
  std::string ply =
      "ply\nformat binary_big_endian 1.0\ncomment x\nelement vertex 3\nproperty double x\n"
      "property uchar red\nproperty double y\nproperty double z\nproperty float nx\nproperty float ny\n"
      "property float nz\nelement face 1\nproperty list uchar uint vertex_indices\nproperty uchar flags\n"
      "end_header\n";
  auto put = [&](const void* p, std::size_t n) {
    for (std::size_t i = n; i-- > 0;) ply += static_cast<const char*>(p)[i];  // big-endian on this host
  };
  const double pos[3][3] = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
  for (const auto& p : pos) {
    put(&p[0], 8);
    ply += '\x7f';
    put(&p[1], 8);
    put(&p[2], 8);
    const float n[3] = {0, 0, 3};  // not unit: normalised on import
    for (float f : n) put(&f, 4);
  }
  ply += '\x03';
  for (std::uint32_t i : {0u, 1u, 2u}) put(&i, 4);
  ply += '\x01';
  const Imported r = run("be.ply", ply);
  ASSERT_TRUE(r.model) << r.messages();
  ASSERT_EQ(r.mesh().vertices.size(), 3u);
  EXPECT_EQ(v3(r.mesh().vertices[1].position), glm::vec3(2, 0, 0));
  EXPECT_EQ(v3(r.mesh().vertices[1].normal), glm::vec3(0, 0, 1));
  // OpenMesh misreads face properties that come before the indices.
  const std::string flags_first =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty uchar flags\n"
      "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 3 0 1 2\n";
  EXPECT_TRUE(run("flags.ply", flags_first).diags.contains(Code::ModelUnsupported));
}

TEST_F(MeshFiles, BinaryStlWhoseCountDisagreesWithItsSize) {
  std::string stl(80, ' ');
  const std::uint32_t n = 5;  // but only one triangle follows
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl += std::string(50, '\0');
  const Imported r = run("short.stl", stl);
  EXPECT_TRUE(r.diags.contains(Code::ModelDropped)) << r.messages();
  EXPECT_NE(r.messages().find("declares 5 triangles"), std::string::npos) << r.messages();
}

TEST_F(MeshFiles, TextEncodingsAreChecked) {
  const Imported le = run("le.obj", std::string("\xFF\xFEv\0 \0", 6));
  EXPECT_TRUE(le.diags.contains(Code::ModelUnsupported));
  EXPECT_NE(le.messages().find("UTF-16 (little-endian)"), std::string::npos);
  const Imported bom = run("bom.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_TRUE(bom.model) << "a UTF-8 byte order mark is harmless: " << bom.messages();
}

TEST_F(MeshFiles, FileNormalsAreUsedOrComputed) {
  // A triangle facing +z whose file normals are zero (unusable) on one corner.
  const Imported r =
      run("n.ply",
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
          "property float nx\nproperty float ny\nproperty float nz\nelement face 1\n"
          "property list uchar int vertex_indices\nend_header\n"
          "0 0 0 1 0 0\n1 0 0 1 0 0\n0 1 0 0 0 0\n3 0 1 2\n");
  ASSERT_TRUE(r.model) << r.messages();
  const MeshData& m = r.mesh();
  EXPECT_EQ(v3(m.vertices[0].normal), glm::vec3(1, 0, 0)) << "the file's normal, however odd";
  EXPECT_EQ(v3(m.vertices[2].normal), glm::vec3(0, 0, 1)) << "computed from the triangle";
  // recompute_normals ignores the file's.
  ImportOptions o;
  o.recompute_normals = true;
  const Imported re = import_file(dir_.path(), "n.ply", o);
  ASSERT_TRUE(re.model);
  for (const pack::Vertex& v : re.mesh().vertices) EXPECT_EQ(v3(v.normal), glm::vec3(0, 0, 1));
}

// ---------------------------------------------------------------------------------------------
// The dispatcher.

TEST_F(MeshFiles, UnsupportedFormatsAreRefusedByExtension) {
  for (const char* name : {"hero.mdl", "scene.fbx", "thing.3ds", "x.dae", "noext"}) {
    const Imported r = run(name, "IDPO not a format we read");
    EXPECT_FALSE(r.model) << name;
    EXPECT_TRUE(r.diags.contains(Code::ModelFormat)) << name << r.messages();
    EXPECT_NE(r.messages().find("supported: .gltf .glb .obj .off .ply .stl"), std::string::npos) << r.messages();
  }
  EXPECT_NE(run("hero.mdl", "").messages().find(".mdl files are not supported"), std::string::npos);
}

TEST_F(MeshFiles, ExtensionsAreCaseInsensitiveAndContentDecidesForUnknownOnes) {
  EXPECT_TRUE(run("UP.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").model);
  EXPECT_TRUE(run("mesh.data", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").model);
  // OBJ has no signature: without its extension it is not guessed at.
  EXPECT_TRUE(run("mesh.txt", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").diags.contains(Code::ModelFormat));
}

TEST_F(MeshFiles, MissingFilesAreReportedByTheResolver) {
  const Imported r = import_file(dir_.path(), "absent.obj");
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.diags.contains(Code::FileNotFound)) << r.messages();
}

TEST_F(MeshFiles, PrimitivesAreOneMeshOnePartWithoutMaterial) {
  Diagnostics diags;
  SceneDesc scene;
  scene.root = dir_.path();
  ModelDesc model;
  model.name = "ball";
  model.primitive = PrimitiveDesc{};
  model.primitive->kind = PrimitiveDesc::Kind::Sphere;
  const PathPolicy policy = policy_for_scene(dir_.path() / "scene.yaml");
  ImportContext ctx{policy, {}, 64, {}, diags};
  const auto m = import_model(model, scene, ctx);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->meshes.size(), 1u);
  ASSERT_EQ(m->parts.size(), 1u);
  EXPECT_EQ(m->parts[0].material, -1);
  EXPECT_EQ(m->parts[0].transform, glm::mat4(1.0f));
  EXPECT_TRUE(m->materials.empty());
}

TEST_F(MeshFiles, UpAxisAndScaleTransformTheParts) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n";  // standing up along the file's +z
  ImportOptions o;
  o.up = ImportOptions::UpAxis::Z;
  o.scale = 2.0f;
  const Imported r = run("zup.obj", tri, o);
  ASSERT_TRUE(r.model) << r.messages();
  const glm::mat4& t = r.model->parts.at(0).transform;
  // (x, y, z) -> (x, z, -y), then scaled.
  EXPECT_EQ(glm::vec3(t * glm::vec4(0, 0, 1, 1)), glm::vec3(0, 2, 0));
  EXPECT_EQ(glm::vec3(t * glm::vec4(0, 1, 0, 1)), glm::vec3(0, 0, -2));
  EXPECT_EQ(glm::vec3(t * glm::vec4(1, 0, 0, 1)), glm::vec3(2, 0, 0));
  EXPECT_GT(glm::determinant(glm::mat3(t)), 0.0f) << "a proper rotation keeps the winding";
  // The vertices themselves are untouched; the default options leave the identity.
  EXPECT_EQ(v3(r.mesh().vertices[2].position), glm::vec3(0, 0, 1));
  EXPECT_EQ(run("yup.obj", tri).model->parts.at(0).transform, glm::mat4(1.0f));
}

TEST_F(MeshFiles, LargeObjFacesDropRepeatedCornersAsOpenMeshDoes) {
  // A convex 40-gon, once plain and once with corners repeated: OpenMesh keeps the first of
  // each, and so must the pre-pass, which marks vertices instead of searching large faces.
  std::string verts, plain = "f", repeated = "f";
  for (int i = 0; i < 40; ++i) {
    const double a = 6.283185307179586 * i / 40;
    char line[64];
    std::snprintf(line, sizeof line, "v %.6f %.6f 0\n", std::cos(a), std::sin(a));
    verts += line;
    plain += " " + std::to_string(i + 1);
    repeated += " " + std::to_string(i + 1) + (i % 7 == 3 ? " " + std::to_string(i / 2 + 1) : "");
  }
  const Imported a = run("plain.obj", verts + plain + "\n"), b = run("repeated.obj", verts + repeated + " 1\n");
  ASSERT_TRUE(a.model) << a.messages();
  ASSERT_TRUE(b.model) << b.messages();
  EXPECT_EQ(triangles(b.mesh()), 38u);
  ASSERT_EQ(a.mesh().vertices.size(), b.mesh().vertices.size());
  EXPECT_EQ(0, std::memcmp(a.mesh().vertices.data(), b.mesh().vertices.data(),
                           a.mesh().vertices.size() * sizeof(pack::Vertex)));
  EXPECT_EQ(a.mesh().indices, b.mesh().indices);
}

TEST_F(MeshFiles, ObjFacesMayComeBeforeAndBetweenTheirVertices) {
  // OpenMesh reads the faces from a stream of only the v and f lines; relative indices,
  // vt and vn parts, comments and other statements around them must not shift a corner.
  const Imported r = run("mix.obj",
                         "# a comment\no thing\nf 1/1 2/1 3/1\nv 0 0 0\nv 1 0 0\nvt 0 0\nusemtl m\nv 0 1 0\r\n"
                         "g part\nvn 0 0 1\nv 1 1 0\nf -3/-1/-1 -1/1/1 -2/-1/1 # a note\n");
  ASSERT_TRUE(r.model) << r.messages();
  const MeshData& m = r.mesh();
  ASSERT_EQ(triangles(m), 2u);
  const glm::vec3 expected[6] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(v3(m.vertices[m.indices[i]].position), expected[i]) << i;
}

TEST_F(MeshFiles, CornersShareAVertexOnlyWhenTheirAttributesAgree) {
  // A fan around vertex 1, whose uv alternates: two output vertices for it, each reused.
  const Imported r = run("fan.obj",
                         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 1 0\nv -1 0 0\n"
                         "vt 0 0\nvt 1 1\nvt 0.5 0.5\n"
                         "f 1/1 2/3 3/3\nf 1/2 3/3 4/3\nf 1/1 4/3 5/3\nf 1/2 5/3 6/3\n");
  ASSERT_TRUE(r.model) << r.messages();
  const MeshData& m = r.mesh();
  EXPECT_EQ(m.vertices.size(), 7u);
  EXPECT_EQ(m.indices, (std::vector<std::uint32_t>{0, 1, 2, 3, 2, 4, 0, 4, 5, 3, 5, 6}));
  EXPECT_EQ(v3(m.vertices[0].position), v3(m.vertices[3].position));
  EXPECT_NE(m.vertices[0].uv, m.vertices[3].uv);
}

TEST(KeyIndex, NumbersKeysInTheOrderTheyFirstAppear) {
  KeyIndex<2> index;
  for (std::uint32_t i = 0; i < 5000; ++i) {  // past several regrowths of the table
    const auto [number, added] = index.insert({i * 7919u, ~i});
    ASSERT_TRUE(added);
    ASSERT_EQ(number, i);
  }
  for (std::uint32_t i = 5000; i-- > 0;) {
    const auto [number, added] = index.insert({i * 7919u, ~i});
    ASSERT_FALSE(added);
    ASSERT_EQ(number, i);
  }
  EXPECT_EQ(index.size(), 5000u);
  EXPECT_TRUE(index.insert({0u, 0u}).second) << "a key is all of its words, not the first";
}

// The pre-pass's numbers must be exactly what the classic-locale istream they replace gives
// (OpenMesh reads the same text with one): which tokens are accepted, and each value's bits.
TEST(MeshNumbers, RealsAreAcceptedAndRoundedAsByAnIstream) {
  std::istringstream reference;
  reference.imbue(std::locale::classic());
  mesh_io::Numbers nums;
  std::size_t accepted = 0, differ = 0;
  auto check = [&](const std::string& token) {
    reference.clear();
    reference.str(token);
    float want = 0, got = 0;
    reference >> want;
    const bool ok = !reference.fail() && reference.eof();
    const bool same = nums.real(token, got) == ok &&
                      (!ok || std::bit_cast<std::uint32_t>(got) == std::bit_cast<std::uint32_t>(want));
    if (!same && ++differ <= 10) ADD_FAILURE() << "'" << token << "': the istream says " << ok << " " << want;
    accepted += ok;
  };
  for (const char* t : {"1", "-1", "+1", "1.", "-.5", ".5", "+.5", "1e3", "1E+3", "1e-3", "1.e5", "-0", "00012",
                        "1e-40", "1e-45", "1e-46", "1e-400", "0e999999", "1e0000000000000000000001",
                        "3.4028235e38", "3.40282357e38", "3.4028236e38", "1e39", "-1e39", "1.17549435e-38",
                        "0.1000000000000000055511151231257827", "16777217", "1.000000059604644775390625", "inf",
                        "-inf", "nan", "infinity", "0x1p3", "1e", "1e+", ".", "-", "+", "+-1", "-+1", "1.2.3",
                        "e5", ".e5", "1e5e", "1,5", "0.1f", "1d3", "3.1+e2", "", " 1", "1 "})
    check(t);
  std::mt19937 rng(1234);
  const char alphabet[] = "0123456789+-.eE";
  for (int i = 0; i < 20000; ++i) {
    std::string t(1 + rng() % 9, ' ');
    for (char& c : t) c = alphabet[rng() % 15];
    check(t);
    // Random floats printed with 1 to 12 significant digits: most of them need rounding.
    char buf[48];
    const auto bits = static_cast<std::uint32_t>(rng());
    std::snprintf(buf, sizeof buf, "%.*g", 1 + static_cast<int>(rng() % 12), double(std::bit_cast<float>(bits)));
    check(buf);
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(accepted, 20000u);
}

TEST_F(MeshFiles, OutputIsDeterministic) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nvt 0 0\nvt 1 1\n"
      "f 1/1 2/2 3/1 4/2\nf 1/1 2/1 5/2\nf 2/1 3/2 5/1\n";
  const Imported a = run("d.obj", obj), b = run("d.obj", obj);
  ASSERT_TRUE(a.model && b.model);
  ASSERT_EQ(a.mesh().vertices.size(), b.mesh().vertices.size());
  EXPECT_EQ(0, std::memcmp(a.mesh().vertices.data(), b.mesh().vertices.data(),
                           a.mesh().vertices.size() * sizeof(pack::Vertex)));
  EXPECT_EQ(a.mesh().indices, b.mesh().indices);
}

}  // namespace
}  // namespace diorama
