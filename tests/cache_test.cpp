// The import cache (compiler/cache/): a warm compile makes the cold compile's pack byte for
// byte and replays its warnings; a changed dependency, or a file appearing where the import
// found none, is a miss; corrupt, truncated and other-version entries are misses with W0520;
// an unusable folder is W0521 and an uncached compile; real concurrent processes and a
// SIGKILLed compile leave a cache that serves correct packs; eviction and the admin functions.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "compiler/cache/cache.h"
#include "compiler/compile.h"
#include "test_util.h"
#include "tests/quake_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string messages(const Diagnostics& d) {
  std::string s;
  for (const auto& item : d.items()) s += format(item) + "\n";
  return s;
}

// A valid MD3 (as md3_import_test's): `frames` frames, one tag, one one-triangle surface.
std::string md3_bytes(int frames) {
  testing::Writer w;
  const std::uint32_t nf = std::uint32_t(frames);
  const std::uint32_t ofs_frames = 108, ofs_tags = ofs_frames + 56 * nf, ofs_surfaces = ofs_tags + 112 * nf;
  const std::uint32_t surface_size = 108 + 12 + 68 + 3 * 8 + 3 * 8 * nf;
  w.text("IDP3", 4);
  w.u32(15);
  w.text("test.md3", 64);
  for (std::uint32_t v : {0u, nf, 1u, 1u, 0u, ofs_frames, ofs_tags, ofs_surfaces, ofs_surfaces + surface_size}) w.u32(v);
  for (std::uint32_t f = 0; f < nf; ++f) {
    for (float v : {0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f, 2.0f}) w.f32(v);
    w.text("(from ASE)", 16);
  }
  for (std::uint32_t f = 0; f < nf; ++f) {
    w.text("tag_weapon", 64);
    for (float v : {1.0f, 2.0f, 3.0f + float(f)}) w.f32(v);
    for (float v : {0.0f, 1.0f, 0.0f, -1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f}) w.f32(v);
  }
  w.text("IDP3", 4);
  w.text("body", 64);
  for (std::uint32_t v : {0u, nf, 1u, 3u, 1u, 108u, 120u, 188u, 212u, surface_size}) w.u32(v);
  for (std::uint32_t i : {0u, 2u, 1u}) w.u32(i);
  w.text("models/x/body.tga", 64);
  w.u32(0);
  for (float v : {0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 1.0f}) w.f32(v);
  for (std::uint32_t f = 0; f < nf; ++f) {
    const std::int32_t up = 64 * std::int32_t(f);
    const std::int32_t xyz[3][3] = {{0, 0, up}, {64, 0, up}, {64, 0, 64 + up}};
    for (const auto& p : xyz) {
      for (std::int32_t c : p) w.u16(std::uint32_t(c) & 0xFFFF);
      w.u16(192u << 8 | 64u);
    }
  }
  return w.str();
}

std::string animation_cfg() {
  std::string s = "sex m\n";
  for (int i = 0; i < 25; ++i) s += std::to_string(i) + "\t1\t0\t20\n";
  return s;
}

