// What a compile writes beside the pack (compiler/outputs/): the -MD depfile, held to what GCC
// writes and to what a real Ninja and GNU Make read back, written with the pack or not at all;
// and the --report JSON.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "compiler/base/paths.h"
#include "compiler/compile.h"
#include "compiler/outputs/depfile.h"
#include "compiler/outputs/report.h"
#include "test_util.h"

namespace diorama {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

std::string messages(const Diagnostics& d) {
  std::string s;
  for (const auto& item : d.items()) s += format(item) + "\n";
  return s;
}

std::string read_text(const fs::path& p) {
  const auto b = testing::read_bytes(p);
  return {b.begin(), b.end()};
}

// Names other than `keep` in `dir`: what a failed write must not leave behind.
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

TEST(DepfileEscape, EscapesAsGccDoesAndColons) {
  const std::pair<std::string, std::string> cases[] = {
      {"plain/a.png", "plain/a.png"},
      {"a b.png", "a\\ b.png"},
      {"a\tb", "a\\\tb"},
      {"a#b", "a\\#b"},
      {"a$b", "a$$b"},
      {"a:b", "a\\:b"},
      {"a\\b", "a\\b"},        // a backslash before an ordinary character stays single
      {"a\\ b", "a\\\\\\ b"},  // 2N+1 backslashes before a space: N backslashes and a space
      {"a\\\\ b", "a\\\\\\\\\\ b"},
      {"a\\#b", "a\\\\#b"},    // GCC adds one backslash before '#', doubling nothing
      {"%*[]|'", "%*[]|'"},
  };
  for (const auto& [in, want] : cases) {
    const auto got = escape_make_path(in);
    ASSERT_TRUE(got) << in;
    EXPECT_EQ(*got, want) << in;
  }
  EXPECT_FALSE(escape_make_path("a\nb"));
  EXPECT_FALSE(escape_make_path("a\rb"));
  EXPECT_FALSE(escape_make_path(std::string("a\0b", 3)));
}

// GCC itself is the reference for every character it escapes: the names, written by `gcc -MD`
// as prerequisites, must read exactly as escape_make_path writes them.
TEST(DepfileEscape, MatchesGccForWhatGccEscapes) {
  if (!testing::have_program("gcc")) GTEST_SKIP() << "needs gcc on PATH, the reference for the depfile syntax";
  TempDir tmp;
  const std::vector<std::string> names = {"a b.h", "a#b.h", "a$b.h", "a\\b.h", "a\\ b.h", "a\\\\ b.h", "a\\#b.h",
                                          "t\tab.h"};
  std::string source;
  for (const auto& n : names) {
    tmp.write("d/" + n, "\n");
    source += "#include \"d/" + n + "\"\n";  // an #include's name is taken literally, backslashes too
  }
  tmp.write("m.c", source);
  const auto r = testing::run_program("gcc", "-MD -MF " + testing::q(tmp / "m.d") + " -c " + testing::q(tmp / "m.c") +
                                                 " -o " + testing::q(tmp / "m.o"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string gcc = read_text(tmp / "m.d");
  for (const auto& n : names) {
    const auto ours = escape_make_path((tmp / "d" / n).string());
    ASSERT_TRUE(ours);
    const bool same = gcc.find(" " + *ours + " ") != std::string::npos || gcc.find(" " + *ours + "\n") != std::string::npos;
    EXPECT_TRUE(same) << "ours: " << *ours << "\ngcc:\n" << gcc;
  }
}

TEST(DepfileText, TargetThenOnePrerequisitePerContinuationLine) {
  const std::vector<fs::path> deps = {"/s/scene.yaml", "/s/a b.png", "/s/scene.yaml"};
  const auto text = depfile_text("out/x.pack", deps);
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, "out/x.pack: \\\n  /s/scene.yaml \\\n  /s/a\\ b.png\n");
  fs::path bad;
  const std::vector<fs::path> with_newline = {"/s/a\nb"};
  EXPECT_FALSE(depfile_text("x", with_newline, &bad));
  EXPECT_EQ(bad, fs::path("/s/a\nb"));
}

// A scene reading through every kind of reference: a texture (in a folder with a space and
// special characters), a glTF with its buffer and image, an OBJ with its MTL file.
struct SceneFiles {
  fs::path scene, texture, obj, mtl, gltf, bin, gltf_image;
};

SceneFiles write_scene(const TempDir& tmp, bool with_gltf) {
  SceneFiles f;
  fs::create_directories(tmp / "src/tex dir#1");
  f.texture = tmp / "src/tex dir#1/a b$c:d.png";
  fs::copy_file(testing::source_dir() / "scenes" / "assets" / "checker.png", f.texture);
  f.obj = tmp.write("src/tri.obj", "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl red\nf 1/1 2/2 3/3\n");
  f.mtl = tmp.write("src/tri.mtl", "newmtl red\nKd 1 0 0\n");
  std::string scene =
      "scene: { name: deps, duration: 1, frame_rate: 30 }\n"
      "models:\n"
      "  tri: { file: tri.obj }\n";
  if (with_gltf) {
    const fs::path box = testing::shared_assets() / "gltf" / "BoxTextured-glTF";
    f.gltf = tmp / "src/box/BoxTextured.gltf";
    f.bin = tmp / "src/box/BoxTextured0.bin";
    f.gltf_image = tmp / "src/box/CesiumLogoFlat.png";
    fs::create_directories(f.gltf.parent_path());
    fs::copy_file(box / "BoxTextured.gltf", f.gltf);
    fs::copy_file(box / "BoxTextured0.bin", f.bin);
    fs::copy_file(box / "CesiumLogoFlat.png", f.gltf_image);
    scene += "  box: { file: box/BoxTextured.gltf }\n";
  }
  scene +=
      "textures:\n"
      "  t: { file: \"tex dir#1/a b$c:d.png\" }\n"
      "materials:\n"
      "  m: { shading: phong_hemisphere_texture, diffuse_texture: t }\n"
      "entities:\n"
      "  a: { model: tri, material: m }\n"
      "  c: { model: tri }\n";  // drawn with the OBJ's own materials, so its .mtl file is read
  if (with_gltf) scene += "  b: { model: box }\n";
  f.scene = tmp.write("src/scene.yaml", scene);
  return f;
}

std::optional<std::vector<std::uint8_t>> compile_with(const fs::path& scene, const fs::path& pack,
                                                      const fs::path& depfile, Diagnostics& diags,
                                                      CompileReport* report = nullptr) {
  CompileOptions o;
  o.input = scene;
  o.output = pack;
  o.depfile = depfile;
  o.use_cache = false;
  return compile(o, diags, report);
}

TEST(Depfile, NamesThePackAndEveryFileTheCompileRead) {
  DIORAMA_NEED_SHARED_ASSETS("gltf");
  TempDir tmp;
  const SceneFiles f = write_scene(tmp, true);
  Diagnostics diags;
  ASSERT_TRUE(compile_with(f.scene, tmp / "out.pack", tmp / "out.d", diags)) << messages(diags);
  const std::string text = read_text(tmp / "out.d");
  const auto target = escape_make_path((tmp / "out.pack").string());
  ASSERT_EQ(text.rfind(*target + ":", 0), 0u) << text;
  for (const fs::path& p : {f.scene, f.texture, f.obj, f.mtl, f.gltf, f.bin, f.gltf_image}) {
    const auto e = escape_make_path(fs::canonical(p).string());
    const bool listed = text.find("  " + *e + " \\\n") != std::string::npos || text.find("  " + *e + "\n") != std::string::npos;
    EXPECT_TRUE(listed) << p << " missing from\n" << text;
  }
}

TEST(Depfile, WrittenOnlyWhenThePackIs) {
  TempDir tmp;
  const auto scene = tmp.write("bad.yaml", "scene: { name: x, duration: 1, frame_rate: 30 }\nentities:\n  a: { model: nothing }\n");
  Diagnostics diags;
  EXPECT_FALSE(compile_with(scene, tmp / "out.pack", tmp / "out.d", diags));
  EXPECT_FALSE(fs::exists(tmp / "out.d"));
  EXPECT_FALSE(fs::exists(tmp / "out.pack"));
}

// Every way the depfile cannot be written leaves the old pack as it was and nothing else behind.
TEST(Depfile, UnwritableDepfileLeavesThePackUnchanged) {
  TempDir tmp;
  const SceneFiles f = write_scene(tmp, false);
  const fs::path pack = tmp / "out/scene.pack";
  fs::create_directories(pack.parent_path());
  std::ofstream(pack, std::ios::binary) << "the old pack";
  fs::create_directories(tmp / "out/a_directory.d");
  const std::set<std::string> before = entries(pack.parent_path());
  for (const fs::path& depfile : {tmp / "missing/folder/x.d", tmp / "out/a_directory.d", fs::path("/proc/diorama_x.d")}) {
    Diagnostics diags;
    EXPECT_FALSE(compile_with(f.scene, pack, depfile, diags)) << depfile;
    EXPECT_TRUE(diags.contains(Code::DepfileWrite)) << depfile << "\n" << messages(diags);
    for (const auto& d : diags.items()) {
      if (d.code == Code::DepfileWrite) {
        EXPECT_EQ(d.loc.file, depfile.string());
      }
    }
    EXPECT_EQ(read_text(pack), "the old pack") << depfile;
    EXPECT_EQ(entries(pack.parent_path()), before) << depfile;
    EXPECT_TRUE(fs::is_directory(tmp / "out/a_directory.d"));
  }
}

TEST(Depfile, RefusedOverAnInputOrThePack) {
  TempDir tmp;
  const SceneFiles f = write_scene(tmp, false);
  const std::string texture_before = read_text(f.texture);
  for (const fs::path& depfile : {f.scene, f.texture, tmp / "out.pack"}) {
    Diagnostics diags;
    EXPECT_FALSE(compile_with(f.scene, tmp / "out.pack", depfile, diags)) << depfile;
    EXPECT_TRUE(diags.contains(Code::OutputIsInput)) << messages(diags);
  }
  EXPECT_EQ(read_text(f.texture), texture_before);
  EXPECT_FALSE(fs::exists(tmp / "out.pack"));
}

// What a build system reads: Ninja's deps = gcc records every prerequisite as a path it can
// stat, GNU Make reads the same file as a rule. Paths with spaces, '#', '$' and ':' included.
TEST(Depfile, NinjaAndMakeReadTheExactPaths) {
  if (!testing::have_program("ninja")) GTEST_SKIP() << "needs ninja on PATH";
  TempDir tmp;
  const SceneFiles f = write_scene(tmp, false);
  Diagnostics diags;
  ASSERT_TRUE(compile_with(f.scene, tmp / "out.pack", tmp / "out.pack.d", diags)) << messages(diags);
  // A rule whose command only reproduces the depfile: what Ninja then records is what it read.
  tmp.write("build.ninja",
            "rule copy\n  command = cp saved.d $out.d && touch $out\n  deps = gcc\n  depfile = $out.d\n"
            "build out.pack: copy\n");
  fs::copy_file(tmp / "out.pack.d", tmp / "saved.d");
  // The depfile's target must be the build statement's output as Ninja spells it.
  std::string saved = read_text(tmp / "saved.d");
  saved.replace(0, saved.find(':'), "out.pack");
  std::ofstream(tmp / "saved.d", std::ios::binary | std::ios::trunc) << saved;
  auto r = testing::run_program("ninja", "-C " + testing::q(tmp.path()), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = testing::run_program("ninja", "-C " + testing::q(tmp.path()) + " -t deps out.pack", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const fs::path& p : {f.scene, f.texture, f.obj, f.mtl}) {
    EXPECT_NE(r.out.find("    " + fs::canonical(p).string() + "\n"), std::string::npos) << p << " not in\n" << r.out;
  }
  if (testing::have_program("make")) {
    // Make: the pack is out of date exactly when one of the files is newer.
    tmp.write("Makefile", "include saved.d\nout.pack:\n\t@echo rebuilt\n");
    const auto make = [&] { return testing::run_program("make", "-C " + testing::q(tmp.path()) + " -s", tmp); };
    r = make();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
    fs::last_write_time(f.texture, fs::last_write_time(tmp / "out.pack") + std::chrono::seconds(5));
    r = make();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "rebuilt\n");
  }
}

TEST(Report, ListsInputsOutputsStagesAndDedup) {
  TempDir tmp;
  fs::copy_file(testing::source_dir() / "scenes" / "assets" / "checker.png", tmp / "checker.png");
  const auto scene = tmp.write("s.yaml",
                               "scene: { name: r, duration: 1, frame_rate: 30 }\n"
                               "models:\n  a: { primitive: { type: cube, size: 1 } }\n  b: { primitive: { type: cube, size: 1 } }\n"
                               "textures:\n  x: { file: checker.png }\n  y: { file: checker.png }\n"
                               "materials:\n  m: { shading: phong_hemisphere_texture, diffuse_texture: x }\n"
                               "  n: { shading: phong_hemisphere_texture, diffuse_texture: y }\n"
                               "entities:\n  e: { model: a, material: m }\n  f: { model: b, material: n }\n"
                               "  g: { model: a, scale: [1, 0, 1] }\n");
  CompileOptions o;
  o.input = scene;
  o.output = tmp / "s.pack";
  o.depfile = tmp / "s.d";
  o.use_cache = false;
  Diagnostics diags;
  CompileReport report;
  const auto bytes = compile(o, diags, &report);
  ASSERT_TRUE(bytes) << messages(diags);
  const auto j = nlohmann::json::parse(report_json(o, report, diags, {"9.9.9", 0, *bytes}));
  EXPECT_EQ(j["report_version"], 1);
  EXPECT_EQ(j["tool"]["version"], "9.9.9");
  EXPECT_EQ(j["exit_status"], 0);
  EXPECT_TRUE(j["success"].get<bool>());
  ASSERT_EQ(j["inputs"].size(), 2u) << j.dump(2);
  EXPECT_EQ(j["inputs"][0]["path"], fs::canonical(scene).string());
  const auto scene_bytes = testing::read_bytes(scene);
  EXPECT_EQ(j["inputs"][0]["xxh3_128"], content_hash_hex(scene_bytes));
  EXPECT_EQ(j["inputs"][0]["size"], scene_bytes.size());
  EXPECT_EQ(j["inputs"][1]["path"], fs::canonical(tmp / "checker.png").string());
  EXPECT_EQ(j["inputs"][1]["xxh3_128"], content_hash_hex(testing::read_bytes(tmp / "checker.png")));
  EXPECT_EQ(j["outputs"]["pack"]["path"], o.output.string());
  EXPECT_EQ(j["outputs"]["pack"]["size"], bytes->size());
  EXPECT_EQ(j["outputs"]["pack"]["xxh3_128"], content_hash_hex(testing::read_bytes(o.output)));
  EXPECT_EQ(j["outputs"]["depfile"], o.depfile.string());
  std::vector<std::string> stages;
  for (const auto& s : j["stages"]) {
    stages.push_back(s["name"]);
    EXPECT_GE(s["seconds"].get<double>(), 0.0);
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"load", "import", "bake", "write"}));
  EXPECT_EQ(j["dedup"]["meshes_in"], 2u);
  EXPECT_EQ(j["dedup"]["meshes_stored"], 1u);
  EXPECT_EQ(j["dedup"]["textures_in"], 2u);
  EXPECT_EQ(j["dedup"]["textures_stored"], 1u);
  EXPECT_FALSE(j["cache"]["enabled"].get<bool>());
  // The zero scale is a warning, which the report carries with its code and place.
  EXPECT_EQ(j["warnings"], 1);
  ASSERT_EQ(j["diagnostics"].size(), 1u);
  EXPECT_EQ(j["diagnostics"][0]["code"], "W0121");
  EXPECT_EQ(j["diagnostics"][0]["file"], scene.string());
  EXPECT_EQ(j["diagnostics"][0]["line"], 14);
}

