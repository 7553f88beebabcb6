// The player's command line, PNG frame output, sequence patterns and video encoding through
// ffmpeg. None of it needs an OpenGL context.
// The decoder that checks the player's PNGs is stb_image, compiled in Debian's libstb.
#include <stb/stb_image.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <chrono>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "common/atomic_write.h"
#include "player/frame_output.h"
#include "player/options.h"
#include "player/run.h"
#include "player/video.h"
#include "test_util.h"

#include <sys/mount.h>
#include <sys/stat.h>

#include <cstring>

namespace {

namespace fs = std::filesystem;
using namespace diorama::play;
using diorama::testing::TempDir;

Result<PlayOptions> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "diorama-play");
  return parse_options(args);
}

PlayOptions parse_ok(std::vector<std::string> args) {
  auto r = parse(args);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : format_error(r.error()));
  return r.ok() ? r.value() : PlayOptions{};
}

// Expects a usage error whose `where` is `where` and whose message contains `fragment`.
void expect_usage(std::vector<std::string> args, const std::string& where, const std::string& fragment = "") {
  std::string joined;
  for (const auto& a : args) joined += " [" + a + "]";
  auto r = parse(args);
  ASSERT_FALSE(r.ok()) << "accepted:" << joined;
  EXPECT_EQ(r.error().code, PlayCode::Usage) << joined;
  EXPECT_EQ(r.error().where, where) << joined << ": " << r.error().message;
  EXPECT_NE(r.error().message.find(fragment), std::string::npos)
      << joined << ": '" << r.error().message << "' lacks '" << fragment << "'";
}

// Only `keep` (or nothing) is left in the folder: no temporary file.
void expect_only(const fs::path& dir, const std::vector<std::string>& keep) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, keep);
}

// --- options -------------------------------------------------------------------------------

TEST(PlayOptions, DefaultsAreTheWindow) {
  const auto o = parse_ok({"scene.pack"});
  EXPECT_EQ(o.mode, Mode::Window);
  EXPECT_EQ(o.pack_path, "scene.pack");
  EXPECT_FALSE(o.backend);
  EXPECT_EQ(o.width, 1280);
  EXPECT_EQ(o.height, 720);
  EXPECT_FALSE(o.size_given);
  EXPECT_FALSE(o.fullscreen);
  EXPECT_TRUE(o.vsync);
  EXPECT_EQ(o.msaa, 0);
  EXPECT_FALSE(o.camera);
  EXPECT_EQ(o.time, 0.0);
  EXPECT_FALSE(o.frames);
  EXPECT_FALSE(o.quit_after);
  EXPECT_FALSE(o.verbose);
}

TEST(PlayOptions, EveryWindowFlagInBothForms) {
  for (bool inline_form : {false, true}) {
    auto flag = [&](const std::string& f, const std::string& v) {
      return inline_form ? std::vector<std::string>{f + "=" + v} : std::vector<std::string>{f, v};
    };
    std::vector<std::string> args = {"s.pack", "--fullscreen", "--no-vsync", "--verbose"};
    for (const auto& part : {flag("--backend", "glfw"), flag("--size", "640x480"), flag("--msaa", "4"),
                             flag("--camera", "top view"), flag("--quit-after", "2.5")}) {
      args.insert(args.end(), part.begin(), part.end());
    }
    const auto o = parse_ok(args);
    EXPECT_EQ(o.mode, Mode::Window);
    EXPECT_EQ(o.backend, Backend::Glfw);
    EXPECT_EQ(o.width, 640);
    EXPECT_EQ(o.height, 480);
    EXPECT_TRUE(o.size_given);
    EXPECT_TRUE(o.fullscreen);
    EXPECT_FALSE(o.vsync);
    EXPECT_EQ(o.msaa, 4);
    EXPECT_EQ(o.camera, "top view");
    EXPECT_EQ(o.quit_after, 2.5);
    EXPECT_TRUE(o.verbose);
  }
}

TEST(PlayOptions, Backends) {
  EXPECT_EQ(parse_ok({"s.pack", "--backend", "egl", "-o", "a.png"}).backend, Backend::Egl);
  EXPECT_EQ(parse_ok({"s.pack", "--backend=osmesa", "-o", "a.png"}).backend, Backend::OsMesa);
  // glfw with a headless mode renders offscreen in the window's context.
  EXPECT_EQ(parse_ok({"s.pack", "--backend", "glfw", "-o", "a.png"}).backend, Backend::Glfw);
  expect_usage({"s.pack", "--backend", "vulkan"}, "--backend", "expected egl, osmesa or glfw, got 'vulkan'");
  expect_usage({"s.pack", "--backend", "EGL"}, "--backend", "got 'EGL'");
}

TEST(PlayOptions, StillFrame) {
  auto o = parse_ok({"s.pack", "-o", "out.png"});
  EXPECT_EQ(o.mode, Mode::StillFrame);
  EXPECT_EQ(o.output, "out.png");
  EXPECT_EQ(o.time, 0.0);
  o = parse_ok({"--time", "1.25", "s.pack", "--output=out.png"});
  EXPECT_EQ(o.mode, Mode::StillFrame);
  EXPECT_EQ(o.time, 1.25);
  EXPECT_EQ(parse_ok({"s.pack", "-o", "a.png", "--time=0"}).time, 0.0);
  EXPECT_EQ(parse_ok({"s.pack", "-o", "a.png", "--time", "1e3"}).time, 1000.0);
  EXPECT_EQ(parse_ok({"s.pack", "-o", "a.png", "--time", ".5"}).time, 0.5);
  // A pattern is just a file name for a still frame.
  EXPECT_EQ(parse_ok({"s.pack", "-o", "f_%04d.png"}).mode, Mode::StillFrame);
}

TEST(PlayOptions, Sequence) {
  auto o = parse_ok({"s.pack", "-o", "out/f_%04d.png", "--frames", "3:10:2"});
  EXPECT_EQ(o.mode, Mode::Sequence);
  ASSERT_TRUE(o.frames);
  EXPECT_EQ(o.frames->first, 3);
  EXPECT_EQ(o.frames->last, 10);
  EXPECT_EQ(o.frames->step, 2);
  o = parse_ok({"s.pack", "--frames=0:0", "-o", "f%d.png"});
  ASSERT_TRUE(o.frames);
  EXPECT_EQ(o.frames->first, 0);
  EXPECT_EQ(o.frames->last, 0);
  EXPECT_EQ(o.frames->step, 1);
  // Exactly the limit of one million frames.
  o = parse_ok({"s.pack", "--frames", "0:999999", "-o", "f%d.png"});
  EXPECT_EQ(o.frames->last, 999999);
  o = parse_ok({"s.pack", "--frames", "0:1999999:2", "-o", "f%d.png"});
  EXPECT_EQ(o.frames->step, 2);
}

TEST(PlayOptions, SequenceNeedsAPattern) {
  expect_usage({"s.pack", "-o", "frame.png", "--frames", "0:9"}, "-o", "no %d");
  expect_usage({"s.pack", "--output", "f_%s.png", "--frames", "0:9"}, "-o", "'%s'");
  expect_usage({"s.pack", "-o", "f_%d_%d.png", "--frames", "0:9"}, "-o", "2 frame number fields");
}

