// The glTF importer against the sample models, hand-built documents for each feature, hostile
// URIs and damaged GLB files. The glTF-Validator corpus is gltf_corpus_test.cpp's.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "compiler/import/import.h"
#include "tests/gltf_test_util.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

using namespace gltf_test_util;
using Json = nlohmann::json;

using testing::read_bytes;

void write_bytes(const fs::path& p, std::span<const std::uint8_t> bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

// ---------------------------------------------------------------------------------------------
// Sample models

TEST(GltfSamples, CleanSamplesImportOrNameWhatIsUnsupported) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  for (const char* name :
       {"BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
        "BoxTextured-glTF-Embedded/BoxTextured.gltf",
        "AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
        "MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf", "SimpleMorph/glTF/SimpleMorph.gltf",
        "simple_skin/simple_skin.gltf", "simple_skin/quad_skin.glb", "cameras/Cameras.gltf",
        "textureTransform/TextureTransformTest.gltf"}) {
    const Result r = import_file(kAssets / "gltf" / name);
    EXPECT_TRUE(r.model || r.only_errors_in({Code::ModelUnsupported})) << name << "\n" << r.text();
    if (r.model) {
      EXPECT_FALSE(r.model->parts.empty()) << name;
      for (const ImportedPart& p : r.model->parts)
        ASSERT_LT(p.mesh, r.model->meshes.size()) << name;
    }
  }
}

// Skins, morph targets, animations and cameras are imported now: no "ignored" warning for them.
TEST(GltfSamples, MotionFeaturesNoLongerWarn) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  for (const char* name : {"AnimatedMorphCube/glTF/AnimatedMorphCube.gltf", "SimpleMorph/glTF/SimpleMorph.gltf",
                           "simple_skin/simple_skin.gltf", "simple_skin/quad_skin.glb"}) {
    const Result r = import_file(kAssets / "gltf" / name);
    ASSERT_TRUE(r.model) << name << "\n" << r.text();
    for (const char* ignored : {"skins are ignored", "morph targets are ignored", "animations are ignored"})
      EXPECT_FALSE(r.message_contains(ignored)) << name << "\n" << r.text();
    EXPECT_TRUE(!r.model->clips.empty() || !r.model->skins.empty()) << name;
  }
  // quad_skin.glb gives 12 influences per vertex: folded, with a warning.
  const Result quad = import_file(kAssets / "gltf/simple_skin/quad_skin.glb");
  EXPECT_TRUE(quad.diags.contains(Code::WeightsFolded)) << quad.text();
  const Result transform = import_file(kAssets / "gltf/textureTransform/TextureTransformTest.gltf");
  // KHR_texture_transform is read now (each texture's uv transform): no "ignored" warning.
  EXPECT_FALSE(transform.message_contains("'KHR_texture_transform' is ignored")) << transform.text();
  const Result cameras = import_file(kAssets / "gltf/cameras/Cameras.gltf");
  EXPECT_FALSE(cameras.message_contains("cameras are ignored")) << cameras.text();
  EXPECT_TRUE(cameras.message_contains("cameras[1]: orthographic cameras are not supported")) << cameras.text();
}

TEST(GltfSamples, BrokenSamplesAreRefused) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const struct {
    const char* file;
    Code code;
    const char* text;
  } cases[] = {
      {"IndexOutOfRange/IndexOutOfRange.gltf", Code::ModelRange, "vertices"},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf", Code::ModelRange, "vertices"},
      {"RecursiveNodes/RecursiveNodes.gltf", Code::ModelMalformed, "loop"},
      {"MissingBin/BoxTextured.gltf", Code::FileNotFound, ""},
  };
  for (const auto& c : cases) {
    const Result r = import_file(kAssets / "gltf" / c.file);
    EXPECT_FALSE(r.model) << c.file;
    EXPECT_TRUE(r.diags.contains(c.code)) << c.file << "\n" << r.text();
    EXPECT_TRUE(r.message_contains(c.text)) << c.file << "\n" << r.text();
  }
}