// A scene with a glTF (buffer and image), an OBJ with an .mtl and a texture (and one usemtl
// that names nothing: a W0306 to replay), an MD3 player part, a scene texture and a sky of
// six faces; `equirect` swaps the faces for a panorama.
fs::path write_scene(const TempDir& tmp, bool equirect = false) {
  const fs::path src = testing::source_dir();
  fs::copy(src / "scenes" / "assets", tmp / "assets", fs::copy_options::recursive | fs::copy_options::skip_existing);
  fs::copy(fs::path(DIORAMA_SHARED_ASSETS) / "gltf" / "BoxTextured-glTF", tmp / "box",
           fs::copy_options::recursive | fs::copy_options::skip_existing);
  tmp.write("crate/crate.obj",
            "mtllib crate.mtl\n"
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "usemtl wood\nf 1/1 2/2 3/3\n"
            "usemtl nothing\nf 1/1 3/3 4/4\n");
  tmp.write("crate/crate.mtl", "newmtl wood\nKd 1 1 1\nmap_Kd crate.png\n");
  fs::copy_file(src / "scenes" / "assets" / "checker.png", tmp / "crate" / "crate.png",
                fs::copy_options::skip_existing);
  tmp.write("player/lower.md3", md3_bytes(18));
  std::string sky = equirect ? "sky:\n  environment:\n    equirect: assets/sky_equirect.png\n"
                             : "sky:\n  environment:\n    faces:\n"
                               "      px: assets/sky_px.png\n      nx: assets/sky_nx.png\n"
                               "      py: assets/sky_py.png\n      ny: assets/sky_ny.png\n"
                               "      pz: assets/sky_pz.png\n      nz: assets/sky_nz.png\n";
  return tmp.write(equirect ? "pano.yaml" : "scene.yaml",
                   "scene:\n  name: cached\n" + sky +
                       "models:\n"
                       "  box:\n    file: box/BoxTextured.gltf\n"
                       "  crate:\n    file: crate/crate.obj\n"
                       "  legs:\n    file: player/lower.md3\n    import: { scale: 0.02 }\n"
                       "textures:\n  wood:\n    file: assets/wood.png\n  data:\n    file: assets/checker.png\n"
                       "    color_space: linear\n"
                       "materials:\n  floor:\n    shading: phong_hemisphere_texture\n    diffuse_texture: wood\n"
                       "  plain:\n    shading: phong_hemisphere_texture\n    diffuse_texture: data\n"
                       "entities:\n"
                       "  b: { model: box }\n  c: { model: crate }\n  l: { model: legs }\n"
                       "  w: { model: box, material: floor, translate: [2, 0, 0] }\n"
                       "  p: { model: crate, material: plain, translate: [-2, 0, 0] }\n");
}

struct Compiled {
  std::optional<std::vector<std::uint8_t>> bytes;
  Diagnostics diags;
  CompileReport report;
};

Compiled compile_scene(const fs::path& scene, const fs::path& out, const fs::path& cache_dir, unsigned threads = 0,
        std::uint64_t max_bytes = 1ull << 30) {
  CompileOptions o;
  o.input = scene;
  o.output = out;
  o.cache_dir = cache_dir;
  o.use_cache = !cache_dir.empty();
  o.cache_max_bytes = max_bytes;
  o.threads = threads;
  Compiled r;
  r.bytes = compile(o, r.diags, &r.report);
  return r;
}

std::vector<std::string> warning_lines(const Diagnostics& d) {
  std::vector<std::string> out;
  for (const auto& item : d.items())
    if (item.severity != Severity::Error) out.push_back(format(item));
  return out;
}

std::vector<fs::path> entries(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && (n.ends_with(".model") || n.ends_with(".images"))) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(b.data()),
                                                            static_cast<std::streamsize>(b.size()));
}

TEST(ImportCache, WarmCompileGivesTheColdPackAndReplaysWarnings) {
  for (const bool equirect : {false, true}) {
    TempDir tmp;
    const fs::path scene = write_scene(tmp, equirect);
    const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
    ASSERT_TRUE(plain.bytes) << messages(plain.diags);
    ASSERT_TRUE(plain.diags.contains(Code::ModelIgnored)) << "the scene should warn, so replay is tested";
    const Compiled cold = compile_scene(scene, tmp / "cold.pack", tmp / "cache", 4);
    ASSERT_TRUE(cold.bytes) << messages(cold.diags);
    EXPECT_EQ(cold.report.cache_hits, 0u);
    // Three models, two scene textures and the sky (six faces or one panorama).
    EXPECT_EQ(cold.report.cache_misses, equirect ? 6u : 11u);
    const Compiled warm = compile_scene(scene, tmp / "warm.pack", tmp / "cache", 4);
    ASSERT_TRUE(warm.bytes) << messages(warm.diags);
    EXPECT_EQ(warm.report.cache_misses, 0u);
    EXPECT_EQ(warm.report.cache_hits, cold.report.cache_misses);
    EXPECT_EQ(*cold.bytes, *plain.bytes);
    EXPECT_EQ(*warm.bytes, *plain.bytes);
    EXPECT_EQ(testing::read_bytes(tmp / "warm.pack"), *plain.bytes);
    EXPECT_EQ(warning_lines(warm.diags), warning_lines(plain.diags));
    // Every file the cold compile read is still an input of the warm one (for -MD, --report).
    std::vector<std::string> cold_inputs, warm_inputs;
    for (const auto& i : cold.report.inputs) cold_inputs.push_back(i.path.string() + " " + i.xxh3_128);
    for (const auto& i : warm.report.inputs) warm_inputs.push_back(i.path.string() + " " + i.xxh3_128);
    std::sort(cold_inputs.begin(), cold_inputs.end());
    std::sort(warm_inputs.begin(), warm_inputs.end());
    EXPECT_EQ(warm_inputs, cold_inputs);
    EXPECT_GE(warm_inputs.size(), 10u);
  }
}