TEST(PlayOptions, Video) {
  auto o = parse_ok({"s.pack", "--video", "out.mp4"});
  EXPECT_EQ(o.mode, Mode::Video);
  EXPECT_EQ(o.video, "out.mp4");
  EXPECT_FALSE(o.frames);  // the run loop uses the scene's duration
  o = parse_ok({"s.pack", "--video=out.MKV", "--frames", "10:20"});
  EXPECT_EQ(o.mode, Mode::Video);
  ASSERT_TRUE(o.frames);
  EXPECT_EQ(o.frames->first, 10);
  EXPECT_EQ(parse_ok({"s.pack", "--video", "a.webm", "--backend", "glfw"}).backend, Backend::Glfw);
  expect_usage({"s.pack", "--video", "out.avi"}, "--video", "expected a video file ending in .mp4, .mkv, .webm, got '.avi'");
  expect_usage({"s.pack", "--video", "out"}, "--video", "no extension");
}

TEST(PlayOptions, VideoFromATime) {
  // --time with --video is where the video starts, not ignored; --duration says how long.
  auto o = parse_ok({"s.pack", "--video", "v.mp4", "--time", "2"});
  EXPECT_EQ(o.mode, Mode::Video);
  EXPECT_EQ(o.time, 2.0);
  EXPECT_FALSE(o.duration);
  o = parse_ok({"s.pack", "--video", "v.mp4", "--time=2.5", "--duration", "0.5"});
  EXPECT_EQ(o.time, 2.5);
  EXPECT_EQ(o.duration, 0.5);
  EXPECT_EQ(parse_ok({"s.pack", "--video", "v.mp4", "--duration=3"}).duration, 3.0);
  for (const char* bad : {"0", "-1", "nan", "inf", "", "2s"}) {
    expect_usage({"s.pack", "--video", "v.mp4", "--duration", bad}, "--duration", "> 0");
  }
  expect_usage({"s.pack", "--video", "v.mp4", "--frames", "0:3", "--duration", "1"}, "--duration", "--frames");
  expect_usage({"s.pack", "-o", "a.png", "--duration", "1"}, "--duration", "needs --video");
  expect_usage({"s.pack", "--duration", "1"}, "--duration", "needs --video");
}

TEST(PlayOptions, OutputsMustBePngFiles) {
  // -o x.jpg used to write PNG bytes under a .jpg name.
  expect_usage({"s.pack", "-o", "x.jpg"}, "-o", "expected an image file ending in .png (the player writes PNG only), got '.jpg'");
  expect_usage({"s.pack", "-o", "x"}, "-o", "got no extension");
  expect_usage({"s.pack", "-o", "x.png.bak"}, "-o", "got '.bak'");
  expect_usage({"s.pack", "-o", "f_%04d.jpeg", "--frames", "0:3"}, "-o", "got '.jpeg'");
  // The extension of the names a pattern gives, not of the pattern: here "f.png0".
  expect_usage({"s.pack", "-o", "f.png%d", "--frames", "0:3"}, "-o", "'.png0'");
  EXPECT_EQ(parse_ok({"s.pack", "-o", "X.PNG"}).output, "X.PNG");
  EXPECT_EQ(parse_ok({"s.pack", "-o", "out/f_%04d.Png", "--frames", "0:3"}).mode, Mode::Sequence);
}

TEST(PlayOptions, ModeConflicts) {
  expect_usage({"s.pack", "-o", "a.png", "--video", "a.mp4"}, "--video", "cannot be combined");
  expect_usage({"s.pack", "-o", "f%d.png", "--frames", "0:3", "--time", "1"}, "--time", "--frames");
  expect_usage({"s.pack", "--video", "a.mp4", "--frames", "0:3", "--time", "1"}, "--time", "--frames");
  expect_usage({"s.pack", "--frames", "0:3"}, "--frames", "needs -o");
  expect_usage({"s.pack", "--time", "1"}, "--time", "needs -o PATH or --video PATH");
  expect_usage({"s.pack", "-o", "a.png", "--fullscreen"}, "--fullscreen", "window only");
  expect_usage({"s.pack", "--video", "a.mp4", "--fullscreen"}, "--fullscreen", "window only");
  expect_usage({"s.pack", "-o", "a.png", "--quit-after", "3"}, "--quit-after", "window only");
  expect_usage({"s.pack", "--video", "a.mp4", "--quit-after=3"}, "--quit-after", "window only");
}

TEST(PlayOptions, DumpPoseTakesAnyFiniteTime) {
  auto o = parse_ok({"s.pack", "--dump-pose", "1.25"});
  EXPECT_EQ(o.mode, Mode::DumpPose);
  EXPECT_EQ(o.dump_time, 1.25);
  EXPECT_FALSE(o.json);
  // Before the scene starts is a time like any other: poses there are defined too.
  o = parse_ok({"s.pack", "--dump-pose", "-0.5", "--json"});
  EXPECT_EQ(o.mode, Mode::DumpPose);
  EXPECT_EQ(o.dump_time, -0.5);
  EXPECT_TRUE(o.json);
  EXPECT_EQ(parse_ok({"s.pack", "--dump-pose=1e3"}).dump_time, 1000.0);
  EXPECT_EQ(parse_ok({"s.pack", "--dump-pose", ".5"}).dump_time, 0.5);
  EXPECT_EQ(parse_ok({"--verbose", "s.pack", "--dump-pose", "0"}).mode, Mode::DumpPose);
}

TEST(PlayOptions, DumpPoseRefusesBadTimesAndOtherOutputs) {
  for (const char* bad : {"", "x", "1s", "inf", "-inf", "nan", "+1", "1e400", "0x10", "1,5", " 1", "--"}) {
    expect_usage({"s.pack", "--dump-pose", bad}, "--dump-pose", "expected a time in seconds");
  }
  expect_usage({"s.pack", "--dump-pose"}, "--dump-pose", "got nothing");
  expect_usage({"s.pack", "--json"}, "--json", "--dump-pose");
  expect_usage({"s.pack", "--dump-pose", "1", "-o", "a.png"}, "-o", "--dump-pose");
  expect_usage({"s.pack", "--dump-pose", "1", "--video", "a.mp4"}, "--video", "--dump-pose");
  expect_usage({"s.pack", "--dump-pose", "1", "--time", "2"}, "--time", "--dump-pose");
  expect_usage({"s.pack", "--dump-pose", "1", "--frames", "0:2"}, "--frames", "--dump-pose");
  expect_usage({"s.pack", "--dump-pose", "1", "--fullscreen"}, "--fullscreen", "--dump-pose");
  expect_usage({"s.pack", "--dump-pose", "1", "--quit-after", "2"}, "--quit-after", "--dump-pose");
  expect_usage({"s.pack", "--dump-pose", "1", "--dump-pose", "2"}, "--dump-pose", "more than once");
}