TEST(GltfBox, TheThreeContainersGiveTheSameModel) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Result a = import_file(kAssets / "gltf/BoxTextured-glTF/BoxTextured.gltf");
  const Result b = import_file(kAssets / "gltf/BoxTextured-glTF-Binary/BoxTextured.glb");
  const Result c = import_file(kAssets / "gltf/BoxTextured-glTF-Embedded/BoxTextured.gltf");
  for (const Result* r : {&a, &b, &c}) {
    ASSERT_TRUE(r->model) << r->text();
    ASSERT_EQ(r->model->meshes.size(), 1u);
    EXPECT_EQ(r->model->meshes[0].vertices.size(), 24u);
    EXPECT_EQ(r->model->meshes[0].indices.size(), 36u);
    ASSERT_EQ(r->model->parts.size(), 1u);
    ASSERT_EQ(r->model->materials.size(), 1u);
    ASSERT_EQ(r->model->images.size(), 1u);
    EXPECT_EQ(r->model->images[0].image.width, 211u);
    EXPECT_EQ(r->model->images[0].image.height, 211u);
  }
  for (const Result* r : {&b, &c}) {
    EXPECT_EQ(r->model->meshes[0].indices, a.model->meshes[0].indices);
    EXPECT_EQ(0, std::memcmp(r->model->meshes[0].vertices.data(),
                             a.model->meshes[0].vertices.data(), 24 * sizeof(pack::Vertex)));
    EXPECT_EQ(r->model->images[0].image.rgba, a.model->images[0].image.rgba);
  }
}

TEST(GltfBox, MaterialSamplerAndTransform) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const Result r = import_file(kAssets / "gltf/BoxTextured-glTF/BoxTextured.gltf");
  ASSERT_TRUE(r.model) << r.text();
  const ImportedModel& m = *r.model;
  EXPECT_EQ(m.materials[0].name, "Texture");
  EXPECT_EQ(m.materials[0].texture, 0);
  EXPECT_EQ(m.materials[0].base_color, glm::vec3(1.0f));
  EXPECT_EQ(m.images[0].name, "CesiumLogoFlat.png");
  EXPECT_EQ(m.images[0].wrap_s, pack::Wrap::MirroredRepeat);
  EXPECT_EQ(m.images[0].wrap_t, pack::Wrap::ClampToEdge);
  EXPECT_EQ(m.images[0].min_filter, pack::Filter::Nearest);  // NEAREST_MIPMAP_LINEAR
  EXPECT_EQ(m.images[0].mag_filter, pack::Filter::Linear);
  EXPECT_EQ(m.parts[0].material, 0);
  // The root node's matrix turns +y into -z.
  const glm::vec4 y = m.parts[0].transform * glm::vec4(0, 1, 0, 0);
  EXPECT_NEAR(y.z, -1.0f, 1e-6f);
  for (const pack::Vertex& v : m.meshes[0].vertices) {
    EXPECT_NEAR(std::hypot(v.normal[0], v.normal[1], v.normal[2]), 1.0, 1e-5);
  }
}

// ---------------------------------------------------------------------------------------------
// URIs: everything a glTF file names must stay inside the scene folder

struct UriCase {
  std::string uri;
  Code code;
};

// gtest would print a UriCase as its bytes (the string's heap pointer among them), so the names
// ctest records would change from run to run.
void PrintTo(const UriCase& c, std::ostream* os) { *os << '"' << c.uri << "\" -> " << info(c.code).id; }

class GltfUri : public ::testing::TestWithParam<std::tuple<bool, UriCase>> {};

TEST_P(GltfUri, IsRefused) {
  const auto& [as_image, c] = GetParam();
  TempDir dir;
  write_text(dir.root() / "outside.bin", std::string(64, 'x'));
  fs::create_directories(dir.scene() / "sub");
  write_text(dir.scene() / "inside.bin", std::string(64, 'x'));
  std::string uri = c.uri;
  if (uri == "<absolute>") uri = (dir.scene() / "inside.bin").string();
  Builder b = triangle();
  if (as_image) {
    b.doc()["images"] = Json::array({{{"uri", uri}}});
  } else {
    b.doc()["buffers"] = Json::array({{{"uri", uri}, {"byteLength", 4}}});
  }
  write_text(dir.scene() / "model.gltf", as_image ? b.text() : b.doc().dump());
  const Result r = import_at(dir.scene() / "model.gltf", dir.scene());
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.diags.contains(c.code)) << uri << "\n" << r.text();
  EXPECT_TRUE(r.message_contains(as_image ? "images[0].uri" : "buffers[0].uri")) << r.text();
}

