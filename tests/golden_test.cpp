// Golden frames: the showcase and five frames of orbit rendered small on llvmpipe and compared
// with checked-in images through the diff library. The list and the tolerances are data, in
// tests/golden/goldens.json. On a mismatch the actual image and a heat map are written under
// the build folder (golden-failures/) to be looked at; scripts/update-goldens.sh rewrites the
// goldens on purpose.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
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

struct Golden {
  std::string image;
  std::string scene;
  std::optional<double> time;
  std::optional<std::int64_t> frame;
  diff::Tolerance tolerance;
  std::string why;  // required when the tolerance is not zero
};

// What ctest shows for a parameter: the golden's file, not its bytes.
void PrintTo(const Golden& g, std::ostream* os) { *os << g.image; }

struct GoldenSet {
  std::string size;
  std::vector<Golden> goldens;
};

GoldenSet load_goldens() {
  std::ifstream in(golden_dir() / "goldens.json");
  const auto j = nlohmann::json::parse(in);
  GoldenSet set;
  set.size = j.at("size").get<std::string>();
  for (const auto& g : j.at("goldens")) {
    Golden x;
    x.image = g.at("image").get<std::string>();
    x.scene = g.at("scene").get<std::string>();
    if (g.contains("time")) x.time = g.at("time").get<double>();
    if (g.contains("frame")) x.frame = g.at("frame").get<std::int64_t>();
    x.tolerance.max_channel_delta = g.at("max_channel_delta").get<int>();
    x.tolerance.max_failing_fraction = g.at("max_failing_fraction").get<double>();
    x.why = g.value("why", "");
    set.goldens.push_back(x);
  }
  return set;
}

const GoldenSet& goldens() {
  static const GoldenSet set = load_goldens();
  return set;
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

  if (std::getenv("DIORAMA_UPDATE_GOLDENS") != nullptr) {
    fs::copy_file(actual_path, golden_path, fs::copy_options::overwrite_existing);
    std::ofstream(golden_dir() / "RENDERER.txt") << renderer << "\n";
    std::cout << "updated " << golden_path.string() << "\n";
    return;
  }

  auto expected = diff::read_png(golden_path);
  ASSERT_TRUE(expected.ok()) << diff::format_error(expected.error());
  const diff::DiffResult result = diff::compare(*expected, *actual, g.tolerance);
  if (!result.match) {
    const fs::path failures = fs::path(DIORAMA_BINARY_DIR) / "golden-failures";
    fs::create_directories(failures);
    const fs::path kept = failures / g.image;
    const fs::path heat = failures / (fs::path(g.image).stem().string() + ".diff.png");
    fs::copy_file(actual_path, kept, fs::copy_options::overwrite_existing);
    if (auto map = diff::heat_map(*expected, *actual, g.tolerance)) (void)diff::write_png(heat, *map);
    std::ifstream recorded_in(golden_dir() / "RENDERER.txt");
    std::string recorded;
    std::getline(recorded_in, recorded);
    ADD_FAILURE() << g.image << " differs from its golden: " << result.reason << "\n"
                  << diff::result_text(result, {golden_path.string(), kept.string(), heat.string()})
                  << "goldens were made on: " << recorded << "\nthis run used: " << renderer << "\n"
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
  for (const Golden& g : goldens().goldens) {
    const bool zero = g.tolerance.max_channel_delta == 0 && g.tolerance.max_failing_fraction == 0.0;
    EXPECT_TRUE(zero || !g.why.empty()) << g.image << " has a non-zero tolerance without a \"why\"";
    EXPECT_TRUE(g.time.has_value() != g.frame.has_value()) << g.image << ": give exactly one of time and frame";
    EXPECT_TRUE(fs::exists(golden_dir() / g.image)) << g.image;
  }
  EXPECT_EQ(goldens().size, "256x144");
  EXPECT_TRUE(fs::exists(golden_dir() / "RENDERER.txt"));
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