TEST(ImportCache, WarningsAsErrorsFailWarmAsCold) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  CompileOptions o;
  o.input = scene;
  o.output = tmp / "out.pack";
  o.cache_dir = tmp / "cache";
  o.warnings_are_errors = true;
  for (int i = 0; i < 2; ++i) {
    Diagnostics d;
    EXPECT_FALSE(compile(o, d)) << "compile " << i;
    EXPECT_TRUE(d.contains(Code::ModelIgnored)) << "compile " << i;
  }
  EXPECT_FALSE(fs::exists(tmp / "out.pack"));
}

TEST(ImportCache, ScenesMovedElsewhereHitAndNameTheirOwnPaths) {
  TempDir tmp;
  const fs::path a = write_scene(tmp);
  const Compiled first = compile_scene(a, tmp / "a.pack", tmp / "cache");
  ASSERT_TRUE(first.bytes) << messages(first.diags);
  fs::create_directories(tmp / "moved");
  for (const char* d : {"assets", "box", "crate", "player"}) fs::copy(tmp / d, tmp / "moved" / d, fs::copy_options::recursive);
  fs::copy_file(a, tmp / "moved" / "scene.yaml");
  const Compiled plain = compile_scene(tmp / "moved" / "scene.yaml", tmp / "plain.pack", {});
  const Compiled moved = compile_scene(tmp / "moved" / "scene.yaml", tmp / "b.pack", tmp / "cache");
  ASSERT_TRUE(moved.bytes && plain.bytes) << messages(moved.diags);
  EXPECT_EQ(moved.report.cache_misses, 0u) << "content, not paths, is the key";
  EXPECT_EQ(*moved.bytes, *plain.bytes);
  EXPECT_EQ(warning_lines(moved.diags), warning_lines(plain.diags));
}

TEST(ImportCache, AChangedDependencyIsAMissAndTheNewPackIsRight) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  ASSERT_TRUE(compile_scene(scene, tmp / "a.pack", tmp / "cache").bytes);
  // The glTF's image, the OBJ's .mtl texture and the .mtl itself, each in turn.
  const std::vector<std::pair<fs::path, fs::path>> changes = {
      {tmp / "box" / "CesiumLogoFlat.png", tmp / "assets" / "wood.png"},
      {tmp / "crate" / "crate.png", tmp / "assets" / "sky_px.png"},
  };
  for (const auto& [target, replacement] : changes) {
    fs::copy_file(replacement, target, fs::copy_options::overwrite_existing);
    const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
    const Compiled warm = compile_scene(scene, tmp / "warm.pack", tmp / "cache");
    ASSERT_TRUE(plain.bytes && warm.bytes) << messages(warm.diags);
    EXPECT_EQ(warm.report.cache_misses, 1u) << target;
    EXPECT_EQ(*warm.bytes, *plain.bytes) << target;
  }
  tmp.write("crate/crate.mtl", "newmtl wood\nKd 0.5 0.25 1\nmap_Kd crate.png\n");
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  const Compiled warm = compile_scene(scene, tmp / "warm.pack", tmp / "cache");
  ASSERT_TRUE(plain.bytes && warm.bytes);
  EXPECT_EQ(warm.report.cache_misses, 1u);
  EXPECT_EQ(*warm.bytes, *plain.bytes);
}

TEST(ImportCache, AFileAppearingWhereTheImportFoundNoneIsAMiss) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  const Compiled before = compile_scene(scene, tmp / "a.pack", tmp / "cache");
  ASSERT_TRUE(before.bytes) << messages(before.diags);
  tmp.write("player/animation.cfg", animation_cfg());  // the MD3 looked for it and found none
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  const Compiled warm = compile_scene(scene, tmp / "warm.pack", tmp / "cache");
  ASSERT_TRUE(plain.bytes && warm.bytes) << messages(warm.diags);
  EXPECT_NE(*plain.bytes, *before.bytes) << "animation.cfg changes the clips";
  EXPECT_EQ(warm.report.cache_misses, 1u);
  EXPECT_EQ(*warm.bytes, *plain.bytes);
}