INSTANTIATE_TEST_SUITE_P(
    Escapes, GltfUri,
    ::testing::Combine(::testing::Bool(),
                       ::testing::Values(UriCase{"../outside.bin", Code::PathEscape},
                                       UriCase{"../../etc/passwd", Code::PathEscape},
                                       UriCase{"%2E%2E/outside.bin", Code::PathEscape},
                                       UriCase{"sub/../../outside.bin", Code::PathEscape},
                                       UriCase{"/etc/passwd", Code::PathEscape},
                                       UriCase{"<absolute>", Code::PathEscape},
                                       UriCase{"file:///etc/passwd", Code::UriScheme},
                                       UriCase{"http://example.com/x.bin", Code::UriScheme},
                                       UriCase{"sub", Code::NotRegularFile},
                                       UriCase{"missing.bin", Code::FileNotFound},
                                       UriCase{"bad%zz.bin", Code::ModelMalformed})));

TEST(GltfUris, FifoIsNotOpened) {
  TempDir dir;
  ASSERT_EQ(::mkfifo((dir.scene() / "pipe.bin").c_str(), 0600), 0);
  Builder b = triangle();
  b.doc()["buffers"] = Json::array({{{"uri", "pipe.bin"}, {"byteLength", 4}}});
  write_text(dir.scene() / "model.gltf", b.doc().dump());
  const Result r = import_at(dir.scene() / "model.gltf", dir.scene());
  EXPECT_TRUE(r.diags.contains(Code::NotRegularFile)) << r.text();
}

// tinygltf decodes '+' as a space; URIs reach files through our own decoding only.
TEST(GltfUris, PercentEncodedNamesWithPlusSignsLoad) {
  TempDir dir;
  Builder b = triangle();
  write_bytes(dir.scene() / "a+b c.bin", b.bin());
  write_text(dir.scene() / "model.gltf", b.text_with_buffer_uri("a+b%20c.bin"));
  const Result r = import_at(dir.scene() / "model.gltf", dir.scene());
  ASSERT_TRUE(r.model) << r.text();
  EXPECT_EQ(r.model->meshes[0].vertices[1].position[0], 1.0f);
}

// ---------------------------------------------------------------------------------------------
// Limits and damaged files

std::string nested(std::size_t depth) { return std::string(depth, '[') + std::string(depth, ']'); }

TEST(GltfLimits, JsonNestingDepthIsCapped) {
  Builder b = triangle();
  b.doc()["extras"] = Json::parse(nested(80));
  const std::string text = b.text();
  const Result deep = import_text(text, 64);
  EXPECT_FALSE(deep.model);
  EXPECT_TRUE(deep.diags.contains(Code::ModelMalformed));
  EXPECT_TRUE(deep.message_contains("nests deeper than 64 levels")) << deep.text();
  const Result allowed = import_text(text, 100);
  EXPECT_TRUE(allowed.model) << allowed.text();
  // Brackets inside strings are text, not nesting.
  Builder s = triangle();
  s.doc()["extras"] = {{"note", nested(500)}};
  const Result in_string = import_text(s.text(), 64);
  EXPECT_TRUE(in_string.model) << in_string.text();
}