TEST(PlayOptions, Positionals) {
  expect_usage({}, "PACK", "expected a pack file");
  expect_usage({"--verbose"}, "PACK", "expected a pack file");
  expect_usage({"a.pack", "b.pack"}, "b.pack", "'a.pack' and 'b.pack'");
  expect_usage({""}, "PACK", "got ''");
  // After "--" everything is a file name, even when it looks like a flag.
  EXPECT_EQ(parse_ok({"--", "--odd.pack"}).pack_path, "--odd.pack");
  EXPECT_EQ(parse_ok({"-"}).pack_path, "-");
}

TEST(PlayOptions, UnknownAndMalformedFlags) {
  expect_usage({"s.pack", "--sise", "1x1"}, "--sise", "unknown flag '--sise'");
  expect_usage({"s.pack", "-x"}, "-x", "unknown flag");
  expect_usage({"s.pack", "--sise=1x1"}, "--sise", "unknown flag '--sise'");
  expect_usage({"s.pack", "--verbose=yes"}, "--verbose", "takes no value, got 'yes'");
  expect_usage({"s.pack", "--size"}, "--size", "expected WxH such as 1280x720 after --size, got nothing");
  expect_usage({"s.pack", "-o"}, "-o", "got nothing");
  expect_usage({"s.pack", "--size", "10x10", "--size=20x20"}, "--size", "more than once");
  expect_usage({"s.pack", "-o", "a.png", "--output", "b.png"}, "--output", "more than once");
}

TEST(PlayOptions, HelpAndVersion) {
  EXPECT_EQ(parse_ok({"--help"}).mode, Mode::Help);
  EXPECT_EQ(parse_ok({"-h"}).mode, Mode::Help);
  EXPECT_EQ(parse_ok({"--version"}).mode, Mode::Version);
  // Help wins over what follows it (including a missing pack), not over errors before it.
  EXPECT_EQ(parse_ok({"s.pack", "--help", "--size", "bogus"}).mode, Mode::Help);
  expect_usage({"--size", "bogus", "--help"}, "--size");
}

TEST(PlayOptions, Size) {
  const auto o = parse_ok({"s.pack", "--size", "16384x1"});
  EXPECT_EQ(o.width, 16384);
  EXPECT_EQ(o.height, 1);
  EXPECT_EQ(parse_ok({"s.pack", "--size", "10X20"}).height, 20);
  for (const char* bad : {"12x", "x12", "12", "", "12x12x12", "1280 x720", "+12x12", "-12x12", "12.5x12",
                          "0x0x", "1e3x10", "0x10"}) {
    expect_usage({"s.pack", "--size", bad}, "--size", "got '" + std::string(bad) + "'");
  }
  expect_usage({"s.pack", "--size", "12x"}, "--size", "expected WxH such as 1280x720, got '12x'");
  expect_usage({"s.pack", "--size", "0x720"}, "--size", "from 1 to 16384");
  expect_usage({"s.pack", "--size", "16385x720"}, "--size", "from 1 to 16384");
  expect_usage({"s.pack", "--size", "99999999999999999999x1"}, "--size", "got '99999999999999999999x1'");
}

TEST(PlayOptions, Msaa) {
  for (int n : {0, 2, 4, 8, 16}) EXPECT_EQ(parse_ok({"s.pack", "--msaa", std::to_string(n)}).msaa, n);
  for (const char* bad : {"1", "3", "32", "-0", "-2", "4x", "", "four"}) {
    expect_usage({"s.pack", "--msaa", bad}, "--msaa", "expected a sample count of 0, 2, 4, 8 or 16, got '" +
                                                          std::string(bad) + "'");
  }
}

TEST(PlayOptions, Times) {
  for (const char* bad : {"-1", "-0", "nan", "inf", "infinity", "", "1e3x", "1e", "0x10", "+1", " 1", "1e400",
                          "1,5"}) {
    expect_usage({"s.pack", "-o", "a.png", "--time", bad}, "--time", "got '" + std::string(bad) + "'");
  }
  EXPECT_EQ(parse_ok({"s.pack", "--quit-after", "0.001"}).quit_after, 0.001);
  for (const char* bad : {"0", "0.0", "-1", "nan", "inf", "", "5s"}) {
    expect_usage({"s.pack", "--quit-after", bad}, "--quit-after", "> 0");
  }
}

TEST(PlayOptions, Frames) {
  for (const char* bad : {"", "5", "5:", ":5", "5:4", "0:10:0", "0:10:-1", "-1:5", "a:b", "1:2:3:4", "1.5:3",
                          "0:5:", "1e3:2e3", "0:99999999999999999999"}) {
    expect_usage({"s.pack", "-o", "f%d.png", "--frames", bad}, "--frames",
                 "expected A:B or A:B:STEP with integers 0 <= A <= B and STEP >= 1, got '" + std::string(bad) + "'");
  }
  expect_usage({"s.pack", "-o", "f%d.png", "--frames", "0:1000000"}, "--frames",
               "expected at most 1000000 frames, got '0:1000000' (1000001 frames)");
  // Large but few frames are fine: the limit is on the count, not the numbers.
  const auto o = parse_ok({"s.pack", "-o", "f%d.png", "--frames", "9000000000:9000000010:5"});
  EXPECT_EQ(o.frames->first, 9000000000);
}

TEST(PlayOptions, EmptyValues) {
  expect_usage({"s.pack", "--camera", ""}, "--camera", "got ''");
  expect_usage({"s.pack", "--camera="}, "--camera", "got ''");
  expect_usage({"s.pack", "-o", ""}, "-o", "got ''");
  expect_usage({"s.pack", "--video="}, "--video", "got ''");
}

TEST(PlayOptions, ValuesMayLookLikeFlags) {
  // The argument after a flag that takes a value is its value, whatever it looks like.
  EXPECT_EQ(parse_ok({"s.pack", "--camera", "--verbose"}).camera, "--verbose");
  expect_usage({"s.pack", "-o", "a.png", "--time", "-1"}, "--time", "got '-1'");
}

TEST(PlayOptions, UsageTextListsEveryFlagAndTheExitCodes) {
  const std::string text = usage_text();
  for (const char* flag : {"--backend", "--size", "--fullscreen", "--no-vsync", "--msaa", "--camera", "--time",
                           "--frames", "--duration", "-o, --output", "--video", "--quit-after", "--verbose", "-h, --help",
                           "--version", "1280x720", "0  success", "1  failure", "2  bad command line"}) {
    EXPECT_NE(text.find(flag), std::string::npos) << flag;
  }
}

// --- the frames a run draws -----------------------------------------------------------------

diorama::pack::SceneRecord scene_of(float duration, float fps) {
  diorama::pack::SceneRecord s{};
  s.duration = duration;
  s.frame_rate = fps;
  return s;
}

FrameSchedule schedule_ok(std::vector<std::string> args, const diorama::pack::SceneRecord& scene) {
  auto r = schedule_frames(parse_ok(std::move(args)), scene);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : format_error(r.error()));
  return r.ok() ? r.value() : FrameSchedule{};
}