TEST(Report, AFailedCompileReportsItsErrorsAndNoPack) {
  TempDir tmp;
  const auto scene = tmp.write("bad.yaml", "scene: { name: x, duration: 1, frame_rate: 30 }\nentities:\n  a: { model: nothing }\n");
  CompileOptions o;
  o.input = scene;
  o.output = tmp / "out.pack";
  o.depfile = tmp / "out.d";
  Diagnostics diags;
  CompileReport report;
  ASSERT_FALSE(compile(o, diags, &report));
  const auto j = nlohmann::json::parse(report_json(o, report, diags, {"1", 1, {}}));
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_EQ(j["exit_status"], 1);
  EXPECT_FALSE(j["outputs"]["pack"]["written"].get<bool>());
  EXPECT_FALSE(j["outputs"]["pack"].contains("xxh3_128"));
  EXPECT_TRUE(j["outputs"]["depfile"].is_null());
  EXPECT_GE(j["errors"].get<int>(), 1);
  EXPECT_EQ(j["diagnostics"][0]["code"], "E0104");
  EXPECT_EQ(j["diagnostics"][0]["line"], 3);
}

TEST(Report, UnwritablePathIsAnErrorAndLeavesNothing) {
  TempDir tmp;
  fs::create_directories(tmp / "dir.json");
  const auto scene = tmp.write("s.yaml", "scene: { name: x, duration: 1, frame_rate: 30 }\n");
  CompileOptions o;
  o.input = scene;
  o.output = tmp / "s.pack";
  CompileReport report;
  report.inputs.push_back({fs::canonical(scene), 0, ""});
  const std::set<std::string> before = entries(tmp.path());
  for (const fs::path& path : {tmp / "missing/r.json", tmp / "dir.json", fs::path("/proc/diorama_r.json")}) {
    Diagnostics diags;
    EXPECT_FALSE(write_report(path, "{}\n", o, report, diags)) << path;
    ASSERT_TRUE(diags.contains(Code::ReportWrite)) << messages(diags);
    EXPECT_EQ(diags.items()[0].loc.file, path.string());
    EXPECT_EQ(entries(tmp.path()), before);
  }
  for (const fs::path& path : {scene, o.output}) {
    Diagnostics diags;
    EXPECT_FALSE(write_report(path, "{}\n", o, report, diags)) << path;
    EXPECT_TRUE(diags.contains(Code::OutputIsInput)) << messages(diags);
  }
  EXPECT_EQ(read_text(scene), "scene: { name: x, duration: 1, frame_rate: 30 }\n");
  Diagnostics diags;
  ASSERT_TRUE(write_report(tmp / "r.json", "{}\n", o, report, diags)) << messages(diags);
  EXPECT_EQ(read_text(tmp / "r.json"), "{}\n");
}

