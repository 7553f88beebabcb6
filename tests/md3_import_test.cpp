// The MD3 importer: a crafted two-frame model with one surface and one tag decodes exactly;
// animation.cfg ranges become the legs' and torso's clips; real OpenArena player models
// (unzipped from Debian's openarena-data at test time) import with their tags, skins and
// clips; and hostile files are refused with a located error and a stable code.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <fstream>
#include <sstream>

#include "compiler/import/md3_animation_cfg.h"
#include "tests/quake_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::import_quake;
using testing::TempDir;
using testing::Writer;

glm::vec3 v3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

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

// A valid MD3: `frames` frames named `frame_name`, one tag "tag_weapon" at (1, 2, 3) + f
// (Quake axes) turned 90 degrees about Quake's z in every frame, and one surface "body" of
// one triangle whose frame f is raised by f units, with the shader `shader`.
struct Md3 {
  int frames = 2;
  std::string frame_name = "(from ASE)";
  std::string shader = "models/x/body.tga";
  Writer build() const {
    Writer w;
    const std::uint32_t nf = std::uint32_t(frames);
    const std::uint32_t ofs_frames = 108, ofs_tags = ofs_frames + 56 * nf, ofs_surfaces = ofs_tags + 112 * nf;
    const std::uint32_t surface_size = 108 + 12 + 68 + 3 * 8 + 3 * 8 * nf;
    w.text("IDP3", 4);
    w.u32(15);
    w.text("test.md3", 64);
    for (std::uint32_t v : {0u, nf, 1u, 1u, 0u, ofs_frames, ofs_tags, ofs_surfaces, ofs_surfaces + surface_size}) w.u32(v);
    for (std::uint32_t f = 0; f < nf; ++f) {
      for (float v : {0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f, 2.0f}) w.f32(v);
      w.text(frame_name, 16);
    }
    for (std::uint32_t f = 0; f < nf; ++f) {
      w.text("tag_weapon", 64);
      for (float v : {1.0f, 2.0f, 3.0f + float(f)}) w.f32(v);
      // Axes: x -> Quake +y, y -> Quake -x, z -> Quake z.
      for (float v : {0.0f, 1.0f, 0.0f, -1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f}) w.f32(v);
    }
    w.text("IDP3", 4);
    w.text("body", 64);
    for (std::uint32_t v : {0u, nf, 1u, 3u, 1u, 108u, 120u, 188u, 212u, surface_size}) w.u32(v);
    for (std::uint32_t i : {0u, 2u, 1u}) w.u32(i);  // clockwise, as Quake 3 lists them
    w.text(shader, 64);
    w.u32(0);
    for (float v : {0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 1.0f}) w.f32(v);
    for (std::uint32_t f = 0; f < nf; ++f) {
      const std::int32_t up = 64 * std::int32_t(f);
      const std::int32_t xyz[3][3] = {{0, 0, up}, {64, 0, up}, {64, 0, 64 + up}};
      for (const auto& p : xyz) {
        for (std::int32_t c : p) w.u16(std::uint32_t(c) & 0xFFFF);
        w.u16(192u << 8 | 64u);  // latitude 270 degrees, longitude 90: Quake's (0, -1, 0)
      }
    }
    return w;
  }
};

// Offsets in the default crafted file: frames 108, tags 220, surface 444 (triangles 552,
// shaders 564, st 632, vertices 656), end 704.

