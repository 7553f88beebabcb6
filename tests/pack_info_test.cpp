// The --info summary's counts of what pack format 2.0 added: unlit and emissive materials,
// entities without a model. Shown in the text only where there are any, always in the JSON.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

#include "compiler/compile.h"
#include "compiler/pack_info/pack_info.h"
#include "pack/pack_reader.h"
#include "pack/pack_writer.h"
#include "tests/pack_test_util.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

using namespace pack::test_util;

pack::PackView read(const Bytes& b) {
  const pack::ReadResult r = pack::read_pack(b);
  EXPECT_FALSE(failure_of(r)) << describe(r);
  return std::get<pack::PackView>(r);
}

TEST(PackInfo, CountsUnlitAndEmissiveMaterialsAndEntitiesWithoutAModel) {
  // make_contents: "lamp" is unlit and glows, "checkered" glows, "root" has no model.
  const Bytes b = pack::write_pack(make_contents());
  const pack::PackView v = read(b);
  const PackSummary s = summarize(v);
  EXPECT_EQ(s.materials, 4u);
  EXPECT_EQ(s.unlit_materials, 1u);
  EXPECT_EQ(s.emissive_materials, 2u);
  EXPECT_EQ(s.entities, 4u);
  EXPECT_EQ(s.entities_without_model, 1u);
  const std::string text = summary_text(v, s);
  EXPECT_NE(text.find(", 4 materials (1 unlit, 2 emissive)\n"), std::string::npos) << text;
  EXPECT_NE(text.find(", 4 entities (1 without a model), "), std::string::npos) << text;
  const auto j = nlohmann::json::parse(summary_json(v, s));
  EXPECT_EQ(j.at("unlit_materials"), 1);
  EXPECT_EQ(j.at("emissive_materials"), 2);
  EXPECT_EQ(j.at("entities_without_model"), 1);
}

TEST(PackInfo, SaysNothingOfUnlitEmissiveOrModelLessWhenThereAreNone) {
  pack::PackContents c = make_contents();
  for (pack::MaterialRecord& m : c.materials) {
    m.emissive = {0, 0, 0};
    if (m.shading == static_cast<std::uint32_t>(pack::Shading::Unlit)) m.shading = 0;
  }
  c.materials[2].emissive = {0, 0, 1e-30f};  // the smallest glow still counts
  c.entities[0].model = 0;
  const Bytes b = pack::write_pack(c);
  const pack::PackView v = read(b);
  const PackSummary s = summarize(v);
  EXPECT_EQ(s.unlit_materials, 0u);
  EXPECT_EQ(s.emissive_materials, 1u);
  EXPECT_EQ(s.entities_without_model, 0u);
  const std::string text = summary_text(v, s);
  EXPECT_NE(text.find(", 4 materials (1 emissive)\n"), std::string::npos) << text;
  EXPECT_NE(text.find(", 4 entities, "), std::string::npos) << text;
  EXPECT_EQ(text.find("unlit"), std::string::npos) << text;
  EXPECT_EQ(nlohmann::json::parse(summary_json(v, s)).at("entities_without_model"), 0);
}

// What pack format 3.0 added: streams, and what posing reads. A line of its own in the text,
// only when the pack has any of it; always in the JSON.
TEST(PackInfo, CountsStreamsAndMotionRecords) {
  const Bytes b = pack::write_pack(make_posed_contents());
  const pack::PackView v = read(b);
  const PackSummary s = summarize(v);
  EXPECT_EQ(s.streams, 17u);
  EXPECT_EQ(s.morph_targets, 1u);
  EXPECT_EQ(s.vertex_frames, 2u);
  EXPECT_EQ(s.nodes, 2u);
  EXPECT_EQ(s.skins, 1u);
  EXPECT_EQ(s.clips, 2u);
  EXPECT_EQ(s.tags, 1u);
  const std::string text = summary_text(v, s);
  EXPECT_NE(text.find("  motion: 2 nodes, 1 skins, 2 clips, 1 tags, 1 morph targets, 2 vertex frames\n"),
            std::string::npos) << text;
  const auto j = nlohmann::json::parse(summary_json(v, s));
  EXPECT_EQ(j.at("streams"), 17);
  EXPECT_EQ(j.at("clips"), 2);
  EXPECT_EQ(j.at("vertex_frames"), 2);
  const Bytes rigid_bytes = pack::write_pack(make_contents());  // the view points into it
  const pack::PackView rigid = read(rigid_bytes);
  EXPECT_EQ(summary_text(rigid, summarize(rigid)).find("motion:"), std::string::npos);
}

