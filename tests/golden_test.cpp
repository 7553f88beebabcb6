// Golden frames: the showcase and five frames of orbit rendered small on llvmpipe and compared
// with checked-in images through the diff library. The list and the tolerance policy are data,
// in tests/golden/goldens.json, with the measurements behind the policy: llvmpipe generates
// different code for different processors, so a golden holds within that tolerance, not
// exactly. On a mismatch the actual image and a heat map are written under the build folder
// (golden-failures/) to be looked at. This test never writes a golden: updating them is
// scripts/update-goldens.sh's job, done on purpose, looking at old and new.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <regex>

#include <nlohmann/json.hpp>

#include "diff/image_diff.h"
#include "diff/png_io.h"
#include "player_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::q;
using testing::TempDir;

fs::path golden_dir() { return testing::source_dir() / "tests" / "golden"; }

// When a rendered frame counts as its golden: diff::compare's per-pixel tolerance, and a cap
// on the mean channel difference, which catches a small systematic change (every pixel one
// step brighter) that a per-pixel delta of 1 would let through.
struct GoldenTolerance {
  diff::Tolerance pixels;
  double max_mean_channel_delta = 0.0;
  std::string why;  // required when the tolerance is not zero

  bool exact() const {
    return pixels.max_channel_delta == 0 && pixels.max_failing_fraction == 0.0 && max_mean_channel_delta == 0.0;
  }
};

struct Golden {
  std::string image;
  std::string scene;
  std::optional<double> time;
  std::optional<std::int64_t> frame;
  GoldenTolerance tolerance;
};

// What ctest shows for a parameter: the golden's file, not its bytes.
void PrintTo(const Golden& g, std::ostream* os) { *os << g.image; }

struct GoldenSet {
  std::string size;
  GoldenTolerance tolerance;
  std::vector<Golden> goldens;
};

GoldenTolerance parse_tolerance(const nlohmann::json& t) {
  GoldenTolerance x;
  x.pixels.max_channel_delta = t.at("max_channel_delta").get<int>();
  x.pixels.max_failing_fraction = t.at("max_failing_fraction").get<double>();
  x.max_mean_channel_delta = t.at("max_mean_channel_delta").get<double>();
  x.why = t.value("why", "");
  return x;
}

// The set's "tolerance" applies to every golden that does not give its own.
GoldenSet load_goldens() {
  std::ifstream in(golden_dir() / "goldens.json");
  const auto j = nlohmann::json::parse(in);
  GoldenSet set;
  set.size = j.at("size").get<std::string>();
  set.tolerance = parse_tolerance(j.at("tolerance"));
  for (const auto& g : j.at("goldens")) {
    Golden x;
    x.image = g.at("image").get<std::string>();
    x.scene = g.at("scene").get<std::string>();
    if (g.contains("time")) x.time = g.at("time").get<double>();
    if (g.contains("frame")) x.frame = g.at("frame").get<std::int64_t>();
    x.tolerance = g.contains("tolerance") ? parse_tolerance(g.at("tolerance")) : set.tolerance;
    set.goldens.push_back(x);
  }
  return set;
}

const GoldenSet& goldens() {
  static const GoldenSet set = load_goldens();
  return set;
}

// Empty when `actual` counts as `expected` under `t`; otherwise why not.
std::string judge(const diff::Image& expected, const diff::Image& actual, const GoldenTolerance& t,
                  diff::DiffResult* result_out = nullptr) {
  const diff::DiffResult result = diff::compare(expected, actual, t.pixels);
  if (result_out != nullptr) *result_out = result;
  if (!result.match) return result.reason;
  if (result.mean_channel_delta > t.max_mean_channel_delta) {
    return "the mean channel difference is " + std::to_string(result.mean_channel_delta) + "; at most " +
           std::to_string(t.max_mean_channel_delta) + " may be (a small change spread over the whole frame)";
  }
  return "";
}

// The llvmpipe settings this run was made under, for the failure message: the same renderer
// string can hide different code (GALLIUM_OVERRIDE_CPU_CAPS, the processor itself).
std::string llvmpipe_settings() {
  std::string s;
  for (const char* name : {"GALLIUM_OVERRIDE_CPU_CAPS", "LP_NATIVE_VECTOR_WIDTH"}) {
    if (const char* v = std::getenv(name)) s += std::string(s.empty() ? "" : ", ") + name + "=" + v;
  }
  return s.empty() ? "the processor's own features" : s;
}

// Where a failing run keeps its frames: one folder per CPU override, so CI's second golden run
// under another feature set does not overwrite the first run's evidence.
fs::path failures_dir() {
  const char* caps = std::getenv("GALLIUM_OVERRIDE_CPU_CAPS");
  return fs::path(DIORAMA_BINARY_DIR) / "golden-failures" / (caps ? std::string("cpu-") + caps : "native");
}