TEST(Md3Crafted, ASmallValidFileDecodes) {
  TempDir dir;
  dir.write("thing.md3", Md3{}.build().str());
  const auto r = import_quake(dir.path(), "thing.md3");
  ASSERT_TRUE(r.model) << r.messages();
  const ImportedModel& m = *r.model;
  ASSERT_EQ(m.meshes.size(), 1u);
  ASSERT_EQ(m.parts.size(), 1u);
  const MeshData& mesh = m.meshes[0];
  ASSERT_EQ(mesh.vertices.size(), 3u);
  ASSERT_EQ(mesh.frames.size(), 2u);
  EXPECT_EQ(mesh.indices, (std::vector<std::uint32_t>{0, 1, 2}));
  // Quake (1, 0, 1) (64ths) is (0, 1, 1) in ours; frame 1 is one unit higher.
  EXPECT_EQ(mesh.frames[0].positions[2], glm::vec3(0, 1, 1));
  EXPECT_EQ(mesh.frames[1].positions[2], glm::vec3(0, 2, 1));
  EXPECT_EQ(v3(mesh.vertices[2].position), glm::vec3(0, 1, 1));
  for (const glm::vec3& n : mesh.frames[1].normals) {
    EXPECT_NEAR(n.x, -1.0f, 1e-6f);
    EXPECT_NEAR(n.y, 0.0f, 1e-6f);
    EXPECT_NEAR(n.z, 0.0f, 1e-6f);
  }
  EXPECT_EQ(facing_share(mesh), 1.0);
  EXPECT_FLOAT_EQ(mesh.vertices[1].uv[0], 1.0f);
  EXPECT_FLOAT_EQ(mesh.vertices[2].uv[1], 1.0f);
  // The tag: origin (1, 2, 3 + f) in Quake is (2, 3 + f, 1) in ours; its axes follow the same
  // rotation, ours x being Quake's y axis: (-1, 0, 0) -> (0, 0, -1).
  ASSERT_EQ(m.tags.size(), 1u);
  EXPECT_EQ(m.tags[0].name, "tag_weapon");
  ASSERT_EQ(m.tags[0].frames.size(), 2u);
  const std::array<float, 12> f1 = {2, 4, 1, 0, 0, -1, 0, 1, 0, 1, 0, 0};
  EXPECT_EQ(m.tags[0].frames[1], f1);
  // Without animation.cfg, and with every frame named alike, one clip of every frame.
  ASSERT_EQ(m.clips.size(), 1u);
  EXPECT_EQ(m.clips[0].name, "all");
  EXPECT_EQ(m.clips[0].channels[0].sampler.values, (std::vector<float>{0, 1, 0}));
  // The shader names a missing image.
  EXPECT_TRUE(r.diags.contains(Code::ModelIgnored)) << r.messages();
}

// A 2x2 uncompressed 24-bit TGA, all blue.
std::string tiny_tga() {
  Writer w;
  for (std::uint32_t v : {0u, 0u, 2u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u}) w.u8(v);
  w.u16(2), w.u16(2), w.u8(24), w.u8(0x20);
  for (int i = 0; i < 4; ++i) w.u8(255), w.u8(0), w.u8(0);
  return w.str();
}

TEST(Md3Crafted, ShadersAndSkinFilesNameTheSurfacesTextures) {
  TempDir dir;
  dir.write("thing.md3", Md3{}.build().str());
  dir.write("models/x/body.tga", tiny_tga());
  auto r = import_quake(dir.path(), "thing.md3");
  ASSERT_TRUE(r.model) << r.messages();
  ASSERT_EQ(r.model->images.size(), 1u);
  EXPECT_EQ(r.model->images[0].image.rgba[2], 255);  // blue
  EXPECT_FALSE(r.diags.contains(Code::ModelIgnored)) << r.messages();
  // A .skin file overrides the shader (surface names without case), and a missing .tga is
  // looked for as .jpg and the other extensions.
  dir.write("thing_default.skin", "BODY,other/paint.tga\ntag_weapon,\n");
  dir.write("other/paint.png", "");  // the right name, but not an image: E0401/E0400 from the decoder
  r = import_quake(dir.path(), "thing.md3");
  EXPECT_FALSE(r.model);
  EXPECT_TRUE(r.diags.contains(Code::ImageFormat)) << r.messages();
  fs::remove(dir / "other/paint.png");
  dir.write("other/paint.tga", tiny_tga());
  r = import_quake(dir.path(), "thing.md3");
  ASSERT_TRUE(r.model) << r.messages();
  EXPECT_EQ(r.model->images.at(0).name, "other/paint.tga");
}