TEST(Schedule, VideoWithoutATimeIsTheWholeScene) {
  const auto s = schedule_ok({"s.pack", "--video", "v.mp4"}, scene_of(10, 30));
  ASSERT_EQ(s.times.size(), 300u);
  EXPECT_EQ(s.times.front(), 0.0);
  EXPECT_DOUBLE_EQ(s.times.back(), 299.0 / 30.0);
  EXPECT_EQ(s.video_fps, 30.0);
}

TEST(Schedule, VideoFromATimeRunsToTheLastFrame) {
  // The same pictures as --frames 60:299.
  const auto s = schedule_ok({"s.pack", "--video", "v.mp4", "--time", "2"}, scene_of(10, 30));
  ASSERT_EQ(s.times.size(), 240u);
  EXPECT_EQ(s.times.front(), 2.0);
  EXPECT_DOUBLE_EQ(s.times[1], 2.0 + 1.0 / 30.0);
  EXPECT_DOUBLE_EQ(s.times.back(), 299.0 / 30.0);
  EXPECT_EQ(s.video_fps, 30.0);
  // A time between frames starts there: 9.98 s is after frame 299 (9.9667 s).
  auto r = schedule_frames(parse_ok({"s.pack", "--video", "v.mp4", "--time", "9.98"}), scene_of(10, 30));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, PlayCode::Usage);
  EXPECT_EQ(r.error().where, "--time");
  EXPECT_NE(r.error().message.find("after the scene's last frame"), std::string::npos) << r.error().message;
  // On the last frame exactly: one frame; 0.1 * 30 rounds above 3 and still gets frame 3.
  EXPECT_EQ(schedule_ok({"s.pack", "--video", "v.mp4", "--time", "9.966666666666667"}, scene_of(10, 30)).times.size(), 1u);
  EXPECT_EQ(schedule_ok({"s.pack", "--video", "v.mp4", "--time", "0.1"}, scene_of(10, 30)).times.size(), 297u);
}

TEST(Schedule, VideoWithADuration) {
  const auto s = schedule_ok({"s.pack", "--video", "v.mp4", "--time", "2", "--duration", "0.5"}, scene_of(10, 30));
  ASSERT_EQ(s.times.size(), 15u);
  EXPECT_EQ(s.times.front(), 2.0);
  // Past the scene's end is allowed with a duration (the animators say what happens there).
  EXPECT_EQ(schedule_ok({"s.pack", "--video", "v.mp4", "--time", "20", "--duration", "1"}, scene_of(10, 30)).times.size(),
            30u);
  // At least one frame however short.
  EXPECT_EQ(schedule_ok({"s.pack", "--video", "v.mp4", "--duration", "0.001"}, scene_of(10, 30)).times.size(), 1u);
  auto r = schedule_frames(parse_ok({"s.pack", "--video", "v.mp4", "--duration", "100000"}), scene_of(10, 30));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "--duration");
  EXPECT_NE(r.error().message.find("at most 1000000 frames"), std::string::npos) << r.error().message;
}

TEST(Schedule, FramesAndStillFrames) {
  auto s = schedule_ok({"s.pack", "--video", "v.mp4", "--frames", "3:9:3"}, scene_of(10, 30));
  EXPECT_EQ(s.frames, (std::vector<std::int64_t>{3, 6, 9}));
  EXPECT_DOUBLE_EQ(s.times[1], 6.0 / 30.0);
  EXPECT_EQ(s.video_fps, 10.0);
  s = schedule_ok({"s.pack", "-o", "a.png", "--time", "1.5"}, scene_of(10, 30));
  EXPECT_EQ(s.times, std::vector<double>{1.5});
}

// --- outputs checked before anything is drawn --------------------------------------------

Status outputs(std::vector<std::string> args) { return check_outputs(parse_ok(std::move(args))); }

void expect_output_error(const Status& s, PlayCode code, const std::string& where, const std::string& fragment) {
  ASSERT_FALSE(s.ok()) << "accepted " << where;
  EXPECT_EQ(s.error().code, code) << format_error(s.error());
  EXPECT_EQ(s.error().where, where) << format_error(s.error());
  EXPECT_NE(s.error().message.find(fragment), std::string::npos) << format_error(s.error());
}

TEST(CheckOutputs, FoldersMustExistAndBeFolders) {
  TempDir tmp;
  const std::string pack = tmp.write("s.pack", "pack bytes").string();
  EXPECT_TRUE(outputs({pack, "-o", (tmp / "a.png").string()}).ok());
  const std::string missing = (tmp / "no" / "a.png").string();
  expect_output_error(outputs({pack, "-o", missing}), PlayCode::Output, missing,
                      "the folder '" + (tmp / "no").string() + "' does not exist");
  const std::string under_file = (tmp / "s.pack" / "a.png").string();
  expect_output_error(outputs({pack, "-o", under_file}), PlayCode::Output, under_file, "is not a folder");
  fs::create_directory(tmp / "taken.png");
  expect_output_error(outputs({pack, "-o", (tmp / "taken.png").string()}), PlayCode::Output,
                      (tmp / "taken.png").string(), "is a folder");
  const std::string video = (tmp / "nodir" / "v.mp4").string();
  expect_output_error(outputs({pack, "--video", video}), PlayCode::Output, video, "does not exist");
  // A pattern whose field is in a folder's name: each frame's folder is checked.
  fs::create_directory(tmp / "d1");
  const std::string pattern = (tmp / "d%d" / "f.png").string();
  EXPECT_TRUE(outputs({pack, "-o", pattern, "--frames", "1:1"}).ok());
  expect_output_error(outputs({pack, "-o", pattern, "--frames", "1:2"}), PlayCode::Output,
                      (tmp / "d2" / "f.png").string(), "does not exist");
}

TEST(CheckOutputs, AnOutputThatIsThePackIsRefusedByAnyName) {
  TempDir tmp;
  const fs::path pack = tmp.write("scene.pack", "pack bytes");
  // Not by name: the same file reached through a symbolic link and a hard link, both ending
  // in .png, and the pack's own name through another spelling of its folder.
  fs::create_symlink(pack, tmp / "link.png");
  fs::create_hard_link(pack, tmp / "hard.png");
  fs::create_symlink(pack, tmp / "v.mp4");
  for (const fs::path& out : {tmp / "link.png", tmp / "hard.png", tmp / "." / "hard.png"}) {
    expect_output_error(outputs({pack.string(), "-o", out.string()}), PlayCode::OutputIsPack, out.string(),
                        "is the pack being played");
  }
  expect_output_error(outputs({pack.string(), "--video", (tmp / "v.mp4").string()}), PlayCode::OutputIsPack,
                      (tmp / "v.mp4").string(), "writing it would destroy the pack");
  // Frame 7 of a sequence is the pack.
  fs::create_hard_link(pack, tmp / "f_0007.png");
  const std::string pattern = (tmp / "f_%04d.png").string();
  EXPECT_TRUE(outputs({pack.string(), "-o", pattern, "--frames", "0:6"}).ok());
  expect_output_error(outputs({pack.string(), "-o", pattern, "--frames", "0:9"}), PlayCode::OutputIsPack,
                      (tmp / "f_0007.png").string(), "is the pack");
  // Another file, and one that does not exist yet, are fine; so is a missing pack (its error
  // comes when it is read).
  tmp.write("other.png", "x");
  EXPECT_TRUE(outputs({pack.string(), "-o", (tmp / "other.png").string()}).ok());
  EXPECT_TRUE(outputs({pack.string(), "-o", (tmp / "new.png").string()}).ok());
  EXPECT_TRUE(outputs({(tmp / "missing.pack").string(), "-o", (tmp / "new.png").string()}).ok());
  EXPECT_EQ(exit_status(PlayCode::OutputIsPack), 2);
  EXPECT_EQ(diorama::testing::read_bytes(pack), std::vector<std::uint8_t>({'p', 'a', 'c', 'k', ' ', 'b', 'y', 't', 'e', 's'}));
}

