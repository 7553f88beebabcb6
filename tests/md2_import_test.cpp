// The MD2 importer: the shared Quake 2 characters import with their frames, clips and skin
// (checked against values read from the files' bytes here, not by the importer), and hostile
// files (counts past the end, offsets into the header, indices out of range, names without a
// NUL, zero frames, every truncation of a small valid file) are refused with a located error
// and a stable code.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>

#include "tests/quake_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::import_quake;
using testing::TempDir;
using testing::Writer;

std::uint32_t le16(const std::vector<std::uint8_t>& b, std::size_t at) { return b[at] | std::uint32_t(b[at + 1]) << 8; }
std::uint32_t le32(const std::vector<std::uint8_t>& b, std::size_t at) { return le16(b, at) | le16(b, at + 2) << 16; }
float lef(const std::vector<std::uint8_t>& b, std::size_t at) {
  const std::uint32_t u = le32(b, at);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
glm::vec3 v3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

// The share of triangles whose counter-clockwise normal agrees with their vertex normals.
double facing_share(const MeshData& m) {
  std::size_t agree = 0, total = 0;
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const auto p = [&](int k) { return v3(m.vertices[m.indices[t + std::size_t(k)]].position); };
    const auto n = [&](int k) { return v3(m.vertices[m.indices[t + std::size_t(k)]].normal); };
    const glm::vec3 g = glm::cross(p(1) - p(0), p(2) - p(0));
    if (glm::length(g) < 1e-9f) continue;
    ++total;
    agree += glm::dot(g, n(0) + n(1) + n(2)) > 0.0f;
  }
  return total ? double(agree) / double(total) : 0.0;
}

struct Expected {
  const char* file;
  std::vector<std::pair<std::string, int>> clips;  // name, frame count
};

const std::vector<std::pair<std::string, int>> kQuake2Clips = {
    {"stand", 40}, {"run", 6},    {"attack", 8}, {"pain", 12},   {"jump", 6},    {"flip", 12},
    {"salute", 11}, {"taunt", 17}, {"wave", 11},  {"point", 12}, {"crstnd", 19}, {"crwalk", 6},
    {"crattak", 9}, {"crpain", 4}, {"crdeath", 5}, {"death", 20}};

class Md2RealFiles : public ::testing::TestWithParam<const char*> {};