// Frames 0..5 BOTH_*, 6..12 TORSO_* (one frame each), then LEGS_* numbered after the torso's
// (13..24), which lower.md3 holds at 6..17.
std::string small_animation_cfg() {
  std::string s = "// animation config file\nsex m\nheadoffset 0 0 0\nfootsteps boot\n\n";
  for (int i = 0; i < 25; ++i) {
    const bool looping = i == 15;  // LEGS_RUN: 1 frame that loops
    s += std::to_string(i) + "\t1\t" + (looping ? "1" : "0") + "\t" + (i == 15 ? "15" : "20") + "\t\t// anim " +
         std::to_string(i) + "\n";
  }
  return s;
}

TEST(Md3Crafted, AnimationCfgGivesTheLegsAndTheTorsoTheirOwnClips) {
  TempDir dir;
  Md3 lower, upper;
  lower.frames = 18;
  upper.frames = 13;
  dir.write("lower.md3", lower.build().str());
  dir.write("upper.md3", upper.build().str());
  dir.write("head.md3", Md3{}.build().str());
  dir.write("animation.cfg", small_animation_cfg());
  const auto legs = import_quake(dir.path(), "lower.md3");
  ASSERT_TRUE(legs.model) << legs.messages();
  std::vector<std::string> names;
  for (const ImportedClip& c : legs.model->clips) names.push_back(c.name);
  ASSERT_EQ(names.size(), 18u);
  EXPECT_EQ(names[0], "BOTH_DEATH1");
  EXPECT_EQ(names[6], "LEGS_WALKCR");
  EXPECT_EQ(names[17], "LEGS_TURN");
  // LEGS_RUN is the cfg's frame 15, the model's 15 - (13 - 6) = 8; it loops over its one
  // frame at 15 fps; the others play once and hold (no key back to the start).
  const ImportedClip& run = legs.model->clips[8];
  EXPECT_EQ(run.name, "LEGS_RUN");
  EXPECT_EQ(run.frame_rate, 15.0f);
  EXPECT_EQ(run.channels[0].sampler.values, (std::vector<float>{8, 8}));
  EXPECT_EQ(run.channels[0].sampler.times, (std::vector<float>{0.0f, float(1.0 / 15.0)}));
  EXPECT_EQ(legs.model->clips[0].channels[0].sampler.values, (std::vector<float>{0}));
  const auto torso = import_quake(dir.path(), "upper.md3");
  ASSERT_TRUE(torso.model) << torso.messages();
  ASSERT_EQ(torso.model->clips.size(), 13u);
  EXPECT_EQ(torso.model->clips[6].name, "TORSO_GESTURE");
  EXPECT_EQ(torso.model->clips[12].channels[0].sampler.values, (std::vector<float>{12}));
  // The head has no animations in animation.cfg.
  const auto head = import_quake(dir.path(), "head.md3");
  ASSERT_TRUE(head.model);
  ASSERT_EQ(head.model->clips.size(), 1u);
  EXPECT_EQ(head.model->clips[0].name, "all");
  // A range past the model's frames, and a short file, are errors naming the line.
  dir.write("lower.md3", Md3{}.build().str());
  auto bad = import_quake(dir.path(), "lower.md3");
  EXPECT_FALSE(bad.model);
  EXPECT_EQ(bad.error_code(), "E0303");
  EXPECT_NE(bad.messages().find("animation.cfg: line 8: BOTH_DEATH2 plays frames 2 to 2, but the model has 2"), std::string::npos)
      << bad.messages();
  dir.write("animation.cfg", "sex m\n0 1 0 20\n1 x 0 20\n");
  bad = import_quake(dir.path(), "lower.md3");
  EXPECT_EQ(bad.error_code(), "E0301");
  EXPECT_NE(bad.messages().find("animation.cfg: line 3: BOTH_DEAD1"), std::string::npos) << bad.messages();
}