TEST(ImportCache, ChangedOptionsAreAMiss) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  ASSERT_TRUE(compile_scene(scene, tmp / "a.pack", tmp / "cache").bytes);
  std::string text;
  {
    const auto b = testing::read_bytes(scene);
    text.assign(b.begin(), b.end());
  }
  text.replace(text.find("scale: 0.02"), 11, "scale: 0.03");
  tmp.write("scene.yaml", text);
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  const Compiled warm = compile_scene(scene, tmp / "warm.pack", tmp / "cache");
  ASSERT_TRUE(plain.bytes && warm.bytes);
  EXPECT_EQ(warm.report.cache_misses, 1u);
  EXPECT_EQ(*warm.bytes, *plain.bytes);
}

TEST(ImportCache, BadEntriesAreMissesWithAWarningAndNeverAWrongPack) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  ASSERT_TRUE(plain.bytes);
  ASSERT_TRUE(compile_scene(scene, tmp / "a.pack", tmp / "cache").bytes);
  const std::vector<fs::path> all = entries(tmp / "cache");
  ASSERT_EQ(all.size(), 11u);
  const std::vector<std::function<void(std::vector<std::uint8_t>&)>> damage = {
      [](std::vector<std::uint8_t>& b) { b[b.size() / 2] ^= 0x10; },     // a flipped payload bit
      [](std::vector<std::uint8_t>& b) { b.resize(b.size() - 7); },       // truncated
      [](std::vector<std::uint8_t>& b) { b.resize(40); },                 // truncated in the header
      [](std::vector<std::uint8_t>& b) { b[64] = '9'; },                  // another compiler version
      [](std::vector<std::uint8_t>& b) { b[8] = 0x7f; },                  // another entry format
      [](std::vector<std::uint8_t>& b) { b.assign({'h', 'i'}); },         // not an entry at all
  };
  for (std::size_t k = 0; k < damage.size(); ++k) {
    for (const fs::path& e : all) {
      auto bytes = testing::read_bytes(e);
      damage[k](bytes);
      write_bytes(e, bytes);
    }
    const Compiled warm = compile_scene(scene, tmp / "warm.pack", tmp / "cache");
    ASSERT_TRUE(warm.bytes) << messages(warm.diags);
    EXPECT_EQ(*warm.bytes, *plain.bytes) << "damage " << k;
    EXPECT_EQ(warm.report.cache_hits, 0u) << "damage " << k;
    EXPECT_EQ(warm.report.cache_misses, 11u) << "damage " << k;
    std::size_t w0520 = 0;
    for (const auto& d : warm.diags.items()) w0520 += d.code == Code::CacheEntryInvalid;
    EXPECT_EQ(w0520, 11u) << "damage " << k << "\n" << messages(warm.diags);
    // Made again: the next compile hits every entry and warns about none.
    const Compiled again = compile_scene(scene, tmp / "again.pack", tmp / "cache");
    ASSERT_TRUE(again.bytes);
    EXPECT_EQ(again.report.cache_hits, 11u) << "damage " << k;
    EXPECT_FALSE(again.diags.contains(Code::CacheEntryInvalid));
    EXPECT_EQ(*again.bytes, *plain.bytes);
  }
}

TEST(ImportCache, AFolderThatIsAFileDegradesToNoCachingWithOneWarning) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  tmp.write("cachefile", "not a folder");
  for (const fs::path& dir : {tmp / "cachefile", tmp / "cachefile" / "below"}) {
    const Compiled r = compile_scene(scene, tmp / "out.pack", dir);
    ASSERT_TRUE(r.bytes) << messages(r.diags);
    EXPECT_EQ(*r.bytes, *plain.bytes);
    std::size_t w0521 = 0;
    for (const auto& d : r.diags.items()) w0521 += d.code == Code::CacheUnusable;
    EXPECT_EQ(w0521, 1u) << messages(r.diags);
    EXPECT_EQ(r.report.cache_warnings.size(), 1u);
    EXPECT_EQ(r.report.cache_hits + r.report.cache_misses, 0u);
  }
}