// Through the program: what a build tool and a CI step see.
class CompileCli : public ::testing::Test {
 protected:
  testing::CliRun compile(const std::string& args) {
    return testing::run_program(DIORAMA_COMPILE_EXE, args + " --no-cache", tmp_);
  }
  TempDir tmp_;
};

// A real Ninja with deps = gcc: built once, nothing to do when nothing changed, the pack again
// when a texture the scene names (known to Ninja only from the depfile) is touched.
TEST_F(CompileCli, NinjaRebuildsThePackWhenATextureChangesAndOnlyThen) {
  if (!testing::have_program("ninja")) GTEST_SKIP() << "needs ninja on PATH";
  const SceneFiles f = write_scene(tmp_, false);
  tmp_.write("build.ninja", std::string("rule dc\n  command = '") + DIORAMA_COMPILE_EXE +
                                "' $in -o $out -MD -MF $out.d --no-cache -q\n  deps = gcc\n  depfile = $out.d\n"
                                "build out.pack: dc src/scene.yaml\n");
  const auto ninja = [&](const std::string& args) {
    return testing::run_program("ninja", "-C " + testing::q(tmp_.path()) + " " + args, tmp_);
  };
  auto r = ninja("");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  ASSERT_TRUE(fs::exists(tmp_ / "out.pack"));
  r = ninja("-n -d explain");
  EXPECT_NE(r.out.find("no work to do"), std::string::npos) << r.out << r.err;
  for (const fs::path& input : {f.texture, f.obj}) {
    // Now, which is after the pack was written (not in the future, so the next pack is newer).
    fs::last_write_time(input, fs::file_time_type::clock::now());
    r = ninja("-n -d explain");
    EXPECT_EQ(r.out.find("no work to do"), std::string::npos) << input << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(fs::canonical(input).string()), std::string::npos) << "ninja's reason names the file:\n" << r.err;
    r = ninja("");
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    r = ninja("-n");
    EXPECT_NE(r.out.find("no work to do"), std::string::npos) << r.out;
  }
}

