// The --info summary's counts of what pack format 2.0 added: unlit and emissive materials,
// entities without a model. Shown in the text only where there are any, always in the JSON.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

#include "compiler/pack_info/pack_info.h"
#include "pack/pack_reader.h"
#include "pack/pack_writer.h"
#include "tests/pack_test_util.h"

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
  const pack::PackView rigid = read(pack::write_pack(make_contents()));
  EXPECT_EQ(summary_text(rigid, summarize(rigid)).find("motion:"), std::string::npos);
}

}  // namespace
}  // namespace diorama