// --werror is about the scene: an unusable cache changes nothing in the pack, so its warning
// must not fail a CI build that insists on a clean scene.
TEST(ImportCache, AnUnusableCacheDoesNotFailWarningsAsErrors) {
  TempDir tmp;
  const fs::path scene = tmp.write("ball.yaml", "models:\n  ball: {primitive: {type: sphere}}\nentities:\n  b: {model: ball}\n");
  tmp.write("cachefile", "not a folder");
  CompileOptions o;
  o.input = scene;
  o.output = tmp / "out.pack";
  o.cache_dir = tmp / "cachefile";
  o.warnings_are_errors = true;
  Diagnostics diags;
  EXPECT_TRUE(compile(o, diags)) << messages(diags);
  EXPECT_TRUE(diags.contains(Code::CacheUnusable));
  EXPECT_TRUE(fs::exists(tmp / "out.pack"));
}

TEST(ImportCache, AReadOnlyFolderDegradesToNoCachingWithOneWarning) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  fs::create_directories(tmp / "ro" / "v1");
  ::chmod((tmp / "ro" / "v1").c_str(), 0555);
  ::chmod((tmp / "ro").c_str(), 0555);
  if (::access((tmp / "ro" / "v1").c_str(), W_OK) == 0) {
    ::chmod((tmp / "ro").c_str(), 0755);
    ::chmod((tmp / "ro" / "v1").c_str(), 0755);
    GTEST_SKIP() << "running as root: chmod 0555 leaves the folder writable (the file-in-place test covers W0521)";
  }
  const Compiled r = compile_scene(scene, tmp / "out.pack", tmp / "ro");
  ::chmod((tmp / "ro").c_str(), 0755);
  ::chmod((tmp / "ro" / "v1").c_str(), 0755);
  ASSERT_TRUE(r.bytes) << messages(r.diags);
  EXPECT_EQ(*r.bytes, *plain.bytes);
  EXPECT_TRUE(r.diags.contains(Code::CacheUnusable));
}

// Runs `f` in a child process; returns its pid.
template <class F> pid_t fork_and(F&& f) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(f() ? 0 : 1);
  return pid;
}

int wait_status(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(ImportCache, ConcurrentProcessesOnOneCacheAllMakeTheRightPack) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  ASSERT_TRUE(plain.bytes);
  for (int round = 0; round < 2; ++round) {  // a cold race, then a warm one
    std::vector<pid_t> kids;
    for (int k = 0; k < 4; ++k) {
      const fs::path out = tmp / ("out" + std::to_string(k) + ".pack");
      kids.push_back(fork_and([&] {
        const Compiled r = compile_scene(scene, out, tmp / "cache", 2);
        return r.bytes && !r.diags.contains(Code::CacheEntryInvalid) && !r.diags.contains(Code::CacheUnusable);
      }));
    }
    for (int k = 0; k < 4; ++k) {
      const int status = wait_status(kids[std::size_t(k)]);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "round " << round << " child " << k;
      EXPECT_EQ(testing::read_bytes(tmp / ("out" + std::to_string(k) + ".pack")), *plain.bytes);
    }
  }
  const Compiled warm = compile_scene(scene, tmp / "warm.pack", tmp / "cache");
  EXPECT_EQ(warm.report.cache_misses, 0u);
  EXPECT_EQ(*warm.bytes, *plain.bytes);
}

TEST(ImportCache, ASigkilledCompileLeavesTheOldPackAndNoTrustedHalfEntry) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  ASSERT_TRUE(plain.bytes);
  const std::vector<std::uint8_t> old_pack = {'o', 'l', 'd'};
  using clock = std::chrono::steady_clock;
  // How long a cold cached compile takes here, to spread the kills over all of it.
  const auto t0 = clock::now();
  ASSERT_TRUE(compile_scene(scene, tmp / "timing.pack", tmp / "timing-cache").bytes);
  const auto cold = std::chrono::duration_cast<std::chrono::microseconds>(clock::now() - t0);
  for (int k = 0; k < 12; ++k) {
    write_bytes(tmp / "out.pack", old_pack);
    const pid_t pid = fork_and([&] { return compile_scene(scene, tmp / "out.pack", tmp / "cache", 2).bytes.has_value(); });
    std::this_thread::sleep_for(cold * k / 10);
    ::kill(pid, SIGKILL);
    wait_status(pid);
    const auto now = testing::read_bytes(tmp / "out.pack");
    EXPECT_TRUE(now == old_pack || now == *plain.bytes) << "kill " << k;
    // Whatever the kill left, a compile on that cache warns of no bad entry and is right.
    const Compiled after = compile_scene(scene, tmp / "after.pack", tmp / "cache");
    ASSERT_TRUE(after.bytes) << messages(after.diags);
    EXPECT_EQ(*after.bytes, *plain.bytes) << "kill " << k;
    EXPECT_FALSE(after.diags.contains(Code::CacheEntryInvalid)) << messages(after.diags);
    fs::remove_all(tmp / "cache");
  }
}

