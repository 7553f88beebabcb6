// diorama-play PACK --dump-pose T [--json]: through the real player, against the posing library
// run in the test on the same pack; the text and JSON forms; and its errors (docs/cli.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "pack/pack_reader.h"
#include "player/pose.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CliRun;
using testing::q;
using testing::TempDir;

CliRun play(const std::string& args, const TempDir& tmp) { return testing::run_program(DIORAMA_PLAY_EXE, args, tmp); }

class OrbitDump : public ::testing::Test {
 protected:
  void SetUp() override {
    pack_ = tmp_ / "orbit.pack";
    const CliRun r = testing::run_program(DIORAMA_COMPILE_EXE,
                                          q(testing::source_dir() / "scenes" / "orbit.yaml") + " -q -o " + q(pack_), tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    bytes_ = testing::read_bytes(pack_);
    auto result = pack::read_pack(bytes_);
    ASSERT_TRUE(std::holds_alternative<pack::PackView>(result)) << std::get<pack::ReadFailure>(result).message;
    view_ = std::get<pack::PackView>(std::move(result));
  }

  TempDir tmp_;
  fs::path pack_;
  std::vector<std::uint8_t> bytes_;
  pack::PackView view_;
};

TEST_F(OrbitDump, JsonHoldsEveryEntitysWorldMatrixAsThePoserComputesIt) {
  for (const double t : {0.0, 0.6, 3.1, 13.0}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    const CliRun r = play(q(pack_) + " --dump-pose " + std::to_string(t) + " --json", tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json dump = json::parse(r.out);
    EXPECT_DOUBLE_EQ(dump["time"].get<double>(), t);
    std::vector<glm::mat4> world;
    play::pose_entities(view_, t, world);
    ASSERT_EQ(dump["entities"].size(), world.size());
    for (std::size_t e = 0; e < world.size(); ++e) {
      const json& entity = dump["entities"][e];
      EXPECT_EQ(entity["index"], e);
      EXPECT_EQ(entity["name"], std::string(view_.str(view_.entities[e].name)));
      ASSERT_EQ(entity["world"].size(), 16u);
      // %.9g reads back as the very float that was printed.
      for (int k = 0; k < 16; ++k) {
        EXPECT_EQ(entity["world"][k].get<float>(), world[e][k / 4][k % 4]) << "entity " << e << " element " << k;
      }
      EXPECT_FALSE(entity.contains("nodes")) << "orbit's models are rigid";
    }
  }
}

TEST_F(OrbitDump, KeysComeInADocumentedOrder) {
  const CliRun r = play(q(pack_) + " --dump-pose 1 --json", tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Stable key order: scripts may diff dumps as text.
  EXPECT_EQ(r.out.rfind("{\"time\":1,\"entities\":[{\"index\":0,\"name\":", 0), 0u) << r.out.substr(0, 80);
  const std::size_t world = r.out.find("\"world\":[");
  EXPECT_NE(world, std::string::npos);
  EXPECT_EQ(r.out.back(), '\n');
  EXPECT_EQ(r.err, "");
}

TEST_F(OrbitDump, TextHasOneLinePerEntityWithItsColumns) {
  const CliRun r = play(q(pack_) + " --dump-pose 0.5", tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "time 0.5");
  std::vector<glm::mat4> world;
  play::pose_entities(view_, 0.5, world);
  for (std::size_t e = 0; e < world.size(); ++e) {
    ASSERT_TRUE(std::getline(in, line)) << "no line for entity " << e;
    const std::string head = "entity " + std::to_string(e) + " \"" + std::string(view_.str(view_.entities[e].name)) +
                             "\" world ";
    ASSERT_EQ(line.rfind(head, 0), 0u) << line;
    std::istringstream numbers(line.substr(head.size()));
    for (int c = 0; c < 4; ++c) {
      for (int row = 0; row < 4; ++row) {
        float v = NAN;
        ASSERT_TRUE(numbers >> v) << line;
        EXPECT_EQ(v, world[e][c][row]) << line;
      }
      std::string bar;
      if (c < 3) {
        ASSERT_TRUE(numbers >> bar) << line;
        EXPECT_EQ(bar, "|") << line;
      }
    }
  }
  EXPECT_FALSE(std::getline(in, line)) << "unexpected: " << line;
}

TEST_F(OrbitDump, ABadTimeIsAUsageErrorAndPrintsNothing) {
  for (const char* bad : {"soon", "nan", "inf", "1e999", "+2"}) {
    const CliRun r = play(q(pack_) + " --dump-pose " + q(bad), tmp_);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_EQ(r.out, "") << bad;
    EXPECT_NE(r.err.find("--dump-pose: error[E0700]"), std::string::npos) << r.err;
  }
  const CliRun json_alone = play(q(pack_) + " --json", tmp_);
  EXPECT_EQ(json_alone.exit_code, 2);
  EXPECT_NE(json_alone.err.find("--json: error[E0700]"), std::string::npos) << json_alone.err;
}

TEST_F(OrbitDump, NegativeTimesArePosedLikeAnyOther) {
  const CliRun r = play(q(pack_) + " --dump-pose -2.5 --json", tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<glm::mat4> world;
  play::pose_entities(view_, -2.5, world);
  const json dump = json::parse(r.out);
  EXPECT_EQ(dump["time"].get<double>(), -2.5);
  EXPECT_EQ(dump["entities"][1]["world"][13].get<float>(), world[1][3][1]);
}

// An MD2 model compiled alone plays its first clip (named from its frames) at 10 frames a
// second: between two keys it shows the two frames blended by the time between them.
TEST(DumpPose, AVertexAnimatedModelShowsItsTwoFramesAndTheFraction) {
  DIORAMA_NEED_SHARED_ASSETS("md2");
  TempDir tmp;
  const fs::path pack = tmp / "faerie.pack";
  const CliRun compiled = testing::run_program(
      DIORAMA_COMPILE_EXE, q(testing::shared_assets() / "md2" / "faerie.md2") + " -q -o " + q(pack), tmp);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err;
  const CliRun r = play(q(pack) + " --dump-pose 0.35 --json", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json dump = json::parse(r.out);
  EXPECT_EQ(dump["time"].get<double>(), 0.35);
  const json& entity = dump["entities"][0];
  ASSERT_TRUE(entity.contains("frame")) << r.out.substr(0, 300);
  EXPECT_EQ(entity["frame"]["a"], 3);
  EXPECT_EQ(entity["frame"]["b"], 4);
  EXPECT_NEAR(entity["frame"]["fraction"].get<double>(), 0.5, 1e-5);
  const CliRun text = play(q(pack) + " --dump-pose 0.35", tmp);
  // Keys at float times 0.3 and 0.4: the fraction is 0.5 to float precision.
  const std::size_t at = text.out.find("\n  frame a 3 b 4 fraction ");
  ASSERT_NE(at, std::string::npos) << text.out;
  EXPECT_NEAR(std::stod(text.out.substr(at + 26)), 0.5, 1e-5) << text.out;
  EXPECT_EQ(text.out.rfind("time 0.35\n", 0), 0u) << text.out;
}

TEST(DumpPose, AMissingOrBrokenPackIsThePlayersUsualErrorWithNothingOnStdout) {
  TempDir tmp;
  const CliRun missing = play(q(tmp / "none.pack") + " --dump-pose 1", tmp);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.out, "");
  EXPECT_NE(missing.err.find("error[E0701]"), std::string::npos) << missing.err;
  const fs::path junk = tmp.write("junk.pack", "this is not a pack at all, but long enough to have a header......");
  const CliRun broken = play(q(junk) + " --dump-pose 1 --json", tmp);
  EXPECT_EQ(broken.exit_code, 1);
  EXPECT_EQ(broken.out, "");
  EXPECT_NE(broken.err.find("error[E0702]"), std::string::npos) << broken.err;
}

}  // namespace
}  // namespace diorama