TEST(GltfGlb, TruncatedAtEveryLengthIsRefusedWithoutCrashing) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const std::vector<std::uint8_t> glb =
      read_bytes(kAssets / "gltf/BoxTextured-glTF-Binary/BoxTextured.glb");
  ASSERT_GT(glb.size(), 1000u);
  TempDir dir;
  const fs::path file = dir.scene() / "cut.glb";
  for (bool fix_length : {false, true}) {
    for (std::size_t n = 0; n < glb.size(); n += fix_length ? 1 : 7) {
      std::vector<std::uint8_t> cut(glb.begin(), glb.begin() + static_cast<std::ptrdiff_t>(n));
      // With the header's length patched, the damage is found deeper, in the chunks.
      if (fix_length && n >= 12) {
        for (int k = 0; k < 4; ++k)
          cut[8 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(n >> (8 * k));
      }
      write_bytes(file, cut);
      const Result r = import_at(file, dir.scene());
      ASSERT_FALSE(r.model) << "imported a GLB cut to " << n << " bytes";
      ASSERT_TRUE(r.diags.has_errors()) << n;
      ASSERT_FALSE(r.diags.contains(Code::Internal)) << n << "\n" << r.text();
    }
  }
}

TEST(GltfGlb, HeaderAndChunkDamageIsNamed) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const std::vector<std::uint8_t> glb =
      read_bytes(kAssets / "gltf/BoxTextured-glTF-Binary/BoxTextured.glb");
  TempDir dir;
  const fs::path file = dir.scene() / "bad.glb";
  auto check = [&](std::vector<std::uint8_t> bytes, const char* text) {
    write_bytes(file, bytes);
    const Result r = import_at(file, dir.scene());
    EXPECT_FALSE(r.model) << text;
    EXPECT_TRUE(r.message_contains(text)) << r.text();
  };
  auto version = glb;
  version[4] = 3;
  check(version, "version 3 is not 2");
  auto length = glb;
  length[8] ^= 1;
  check(length, "declares");
  auto unaligned = glb;
  unaligned[12] += 1;  // JSON chunk length
  check(unaligned, "not a multiple of 4");
  auto first = glb;
  first[16] = 'B';  // JSON chunk type
  check(first, "first chunk must be JSON");
  auto magic = glb;
  magic[0] = 'x';
  check(magic, "");  // no longer GLB: read as JSON text, which it is not
  write_bytes(file, magic);
  EXPECT_TRUE(import_at(file, dir.scene()).diags.contains(Code::ModelMalformed));
}

std::vector<std::uint8_t> make_glb(
    std::string json, char pad,
    std::vector<std::pair<std::uint32_t, std::vector<std::uint8_t>>> chunks) {
  do {
    json += pad;  // at least one, so the padding is always exercised
  } while (json.size() % 4);
  chunks.insert(chunks.begin(), {0x4E4F534Au, std::vector<std::uint8_t>(json.begin(), json.end())});
  std::vector<std::uint8_t> out;
  auto u32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  };
  u32(0x46546C67u);
  u32(2);
  u32(0);  // patched below
  for (const auto& [type, data] : chunks) {
    u32(static_cast<std::uint32_t>(data.size()));
    u32(type);
    out.insert(out.end(), data.begin(), data.end());
  }
  for (int k = 0; k < 4; ++k)
    out[8 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(out.size() >> (8 * k));
  return out;
}

TEST(GltfGlb, ChunkOrderAndPadding) {
  TempDir dir;
  const fs::path file = dir.scene() / "t.glb";
  Builder b = triangle();
  const std::string json = b.text();
  const std::vector<std::uint8_t> bin(4, 0);
  struct Case {
    std::vector<std::uint8_t> glb;
    const char* error;  // nullptr: imports
  } cases[] = {
      {make_glb(json, ' ', {}), nullptr},
      {make_glb(json, '\0', {}), nullptr},  // NUL padding, as some exporters write
      {make_glb(json, ' ', {{0x004E4942u, bin}}), nullptr},
      {make_glb(json, ' ', {{0x12345678u, bin}}), nullptr},  // unknown chunks are skipped
      {make_glb(json, ' ', {{0x12345678u, bin}, {0x004E4942u, bin}}), "must directly follow"},
      {make_glb(json, ' ', {{0x4E4F534Au, bin}}), "second JSON chunk"},
  };
  for (const Case& c : cases) {
    write_bytes(file, c.glb);
    const Result r = import_at(file, dir.scene());
    if (!c.error) {
      EXPECT_TRUE(r.model) << r.text();
    } else {
      EXPECT_FALSE(r.model);
      EXPECT_TRUE(r.message_contains(c.error)) << r.text();
    }
  }
}