TEST(Md3Crafted, ControlAndNonAsciiBytesInAnimationCfgAreAnErrorNotAHang) {
  // The tokenizer once took a byte below ' ' that is not a space, or any byte >= 0x80 (a
  // negative char), for neither a separator nor part of a word, and added empty tokens at the
  // same place for ever (found by fuzz_model_md3_animation_cfg).
  for (const char* text : {"sex m\n\x01 0 1 0 20\n", "sex m\n0 1\xff 0 20\n", "\x7f"}) {
    std::string error;
    EXPECT_FALSE(quake::parse_animation_cfg(text, error));
    EXPECT_FALSE(error.empty());
  }
}

struct Hostile {
  const char* name;
  std::function<void(Writer&)> damage;
  const char* code;
  const char* message;
};

class Md3Hostile : public ::testing::TestWithParam<Hostile> {};

TEST_P(Md3Hostile, IsRefusedWithALocatedError) {
  TempDir dir;
  Writer w = Md3{}.build();
  GetParam().damage(w);
  dir.write("m.md3", w.str());
  const auto r = import_quake(dir.path(), "m.md3");
  EXPECT_FALSE(r.model);
  EXPECT_EQ(r.error_code(), GetParam().code) << r.messages();
  EXPECT_NE(r.messages().find(GetParam().message), std::string::npos) << r.messages();
}

INSTANTIATE_TEST_SUITE_P(
    Md3, Md3Hostile,
    ::testing::Values(
        Hostile{"BadIdent", [](Writer& w) { w.b[0] = 'X'; }, "E0301", "byte 0 (ident)"},
        Hostile{"Version", [](Writer& w) { w.put32(4, 16); }, "E0302", "byte 4 (version)"},
        Hostile{"NameWithoutNul", [](Writer& w) { std::memset(&w.b[8], 'a', 64); }, "E0301", "byte 8 (name): the 64-byte name has no terminating NUL"},
        Hostile{"ZeroFrames", [](Writer& w) { w.put32(76, 0); }, "E0303", "byte 76 (num_frames): 0 is out of range"},
        Hostile{"AbsurdTags", [](Writer& w) { w.put32(80, 0x40000000); }, "E0303", "byte 80 (num_tags)"},
        Hostile{"TagsPastTheEnd", [](Writer& w) { w.put32(80, 5); }, "E0303", "byte 96 (ofs_tags): 10 tags"},
        Hostile{"FramesPastTheEnd", [](Writer& w) { w.put32(76, 50); }, "E0303", "byte 92 (ofs_frames): 50 frames"},
        Hostile{"OffsetIntoTheHeader", [](Writer& w) { w.put32(96, 50); }, "E0303", "byte 96 (ofs_tags): the offset 50 points into the 108-byte header"},
        Hostile{"EndPastTheFile", [](Writer& w) { w.put32(104, 5000); }, "E0303", "byte 104 (ofs_end)"},
        Hostile{"SurfacesPastTheEnd", [](Writer& w) { w.put32(84, 3); }, "E0303", "byte 100 (ofs_surfaces): 3 surface headers"},
        Hostile{"FrameNameWithoutNul", [](Writer& w) { std::memset(&w.b[108 + 56 + 40], 'a', 16); }, "E0301", "byte 204 (frame 1 name)"},
        Hostile{"TagNameWithoutNul", [](Writer& w) { std::memset(&w.b[220 + 112], 'a', 64); }, "E0301", "byte 332 (frame 1 tag 0 name)"},
        Hostile{"NaNTag", [](Writer& w) { w.put32(220 + 64, 0x7F800000); }, "E0301", "byte 284 (frame 0 tag 0 transform)"},
        Hostile{"SurfaceIdent", [](Writer& w) { w.b[444] = 'Z'; }, "E0301", "byte 444 (surface 0 ident)"},
        Hostile{"SurfaceNameWithoutNul", [](Writer& w) { std::memset(&w.b[448], 'a', 64); }, "E0301", "byte 448 (surface 0 name)"},
        Hostile{"SurfaceFrameCount", [](Writer& w) { w.put32(444 + 72, 3); }, "E0303", "byte 516 (surface 0 num_frames): 3 is out of range; it must be 2 to 2"},
        Hostile{"SurfaceOffsetIntoItsHeader", [](Writer& w) { w.put32(444 + 96, 20); }, "E0303", "byte 540 (surface 0 ofs_st): the offset 20 points into the 108-byte header"},
        Hostile{"SurfaceVerticesPastItsEnd", [](Writer& w) { w.put32(444 + 80, 4); }, "E0303", "byte 544 (surface 0 ofs_xyznormal): 8 vertices"},
        Hostile{"SurfaceEndOutside", [](Writer& w) { w.put32(444 + 104, 9999); }, "E0303", "byte 548 (surface 0 ofs_end)"},
        Hostile{"TriangleIndexOutOfRange", [](Writer& w) { w.put32(552 + 4, 3); }, "E0303", "byte 556 (surface 0 triangle 0): vertex index 3, but the surface has 3 vertices"},
        Hostile{"NegativeTriangleIndex", [](Writer& w) { w.put32(552, 0xFFFFFFFF); }, "E0303", "vertex index -1"},
        Hostile{"ShaderNameWithoutNul", [](Writer& w) { std::memset(&w.b[564], 'a', 64); }, "E0301", "byte 564 (surface 0 shader 0 name)"},
        Hostile{"NaNTexcoord", [](Writer& w) { w.put32(632 + 8, 0x7FC00000); }, "E0301", "byte 640 (surface 0 texture coordinate 1)"},
        Hostile{"NoTriangles", [](Writer& w) { w.put32(444 + 84, 0); }, "E0304", "no triangles"}),
    [](const ::testing::TestParamInfo<Hostile>& p) { return std::string(p.param.name); });

