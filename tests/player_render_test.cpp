// diorama-play as a user runs it: its errors and exit codes, and the properties every frame
// must have whatever the goldens say: the two headless backends agree, rendering is
// repeatable, the clock moves things, and --frames and --time agree on what a time looks like.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdlib>
#include <fstream>

#include "diff/image_diff.h"
#include "diff/png_io.h"
#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::q;
using testing::TempDir;

constexpr const char* kSize = " --size 256x144";

diff::Image load(const fs::path& p) {
  auto r = diff::read_png(p);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : diff::format_error(r.error()));
  return r.ok() ? *r : diff::Image{};
}

bool same_pixels(const diff::Image& a, const diff::Image& b) {
  return diff::compare(a, b, diff::Tolerance{}).match;
}

TEST(PlayerCli, HelpListsEveryFlagAndExitCodes) {
  TempDir tmp;
  const CliRun r = testing::run_player("--help", tmp);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--backend", "--size", "--fullscreen", "--msaa", "--camera", "--time", "--frames", "-o",
                           "--video", "--quit-after", "--verbose", "--no-vsync"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
}

TEST(PlayerCli, MissingPackIsAnErrorNamingIt) {
  TempDir tmp;
  const CliRun r = testing::run_player(q(tmp / "nope.pack") + " -o " + q(tmp / "x.png"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nope.pack: error[E0701]"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "x.png"));
}

TEST(PlayerCli, FifoInPlaceOfThePackIsRefusedWithoutHanging) {
  TempDir tmp;
  const fs::path fifo = tmp / "pipe.pack";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const CliRun r = testing::run_player(q(fifo) + " -o " + q(tmp / "x.png"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("pipe.pack: error[E0701]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
}

TEST(PlayerCli, CorruptPackIsRefusedBeforeAnyDrawing) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  auto bytes = testing::read_bytes(pack);
  bytes[bytes.size() / 2] ^= 0x5a;  // the checksum no longer matches
  const fs::path bad = tmp / "bad.pack";
  std::ofstream(bad, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  const CliRun r = testing::run_player(q(bad) + " -o " + q(tmp / "x.png"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.pack: error[E0702]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad-checksum"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "x.png"));

  std::ofstream(tmp / "text.pack") << "scene:\n  name: not a pack\n";
  const CliRun t = testing::run_player(q(tmp / "text.pack") + " -o " + q(tmp / "x.png"), tmp);
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_NE(t.err.find("error[E0702]"), std::string::npos) << t.err;
}

TEST(PlayerCli, UnknownCameraListsTheCameras) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const CliRun r = testing::run_player(q(pack) + " --camera side -o " + q(tmp / "x.png"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("error[E0707]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("overview"), std::string::npos) << r.err;
}

TEST(PlayerCli, BadFlagsExit2) {
  TempDir tmp;
  EXPECT_EQ(testing::run_player("", tmp).exit_code, 2);
  EXPECT_EQ(testing::run_player("a.pack --size 0x10 -o x.png", tmp).exit_code, 2);
  EXPECT_EQ(testing::run_player("a.pack --frames 5:2 -o x_%04d.png", tmp).exit_code, 2);
  EXPECT_EQ(testing::run_player("a.pack --backend vulkan -o x.png", tmp).exit_code, 2);
  EXPECT_EQ(testing::run_player("a.pack --bogus", tmp).exit_code, 2);
}

TEST(PlayerCli, UnwritableOutputFailsAndLeavesNothing) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const CliRun r = testing::run_player(q(pack) + kSize + " -o " + q(tmp / "missing" / "x.png"), tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("error[E0705]"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "missing"));
}

TEST(PlayerCli, SaysWhichBackendItUsed) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const CliRun r = testing::run_player(q(pack) + kSize + " --verbose -o " + q(tmp / "x.png"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("backend egl"), std::string::npos) << r.err;  // EGL is probed first
  EXPECT_NE(r.err.find("GL renderer"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("shaders built in"), std::string::npos) << r.err;
}

TEST(PlayerRender, EglAndOsmesaGiveIdenticalPixels) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/showcase.yaml", tmp);
  for (const char* backend : {"egl", "osmesa"}) {
    const CliRun r = testing::run_player(q(pack) + kSize + " --backend " + backend + " -o " +
                                             q(tmp / (std::string(backend) + ".png")), tmp);
    ASSERT_EQ(r.exit_code, 0) << backend << ": " << r.err;
  }
  const auto egl = load(tmp / "egl.png");
  const auto osmesa = load(tmp / "osmesa.png");
  const auto result = diff::compare(egl, osmesa, diff::Tolerance{});
  EXPECT_TRUE(result.match) << result.reason;
}

TEST(PlayerRender, SameFrameTwiceGivesSameBytes) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  for (const char* name : {"a.png", "b.png"})
    ASSERT_EQ(testing::run_player(q(pack) + kSize + " --time 3.5 -o " + q(tmp / name), tmp).exit_code, 0);
  EXPECT_EQ(testing::read_bytes(tmp / "a.png"), testing::read_bytes(tmp / "b.png"));
}

TEST(PlayerRender, ConsecutiveOrbitFramesDiffer) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const CliRun r = testing::run_player(q(pack) + kSize + " --frames 40:42 -o " + q(tmp / "f_%03d.png"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = load(tmp / "f_040.png");
  const auto b = load(tmp / "f_041.png");
  const auto c = load(tmp / "f_042.png");
  EXPECT_FALSE(same_pixels(a, b));
  EXPECT_FALSE(same_pixels(b, c));
}

TEST(PlayerRender, FramesAndTimeAgree) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  // Frame 36 of a 30 fps scene is at 1.2 s.
  ASSERT_EQ(testing::run_player(q(pack) + kSize + " --frames 30:40:6 -o " + q(tmp / "f_%04d.png"), tmp).exit_code, 0);
  ASSERT_EQ(testing::run_player(q(pack) + kSize + " --time 1.2 -o " + q(tmp / "t.png"), tmp).exit_code, 0);
  EXPECT_TRUE(fs::exists(tmp / "f_0030.png"));
  EXPECT_FALSE(fs::exists(tmp / "f_0031.png"));  // step 6
  EXPECT_TRUE(same_pixels(load(tmp / "f_0036.png"), load(tmp / "t.png")));
  EXPECT_FALSE(same_pixels(load(tmp / "f_0030.png"), load(tmp / "t.png")));
}

TEST(PlayerRender, SizeFlagSetsTheImageSize) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  ASSERT_EQ(testing::run_player(q(pack) + " --size 97x61 -o " + q(tmp / "x.png"), tmp).exit_code, 0);
  const auto img = load(tmp / "x.png");
  EXPECT_EQ(img.width, 97);
  EXPECT_EQ(img.height, 61);
}

TEST(PlayerRender, MsaaSmoothsEdgesOnlyWhenAskedFor) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/showcase.yaml", tmp);
  ASSERT_EQ(testing::run_player(q(pack) + kSize + " -o " + q(tmp / "plain.png"), tmp).exit_code, 0);
  ASSERT_EQ(testing::run_player(q(pack) + kSize + " --msaa 4 -o " + q(tmp / "msaa.png"), tmp).exit_code, 0);
  const auto plain = load(tmp / "plain.png");
  const auto msaa = load(tmp / "msaa.png");
  const auto result = diff::compare(plain, msaa, diff::Tolerance{0, 0.0});
  EXPECT_FALSE(result.match);
  // Only edges change: most pixels are untouched.
  EXPECT_LT(result.failing_fraction(), 0.2) << result.reason;
}

TEST(PlayerRender, OtherCameraGivesAnotherPicture) {
  TempDir tmp;
  const std::string scene = R"(scene: {name: two_cameras, duration: 1, frame_rate: 10}
cameras:
  front: {position: [0, 0, 5], look_at: [0, 0, 0], default: true}
  top: {position: [0, 6, 0.01], look_at: [0, 0, 0]}
lights:
  sun: {type: directional, direction: [0, -1, -1]}
models:
  box: {primitive: {type: cube, size: 1}}
entities:
  box: {model: box, translate: [1, 0, 0]}
)";
  const fs::path src = tmp.write("two.yaml", scene);
  const fs::path pack = tmp / "two.pack";
  ASSERT_EQ(testing::run_program(DIORAMA_COMPILE_EXE, q(src) + " -o " + q(pack) + " -q", tmp).exit_code, 0);
  ASSERT_EQ(testing::run_player(q(pack) + kSize + " -o " + q(tmp / "front.png"), tmp).exit_code, 0);
  ASSERT_EQ(testing::run_player(q(pack) + kSize + " --camera front -o " + q(tmp / "front2.png"), tmp).exit_code, 0);
  ASSERT_EQ(testing::run_player(q(pack) + kSize + " --camera top -o " + q(tmp / "top.png"), tmp).exit_code, 0);
  EXPECT_TRUE(same_pixels(load(tmp / "front.png"), load(tmp / "front2.png")));
  EXPECT_FALSE(same_pixels(load(tmp / "front.png"), load(tmp / "top.png")));
}

TEST(PlayerVideo, EncodesAnMp4) {
  if (!testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed";
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const CliRun r = testing::run_player(q(pack) + " --size 128x72 --frames 0:14 --video " + q(tmp / "o.mp4"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto bytes = testing::read_bytes(tmp / "o.mp4");
  ASSERT_GT(bytes.size(), 12u);
  EXPECT_EQ(std::string(bytes.begin() + 4, bytes.begin() + 8), "ftyp");
  // A truncated MP4 starts the same way; only decoding every frame shows the file is whole.
  if (!testing::have_program("ffprobe")) GTEST_SKIP() << "ffprobe is not installed (Debian package ffmpeg): o.mp4 was not decoded";
  const CliRun probe = testing::run_program(
      "ffprobe", "-v error -count_frames -show_entries stream=width,height,nb_read_frames -of default=nw=1 " +
                     q(tmp / "o.mp4"), tmp);
  EXPECT_EQ(probe.out, "width=128\nheight=72\nnb_read_frames=15\n") << probe.err;
}

TEST(PlayerWindow, RunsUnderXvfbAndQuitsOnTime) {
  if (!testing::have_program("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const CliRun r = testing::run_program("xvfb-run", "-a -n 181 -s '-screen 0 640x480x24' env " + testing::player_env() +
                                                        "'" DIORAMA_PLAY_EXE "' " + q(pack) +
                                                        " --size 320x180 --quit-after 0.5 --verbose",
                                        tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("backend glfw"), std::string::npos) << r.err;
  // 0.5 s of a 30 fps scene is 15 frames, whatever the wall clock did.
  EXPECT_NE(r.err.find("15 frames shown"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace diorama