TEST(ImportCache, StaleTemporariesAreRemovedAndNeverRead) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  ASSERT_TRUE(compile_scene(scene, tmp / "a.pack", tmp / "cache").bytes);
  const std::vector<fs::path> all = entries(tmp / "cache");
  ASSERT_FALSE(all.empty());
  // What a SIGKILL between naming a temporary and renaming it leaves: a hidden partial file.
  const fs::path stale = all[0].parent_path() / ("." + all[0].filename().string() + ".tmp-1");
  const fs::path fresh = all[0].parent_path() / ("." + all[0].filename().string() + ".tmp-2");
  write_bytes(stale, {1, 2, 3});
  write_bytes(fresh, {1, 2, 3});
  fs::last_write_time(stale, fs::file_time_type::clock::now() - std::chrono::hours(3));
  auto info = std::get<CacheInfo>(cache_info(tmp / "cache", 1));
  EXPECT_EQ(info.temporaries, 2u);
  fs::remove(all[0]);  // one miss, so this compile writes and cleans up
  const Compiled r = compile_scene(scene, tmp / "b.pack", tmp / "cache");
  ASSERT_TRUE(r.bytes);
  EXPECT_EQ(r.report.cache_misses, 1u);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(fresh)) << "a young temporary may be a live compile's";
}

TEST(ImportCache, LeastRecentlyUsedEntriesGoFirstPastTheCap) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  ASSERT_TRUE(compile_scene(scene, tmp / "a.pack", tmp / "cache").bytes);
  std::vector<fs::path> all = entries(tmp / "cache");
  ASSERT_EQ(all.size(), 11u);
  // Age every entry, then use them all (a warm compile): hits renew their times.
  for (const fs::path& e : all) fs::last_write_time(e, fs::file_time_type::clock::now() - std::chrono::hours(48));
  ASSERT_EQ(compile_scene(scene, tmp / "b.pack", tmp / "cache").report.cache_hits, 11u);
  for (const fs::path& e : all) {
    EXPECT_GT(fs::last_write_time(e), fs::file_time_type::clock::now() - std::chrono::hours(1)) << e;
  }
  // An old entry nobody uses and one new miss with a cap that keeps all but about one entry.
  const fs::path old_one = all[0].parent_path() / ("00000000000000000000000000000000.images");
  fs::copy_file(all[0], old_one);
  fs::last_write_time(old_one, fs::file_time_type::clock::now() - std::chrono::hours(100));
  std::uint64_t total = 0;
  for (const fs::path& e : entries(tmp / "cache")) total += fs::file_size(e);
  fs::remove(all[1]);
  const Compiled r = compile_scene(scene, tmp / "c.pack", tmp / "cache", 0, total - 1);
  ASSERT_TRUE(r.bytes);
  EXPECT_FALSE(fs::exists(old_one)) << "the least recently used entry goes";
  EXPECT_TRUE(fs::exists(all[1])) << "the entry just made stays";
  // A cap of nothing keeps nothing, and the compile still succeeds.
  fs::remove(all[2]);
  const Compiled none = compile_scene(scene, tmp / "d.pack", tmp / "cache", 0, 0);
  ASSERT_TRUE(none.bytes);
  EXPECT_TRUE(entries(tmp / "cache").empty());
}