TEST(Md3Crafted, EveryTruncationIsRefusedWithACode) {
  TempDir dir;
  const Writer full = Md3{}.build();
  for (std::size_t n = 0; n < full.size(); ++n) {
    dir.write("m.md3", std::string(full.b.begin(), full.b.begin() + std::ptrdiff_t(n)));
    const auto r = import_quake(dir.path(), "m.md3");
    ASSERT_FALSE(r.model) << n;
    const std::string code = r.error_code();
    ASSERT_TRUE(code == "E0301" || code == "E0303") << n << ": " << r.messages();
  }
}

// --- OpenArena's players, from Debian's openarena-data -------------------------------------

const fs::path kBaseoa = "/usr/share/games/openarena/baseoa";

// Unzips `members` of pak0.pk3 into `dir`, keeping their paths; false when unzip fails.
bool unzip(const TempDir& dir, const std::string& members) {
  const std::string cmd = "unzip -q -o '" + (kBaseoa / "pak0.pk3").string() + "' " + members + " -d '" + dir.path().string() + "'";
  return std::system(cmd.c_str()) == 0;
}

#define NEED_OPENARENA()                                                                                \
  do {                                                                                                  \
    if (!fs::exists(kBaseoa / "pak0.pk3"))                                                              \
      GTEST_SKIP() << "needs Debian's openarena-data (apt-get install openarena-data): no " << kBaseoa / "pak0.pk3"; \
    if (!testing::have_program("unzip")) GTEST_SKIP() << "needs unzip to read the .pk3 archive";      \
  } while (false)