TEST_P(Md2RealFiles, FramesTrianglesClipsAndBoundsMatchTheFile) {
  DIORAMA_NEED_SHARED_ASSETS("md2");
  const fs::path dir = testing::shared_assets() / "md2";
  const std::vector<std::uint8_t> raw = testing::read_bytes(dir / GetParam());
  ASSERT_GE(raw.size(), 68u);
  const std::uint32_t num_xyz = le32(raw, 24), num_tris = le32(raw, 32), num_frames = le32(raw, 40);
  const std::uint32_t ofs_tris = le32(raw, 52), ofs_frames = le32(raw, 56), framesize = le32(raw, 16);
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t t = 0; t < num_tris; ++t)
    for (int c = 0; c < 3; ++c) pairs.insert({le16(raw, ofs_tris + t * 12 + 2 * c), le16(raw, ofs_tris + t * 12 + 6 + 2 * c)});

  const auto r = import_quake(dir, GetParam());
  ASSERT_TRUE(r.model) << r.messages();
  const ImportedModel& m = *r.model;
  ASSERT_EQ(m.meshes.size(), 1u);
  const MeshData& mesh = m.meshes[0];
  EXPECT_EQ(mesh.frames.size(), num_frames);
  EXPECT_EQ(num_frames, 198u);
  EXPECT_EQ(mesh.indices.size(), std::size_t(num_tris) * 3);
  EXPECT_EQ(mesh.vertices.size(), pairs.size());  // one vertex per (xyz, st) pair
  EXPECT_TRUE(mesh.has_uvs);
  for (const MeshData::Frame& f : mesh.frames) {
    ASSERT_EQ(f.positions.size(), mesh.vertices.size());
    ASSERT_EQ(f.normals.size(), mesh.vertices.size());
    for (const glm::vec3& n : f.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
  }
  EXPECT_EQ(mesh.frames[0].name.substr(0, 5), "stand");
  EXPECT_EQ(mesh.frames[197].name.substr(0, 5), "death");

  // Frame 0's scale * byte + translate of the first triangle's first vertex, in our axes.
  const std::uint32_t xyz0 = le16(raw, ofs_tris);
  glm::vec3 q;
  for (int i = 0; i < 3; ++i) q[i] = float(raw[ofs_frames + 40 + xyz0 * 4 + std::size_t(i)]) * lef(raw, ofs_frames + 4 * std::size_t(i)) + lef(raw, ofs_frames + 12 + 4 * std::size_t(i));
  const glm::vec3 ours = v3(mesh.vertices[mesh.indices[0]].position);
  EXPECT_NEAR(ours.x, q.y, 1e-4f);
  EXPECT_NEAR(ours.y, q.z, 1e-4f);
  EXPECT_NEAR(ours.z, q.x, 1e-4f);
  (void)framesize;

  // Upright: y (Quake's z) is the tallest extent, about a Quake player's 56 units.
  glm::vec3 lo, hi;
  mesh_bounds(mesh, lo, hi);
  const glm::vec3 extent = hi - lo;
  EXPECT_GT(extent.y, 40.0f);
  EXPECT_LT(extent.y, 70.0f);
  EXPECT_GT(extent.y, extent.x);
  EXPECT_GT(extent.y, extent.z);
  // Front faces counter-clockwise: nearly every triangle agrees with the file's normals
  // (a few slivers on a character do not).
  EXPECT_GT(facing_share(mesh), 0.97);

  ASSERT_EQ(m.clips.size(), kQuake2Clips.size());
  std::uint32_t first = 0;
  for (std::size_t i = 0; i < m.clips.size(); ++i) {
    const ImportedClip& c = m.clips[i];
    const std::string expected_name = i == 14 && std::string(GetParam()) == "sydney.md2" ? "crdeth" : kQuake2Clips[i].first;
    EXPECT_EQ(c.name, expected_name);
    const auto frames = static_cast<std::uint32_t>(kQuake2Clips[i].second);
    ASSERT_EQ(c.channels.size(), 1u);
    const ImportedChannel& ch = c.channels[0];
    EXPECT_EQ(ch.node, -1);
    EXPECT_EQ(ch.path, pack::ChannelPath::VertexFrame);
    EXPECT_EQ(ch.sampler.interpolation, pack::Interpolation::Linear);
    EXPECT_EQ(ch.sampler.components, 1);
    ASSERT_EQ(ch.sampler.times.size(), frames + 1) << c.name;
    ASSERT_EQ(ch.sampler.values.size(), frames + 1);
    for (std::uint32_t k = 0; k < frames; ++k) {
      EXPECT_FLOAT_EQ(ch.sampler.times[k], float(k) / 10.0f);
      EXPECT_EQ(ch.sampler.values[k], float(first + k));
    }
    // The last key, at frames / fps, goes back to the first frame: the loop blends round.
    EXPECT_FLOAT_EQ(ch.sampler.times[frames], float(frames) / 10.0f);
    EXPECT_EQ(ch.sampler.values[frames], float(first));
    EXPECT_EQ(c.frame_rate, 10.0f);
    first += frames;
  }
  EXPECT_EQ(first, num_frames);
  (void)num_xyz;
}

INSTANTIATE_TEST_SUITE_P(Shared, Md2RealFiles, ::testing::Values("faerie.md2", "sydney.md2"));

TEST(Md2Import, TheSkinNamedAfterTheModelIsItsTextureWhenTheFileNamesNone) {
  DIORAMA_NEED_SHARED_ASSETS("md2");
  const fs::path dir = testing::shared_assets() / "md2";
  const auto sydney = import_quake(dir, "sydney.md2");
  ASSERT_TRUE(sydney.model) << sydney.messages();
  ASSERT_EQ(sydney.model->images.size(), 1u);
  EXPECT_EQ(sydney.model->images[0].name, "sydney.bmp");
  EXPECT_EQ(sydney.model->images[0].image.width, 308u);
  EXPECT_EQ(sydney.model->images[0].image.height, 193u);
  ASSERT_EQ(sydney.model->parts.size(), 1u);
  const int material = sydney.model->parts[0].material;
  ASSERT_GE(material, 0);
  EXPECT_EQ(sydney.model->materials[std::size_t(material)].texture, 0);
  EXPECT_TRUE(sydney.diags.items().empty()) << sydney.messages();
  // faerie.md2's skin is faerie2.bmp: not its name, so no texture and no warning (a scene
  // gives it one through a material).
  const auto faerie = import_quake(dir, "faerie.md2");
  ASSERT_TRUE(faerie.model) << faerie.messages();
  EXPECT_TRUE(faerie.model->images.empty());
  EXPECT_EQ(faerie.model->parts[0].material, -1);
  EXPECT_TRUE(faerie.diags.items().empty()) << faerie.messages();
}