TEST(GltfGlb, MutatedBytesNeverCrash) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  const std::vector<std::uint8_t> glb =
      read_bytes(kAssets / "gltf/BoxTextured-glTF-Binary/BoxTextured.glb");
  TempDir dir;
  const fs::path file = dir.scene() / "mutant.glb";
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::uint32_t>(state >> 33);
  };
  int imported = 0;
  for (int round = 0; round < 400; ++round) {
    std::vector<std::uint8_t> m = glb;
    for (int k = 0, flips = 1 + static_cast<int>(next() % 4); k < flips; ++k) {
      m[next() % m.size()] = static_cast<std::uint8_t>(next());
    }
    write_bytes(file, m);
    const Result r = import_at(file, dir.scene());
    ASSERT_FALSE(r.diags.contains(Code::Internal)) << round << "\n" << r.text();
    ASSERT_EQ(r.model.has_value(), !r.diags.has_errors()) << round << "\n" << r.text();
    imported += r.model.has_value();
  }
  EXPECT_GT(imported, 0);  // some flips land in harmless bytes (pixels, padding)
}

// ---------------------------------------------------------------------------------------------
// Features, one document each

TEST(GltfFeatures, WorldTransformsCompose) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int mesh = b.mesh({{"POSITION", pos}});
  const int child = b.node({{"mesh", mesh}, {"scale", {2, 2, 2}}});
  const int mat =
      b.node({{"mesh", mesh}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1}}});
  const int parent =
      b.node({{"translation", {10, 0, 0}},
              {"rotation", {0, 0, std::sqrt(0.5), std::sqrt(0.5)}},  // 90 deg about z
              {"children", {child, mat}}});
  b.scene({parent});
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->parts.size(), 2u);
  EXPECT_EQ(r.model->meshes.size(), 1u) << "nodes sharing a mesh share its MeshData";
  EXPECT_EQ(r.model->parts[0].mesh, r.model->parts[1].mesh);
  const glm::vec4 p =
      r.model->parts[0].transform * glm::vec4(1, 0, 0, 1);  // scaled, rotated, moved
  EXPECT_NEAR(p.x, 10.0f, 1e-5f);
  EXPECT_NEAR(p.y, 2.0f, 1e-5f);
  const glm::vec4 q =
      r.model->parts[1].transform * glm::vec4(0, 0, 0, 1);  // (5,6,7) rotated, moved
  EXPECT_NEAR(q.x, 10.0f - 6.0f, 1e-5f);
  EXPECT_NEAR(q.y, 5.0f, 1e-5f);
  EXPECT_NEAR(q.z, 7.0f, 1e-5f);
}

TEST(GltfFeatures, StripsAndFansBecomeTriangleLists) {
  for (int mode : {5, 6}) {
    Builder b;
    const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
    b.scene({b.node({{"mesh", b.mesh({{"POSITION", pos}}, std::nullopt, mode)}})});
    const Result r = import_text(b.text());
    ASSERT_TRUE(r.model) << r.text();
    const std::vector<std::uint32_t> expected = mode == 5
                                                    ? std::vector<std::uint32_t>{0, 1, 2, 2, 1, 3}
                                                    : std::vector<std::uint32_t>{1, 2, 0, 2, 3, 0};
    EXPECT_EQ(r.model->meshes[0].indices, expected) << mode;
  }
}

TEST(GltfFeatures, PointsAndLinesAreUnsupported) {
  for (int mode : {0, 1, 2, 3}) {
    Builder b;
    const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
    b.scene({b.node({{"mesh", b.mesh({{"POSITION", pos}}, std::nullopt, mode)}})});
    const Result r = import_text(b.text());
    EXPECT_FALSE(r.model);
    EXPECT_TRUE(r.diags.contains(Code::ModelUnsupported)) << r.text();
    EXPECT_TRUE(r.message_contains(mode == 0 ? "POINTS" : "LINE")) << r.text();
  }
}

