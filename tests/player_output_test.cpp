// diorama-play's outputs through the real binary: checked before any context is made, never
// the pack, only formats it writes, --time with --video, and a video onto a full disk.
#include <sys/mount.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::q;
using testing::TempDir;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(PlayerOutputs, AMissingFolderIsReportedBeforeAnyContext) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const fs::path out = tmp / "no" / "such" / "x.png";
  const CliRun r = testing::run_player(q(pack) + " --verbose -o " + q(out), tmp);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(out.string() + ": error[E0705]: the folder '" + (tmp / "no" / "such").string() + "' does not exist"),
            std::string::npos)
      << r.err;
  // Nothing was set up: the backend line comes once a context exists.
  EXPECT_EQ(r.err.find("backend"), std::string::npos) << r.err;
  const CliRun v = testing::run_player(q(pack) + " --verbose --video " + q(tmp / "none" / "v.mp4"), tmp);
  EXPECT_EQ(v.exit_code, 1) << v.err;
  EXPECT_NE(v.err.find("error[E0705]"), std::string::npos) << v.err;
  EXPECT_EQ(v.err.find("backend"), std::string::npos) << v.err;
}

TEST(PlayerOutputs, TheOutputIsNeverThePack) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const auto before = testing::read_bytes(pack);
  fs::create_hard_link(pack, tmp / "same.png");
  fs::create_symlink(pack, tmp / "v.mp4");
  for (const std::string& args : {"-o " + q(tmp / "same.png"), "--video " + q(tmp / "v.mp4"),
                                  "-o " + q(tmp / "f_%d.png") + " --frames 0:0"}) {
    if (args.find("f_%d") != std::string::npos) fs::create_hard_link(pack, tmp / "f_0.png");
    const CliRun r = testing::run_player(q(pack) + " --size 32x18 " + args, tmp);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("error[E0709]: this output is the pack being played"), std::string::npos) << r.err;
  }
  EXPECT_EQ(testing::read_bytes(pack), before);
}

TEST(PlayerOutputs, OnlyFormatsThePlayerWrites) {
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const CliRun r = testing::run_player(q(pack) + " -o " + q(tmp / "x.jpg"), tmp);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("-o: error[E0700]: expected an image file ending in .png"), std::string::npos) << r.err;
  const CliRun v = testing::run_player(q(pack) + " --video " + q(tmp / "x.gif"), tmp);
  EXPECT_EQ(v.exit_code, 2) << v.err;
  EXPECT_NE(v.err.find("expected a video file ending in .mp4, .mkv, .webm, got '.gif'"), std::string::npos) << v.err;
  EXPECT_EQ(names_in(tmp.path()), (std::vector<std::string>{"orbit.pack", "stderr.txt"}));
}

// Frames in a video, by decoding all of them.
std::string frames_in(const fs::path& video, const TempDir& tmp) {
  return testing::run_program("ffprobe", "-v error -count_frames -show_entries stream=nb_read_frames -of default=nw=1 " +
                                             q(video), tmp)
      .out;
}

TEST(PlayerOutputs, VideoStartsAtTime) {
  if (!testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  if (!testing::have_program("ffprobe")) GTEST_SKIP() << "ffprobe is not installed (Debian package ffmpeg)";
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);  // 12 s at 30 fps: 360 frames
  CliRun r = testing::run_player(q(pack) + " --size 32x18 --time 11 --video " + q(tmp / "end.mp4"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(frames_in(tmp / "end.mp4", tmp), "nb_read_frames=30\n");  // 11 s to frame 359, not all 360
  r = testing::run_player(q(pack) + " --size 32x18 --time 2 --duration 0.5 --video " + q(tmp / "half.mp4"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(frames_in(tmp / "half.mp4", tmp), "nb_read_frames=15\n");
  r = testing::run_player(q(pack) + " --size 32x18 --time 12 --video " + q(tmp / "past.mp4"), tmp);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--time: error[E0700]: --time 12 is after the scene's last frame"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "past.mp4"));
}

TEST(PlayerOutputs, AVideoOntoAFullDiskFailsAndLeavesNothing) {
  if (!testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  TempDir tmp;
  const fs::path pack = testing::compile_scene("scenes/orbit.yaml", tmp);
  const fs::path mnt = tmp / "tiny";
  fs::create_directory(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "cannot mount a 64 KiB tmpfs to fill (" << std::strerror(errno)
                 << "); Video.ATruncatedMp4IsAnErrorEvenWhenFfmpegExits0 covers the check";
  }
  // 8 KiB left: the frames fit, the index at the end does not. ffmpeg 5.1 then says "Error
  // writing trailer ... No space left on device" and exits 0, with a file that does not play.
  { std::ofstream(mnt / "filler", std::ios::binary) << std::string(56 * 1024, '\0'); }
  const CliRun r = testing::run_player(q(pack) + " --size 320x180 --frames 0:59 --video " + q(mnt / "v.mp4"), tmp);
  const auto names = names_in(mnt);
  ::umount2(mnt.c_str(), MNT_DETACH);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(r.err.find("error[E0706]") != std::string::npos || r.err.find("error[E0705]") != std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_EQ(names, std::vector<std::string>{"filler"});
}

}  // namespace
}  // namespace diorama