// A 32 x 32 vertex grid OBJ whose triangles come in a shuffled order: almost no vertex cache
// reuse as written.
std::string shuffled_grid_obj() {
  constexpr int n = 32;
  std::string obj;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) obj += "v " + std::to_string(i) + " 0 " + std::to_string(j) + "\n";
  std::vector<std::string> faces;
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i + 1, b = a + 1, c = a + n, d = c + 1;
      faces.push_back("f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(b) + "\n");
      faces.push_back("f " + std::to_string(b) + " " + std::to_string(c) + " " + std::to_string(d) + "\n");
    }
  }
  std::uint64_t state = 7;
  for (std::size_t k = faces.size() - 1; k > 0; --k) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(faces[k], faces[static_cast<std::size_t>((state >> 33) % (k + 1))]);
  }
  for (const std::string& f : faces) obj += f;
  return obj;
}

// The vertex cache figures: --info gives the stored order's ACMR (from the pack's indices,
// and null for the imported order, which the pack does not keep); the compile's own summary
// also gives the imported order's, from its CompileReport.
TEST(PackInfo, ReportsTheVertexCacheMissRatioBeforeAndAfterOptimising) {
  const diorama::testing::TempDir tmp;
  CompileOptions options;
  options.input = tmp.write("grid.obj", shuffled_grid_obj());
  options.output = tmp / "grid.pack";
  options.use_cache = false;
  Diagnostics diags;
  CompileReport report;
  const auto bytes = compile(options, diags, &report);
  ASSERT_TRUE(bytes);
  const pack::PackView v = read(*bytes);
  PackSummary s = summarize(v);
  ASSERT_EQ(s.triangles, 2u * 31 * 31);
  const double after = double(s.cache_misses) / double(s.triangles);
  EXPECT_GT(after, 0.5);  // every vertex is transformed at least once: 1024 / 1922
  EXPECT_LT(after, 0.8);
  const std::string info = summary_text(v, s);
  char expect[128];
  std::snprintf(expect, sizeof expect, "  vertex cache: ACMR %.3f (FIFO of 16 vertices)\n", after);
  EXPECT_NE(info.find(expect), std::string::npos) << info;
  auto j = nlohmann::json::parse(summary_json(v, s));
  EXPECT_EQ(j.at("vertex_cache").at("cache_size"), 16);
  EXPECT_NEAR(j.at("vertex_cache").at("acmr").get<double>(), after, 1e-9);
  EXPECT_TRUE(j.at("vertex_cache").at("imported_acmr").is_null());

  ASSERT_EQ(report.imported_triangles, s.triangles);
  s.imported_cache_misses = static_cast<std::int64_t>(report.imported_cache_misses);
  s.imported_triangles = report.imported_triangles;
  const double before = double(report.imported_cache_misses) / double(report.imported_triangles);
  EXPECT_GT(before, 2.0);  // shuffled
  std::snprintf(expect, sizeof expect, "  vertex cache: ACMR %.3f (FIFO of 16 vertices), %.3f as imported\n", after,
                before);
  const std::string compiled = summary_text(v, s);
  EXPECT_NE(compiled.find(expect), std::string::npos) << compiled;
  j = nlohmann::json::parse(summary_json(v, s));
  EXPECT_NEAR(j.at("vertex_cache").at("imported_acmr").get<double>(), before, 1e-9);
}

}  // namespace
}  // namespace diorama
