// diorama-compile --diff: what changed between two packs, through the library (real scenes
// compiled twice with one change each) and as a user runs it (exit codes, text, JSON).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compiler/compile.h"
#include "compiler/pack_info/pack_diff.h"
#include "pack/pack_reader.h"
#include "pack/pack_writer.h"
#include "tests/pack_test_util.h"
#include "test_util.h"

namespace diorama {
namespace {

using testing::CliRun;
using testing::q;
using testing::TempDir;
namespace fs = std::filesystem;

// A scene with a bit of everything --diff compares. Each `{...}` is replaced to make a variant.
constexpr const char* kScene = R"(scene: {name: diffed, duration: 4, frame_rate: 30}
cameras:
  main: {position: [0, 2, 8], look_at: [0, 0, 0], fov: 45}
lights:
  key: {type: point, position: [4, 6, 5], color: {KEY_COLOR}, intensity: 1.2}
  fill: {type: directional, direction: [0.5, -0.3, -1], color: [0.4, 0.45, 0.6], intensity: 0.5}
models:
  ball: {primitive: {type: sphere, radius: 1, segments: {BALL_SEGMENTS}, rings: 12}}
  block: {primitive: {type: cube, size: 1}}
textures:
  checker: {file: {CHECKER_FILE}}
materials:
  red: {shading: phong, diffuse: [0.9, 0.1, 0.1], specular: [0.5, 0.5, 0.5], shininess: 32}
  tiles: {shading: lambert, diffuse_texture: checker}
{MOON}entities:
  ball: {model: ball, material: red, translate: [0, 1, 0]}
  floor: {model: block, material: tiles, scale: [6, 0.1, 6]}
{LAMP})";

struct Variant {
  std::string key_color = "[1, 1, 1]";
  std::string ball_segments = "24";
  std::string checker_file = "checker.png";
  bool moon = true;   // an extra material
  bool lamp = false;  // an extra entity
};

std::string replace(std::string s, const std::string& what, const std::string& with) {
  const std::size_t at = s.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  return at == std::string::npos ? s : s.replace(at, what.size(), with);
}

std::string scene_text(const Variant& v) {
  std::string s = kScene;
  s = replace(s, "{KEY_COLOR}", v.key_color);
  s = replace(s, "{BALL_SEGMENTS}", v.ball_segments);
  s = replace(s, "{CHECKER_FILE}", v.checker_file);
  s = replace(s, "{MOON}", v.moon ? "  moon: {shading: lambert, diffuse: [0.7, 0.7, 0.75]}\n" : "");
  s = replace(s, "{LAMP}", v.lamp ? "  lamp: {model: ball, material: red, translate: [2, 3, 0], scale: [0.2, 0.2, 0.2]}\n" : "");
  return s;
}

// Compiles the variant in `tmp` (the scene's images beside it) to `name`.pack; the cache is off
// so nothing but the scene decides the bytes.
fs::path compile_variant(const TempDir& tmp, const Variant& v, const std::string& name) {
  const fs::path assets = testing::source_dir() / "scenes" / "assets";
  for (const char* image : {"checker.png", "wood.png"})
    fs::copy_file(assets / image, tmp / image, fs::copy_options::skip_existing);
  const fs::path scene = tmp.write(name + ".yaml", scene_text(v));
  CompileOptions o;
  o.input = scene;
  o.output = tmp / (name + ".pack");
  o.use_cache = false;
  Diagnostics diags;
  const auto bytes = compile(o, diags);
  std::string messages;
  for (const auto& d : diags.items()) messages += format(d) + "\n";
  EXPECT_TRUE(bytes) << messages;
  return o.output;
}

struct Loaded {
  std::vector<std::uint8_t> bytes;
  pack::PackView view;
};

Loaded load(const fs::path& p) {
  Loaded l{testing::read_bytes(p), {}};
  const pack::ReadResult r = pack::read_pack(l.bytes);
  EXPECT_TRUE(std::holds_alternative<pack::PackView>(r)) << p;
  if (const auto* v = std::get_if<pack::PackView>(&r)) l.view = *v;
  return l;
}

const SectionDiff& section(const PackDiff& d, const std::string& name) {
  const auto it = std::find_if(d.sections.begin(), d.sections.end(), [&](const SectionDiff& s) { return s.name == name; });
  if (it == d.sections.end()) throw std::runtime_error("no section " + name);
  return *it;
}

const FieldChange* change(const ItemDiff& item, const std::string& field) {
  for (const auto& c : item.changes)
    if (c.field == field) return &c;
  return nullptr;
}

std::string text_of(const PackDiff& d) { return diff_text(d, "old", "new"); }

TEST(PackDiff, OneLightColourIsOneChangedField) {
  TempDir tmp;
  Variant changed;
  changed.key_color = "[1, 0.5, 0.25]";
  const Loaded a = load(compile_variant(tmp, Variant{}, "a"));
  const Loaded b = load(compile_variant(tmp, changed, "b"));
  const PackDiff d = diff_packs(a.view, b.view);
  EXPECT_TRUE(d.differs());
  const SectionDiff& lights = section(d, "lights");
  EXPECT_EQ(lights.matched_by, "name");
  ASSERT_EQ(lights.items.size(), 1u) << text_of(d);
  const ItemDiff& key = lights.items[0];
  EXPECT_EQ(key.kind, ItemDiff::Kind::Changed);
  EXPECT_EQ(key.key, "key");
  ASSERT_EQ(key.changes.size(), 1u) << text_of(d);
  EXPECT_EQ(key.changes[0].field, "color");
  EXPECT_EQ(key.changes[0].old_value, "[1, 1, 1]");
  EXPECT_EQ(key.changes[0].new_value, "[1, 0.5, 0.25]");
  // Nothing else moved.
  for (const auto& s : d.sections) {
    if (s.name != "lights") {
      EXPECT_TRUE(s.items.empty()) << text_of(d);
    }
  }
  const std::string text = text_of(d);
  EXPECT_NE(text.find("lights (matched by name, 2 -> 2): 1 changed\n  ~ light \"key\"\n      color: [1, 1, 1] -> [1, 0.5, 0.25]\n"),
            std::string::npos)
      << text;
}

TEST(PackDiff, AddedEntityAndRemovedMaterialAreNamed) {
  TempDir tmp;
  Variant changed;
  changed.lamp = true;
  changed.moon = false;
  const Loaded a = load(compile_variant(tmp, Variant{}, "a"));
  const Loaded b = load(compile_variant(tmp, changed, "b"));
  const PackDiff d = diff_packs(a.view, b.view);
  const SectionDiff& entities = section(d, "entities");
  ASSERT_EQ(entities.items.size(), 1u) << text_of(d);
  EXPECT_EQ(entities.items[0].kind, ItemDiff::Kind::Added);
  EXPECT_EQ(entities.items[0].key, "lamp");
  EXPECT_EQ(entities.old_count + 1, entities.new_count);
  const SectionDiff& materials = section(d, "materials");
  ASSERT_EQ(materials.items.size(), 1u) << text_of(d);
  EXPECT_EQ(materials.items[0].kind, ItemDiff::Kind::Removed);
  EXPECT_EQ(materials.items[0].key, "moon");
  // The other entities refer to their materials by name, so "moon" leaving (and shifting the
  // indices after it) changes none of them.
  const std::string text = text_of(d);
  EXPECT_NE(text.find("  + entity \"lamp\""), std::string::npos) << text;
  EXPECT_NE(text.find("  - material \"moon\" (lambert)"), std::string::npos) << text;
  EXPECT_NE(text.find("  MATL  "), std::string::npos) << text;  // its section shrank
}

TEST(PackDiff, ChangedTextureImageIsAChangedContentHash) {
  TempDir tmp;
  Variant changed;
  changed.checker_file = "wood.png";
  const Loaded a = load(compile_variant(tmp, Variant{}, "a"));
  const Loaded b = load(compile_variant(tmp, changed, "b"));
  const PackDiff d = diff_packs(a.view, b.view);
  const SectionDiff& textures = section(d, "textures");
  ASSERT_EQ(textures.items.size(), 1u) << text_of(d);
  EXPECT_EQ(textures.items[0].key, "checker");
  const FieldChange* content = change(textures.items[0], "content");
  ASSERT_NE(content, nullptr) << text_of(d);
  EXPECT_NE(content->old_value, content->new_value);
  EXPECT_EQ(content->old_value.rfind("\"xxh3:", 0), 0u) << content->old_value;
  EXPECT_TRUE(section(d, "materials").items.empty()) << text_of(d);  // "tiles" still names "checker"
}

TEST(PackDiff, ChangedMeshIsOneRemovedAndOneAddedByContent) {
  TempDir tmp;
  Variant changed;
  changed.ball_segments = "32";
  const Loaded a = load(compile_variant(tmp, Variant{}, "a"));
  const Loaded b = load(compile_variant(tmp, changed, "b"));
  const PackDiff d = diff_packs(a.view, b.view);
  const SectionDiff& meshes = section(d, "meshes");
  EXPECT_EQ(meshes.matched_by, "content");
  ASSERT_EQ(meshes.items.size(), 2u) << text_of(d);
  EXPECT_EQ(meshes.items[0].kind, ItemDiff::Kind::Removed);
  EXPECT_EQ(meshes.items[1].kind, ItemDiff::Kind::Added);
  EXPECT_NE(meshes.items[0].summary.find("triangles"), std::string::npos);
  // The ball model's part now names the new mesh; the cube's is untouched.
  const SectionDiff& models = section(d, "models");
  ASSERT_EQ(models.items.size(), 1u) << text_of(d);
  EXPECT_EQ(models.items[0].key, "ball");
  const FieldChange* mesh = change(models.items[0], "parts[0].mesh");
  ASSERT_NE(mesh, nullptr) << text_of(d);
  EXPECT_EQ(mesh->old_value, "\"" + meshes.items[0].key + "\"");
  EXPECT_EQ(mesh->new_value, "\"" + meshes.items[1].key + "\"");
}

TEST(PackDiff, SamePackAndSameSceneCompiledTwiceHaveNoDifference) {
  TempDir tmp;
  const Loaded a = load(compile_variant(tmp, Variant{}, "a"));
  const Loaded again = load(compile_variant(tmp, Variant{}, "again"));
  for (const Loaded* other : {&a, &again}) {
    const PackDiff d = diff_packs(a.view, other->view);
    EXPECT_FALSE(d.differs()) << text_of(d);
    for (const auto& s : d.sections) EXPECT_TRUE(s.items.empty()) << text_of(d);
    EXPECT_NE(text_of(d).find("no differences"), std::string::npos) << text_of(d);
  }
}

// Meshes stored in another order, with the parts following them: the same content, so no
// mesh (and no part) is reported changed.
TEST(PackDiff, ReorderedMeshesAreNoChange) {
  using namespace pack::test_util;
  const pack::PackContents c = make_contents();
  ASSERT_GE(c.meshes.size(), 2u);
  pack::PackContents r = c;
  std::swap(r.meshes[0], r.meshes[1]);
  for (auto& p : r.parts) p.mesh = p.mesh == 0 ? 1 : p.mesh == 1 ? 0 : p.mesh;
  const Bytes ba = pack::write_pack(c), bb = pack::write_pack(r);
  ASSERT_NE(ba, bb);  // the files do differ
  const auto ra = pack::read_pack(ba), rb = pack::read_pack(bb);
  ASSERT_FALSE(failure_of(ra)) << describe(ra);
  ASSERT_FALSE(failure_of(rb)) << describe(rb);
  const PackDiff d = diff_packs(std::get<pack::PackView>(ra), std::get<pack::PackView>(rb));
  EXPECT_FALSE(d.differs()) << text_of(d);
  // And a real change to one of them is seen.
  pack::PackContents moved = c;
  moved.lights.at(0).intensity += 1;
  const Bytes bm = pack::write_pack(moved);
  const auto rm = pack::read_pack(bm);
  ASSERT_FALSE(failure_of(rm)) << describe(rm);
  EXPECT_TRUE(diff_packs(std::get<pack::PackView>(ra), std::get<pack::PackView>(rm)).differs());
}

// Where a section's names are not unique its records are matched by index, and the output says
// so; references to them are then "#i".
TEST(PackDiff, RepeatedNamesAreMatchedByIndex) {
  using namespace pack::test_util;
  pack::PackContents c = make_contents();
  ASSERT_GE(c.entities.size(), 3u);
  c.entities[1].name = c.entities[0].name;
  pack::PackContents moved = c;
  moved.entities[2].translate[1] += 2;
  const Bytes ba = pack::write_pack(c), bb = pack::write_pack(moved);
  const auto ra = pack::read_pack(ba), rb = pack::read_pack(bb);
  ASSERT_FALSE(failure_of(ra)) << describe(ra);
  ASSERT_FALSE(failure_of(rb)) << describe(rb);
  const PackDiff d = diff_packs(std::get<pack::PackView>(ra), std::get<pack::PackView>(rb));
  const SectionDiff& entities = section(d, "entities");
  EXPECT_EQ(entities.matched_by, "index");
  ASSERT_EQ(entities.items.size(), 1u) << text_of(d);
  EXPECT_EQ(entities.items[0].key, "#2");
  const FieldChange* translate = change(entities.items[0], "translate");
  ASSERT_NE(translate, nullptr) << text_of(d);
  EXPECT_NE(translate->old_value, translate->new_value);
  EXPECT_NE(text_of(d).find("entities (matched by index, "), std::string::npos) << text_of(d);
  EXPECT_EQ(section(d, "lights").matched_by, "name");
}

TEST(PackDiff, JsonCarriesTypedValues) {
  TempDir tmp;
  Variant changed;
  changed.key_color = "[1, 0.5, 0.25]";
  changed.lamp = true;
  const Loaded a = load(compile_variant(tmp, Variant{}, "a"));
  const Loaded b = load(compile_variant(tmp, changed, "b"));
  const auto j = nlohmann::json::parse(diff_json(diff_packs(a.view, b.view), "a.pack", "b.pack"));
  EXPECT_EQ(j.at("differ"), true);
  EXPECT_EQ(j.at("old").at("path"), "a.pack");
  bool saw_color = false, saw_lamp = false;
  for (const auto& s : j.at("sections")) {
    for (const auto& item : s.at("changed"))
      for (const auto& f : item.at("fields"))
        if (s.at("name") == "lights" && f.at("field") == "color") {
          saw_color = true;
          EXPECT_EQ(f.at("old"), nlohmann::json::parse("[1, 1, 1]"));
          EXPECT_EQ(f.at("new"), nlohmann::json::parse("[1, 0.5, 0.25]"));
        }
    for (const auto& item : s.at("added"))
      if (s.at("name") == "entities" && item.at("key") == "lamp") saw_lamp = true;
  }
  EXPECT_TRUE(saw_color) << j.dump(2);
  EXPECT_TRUE(saw_lamp) << j.dump(2);
}

// ---------------------------------------------------------------------------------------------
// diorama-compile --diff OLD NEW as CI runs it: like diff(1), 0 the same, 1 different, and a
// code of its own (2 usage, 3 unreadable, 4 an invalid pack) for trouble.

CliRun run(const std::string& args, const TempDir& tmp) { return testing::run_program(DIORAMA_COMPILE_EXE, args, tmp); }

TEST(PackDiffCli, SamePacksExit0AndDifferentPacksExit1) {
  TempDir tmp;
  Variant changed;
  changed.key_color = "[1, 0.5, 0.25]";
  const fs::path a = compile_variant(tmp, Variant{}, "a");
  const fs::path again = compile_variant(tmp, Variant{}, "again");
  const fs::path b = compile_variant(tmp, changed, "b");

  CliRun r = run("--diff " + q(a) + " " + q(a), tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no differences"), std::string::npos) << r.out;
  r = run("--diff " + q(a) + " " + q(again), tmp);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;

  r = run("--diff " + q(a) + " " + q(b), tmp);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("--- " + a.string() + "\n+++ " + b.string() + "\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("      color: [1, 1, 1] -> [1, 0.5, 0.25]\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("packs differ\n"), std::string::npos) << r.out;

  r = run("--diff " + q(a) + " " + q(b) + " --json", tmp);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("differ"), true);
  EXPECT_EQ(j.at("new").at("path"), b.string());
}

TEST(PackDiffCli, InvalidPackIsNamedWithItsByteOffset) {
  TempDir tmp;
  const fs::path a = compile_variant(tmp, Variant{}, "a");
  auto bytes = testing::read_bytes(a);
  bytes.at(bytes.size() / 2) ^= 0x40;  // the checksum no longer matches
  const fs::path bad = tmp / "bad.pack";
  {
    std::ofstream out(bad, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }
  for (const std::string& args : {"--diff " + q(a) + " " + q(bad), "--diff " + q(bad) + " " + q(a)}) {
    const CliRun r = run(args, tmp);
    EXPECT_EQ(r.exit_code, 4) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("bad-checksum at byte "), std::string::npos) << r.err;
  }
  const CliRun missing = run("--diff " + q(a) + " " + q(tmp / "nope.pack"), tmp);
  EXPECT_EQ(missing.exit_code, 4) << missing.err;
  EXPECT_NE(missing.err.find("nope.pack"), std::string::npos) << missing.err;
}

TEST(PackDiffCli, UsageErrorsExit2) {
  TempDir tmp;
  const fs::path a = compile_variant(tmp, Variant{}, "a");
  EXPECT_EQ(run("--diff " + q(a), tmp).exit_code, 2);                             // no NEW
  EXPECT_EQ(run("--diff", tmp).exit_code, 2);                                     // no OLD
  EXPECT_EQ(run("--diff " + q(a) + " " + q(a) + " -o x.pack", tmp).exit_code, 2);  // not a compile
  EXPECT_EQ(run("--diff " + q(a) + " " + q(a) + " --info " + q(a), tmp).exit_code, 2);
  const CliRun help = run("--help", tmp);
  EXPECT_NE(help.out.find("--diff"), std::string::npos) << help.out;
}

// A pack that exists but cannot be read is an I/O failure (3), as for every other command; and
// --help and docs/cli.md give the same --diff exit codes.
TEST(PackDiffCli, UnreadablePackExits3AndDocsAgreeOnTheCodes) {
  TempDir tmp;
  const fs::path a = compile_variant(tmp, Variant{}, "a");
  // /proc/self/mem is a regular file whose first page gives EIO to read(), even for root.
  if (fs::exists("/proc/self/mem")) {
    fs::create_symlink("/proc/self/mem", tmp / "eio.pack");
    const CliRun r = run("--diff " + q(a) + " " + q(tmp / "eio.pack"), tmp);
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("eio.pack"), std::string::npos) << r.err;
  }
  const CliRun help = run("--help", tmp);
  std::ifstream in(testing::source_dir() / "docs" / "cli.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = doc.find("### Pack diff");
  ASSERT_NE(at, std::string::npos) << "docs/cli.md has no Pack diff section";
  const std::string section = doc.substr(at, doc.find("\n#", at + 1) - at);
  for (const char* row : {"| 0 | the packs are the same", "| 1 | the packs differ", "| 2 | usage error",
                          "| 3 | a pack that exists cannot be read", "| 4 | a pack is invalid"})
    EXPECT_NE(section.find(row), std::string::npos) << "docs/cli.md's Pack diff section lacks: " << row;
  for (const char* line : {"0 the packs are the same, 1 they differ, 2 usage error", "3 a pack that exists cannot be read",
                           "4 a pack that is missing or invalid"})
    EXPECT_NE(help.out.find(line), std::string::npos) << "--help lacks: " << line;
}

}  // namespace
}  // namespace diorama