TEST(ImportCache, InfoAndClear) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  auto empty = cache_info(tmp / "nothing", 123);
  ASSERT_TRUE(std::holds_alternative<CacheInfo>(empty));
  EXPECT_EQ(std::get<CacheInfo>(empty).entries, 0u);
  ASSERT_TRUE(compile_scene(scene, tmp / "a.pack", tmp / "cache").bytes);
  const auto info = std::get<CacheInfo>(cache_info(tmp / "cache", 1ull << 30));
  EXPECT_EQ(info.entries, 11u);
  std::uint64_t total = 0;
  for (const fs::path& e : entries(tmp / "cache")) total += fs::file_size(e);
  EXPECT_EQ(info.bytes, total);
  const std::string text = format_cache_info(info);
  EXPECT_NE(text.find("entries: 11\n"), std::string::npos) << text;
  EXPECT_NE(text.find((tmp / "cache").string()), std::string::npos) << text;
  tmp.write("cache/keep.txt", "not ours");
  const auto cleared = cache_clear(tmp / "cache");
  ASSERT_TRUE(std::holds_alternative<CacheInfo>(cleared));
  EXPECT_EQ(std::get<CacheInfo>(cleared).entries, 11u);
  EXPECT_TRUE(entries(tmp / "cache").empty());
  EXPECT_TRUE(fs::exists(tmp / "cache" / "keep.txt")) << "clear removes only what the cache made";
  tmp.write("file", "x");
  EXPECT_TRUE(std::holds_alternative<std::string>(cache_info(tmp / "file", 1)));
  EXPECT_TRUE(std::holds_alternative<std::string>(cache_clear(tmp / "file")));
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(ImportCache, ConcurrentDioramaCompileProcessesAgreeAndTheAdminFlagsWork) {
  TempDir tmp;
  const fs::path scene = write_scene(tmp);
  const Compiled plain = compile_scene(scene, tmp / "plain.pack", {});
  ASSERT_TRUE(plain.bytes);
  // Four diorama-compile processes at once on one empty cache, then four on the warm one.
  for (int round = 0; round < 2; ++round) {
    std::string cmd;
    for (int k = 0; k < 4; ++k) {
      cmd += "'" + std::string(DIORAMA_COMPILE_EXE) + "' " + q(scene) + " -o " + q(tmp / ("p" + std::to_string(k) + ".pack")) +
             " --cache-dir " + q(tmp / "cache") + " -q 2>" + q(tmp / ("e" + std::to_string(k) + ".txt")) +
             " || echo fail > " + q(tmp / ("f" + std::to_string(k))) + " &\n";
    }
    cmd += "wait\n";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    for (int k = 0; k < 4; ++k) {
      EXPECT_FALSE(fs::exists(tmp / ("f" + std::to_string(k)))) << "round " << round << " process " << k;
      EXPECT_EQ(testing::read_bytes(tmp / ("p" + std::to_string(k) + ".pack")), *plain.bytes) << round << " " << k;
      const auto err = testing::read_bytes(tmp / ("e" + std::to_string(k) + ".txt"));
      EXPECT_EQ(std::string(err.begin(), err.end()).find("W052"), std::string::npos);
    }
  }
  const auto info = testing::run_program(DIORAMA_COMPILE_EXE, "--cache-info --cache-dir " + q(tmp / "cache"), tmp);
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("entries: 11\n"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("limit: 1073741824 bytes"), std::string::npos) << info.out;
  const auto clear = testing::run_program(DIORAMA_COMPILE_EXE, "--cache-clear --cache-dir " + q(tmp / "cache"), tmp);
  EXPECT_EQ(clear.exit_code, 0) << clear.err;
  EXPECT_NE(clear.out.find("removed 11 entries"), std::string::npos) << clear.out;
  EXPECT_TRUE(entries(tmp / "cache").empty());
  const auto again = testing::run_program(DIORAMA_COMPILE_EXE, "--cache-info --cache-dir " + q(tmp / "cache"), tmp);
  EXPECT_NE(again.out.find("entries: 0\n"), std::string::npos) << again.out;
  tmp.write("afile", "x");
  const auto bad = testing::run_program(DIORAMA_COMPILE_EXE, "--cache-info --cache-dir " + q(tmp / "afile"), tmp);
  EXPECT_EQ(bad.exit_code, 3) << bad.out;
  EXPECT_NE(bad.err.find("not a folder"), std::string::npos) << bad.err;
  const auto with_scene = testing::run_program(DIORAMA_COMPILE_EXE, "--cache-info " + q(scene), tmp);
  EXPECT_EQ(with_scene.exit_code, 2);
}

}  // namespace
}  // namespace diorama