// --- PNG output ----------------------------------------------------------------------------

// A frame whose every pixel differs, with a non-opaque alpha to show that alpha is dropped.
Frame test_frame(int w, int h) {
  Frame f{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 4)};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = f.rgba.data() + (static_cast<std::size_t>(y) * w + x) * 4;
      p[0] = static_cast<std::uint8_t>(x * 20);
      p[1] = static_cast<std::uint8_t>(y * 30);
      p[2] = static_cast<std::uint8_t>(x * y + 7);
      p[3] = static_cast<std::uint8_t>(x + y);
    }
  }
  return f;
}

TEST(FrameOutput, PngIsTopRowFirstRgb) {
  const Frame f = test_frame(7, 5);
  const auto png = encode_png(f);
  ASSERT_FALSE(png.empty());
  int w = 0, h = 0, channels = 0;
  stbi_uc* pixels = stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &w, &h, &channels, 0);
  ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
  EXPECT_EQ(w, 7);
  EXPECT_EQ(h, 5);
  EXPECT_EQ(channels, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      // PNG row y is GL row h - 1 - y.
      const std::uint8_t* gl = f.rgba.data() + (static_cast<std::size_t>(h - 1 - y) * w + x) * 4;
      const stbi_uc* p = pixels + (static_cast<std::size_t>(y) * w + x) * 3;
      ASSERT_EQ(p[0], gl[0]) << x << "," << y;
      ASSERT_EQ(p[1], gl[1]) << x << "," << y;
      ASSERT_EQ(p[2], gl[2]) << x << "," << y;
    }
  }
  stbi_image_free(pixels);
}

TEST(FrameOutput, PngBytesAreDeterministic) {
  const auto a = encode_png(test_frame(33, 17));
  const auto b = encode_png(test_frame(33, 17));
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  Frame other = test_frame(33, 17);
  other.rgba[0] ^= 1;
  EXPECT_NE(encode_png(other), a);
  // Alpha does not reach the file.
  Frame alpha = test_frame(33, 17);
  alpha.rgba[3] ^= 0xFF;
  EXPECT_EQ(encode_png(alpha), a);
}

// Pixels with little structure for a compressor to find, so that the encoded frame spans many
// IDAT chunks and filter bytes of every row matter.
Frame noisy_frame(int w, int h, std::uint32_t seed) {
  Frame f{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 4)};
  std::uint32_t state = seed;
  for (auto& byte : f.rgba) {
    state = state * 1664525u + 1013904223u;
    byte = static_cast<std::uint8_t>(state >> 24);
  }
  return f;
}

// Decodes `png` with stb_image and expects the frame's pixels, top row first, alpha dropped.
void expect_decodes_to(const std::vector<std::uint8_t>& png, const Frame& f) {
  ASSERT_FALSE(png.empty());
  int w = 0, h = 0, channels = 0;
  stbi_uc* pixels = stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &w, &h, &channels, 0);
  ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
  ASSERT_EQ(w, f.width);
  ASSERT_EQ(h, f.height);
  ASSERT_EQ(channels, 3);
  std::size_t wrong = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* gl = f.rgba.data() + (static_cast<std::size_t>(h - 1 - y) * w + x) * 4;
      const stbi_uc* p = pixels + (static_cast<std::size_t>(y) * w + x) * 3;
      if (p[0] != gl[0] || p[1] != gl[1] || p[2] != gl[2]) ++wrong;
    }
  }
  stbi_image_free(pixels);
  EXPECT_EQ(wrong, 0u) << "of " << w << "x" << h << " pixels";
}

// The chunk types of a PNG in file order, from its framing (length, type, data, CRC).
std::vector<std::string> chunk_types(const std::vector<std::uint8_t>& png) {
  std::vector<std::string> types;
  std::size_t at = 8;  // the signature
  while (at + 12 <= png.size()) {
    const std::uint32_t length = (std::uint32_t{png[at]} << 24) | (std::uint32_t{png[at + 1]} << 16) |
                                 (std::uint32_t{png[at + 2]} << 8) | std::uint32_t{png[at + 3]};
    types.emplace_back(reinterpret_cast<const char*>(png.data() + at + 4), 4);
    at += 12 + std::size_t{length};
  }
  EXPECT_EQ(at, png.size()) << "the chunks do not end with the file";
  return types;
}

TEST(FrameOutput, LargeFrameRoundTripsDeterministically) {
  const Frame f = noisy_frame(1280, 720, 1);
  const auto a = encode_png(f);
  expect_decodes_to(a, f);
  // The same pixels from a separate copy give the same bytes; no timestamp or other ancillary
  // chunk is written, so there is nothing in the file but the header, the data and the end.
  EXPECT_EQ(encode_png(noisy_frame(1280, 720, 1)), a);
  const auto types = chunk_types(a);
  ASSERT_GE(types.size(), 4u);  // incompressible data spans several IDAT chunks
  EXPECT_EQ(types.front(), "IHDR");
  EXPECT_EQ(types.back(), "IEND");
  for (std::size_t i = 1; i + 1 < types.size(); ++i) EXPECT_EQ(types[i], "IDAT") << i;
  EXPECT_NE(encode_png(noisy_frame(1280, 720, 2)), a);
}

TEST(FrameOutput, ThinAndSinglePixelFramesRoundTrip) {
  for (auto [w, h] : {std::pair{1, 1}, std::pair{1, 700}, std::pair{2000, 1}, std::pair{3, 2}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const Frame f = noisy_frame(w, h, 7);
    expect_decodes_to(encode_png(f), f);
  }
}

TEST(FrameOutput, InvalidFrameIsRefused) {
  Frame f = test_frame(4, 4);
  f.rgba.pop_back();
  EXPECT_TRUE(encode_png(f).empty());
  EXPECT_TRUE(encode_png(Frame{}).empty());
  EXPECT_TRUE(encode_png(Frame{-2, -2, std::vector<std::uint8_t>(16)}).empty());
  TempDir tmp;
  const auto path = (tmp / "a.png").string();
  auto s = write_png(path, f);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, PlayCode::Output);
  EXPECT_EQ(s.error().where, path);
  EXPECT_FALSE(fs::exists(path));
}