TEST(Md2Import, FrameRateOptionSetsTheClipRate) {
  DIORAMA_NEED_SHARED_ASSETS("md2");
  ImportOptions options;
  options.frame_rate = 25.0f;
  const auto r = import_quake(testing::shared_assets() / "md2", "faerie.md2", options);
  ASSERT_TRUE(r.model) << r.messages();
  const ImportedSampler& s = r.model->clips.at(0).channels.at(0).sampler;
  EXPECT_FLOAT_EQ(s.times.back(), 40.0f / 25.0f);
  EXPECT_EQ(r.model->clips[0].frame_rate, 25.0f);
}

// --- Crafted files ---------------------------------------------------------------------------

// A valid MD2: a 4x4 skin, 4 vertices, 4 st, 2 triangles, frames "run1" and "run2" (and more
// when asked), one skin name.
struct Md2 {
  std::string skin = "models/monsters/x/skin.pcx";
  std::vector<std::string> frames = {"run1", "run2"};
  Writer build() const {
    Writer w;
    const std::uint32_t xyz = 4, st = 4, tris = 2, skins = 1;
    const std::uint32_t framesize = 40 + 4 * xyz;
    const std::uint32_t ofs_skins = 68, ofs_st = ofs_skins + 64 * skins, ofs_tris = ofs_st + 4 * st;
    const std::uint32_t ofs_frames = ofs_tris + 12 * tris, ofs_glcmds = ofs_frames + framesize * std::uint32_t(frames.size());
    const std::uint32_t ofs_end = ofs_glcmds + 4;
    w.text("IDP2", 4);
    for (std::uint32_t v : {8u, 4u, 4u, framesize, skins, xyz, st, tris, 1u, std::uint32_t(frames.size()), ofs_skins, ofs_st,
                            ofs_tris, ofs_frames, ofs_glcmds, ofs_end})
      w.u32(v);
    w.text(skin, 64);
    for (std::uint32_t s : {0u, 0u, 4u, 0u, 4u, 4u, 0u, 4u}) w.u16(s);
    // Two triangles of a square in Quake's x-z plane (a wall facing -y, Quake's right),
    // listed clockwise seen from there, as Quake 2 does.
    for (std::uint32_t i : {0u, 2u, 1u, 0u, 2u, 1u, 0u, 3u, 2u, 0u, 3u, 2u}) w.u16(i);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      for (float s : {1.0f, 1.0f, 1.0f}) w.f32(s);
      for (float t : {0.0f, 0.0f, float(f)}) w.f32(t);  // frame f is raised by f units
      w.text(frames[f], 16);
      // Vertex normal index 100 is (0, -1, 0) in Quake's axes (facing -y).
      const std::uint8_t v[4][3] = {{0, 0, 0}, {10, 0, 0}, {10, 0, 10}, {0, 0, 10}};
      for (const auto& p : v) w.u8(p[0]), w.u8(p[1]), w.u8(p[2]), w.u8(104);
    }
    w.u32(0);
    return w;
  }
};

// A 4x4 8-bit PCX, every pixel palette entry 1, which is pure red.
std::string tiny_pcx() {
  Writer w;
  w.u8(0x0A), w.u8(5), w.u8(1), w.u8(8);
  w.u16(0), w.u16(0), w.u16(3), w.u16(3), w.u16(72), w.u16(72);
  w.text("", 48);
  w.u8(0), w.u8(1), w.u16(4), w.u16(1), w.u16(0), w.u16(0);
  w.text("", 54);
  for (int i = 0; i < 4; ++i) w.u8(0xC4), w.u8(1);
  w.u8(0x0C);
  for (int i = 0; i < 256; ++i) w.u8(i == 1 ? 255 : 0), w.u8(0), w.u8(0);
  return w.str();
}