// Renders one golden's frame with the player; returns the PNG path, and the GL renderer string
// the player reported through `renderer`.
fs::path render(const Golden& g, const TempDir& tmp, std::string& renderer) {
  const fs::path pack = testing::compile_scene(g.scene, tmp);
  std::string args = q(pack) + " --size " + goldens().size + " --verbose";
  fs::path out;
  if (g.frame) {
    args += " --frames " + std::to_string(*g.frame) + ":" + std::to_string(*g.frame) + " -o " + q(tmp / "frame_%04d.png");
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04lld.png", static_cast<long long>(*g.frame));
    out = tmp / name;
  } else {
    args += " --time " + std::to_string(g.time.value_or(0.0)) + " -o " + q(tmp / "frame.png");
    out = tmp / "frame.png";
  }
  const CliRun r = testing::run_player(args, tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  if (std::regex_search(r.err, m, std::regex("GL renderer ([^\\n]*)"))) renderer = m[1];
  return out;
}

class GoldenFrame : public ::testing::TestWithParam<Golden> {};

TEST_P(GoldenFrame, MatchesGolden) {
  const Golden& g = GetParam();
  TempDir tmp;
  std::string renderer;
  const fs::path actual_path = render(g, tmp, renderer);
  auto actual = diff::read_png(actual_path);
  ASSERT_TRUE(actual.ok()) << diff::format_error(actual.error());
  const fs::path golden_path = golden_dir() / g.image;
  auto expected = diff::read_png(golden_path);
  ASSERT_TRUE(expected.ok()) << diff::format_error(expected.error());

  diff::DiffResult result;
  const std::string why_not = judge(*expected, *actual, g.tolerance, &result);
  if (!why_not.empty()) {
    const fs::path failures = failures_dir();
    fs::create_directories(failures);
    const fs::path kept = failures / g.image;
    const fs::path heat = failures / (fs::path(g.image).stem().string() + ".diff.png");
    fs::copy_file(actual_path, kept, fs::copy_options::overwrite_existing);
    if (auto map = diff::heat_map(*expected, *actual, g.tolerance.pixels)) (void)diff::write_png(heat, *map);
    std::ifstream recorded_in(golden_dir() / "RENDERER.txt");
    std::string recorded;
    std::getline(recorded_in, recorded);
    ADD_FAILURE() << g.image << " differs from its golden: " << why_not << "\n"
                  << diff::result_text(result, {golden_path.string(), kept.string(), heat.string()})
                  << "goldens were made on: " << recorded << "\nthis run used: " << renderer << " with "
                  << llvmpipe_settings() << "\n"
                  << "look at " << kept.string() << " and " << heat.string()
                  << "; if the change is intended, run scripts/update-goldens.sh";
  }
}

INSTANTIATE_TEST_SUITE_P(Goldens, GoldenFrame, ::testing::ValuesIn(goldens().goldens),
                         [](const ::testing::TestParamInfo<Golden>& param_info) {
                           std::string n = fs::path(param_info.param.image).stem().string();
                           for (char& c : n) if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(GoldenData, EveryToleranceIsExplained) {
  const GoldenTolerance& policy = goldens().tolerance;
  EXPECT_TRUE(policy.exact() || !policy.why.empty()) << "the set's tolerance is not zero and has no \"why\"";
  for (const Golden& g : goldens().goldens) {
    EXPECT_TRUE(g.tolerance.exact() || !g.tolerance.why.empty())
        << g.image << " has a non-zero tolerance without a \"why\"";
    EXPECT_TRUE(g.time.has_value() != g.frame.has_value()) << g.image << ": give exactly one of time and frame";
    EXPECT_TRUE(fs::exists(golden_dir() / g.image)) << g.image;
  }
  EXPECT_EQ(goldens().size, "256x144");
  EXPECT_TRUE(fs::exists(golden_dir() / "RENDERER.txt"));
}

// The tolerance is there for llvmpipe's rounding, not for mistakes. These edits of each golden
// stand for the bugs a loose tolerance would hide; each must still fail. Measured on real planted
// bugs too (see goldens.json), but these hold the policy itself: loosen it past them and this
// test says so.
diff::Image edited(const diff::Image& img, const std::function<void(int x, int y, std::uint8_t* px)>& edit) {
  diff::Image out = img;
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      edit(x, y, out.pixels.data() + (static_cast<std::size_t>(y) * out.width + x) * out.channels);
  return out;
}

std::uint8_t clamp8(int v) { return static_cast<std::uint8_t>(std::clamp(v, 0, 255)); }

TEST(GoldenPolicy, StillCatchesTheMistakesItMustCatch) {
  for (const Golden& g : goldens().goldens) {
    SCOPED_TRACE(g.image);
    auto read = diff::read_png(golden_dir() / g.image);
    ASSERT_TRUE(read.ok()) << diff::format_error(read.error());
    const diff::Image& img = *read;
    const int channels = img.channels;
    const auto at = [&](int x, int y) {
      x = std::clamp(x, 0, img.width - 1);
      y = std::clamp(y, 0, img.height - 1);
      return img.pixels.data() + (static_cast<std::size_t>(y) * img.width + x) * channels;
    };
    // The camera one pixel to the side: every edge moves.
    const diff::Image shifted = edited(img, [&](int x, int y, std::uint8_t* px) {
      std::copy_n(at(x + 1, y), channels, px);
    });
    EXPECT_NE(judge(img, shifted, g.tolerance), "") << "a frame one pixel to the side passes";
    // A texture decoded twice (linear data shown as sRGB, or the reverse) changes a textured
    // area's mid-tones by far more than 1; the floor alone is a few percent of the frame. Here:
    // one eighth of the frame, gamma-shifted.
    const diff::Image regraded = edited(img, [&](int x, int y, std::uint8_t* px) {
      if ((x / 16 + y / 16) % 8 != 0) return;
      for (int c = 0; c < std::min(channels, 3); ++c) px[c] = clamp8(static_cast<int>(std::lround(255.0 * std::pow(px[c] / 255.0, 2.2))));
    });
    EXPECT_NE(judge(img, regraded, g.tolerance), "") << "an eighth of the frame gamma-shifted passes";
    // Everything one step brighter in one channel: within a delta of 1 per pixel, so only the
    // mean catches it.
    const diff::Image brighter = edited(img, [&](int, int, std::uint8_t* px) { px[0] = clamp8(px[0] + 1); });
    EXPECT_NE(judge(img, brighter, g.tolerance), "") << "a frame one step redder passes";
    // A small object gone or moved: 64 pixels (an 8x8 square) off by a lot.
    const diff::Image patched = edited(img, [&](int x, int y, std::uint8_t* px) {
      if (x >= 100 && x < 108 && y >= 60 && y < 68)
        for (int c = 0; c < std::min(channels, 3); ++c) px[c] = clamp8(255 - px[c]);
    });
    EXPECT_NE(judge(img, patched, g.tolerance), "") << "an 8x8 patch inverted passes";
    // A short edge a pixel off: 128 pixels (0.35%) off by 3, too few to move the mean; only the
    // per-pixel delta and the failing fraction see it.
    const diff::Image nudged = edited(img, [&](int x, int y, std::uint8_t* px) {
      if (x >= 40 && x < 56 && y >= 100 && y < 108)
        for (int c = 0; c < std::min(channels, 3); ++c) px[c] = px[c] < 128 ? px[c] + 3 : px[c] - 3;
    });
    EXPECT_NE(judge(img, nudged, g.tolerance), "") << "128 pixels off by 3 pass";
  }
}

// And what it is for: llvmpipe on another processor moves about 4% of the pixels by 1 (see the
// measurements in goldens.json). Twice that, scattered, must pass.
TEST(GoldenPolicy, AcceptsWhatAnotherProcessorChanges) {
  for (const Golden& g : goldens().goldens) {
    SCOPED_TRACE(g.image);
    auto read = diff::read_png(golden_dir() / g.image);
    ASSERT_TRUE(read.ok()) << diff::format_error(read.error());
    std::uint32_t lcg = 12345;  // deterministic scatter
    const diff::Image jittered = edited(*read, [&](int, int, std::uint8_t* px) {
      lcg = lcg * 1664525u + 1013904223u;
      if ((lcg >> 24) % 100 >= 8) return;  // 8% of the pixels
      const int c = static_cast<int>((lcg >> 8) % 3);
      px[c] = px[c] == 255 ? 254 : static_cast<std::uint8_t>(px[c] + 1);
    });
    EXPECT_EQ(judge(*read, jittered, g.tolerance), "");
  }
}

TEST(GoldenData, OrbitFramesSpanTheScene) {
  // Five frames of orbit (12 s at 30 fps = 360 frames), spread over its duration.
  std::vector<std::int64_t> frames;
  for (const Golden& g : goldens().goldens)
    if (g.scene == "scenes/orbit.yaml" && g.frame) frames.push_back(*g.frame);
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_EQ(frames.front(), 0);
  EXPECT_GE(frames.back(), 240);
  EXPECT_LT(frames.back(), 360);
}

}  // namespace
}  // namespace diorama