TEST(FrameOutput, FrameWiderThanPngAllowsIsRefusedBySize) {
  // libpng takes at most 1000000 pixels a side; the refusal names the size, not the encoder.
  const Frame wide{1000001, 1, std::vector<std::uint8_t>(1000001 * 4, 0x80)};
  EXPECT_TRUE(encode_png(wide).empty());
  TempDir tmp;
  const auto path = (tmp / "wide.png").string();
  auto s = write_png(path, wide);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, PlayCode::Output);
  EXPECT_NE(s.error().message.find("cannot encode a 1000001x1 frame"), std::string::npos)
      << s.error().message;
  EXPECT_FALSE(fs::exists(path));
  // The largest accepted width still encodes.
  const Frame widest = noisy_frame(1000000, 1, 3);
  expect_decodes_to(encode_png(widest), widest);
}

TEST(FrameOutput, WritePngWritesTheEncodedBytes) {
  TempDir tmp;
  const Frame f = test_frame(9, 3);
  const auto path = tmp / "out.png";
  ASSERT_TRUE(write_png(path.string(), f).ok());
  EXPECT_EQ(diorama::testing::read_bytes(path), encode_png(f));
  // Replacing an existing file.
  const Frame g = test_frame(3, 9);
  ASSERT_TRUE(write_png(path.string(), g).ok());
  EXPECT_EQ(diorama::testing::read_bytes(path), encode_png(g));
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator()), 1);
}

TEST(FrameOutput, WritePngIntoAMissingFolderOrOverAFolderFails) {
  TempDir tmp;
  const auto missing = (tmp / "no" / "such" / "dir" / "a.png").string();
  auto s = write_png(missing, test_frame(2, 2));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, PlayCode::Output);
  EXPECT_EQ(s.error().where, missing);

  // The rename fails (the target is a folder) after the temporary file was written: it is
  // removed again. This part works even for root.
  const auto folder = tmp / "taken";
  fs::create_directories(folder / "inside");
  s = write_png(folder.string(), test_frame(2, 2));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, PlayCode::Output);
  EXPECT_EQ(s.error().where, folder.string());
  EXPECT_NE(s.error().message.find("rename"), std::string::npos) << s.error().message;
  expect_only(tmp.path(), {"taken"});
}

TEST(FrameOutput, WritePngIntoAReadOnlyFolderFails) {
  TempDir tmp;
  const auto ro = tmp / "ro";
  fs::create_directory(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  if (::access(ro.c_str(), W_OK) == 0) {
    fs::permissions(ro, fs::perms::owner_all);
    GTEST_SKIP() << "running with permission to write into read-only folders (root?)";
  }
  auto s = write_png((ro / "a.png").string(), test_frame(2, 2));
  EXPECT_FALSE(s.ok());
  if (!s.ok()) {
    EXPECT_EQ(s.error().code, PlayCode::Output);
    EXPECT_NE(s.error().message.find("temporary"), std::string::npos) << s.error().message;
  }
  fs::permissions(ro, fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(ro));
}

// --- sequence patterns ---------------------------------------------------------------------

TEST(SequencePattern, AcceptedFieldsAndTheirPaths) {
  struct Case {
    const char* pattern;
    std::int64_t frame;
    const char* path;
  };
  for (const Case& c : {Case{"f_%d.png", 7, "f_7.png"}, Case{"f_%d.png", 12345, "f_12345.png"},
                        Case{"f_%04d.png", 7, "f_0007.png"}, Case{"f_%04d.png", 123456, "f_123456.png"},
                        Case{"f_%4d.png", 42, "f_  42.png"}, Case{"out/%03d", 0, "out/000"},
                        Case{"100%%_%d.png", 5, "100%_5.png"}, Case{"%d%%", 1, "1%"},
                        Case{"a%%%d%%%%b", 9, "a%9%%b"}, Case{"%20d", 1, "                   1"}}) {
    EXPECT_TRUE(check_sequence_pattern(c.pattern).ok()) << c.pattern;
    EXPECT_EQ(sequence_path(c.pattern, c.frame), c.path) << c.pattern;
  }
}

TEST(SequencePattern, RefusedPatternsAreNamed) {
  for (const char* bad : {"frame.png", "", "%%d", "f_%s.png", "f_%x.png", "f_%i.png", "f_%d_%d.png", "f_%",
                          "f_%-4d.png", "f_%+d.png", "f_%ld.png", "f_%.3d.png", "f_%0d.png", "f_%21d.png",
                          "f_%1000d.png", "f_%04%d", "f_% d"}) {
    auto s = check_sequence_pattern(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_EQ(s.error().code, PlayCode::Usage);
    EXPECT_EQ(s.error().where, bad);
    EXPECT_NE(s.error().message.find("got '" + std::string(bad) + "'"), std::string::npos) << s.error().message;
  }
  EXPECT_NE(check_sequence_pattern("f_%s.png").error().message.find("'%s'"), std::string::npos);
  EXPECT_NE(check_sequence_pattern("a%db%d").error().message.find("2 frame number fields"), std::string::npos);
}

// --- video ---------------------------------------------------------------------------------

// A moving gradient, so the encoder sees motion between frames.
Frame video_frame(int w, int h, int n) {
  Frame f{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 4)};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = f.rgba.data() + (static_cast<std::size_t>(y) * w + x) * 4;
      p[0] = static_cast<std::uint8_t>((x + n * 3) * 4);
      p[1] = static_cast<std::uint8_t>(y * 4);
      p[2] = static_cast<std::uint8_t>(n * 20);
      p[3] = 255;
    }
  }
  return f;
}

Status encode(const std::string& path, int w, int h, int frames, const std::string& ffmpeg = "ffmpeg") {
  auto writer = VideoWriter::open(path, w, h, 24.0, ffmpeg);
  if (!writer) return writer.error();
  for (int n = 0; n < frames; ++n) {
    if (auto s = (*writer)->write(video_frame(w, h, n)); !s) return s;
  }
  return (*writer)->finish();
}