TEST_F(CompileCli, ReportIsWrittenOnSuccessAndOnFailureWithTheExitStatus) {
  const SceneFiles f = write_scene(tmp_, false);
  auto r = compile(testing::q(f.scene) + " -o " + testing::q(tmp_ / "a.pack") + " --report " + testing::q(tmp_ / "a.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(read_text(tmp_ / "a.json"));
  EXPECT_EQ(j["exit_status"], 0);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(j["outputs"]["pack"]["xxh3_128"], content_hash_hex(testing::read_bytes(tmp_ / "a.pack")));
  EXPECT_FALSE(j["tool"]["version"].get<std::string>().empty());

  const auto bad = tmp_.write("bad.yaml", "scene: { name: x, duration: 1, frame_rate: 30 }\nentities:\n  a: { model: nothing }\n");
  r = compile(testing::q(bad) + " -o " + testing::q(tmp_ / "b.pack") + " --report " + testing::q(tmp_ / "b.json"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  j = nlohmann::json::parse(read_text(tmp_ / "b.json"));
  EXPECT_EQ(j["exit_status"], 1);
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_EQ(j["diagnostics"][0]["code"], "E0104");
  EXPECT_FALSE(fs::exists(tmp_ / "b.pack"));
}

TEST_F(CompileCli, AnUnwritableDepfileIsAnIoErrorAndThePackStaysAsItWas) {
  const SceneFiles f = write_scene(tmp_, false);
  std::ofstream(tmp_ / "old.pack", std::ios::binary) << "old";
  for (const std::string& where : {std::string("/proc/x.d"), (tmp_ / "no/such/x.d").string()}) {
    const auto r = compile(testing::q(f.scene) + " -o " + testing::q(tmp_ / "old.pack") + " -MF " + testing::q(where));
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find(where + ": error[E0503]:"), std::string::npos) << r.err;
    EXPECT_EQ(read_text(tmp_ / "old.pack"), "old");
  }
}

TEST_F(CompileCli, AnUnwritableReportIsAnIoError) {
  const SceneFiles f = write_scene(tmp_, false);
  const auto r = compile(testing::q(f.scene) + " -o " + testing::q(tmp_ / "a.pack") + " --report " +
                         testing::q(tmp_ / "no/such/r.json"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("r.json: error[E0504]:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp_ / "no"));
  // A report over the scene is refused before anything is written.
  const std::string scene_before = read_text(f.scene);
  const auto r2 = compile(testing::q(f.scene) + " -o " + testing::q(tmp_ / "c.pack") + " --report " + testing::q(f.scene));
  EXPECT_EQ(r2.exit_code, 1) << r2.err;
  EXPECT_NE(r2.err.find("E0502"), std::string::npos) << r2.err;
  EXPECT_EQ(read_text(f.scene), scene_before);
  EXPECT_FALSE(fs::exists(tmp_ / "c.pack"));
}

TEST_F(CompileCli, DiagnosticsAsJsonAndSarifOnStderr) {
  const auto bad = tmp_.write("bad.yaml", "scene: { name: x, duration: 1, frame_rate: 30 }\nentities:\n  a: { model: nothing }\n");
  auto r = compile(testing::q(bad) + " -o " + testing::q(tmp_ / "b.pack") + " --diagnostics-format=json");
  EXPECT_EQ(r.exit_code, 1);
  const auto j = nlohmann::json::parse(r.err);  // the whole of stderr is the document
  ASSERT_TRUE(j.is_array());
  EXPECT_EQ(j[0]["kind"], "error");
  EXPECT_EQ(j[0]["code"], "E0104");
  EXPECT_EQ(j[0]["locations"][0]["caret"]["line"], 3);
  r = compile(testing::q(bad) + " -o " + testing::q(tmp_ / "b.pack") + " --diagnostics-format sarif");
  EXPECT_EQ(r.exit_code, 1);
  const auto s = nlohmann::json::parse(r.err);
  EXPECT_EQ(s["version"], "2.1.0");
  EXPECT_EQ(s["runs"][0]["results"][0]["ruleId"], "E0104");
  EXPECT_EQ(s["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["region"]["startLine"], 3);
  r = compile(testing::q(bad) + " -o " + testing::q(tmp_ / "b.pack") + " --diagnostics-format xml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
}  // namespace diorama