TEST(GltfFeatures, RequiredExtensionsAreRefusedByName) {
  Builder b = triangle();
  b.doc()["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  b.doc()["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  const Result r = import_text(b.text());
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.diags.contains(Code::ModelUnsupported));
  EXPECT_TRUE(r.message_contains("KHR_draco_mesh_compression")) << r.text();
}

TEST(GltfFeatures, IndexedNormalsUvsAndComputedNormals) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int uv = b.accessor(std::vector<std::uint16_t>{0, 0, 65535, 0, 0, 65535}, 5123, "VEC2", 3,
                            {{"normalized", true}});
  const int idx = b.accessor(std::vector<std::uint16_t>{0, 1, 2, 0}, 5123, "SCALAR", 3);
  b.scene({b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv}}, idx)}})});
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  const MeshData& m = r.model->meshes[0];
  EXPECT_EQ(m.indices, (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_FLOAT_EQ(m.vertices[1].uv[0], 1.0f);
  EXPECT_FLOAT_EQ(m.vertices[2].uv[1], 1.0f);
  EXPECT_NEAR(m.vertices[0].normal[2], 1.0f, 1e-6f)
      << "computed from the counter-clockwise triangle";
  EXPECT_EQ(r.model->parts[0].material, -1);
}

TEST(GltfFeatures, SparsePositionsAreApplied) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.accessor(std::vector<std::uint8_t>{2, 0, 0, 0}, 5121, "SCALAR", 1);  // bufferView 1
  b.accessor(std::vector<float>{0, 3, 0}, 5126, "VEC3", 1);              // bufferView 2
  b.doc()["accessors"][pos]["sparse"] = {{"count", 1},
                                         {"indices", {{"bufferView", 1}, {"componentType", 5121}}},
                                         {"values", {{"bufferView", 2}}}};
  b.doc()["accessors"][pos]["max"] = {1, 3, 0};
  b.scene({b.node({{"mesh", b.mesh({{"POSITION", pos}})}})});
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  EXPECT_EQ(r.model->meshes[0].vertices[2].position[1], 3.0f);
}

// Indices without a bufferView are zeros overridden by sparse data; tinygltf refuses them,
// so the importer reads them itself.
TEST(GltfFeatures, SparseIndicesWithoutABufferView) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int sparse_at = b.accessor(std::vector<std::uint8_t>{1, 2, 0, 0}, 5121, "SCALAR", 2);
  const int sparse_values = b.accessor(std::vector<std::uint16_t>{1, 2}, 5123, "SCALAR", 2);
  b.doc()["accessors"].push_back(
      {{"componentType", 5123},
       {"type", "SCALAR"},
       {"count", 3},
       {"sparse",
        {{"count", 2},
         {"indices",
          {{"bufferView", b.doc()["accessors"][sparse_at]["bufferView"]}, {"componentType", 5121}}},
         {"values", {{"bufferView", b.doc()["accessors"][sparse_values]["bufferView"]}}}}}});
  const int idx = static_cast<int>(b.doc()["accessors"].size() - 1);
  b.scene({b.node({{"mesh", b.mesh({{"POSITION", pos}}, idx)}})});
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  EXPECT_EQ(r.model->meshes[0].indices, (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST(GltfFeatures, SparseIndicesMustIncrease) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.accessor(std::vector<std::uint8_t>{2, 1, 0, 0}, 5121, "SCALAR", 2);
  b.accessor(std::vector<float>{0, 3, 0, 0, 4, 0}, 5126, "VEC3", 2);
  b.doc()["accessors"][pos]["sparse"] = {{"count", 2},
                                         {"indices", {{"bufferView", 1}, {"componentType", 5121}}},
                                         {"values", {{"bufferView", 2}}}};
  b.scene({b.node({{"mesh", b.mesh({{"POSITION", pos}})}})});
  const Result r = import_text(b.text());
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.diags.contains(Code::ModelRange));
  EXPECT_TRUE(r.message_contains("not above the one before")) << r.text();
}