TEST(Video, EncodesAnMp4) {
  if (!diorama::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  TempDir tmp;
  const auto path = tmp / "out.mp4";
  auto s = encode(path.string(), 64, 48, 10);
  ASSERT_TRUE(s.ok()) << format_error(s.error());
  const auto bytes = diorama::testing::read_bytes(path);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(std::string(bytes.begin() + 4, bytes.begin() + 8), "ftyp");
  expect_only(tmp.path(), {"out.mp4"});
  // The bytes above would also start a truncated file; only decoding it shows it is whole.
  if (!diorama::testing::have_program("ffprobe")) GTEST_SKIP() << "ffprobe is not installed (Debian package ffmpeg): the video was not decoded";
  const auto probe = diorama::testing::run_program(
      "ffprobe", "-v error -count_frames -show_entries stream=codec_name,width,height,nb_read_frames,r_frame_rate "
                 "-of default=nw=1 " + diorama::testing::q(path), tmp);
  EXPECT_EQ(probe.out, "codec_name=h264\nwidth=64\nheight=48\nr_frame_rate=24/1\nnb_read_frames=10\n") << probe.err;
}

TEST(Video, NoFramesIsAnError) {
  if (!diorama::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  TempDir tmp;
  auto s = encode((tmp / "out.mp4").string(), 16, 16, 0);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, PlayCode::Video);
  EXPECT_NE(s.error().message.find("no frames"), std::string::npos) << s.error().message;
  expect_only(tmp.path(), {});
}

TEST(Video, SameFramesGiveTheSameBytes) {
  if (!diorama::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  TempDir tmp;
  for (const char* ext : {".mp4", ".mkv", ".webm"}) {
    const auto a = tmp / (std::string("a") + ext);
    const auto b = tmp / (std::string("b") + ext);
    auto s = encode(a.string(), 32, 32, 10);
    ASSERT_TRUE(s.ok()) << format_error(s.error());
    s = encode(b.string(), 32, 32, 10);
    ASSERT_TRUE(s.ok()) << format_error(s.error());
    const auto bytes = diorama::testing::read_bytes(a);
    EXPECT_FALSE(bytes.empty());
    EXPECT_EQ(bytes, diorama::testing::read_bytes(b)) << ext;
  }
}

TEST(Video, OddSizesArePadded) {
  if (!diorama::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  TempDir tmp;
  const auto path = tmp / "odd.mp4";
  auto s = encode(path.string(), 33, 17, 3);
  ASSERT_TRUE(s.ok()) << format_error(s.error());
  EXPECT_GT(fs::file_size(path), 0u);
  if (!diorama::testing::have_program("ffprobe")) GTEST_SKIP() << "ffprobe is not installed (Debian package ffmpeg): the size was not read back";
  const auto probe = diorama::testing::run_program(
      "ffprobe", "-v error -show_entries stream=width,height -of default=nw=1 " + diorama::testing::q(path), tmp);
  EXPECT_EQ(probe.out, "width=34\nheight=18\n") << probe.err;
}

TEST(Video, MissingFfmpegIsAVideoError) {
  TempDir tmp;
  const auto path = (tmp / "out.mp4").string();
  auto w = VideoWriter::open(path, 16, 16, 30.0, "diorama-no-such-ffmpeg");
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().code, PlayCode::Video);
  EXPECT_EQ(w.error().where, path);
  EXPECT_NE(w.error().message.find("is not installed (needed for --video); install the Debian package ffmpeg"),
            std::string::npos)
      << w.error().message;
  expect_only(tmp.path(), {});
}

TEST(Video, FailingFfmpegLeavesNothing) {
  TempDir tmp;
  const auto path = (tmp / "out.mp4").string();
  // `false` exits at once: the frames may or may not fit in the pipe before it is gone, so
  // the failure shows at a write or at finish(), never as success.
  auto s = encode(path, 64, 64, 10, "false");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, PlayCode::Video);
  EXPECT_EQ(s.error().where, path);
  EXPECT_NE(s.error().message.find("ffmpeg exited with status 1"), std::string::npos) << s.error().message;
  expect_only(tmp.path(), {});
}

TEST(Video, FailureMessageQuotesFfmpegStderr) {
  TempDir tmp;
  const auto fake = tmp.write("fake-ffmpeg", "#!/bin/sh\ncat >/dev/null\necho 'first line' >&2\n"
                                             "echo 'Unknown encoder libx264' >&2\nexit 3\n");
  fs::permissions(fake, fs::perms::owner_all);
  const auto path = (tmp / "out.mkv").string();
  auto s = encode(path, 8, 8, 2, fake.string());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, PlayCode::Video);
  EXPECT_NE(s.error().message.find("ffmpeg exited with status 3"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("first line | Unknown encoder libx264"), std::string::npos) << s.error().message;
  expect_only(tmp.path(), {"fake-ffmpeg"});
}

TEST(Video, DyingFfmpegDoesNotRaiseSigpipe) {
  TempDir tmp;
  // Reads nothing and exits after a moment: writes of 1 MiB frames then hit a closed pipe.
  const auto fake = tmp.write("fake-ffmpeg", "#!/bin/sh\nexec 0<&-\necho 'gone' >&2\nexit 0\n");
  fs::permissions(fake, fs::perms::owner_all);
  const auto path = (tmp / "out.mp4").string();
  auto w = VideoWriter::open(path, 512, 512, 30.0, fake.string());
  ASSERT_TRUE(w.ok()) << format_error(w.error());
  Status s = Ok{};
  for (int n = 0; n < 50 && s.ok(); ++n) s = (*w)->write(video_frame(512, 512, n));
  ASSERT_FALSE(s.ok());  // still alive: no SIGPIPE killed the test
  EXPECT_EQ(s.error().code, PlayCode::Video);
  EXPECT_NE(s.error().message.find("gone"), std::string::npos) << s.error().message;
  // Later calls repeat the failure.
  EXPECT_FALSE((*w)->finish().ok());
  // No SIGPIPE is left pending on this thread either.
  sigset_t pending;
  sigemptyset(&pending);
  sigpending(&pending);
  EXPECT_EQ(sigismember(&pending, SIGPIPE), 0);
  w.value().reset();
  expect_only(tmp.path(), {"fake-ffmpeg"});
}

// A fake ffmpeg that reads its input, writes `bytes` (printf escapes) to its output (the last
// argument, after "file:") and exits with `status`.
fs::path fake_writer(const TempDir& tmp, const std::string& bytes, int status) {
  const auto fake = tmp.write("fake-ffmpeg", "#!/bin/sh\ncat >/dev/null\nfor last; do :; done\nprintf '" + bytes +
                                                 "' > \"${last#file:}\"\necho 'wrote some' >&2\nexit " +
                                                 std::to_string(status) + "\n");
  fs::permissions(fake, fs::perms::owner_all);
  return fake;
}

TEST(Video, ATruncatedMp4IsAnErrorEvenWhenFfmpegExits0) {
  // An ftyp box and the start of an mdat box that claims more bytes than there are: what a
  // full disk leaves. ffmpeg's exit status alone is not trusted.
  TempDir tmp;
  const auto fake = fake_writer(tmp, "\\0\\0\\0\\020ftypisom\\0\\0\\2\\0\\0\\1\\0\\0mdatxxxx", 0);
  const auto path = tmp.write("out.mp4", "old video");
  auto s = encode(path.string(), 8, 8, 2, fake.string());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, PlayCode::Video);
  EXPECT_NE(s.error().message.find("ffmpeg exited 0 but the video is truncated in its 'mdat' box"), std::string::npos)
      << s.error().message;
  EXPECT_EQ(diorama::testing::read_bytes(path), std::vector<std::uint8_t>({'o', 'l', 'd', ' ', 'v', 'i', 'd', 'e', 'o'}));
  expect_only(tmp.path(), {"fake-ffmpeg", "out.mp4"});
  // Complete boxes but no index.
  const auto no_moov = fake_writer(tmp, "\\0\\0\\0\\020ftypisom\\0\\0\\2\\0\\0\\0\\0\\010mdat", 0);
  s = encode((tmp / "b.mp4").string(), 8, 8, 2, no_moov.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("no index ('moov' box)"), std::string::npos) << s.error().message;
  // Half a file and status 1.
  const auto half = fake_writer(tmp, "\\0\\0\\0\\020ftyp", 1);
  s = encode((tmp / "c.mp4").string(), 8, 8, 2, half.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("ffmpeg exited with status 1"), std::string::npos) << s.error().message;
  expect_only(tmp.path(), {"fake-ffmpeg", "out.mp4"});
}