TEST(Md2Crafted, ASmallValidFileDecodes) {
  TempDir dir;
  dir.write("m.md2", Md2{}.build().str());
  const auto r = import_quake(dir.path(), "m.md2");
  ASSERT_TRUE(r.model) << r.messages();
  const MeshData& mesh = r.model->meshes.at(0);
  ASSERT_EQ(mesh.frames.size(), 2u);
  EXPECT_EQ(mesh.indices.size(), 6u);
  EXPECT_EQ(mesh.vertices.size(), 4u);
  // Quake (10, 0, 10) is (0, 10, 10) in ours; frame 1 is one unit higher.
  bool found = false;
  for (std::size_t v = 0; v < 4; ++v) {
    if (mesh.frames[0].positions[v] == glm::vec3(0, 10, 10)) {
      found = true;
      EXPECT_EQ(mesh.frames[1].positions[v], glm::vec3(0, 11, 10));
      EXPECT_FLOAT_EQ(mesh.vertices[v].uv[0], 1.0f);
      EXPECT_FLOAT_EQ(mesh.vertices[v].uv[1], 1.0f);
    }
    // Normal 104 of the table, (0, -1, 0) in Quake's axes, is -x in ours.
    EXPECT_EQ(mesh.frames[0].normals[v], glm::vec3(-1, 0, 0));
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(facing_share(mesh), 1.0);
  ASSERT_EQ(r.model->clips.size(), 1u);
  EXPECT_EQ(r.model->clips[0].name, "run");
  EXPECT_EQ(r.model->clips[0].channels[0].sampler.times, (std::vector<float>{0.0f, 0.1f, 0.2f}));
  EXPECT_EQ(r.model->clips[0].channels[0].sampler.values, (std::vector<float>{0, 1, 0}));
  // The skin is nowhere: a warning naming it, and no texture.
  EXPECT_TRUE(r.diags.contains(Code::ModelIgnored)) << r.messages();
  EXPECT_NE(r.messages().find("models/monsters/x/skin.pcx"), std::string::npos) << r.messages();
  EXPECT_TRUE(r.model->images.empty());
}

TEST(Md2Crafted, TheSkinIsFoundByItsQuakePathOrNextToTheModel) {
  for (const std::string place : {"models/monsters/x/skin.pcx", "skin.pcx"}) {
    TempDir dir;
    dir.write("m.md2", Md2{}.build().str());
    dir.write(place, tiny_pcx());
    const auto r = import_quake(dir.path(), "m.md2");
    ASSERT_TRUE(r.model) << r.messages();
    EXPECT_FALSE(r.diags.contains(Code::ModelIgnored)) << r.messages();
    ASSERT_EQ(r.model->images.size(), 1u) << place;
    const Image& img = r.model->images[0].image;
    EXPECT_EQ(img.width, 4u);
    EXPECT_EQ(img.rgba[0], 255);
    EXPECT_EQ(img.rgba[1], 0);
    EXPECT_EQ(r.model->materials.at(std::size_t(r.model->parts[0].material)).texture, 0);
  }
}

TEST(Md2Crafted, ASkinNameThatLeavesTheFolderIsNotRead) {
  TempDir dir;
  Md2 md2;
  md2.skin = "../../../../../../etc/passwd";
  dir.write("sub/m.md2", md2.build().str());
  const auto r = import_quake(dir.path() / "sub", "m.md2");
  ASSERT_TRUE(r.model) << r.messages();
  EXPECT_TRUE(r.diags.contains(Code::ModelIgnored));
  EXPECT_TRUE(r.model->images.empty());
}

TEST(Md2Crafted, SameFrameNamesGiveTheSameClipsSoACharacterAndItsWeaponShareAClock) {
  TempDir dir;
  Md2 character, weapon;
  character.frames = weapon.frames = {"stand01", "stand02", "stand03", "run1", "run2"};
  weapon.skin = "weapon.pcx";
  dir.write("tris.md2", character.build().str());
  dir.write("weapon.md2", weapon.build().str());
  const auto a = import_quake(dir.path(), "tris.md2"), b = import_quake(dir.path(), "weapon.md2");
  ASSERT_TRUE(a.model && b.model);
  ASSERT_EQ(a.model->clips.size(), 2u);
  ASSERT_EQ(b.model->clips.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a.model->clips[i].name, b.model->clips[i].name);
    EXPECT_EQ(a.model->clips[i].channels[0].sampler.times, b.model->clips[i].channels[0].sampler.times);
    EXPECT_EQ(a.model->clips[i].channels[0].sampler.values, b.model->clips[i].channels[0].sampler.values);
  }
  EXPECT_EQ(a.model->clips[1].channels[0].sampler.values, (std::vector<float>{3, 4, 3}));
}

TEST(Md2Crafted, AnExtensionlessFileIsRecognisedByItsIdent) {
  TempDir dir;
  dir.write("model", Md2{}.build().str());
  const auto r = import_quake(dir.path(), "model");
  ASSERT_TRUE(r.model) << r.messages();
  EXPECT_EQ(r.model->meshes.at(0).frames.size(), 2u);
}

struct Hostile {
  const char* name;
  std::function<void(Writer&)> damage;
  const char* code;
  const char* message;  // part of the message: the field and what is wrong
};

class Md2Hostile : public ::testing::TestWithParam<Hostile> {};