// glTF lets a channel leave its target node out (for extensions); tinygltf 2.7 does not, so
// animations never reach it: the import reads them from the validated JSON. Such a channel
// drives nothing, and its clip is kept (empty) under its name.
TEST(GltfFeatures, AnimationsTinygltfWouldRefuseStillImport) {
  Builder b = triangle();
  const int times =
      b.accessor(std::vector<float>{0, 1}, 5126, "SCALAR", 2, {{"min", {0}}, {"max", {1}}});
  const int values = b.accessor(std::vector<float>{0, 0, 0, 1, 1, 1}, 5126, "VEC3", 2);
  b.doc()["animations"] = Json::array(
      {{{"samplers", Json::array({{{"input", times}, {"output", values}}})},
        {"channels", Json::array({{{"sampler", 0}, {"target", {{"path", "translation"}}}}})}}});
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  ASSERT_EQ(r.model->clips.size(), 1u);
  EXPECT_EQ(r.model->clips[0].name, "animation 0");
  EXPECT_TRUE(r.model->clips[0].channels.empty());
}

TEST(GltfFeatures, AccessorsOfUnknownTypeAreFineUnlessUsed) {
  Builder b = triangle();
  b.doc()["accessors"].push_back({{"componentType", 5126}, {"type", "VEC5"}, {"count", 1}});
  const Result unused = import_text(b.text());
  EXPECT_TRUE(unused.model) << unused.text();
  b.doc()["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1;
  const Result used = import_text(b.text());
  EXPECT_FALSE(used.model);
  EXPECT_TRUE(used.message_contains("attributes.NORMAL: accessors[1] has no valid type"))
      << used.text();
}

TEST(GltfFeatures, RangeErrorsNameTheFileAndPlace) {
  Builder b = triangle();
  b.doc()["accessors"][0]["count"] = 40;  // 40 x 12 bytes in a 36-byte view
  const Result r = import_text(b.text());
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.diags.contains(Code::ModelRange));
  EXPECT_TRUE(r.message_contains(
      "model.gltf: accessors[0]: byteOffset 0 + 40 x 12 bytes exceeds bufferView 0 (36 bytes)"))
      << r.text();

  Builder i;
  const int pos = i.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int idx = i.accessor(std::vector<std::uint16_t>{0, 1, 7, 0}, 5123, "SCALAR", 3);
  i.scene({i.node({{"mesh", i.mesh({{"POSITION", pos}}, idx)}})});
  const Result oob = import_text(i.text());
  EXPECT_FALSE(oob.model);
  EXPECT_TRUE(oob.diags.contains(Code::ModelRange));
  EXPECT_TRUE(oob.message_contains("element 2 is 7, but there are only 3 vertices")) << oob.text();
}

TEST(GltfFeatures, NonFinitePositionsAreRefused) {
  Builder b;
  const int pos = b.accessor(std::vector<float>{0, 0, 0, NAN, 0, 0, 0, 1, 0}, 5126, "VEC3", 3,
                             {{"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
  b.scene({b.node({{"mesh", b.mesh({{"POSITION", pos}})}})});
  const Result r = import_text(b.text());
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.message_contains("accessors[0]: component 3 is not a finite float")) << r.text();
}

TEST(GltfFeatures, SecondUvSetWarnsAndIsUsed) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int uv0 = b.accessor(std::vector<float>(6, 0.0f), 5126, "VEC2", 3);
  const int uv1 = b.accessor(std::vector<float>{0, 0, 0.5f, 0, 0, 0.5f}, 5126, "VEC2", 3);
  const int mesh = b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}});
  b.doc()["meshes"][mesh]["primitives"][0]["material"] = 0;
  b.doc()["materials"] = Json::array({{{"pbrMetallicRoughness",
                                        {{"baseColorFactor", {0.5, 0.25, 1, 1}},
                                         {"baseColorTexture", {{"index", 0}, {"texCoord", 1}}}}}}});
  // A 1x1 PNG.
  b.doc()["images"] = Json::array(
      {{{"uri",
         "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVQYV2P4z/"
         "AfAAQAAf+I0P3MAAAAAElFTkSuQmCC"}}});
  b.doc()["textures"] = Json::array({{{"source", 0}}});
  b.scene({b.node({{"mesh", mesh}})});
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  EXPECT_TRUE(r.message_contains("TEXCOORD_1")) << r.text();
  EXPECT_FLOAT_EQ(r.model->meshes[0].vertices[1].uv[0], 0.5f);
  ASSERT_EQ(r.model->materials.size(), 1u);
  EXPECT_EQ(r.model->materials[0].base_color, glm::vec3(0.5f, 0.25f, 1.0f));
  EXPECT_EQ(r.model->images.at(0).image.width, 1u);
}