TEST(Md3OpenArena, SargeImportsWithClipsTagsAndSkins) {
  NEED_OPENARENA();
  TempDir dir;
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(unzip(dir, "'models/players/sarge/*.md3' 'models/players/sarge/*_default.skin' "
                         "models/players/sarge/animation.cfg models/players/grism/enkiskin.tga"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "unzipping sarge from pak0.pk3 took " << seconds << " s\n";
  const fs::path sarge = dir / "models/players/sarge";

  // The cfg's own numbers, read here: the lines that start with a digit, in order.
  std::vector<std::array<int, 4>> cfg;
  {
    std::ifstream in(sarge / "animation.cfg");
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ss(line);
      std::array<int, 4> a{};
      if (line.empty() || !std::isdigit(static_cast<unsigned char>(line[0]))) continue;
      ss >> a[0] >> a[1] >> a[2] >> a[3];
      cfg.push_back(a);
    }
  }
  ASSERT_GE(cfg.size(), 25u);
  const int skip = cfg[13][0] - cfg[6][0];  // LEGS_WALKCR - TORSO_GESTURE

  // Scene at the top of the unpacked tree: the skins' Quake paths resolve from there.
  const auto lower = import_quake(dir.path(), "models/players/sarge/lower.md3");
  ASSERT_TRUE(lower.model) << lower.messages();
  EXPECT_FALSE(lower.diags.contains(Code::ModelIgnored)) << lower.messages();
  const std::vector<std::uint8_t> raw = testing::read_bytes(sarge / "lower.md3");
  const std::size_t frames = raw[76] | std::size_t(raw[77]) << 8;
  const ImportedModel& l = *lower.model;
  ASSERT_FALSE(l.meshes.empty());
  for (const MeshData& m : l.meshes) {
    EXPECT_EQ(m.frames.size(), frames);
    EXPECT_GT(facing_share(m), 0.95);
  }
  ASSERT_FALSE(l.images.empty());
  EXPECT_EQ(l.images[0].name, "models/players/grism/enkiskin.tga");
  EXPECT_GE(l.images[0].image.width, 256u);
  ASSERT_EQ(l.tags.size(), 1u);
  EXPECT_EQ(l.tags[0].name, "tag_torso");
  EXPECT_EQ(l.tags[0].frames.size(), frames);
  // BOTH_* then LEGS_*, LEGS_RUN moved back past the torso's frames, looping to its start.
  ASSERT_EQ(l.clips.size(), 18u);
  EXPECT_EQ(l.clips[0].name, "BOTH_DEATH1");
  const ImportedClip& run = l.clips[6 + 2];
  EXPECT_EQ(run.name, "LEGS_RUN");
  EXPECT_EQ(run.frame_rate, float(cfg[15][3]));
  const std::vector<float>& v = run.channels[0].sampler.values;
  ASSERT_EQ(v.size(), std::size_t(cfg[15][1]) + 1);
  EXPECT_EQ(v[0], float(cfg[15][0] - skip));
  EXPECT_EQ(v.back(), float(cfg[15][0] - skip + cfg[15][1] - cfg[15][2]));

  const auto upper = import_quake(dir.path(), "models/players/sarge/upper.md3");
  ASSERT_TRUE(upper.model) << upper.messages();
  std::vector<std::string> tags;
  for (const ImportedTag& t : upper.model->tags) tags.push_back(t.name);
  EXPECT_NE(std::find(tags.begin(), tags.end(), "tag_head"), tags.end());
  EXPECT_NE(std::find(tags.begin(), tags.end(), "tag_weapon"), tags.end());
  ASSERT_EQ(upper.model->clips.size(), 13u);
  EXPECT_EQ(upper.model->clips[6].name, "TORSO_GESTURE");
  EXPECT_EQ(upper.model->clips[6].channels[0].sampler.values[0], float(cfg[6][0]));
  // Standing (TORSO_STAND's frame), the head sits above the torso: tag_head is up (+y), not
  // forward or sideways, and its y axis is about ours.
  const std::size_t stand = std::size_t(cfg[11][0]);
  for (const ImportedTag& t : upper.model->tags) {
    if (t.name != "tag_head") continue;
    ASSERT_LT(stand, t.frames.size());
    const std::array<float, 12>& f = t.frames[stand];
    EXPECT_GT(f[1], 5.0f);
    EXPECT_GT(f[1], std::abs(f[0]));
    EXPECT_GT(f[1], std::abs(f[2]));
    EXPECT_GT(f[7], 0.8f);
  }
  for (const MeshData& m : upper.model->meshes) EXPECT_GT(facing_share(m), 0.95);

  const auto head = import_quake(dir.path(), "models/players/sarge/head.md3");
  ASSERT_TRUE(head.model) << head.messages();
  ASSERT_EQ(head.model->clips.size(), 1u);
  EXPECT_EQ(head.model->clips[0].name, "all");
}

}  // namespace
}  // namespace diorama