TEST(Video, AWellFormedFileFromAFakeFfmpegIsAccepted) {
  // The check is of the container's framing, not of ffmpeg: the smallest framing that passes.
  TempDir tmp;
  const auto fake = fake_writer(tmp, "\\0\\0\\0\\010ftyp\\0\\0\\0\\010moov", 0);
  const auto path = tmp / "ok.mp4";
  auto s = encode(path.string(), 8, 8, 2, fake.string());
  ASSERT_TRUE(s.ok()) << format_error(s.error());
  EXPECT_EQ(fs::file_size(path), 16u);
  const auto mkv = fake_writer(tmp, "\\032\\105\\337\\243rest", 0);
  ASSERT_TRUE(encode((tmp / "ok.mkv").string(), 8, 8, 2, mkv.string()).ok());
  const auto not_mkv = fake_writer(tmp, "RIFFrest", 0);
  s = encode((tmp / "bad.webm").string(), 8, 8, 2, not_mkv.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("Matroska header"), std::string::npos) << s.error().message;
  expect_only(tmp.path(), {"fake-ffmpeg", "ok.mkv", "ok.mp4"});
}

TEST(Video, AFullFileSystemIsAnErrorAndLeavesNothing) {
  if (!diorama::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  TempDir tmp;
  const auto mnt = tmp / "tiny";
  fs::create_directory(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "cannot mount a 64 KiB tmpfs to fill (" << std::strerror(errno)
                 << "); ATruncatedMp4IsAnErrorEvenWhenFfmpegExits0 covers the check";
  }
  // Noise does not compress: 20 frames of 256x256 are far more than 64 KiB of H.264.
  auto writer = VideoWriter::open((mnt / "v.mp4").string(), 256, 256, 24.0);
  Status s = writer.ok() ? Status(Ok{}) : Status(writer.error());
  for (int n = 0; n < 20 && s.ok(); ++n) s = (*writer)->write(noisy_frame(256, 256, static_cast<std::uint32_t>(n)));
  if (s.ok()) s = (*writer)->finish();
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(mnt)) names.push_back(e.path().filename().string());
  if (writer.ok()) writer.value().reset();
  ::umount2(mnt.c_str(), MNT_DETACH);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(s.error().code == PlayCode::Video || s.error().code == PlayCode::Output) << format_error(s.error());
  EXPECT_NE(s.error().message.find("No space left on device"), std::string::npos) << s.error().message;
  EXPECT_EQ(names, std::vector<std::string>{});
}

TEST(Video, NothingIsNamedWhileEncoding) {
  // The video is an unnamed file until finish(): a kill at any moment leaves nothing.
  if (!diorama::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  TempDir tmp;
  {
    diorama::FileSystemCalls real;
    auto probe = diorama::PendingFile::create(tmp / "probe", real);
    ASSERT_TRUE(probe.ok());
    if (!(*probe)->unnamed()) GTEST_SKIP() << "the temporary folder's file system has no O_TMPFILE: a hidden name is used";
  }
  auto w = VideoWriter::open((tmp / "v.mp4").string(), 16, 16, 30.0);
  ASSERT_TRUE(w.ok()) << format_error(w.error());
  for (int n = 0; n < 5; ++n) ASSERT_TRUE((*w)->write(video_frame(16, 16, n)).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // ffmpeg has opened its output by now
  expect_only(tmp.path(), {});
  ASSERT_TRUE((*w)->finish().ok());
  expect_only(tmp.path(), {"v.mp4"});
}

TEST(Video, AbandonedWriterRemovesItsTemporaryFile) {
  if (!diorama::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  TempDir tmp;
  const auto path = tmp / "out.mp4";
  {
    auto w = VideoWriter::open(path.string(), 16, 16, 30.0);
    ASSERT_TRUE(w.ok()) << format_error(w.error());
    ASSERT_TRUE((*w)->write(video_frame(16, 16, 0)).ok());
  }
  expect_only(tmp.path(), {});
}

TEST(Video, FailedEncodeKeepsAnExistingFile) {
  TempDir tmp;
  const auto path = tmp.write("out.mp4", "old video");
  auto s = encode(path.string(), 16, 16, 2, "false");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(diorama::testing::read_bytes(path), std::vector<std::uint8_t>({'o', 'l', 'd', ' ', 'v', 'i', 'd', 'e', 'o'}));
  expect_only(tmp.path(), {"out.mp4"});
}

TEST(Video, BadArgumentsAndFrames) {
  TempDir tmp;
  const auto mp4 = (tmp / "a.mp4").string();
  for (auto [w, h, fps] : {std::tuple{0, 16, 30.0}, std::tuple{16, 16385, 30.0}, std::tuple{16, 16, 0.0},
                           std::tuple{16, 16, -1.0}, std::tuple{16, 16, std::nan("")}}) {
    auto r = VideoWriter::open(mp4, w, h, fps, "false");
    ASSERT_FALSE(r.ok()) << w << "x" << h << "@" << fps;
    EXPECT_EQ(r.error().code, PlayCode::Video);
  }
  auto r = VideoWriter::open((tmp / "a.avi").string(), 16, 16, 30.0, "false");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(".mp4, .mkv, .webm"), std::string::npos) << r.error().message;
  r = VideoWriter::open((tmp / "missing" / "a.mp4").string(), 16, 16, 30.0, "false");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, PlayCode::Output);

  if (!diorama::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  auto w = VideoWriter::open(mp4, 16, 16, 30.0);
  ASSERT_TRUE(w.ok()) << format_error(w.error());
  auto s = (*w)->write(video_frame(16, 8, 0));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("expected 16x16"), std::string::npos) << s.error().message;
  // A wrong frame is refused without breaking the writer.
  ASSERT_TRUE((*w)->write(video_frame(16, 16, 0)).ok());
  ASSERT_TRUE((*w)->finish().ok());
  EXPECT_FALSE((*w)->finish().ok());
  EXPECT_FALSE((*w)->write(video_frame(16, 16, 1)).ok());
  expect_only(tmp.path(), {"a.mp4"});
}

TEST(Video, CheckVideoPath) {
  EXPECT_TRUE(check_video_path("a.mp4").ok());
  EXPECT_TRUE(check_video_path("dir.x/A.WebM").ok());
  EXPECT_TRUE(check_video_path("b.mkv").ok());
  for (const char* bad : {"a.avi", "a", "mp4", "a.mp4/", "a.gif"}) {
    auto s = check_video_path(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_EQ(s.error().where, bad);
  }
}

}  // namespace