TEST_P(Md2Hostile, IsRefusedWithALocatedError) {
  TempDir dir;
  Writer w = Md2{}.build();
  GetParam().damage(w);
  dir.write("m.md2", w.str());
  const auto r = import_quake(dir.path(), "m.md2");
  EXPECT_FALSE(r.model);
  EXPECT_EQ(r.error_code(), GetParam().code) << r.messages();
  EXPECT_NE(r.messages().find(GetParam().message), std::string::npos) << r.messages();
  EXPECT_NE(r.messages().find("scene.yaml:3:5: error"), std::string::npos) << r.messages();
}

// Offsets in the crafted file: skins 68, st 132, tris 148, frames 172 (56 bytes each), glcmds 284.
INSTANTIATE_TEST_SUITE_P(
    Md2, Md2Hostile,
    ::testing::Values(
        Hostile{"BadIdent", [](Writer& w) { w.b[3] = 'X'; }, "E0301", "byte 0 (ident)"},
        Hostile{"Version", [](Writer& w) { w.put32(4, 7); }, "E0302", "byte 4 (version): version 7"},
        Hostile{"ZeroFrames", [](Writer& w) { w.put32(40, 0); }, "E0303", "byte 40 (num_frames): 0 is out of range"},
        Hostile{"NegativeCount", [](Writer& w) { w.put32(32, 0xFFFFFFFF); }, "E0303", "byte 32 (num_tris): -1"},
        Hostile{"AbsurdCount", [](Writer& w) { w.put32(24, 0x7FFFFFFF); }, "E0303", "byte 24 (num_xyz): 2147483647 is out of range"},
        Hostile{"FramesPastTheEnd", [](Writer& w) { w.put32(40, 1000); }, "E0303", "byte 56 (ofs_frames): 1000 frames"},
        Hostile{"TrianglesPastTheEnd", [](Writer& w) { w.put32(32, 100000); }, "E0303", "byte 52 (ofs_tris)"},
        Hostile{"OffsetIntoTheHeader", [](Writer& w) { w.put32(52, 10); }, "E0303", "byte 52 (ofs_tris): the offset 10 points into the 68-byte header"},
        Hostile{"NegativeOffset", [](Writer& w) { w.put32(48, 0x80000000); }, "E0303", "byte 48 (ofs_st): the offset -2147483648 is negative"},
        Hostile{"EndPastTheFile", [](Writer& w) { w.put32(64, 100000); }, "E0303", "byte 64 (ofs_end): the header says the file is 100000 bytes long"},
        Hostile{"FrameSizeTooSmall", [](Writer& w) { w.put32(16, 40); }, "E0303", "byte 16 (framesize): 40 is out of range"},
        Hostile{"VertexIndexOutOfRange", [](Writer& w) { w.put16(148, 4); }, "E0303", "byte 148 (triangle 0 corner 0 vertex): index 4"},
        Hostile{"StIndexOutOfRange", [](Writer& w) { w.put16(148 + 12 + 10, 9); }, "E0303", "byte 170 (triangle 1 corner 2 texture coordinate): index 9"},
        Hostile{"NormalIndexOutOfRange", [](Writer& w) { w.b[172 + 56 + 40 + 3] = 162; }, "E0303", "byte 271 (frame 1 vertex 0 normal): index 162"},
        Hostile{"FrameNameWithoutNul", [](Writer& w) { std::memset(&w.b[172 + 56 + 24], 'a', 16); }, "E0301", "byte 252 (frame 1 name): the 16-byte name has no terminating NUL"},
        Hostile{"SkinNameWithoutNul", [](Writer& w) { std::memset(&w.b[68], 'a', 64); }, "E0301", "byte 68 (skin 0): the 64-byte name has no terminating NUL"},
        Hostile{"NaNScale", [](Writer& w) { w.put32(172, 0x7FC00000); }, "E0301", "byte 172 (frame 0 scale and translate)"},
        Hostile{"NoTriangles", [](Writer& w) { w.put32(32, 0); }, "E0304", "no triangles"},
        Hostile{"ZeroSkinWidth", [](Writer& w) { w.put32(8, 0); }, "E0303", "byte 8 (skinwidth)"}),
    [](const ::testing::TestParamInfo<Hostile>& p) { return std::string(p.param.name); });

TEST(Md2Crafted, EveryTruncationIsRefusedWithACode) {
  TempDir dir;
  const Writer full = Md2{}.build();
  for (std::size_t n = 0; n < full.size(); ++n) {
    dir.write("m.md2", std::string(full.b.begin(), full.b.begin() + std::ptrdiff_t(n)));
    const auto r = import_quake(dir.path(), "m.md2");
    ASSERT_FALSE(r.model) << n;
    const std::string code = r.error_code();
    ASSERT_TRUE(code == "E0301" || code == "E0303") << n << ": " << r.messages();
  }
}

}  // namespace
}  // namespace diorama