TEST(GltfFeatures, ImagesOtherThanPngOrJpegMatterOnlyWhenUsed) {
  Builder b = triangle();
  b.doc()["images"] =
      Json::array({{{"uri", "data:image/png;base64," + base64(std::vector<std::uint8_t>(16, 7))}}});
  const Result unused = import_text(b.text());
  EXPECT_TRUE(unused.model) << unused.text();
  EXPECT_TRUE(
      unused.message_contains("images[0]: image 0 is neither PNG nor JPEG; it is not decoded"))
      << unused.text();
  b.doc()["textures"] = Json::array({{{"source", 0}}});
  b.doc()["materials"] =
      Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.doc()["meshes"][0]["primitives"][0]["material"] = 0;
  b.doc()["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] =
      b.accessor(std::vector<float>(6, 0.0f), 5126, "VEC2", 3);
  const Result used = import_text(b.text());
  EXPECT_FALSE(used.model);
  EXPECT_TRUE(used.diags.contains(Code::ImageFormat)) << used.text();
}

TEST(GltfFeatures, NodeGraphMustBeAForest) {
  Builder b = triangle();
  b.doc()["nodes"].push_back({{"children", {0}}});
  b.doc()["nodes"].push_back({{"children", {0}}});
  const Result two_parents = import_text(b.text());
  EXPECT_FALSE(two_parents.model);
  EXPECT_TRUE(two_parents.message_contains("already has the parent")) << two_parents.text();
}

// Sizes that a quadratic check would not finish (ctest's timeout catches a regression).
TEST(GltfFeatures, LargeGraphsAreCheckedInLinearTime) {
  constexpr int kNodes = 50000;
  Builder b = triangle();
  Json& nodes = b.doc()["nodes"];
  nodes[0]["children"] = {1};
  std::vector<int> joints;
  // The most joints a skin may have, spread along the chain, each checked against the skeleton.
  for (int i = 1; i < kNodes; ++i) {
    nodes.push_back(i + 1 < kNodes ? Json{{"children", {i + 1}}} : Json::object());
    if (i % (kNodes / static_cast<int>(pack::kMaxSkinJoints)) == 0 && joints.size() < pack::kMaxSkinJoints)
      joints.push_back(i);
  }
  b.doc()["skins"] = Json::array({{{"joints", joints}, {"skeleton", 0}}});
  const Result chain = import_text(b.text());
  ASSERT_TRUE(chain.model) << chain.text();
  EXPECT_FALSE(chain.diags.has_errors()) << chain.text();

  std::vector<int> kids;
  for (int i = 1; i < kNodes; ++i) kids.push_back(i);
  kids.push_back(1);
  Builder d = triangle();
  d.doc()["nodes"].push_back({{"children", kids}});
  for (int i = 1; i < kNodes; ++i) d.doc()["nodes"].push_back(Json::object());
  const Result dup = import_text(d.text());
  EXPECT_FALSE(dup.model);
  EXPECT_TRUE(dup.message_contains("lists nodes[1] twice")) << dup.text();
}

TEST(GltfFeatures, WithoutScenesEveryRootNodeIsImported) {
  Builder b = triangle();
  b.doc().erase("scenes");
  b.doc().erase("scene");
  const Result r = import_text(b.text());
  ASSERT_TRUE(r.model) << r.text();
  EXPECT_EQ(r.model->parts.size(), 1u);
  EXPECT_TRUE(r.message_contains("no scene")) << r.text();
}

TEST(GltfFeatures, NothingToDrawIsEmpty) {
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const Result r = import_text(b.text());
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.diags.contains(Code::ModelEmpty)) << r.text();
}

}  // namespace
}  // namespace diorama
