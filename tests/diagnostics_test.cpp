#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "compiler/diagnostics.h"

namespace diorama {
namespace {

TEST(Diagnostics, FormatsPathLineColumnAndCode) {
  Diagnostic d;
  d.severity = Severity::Error;
  d.code = Code::UnknownReference;
  d.loc = SourceLoc{"scenes/a.yaml", 12, 7};
  d.message = "no model 'duk' (did you mean 'duck'?)";
  EXPECT_EQ(format(d), "scenes/a.yaml:12:7: error[E0104]: no model 'duk' (did you mean 'duck'?)");
  d.severity = Severity::Warning;
  d.code = Code::ModelIgnored;
  d.loc = {"m.gltf", 0, 0};
  d.message = "skins are ignored";
  EXPECT_EQ(format(d), "m.gltf: warning[W0306]: skins are ignored");
}

TEST(Diagnostics, CodesAreUniqueAndStable) {
  std::set<std::string_view> ids;
  for (const CodeInfo& c : all_codes()) {
    EXPECT_TRUE(ids.insert(c.id).second) << "duplicate code " << c.id;
    EXPECT_EQ(c.id.size(), 5u);
    EXPECT_EQ(&info(c.code), &info(c.code));
    EXPECT_EQ(info(c.code).id, c.id);
  }
  // Published codes never change meaning.
  EXPECT_EQ(info(Code::SceneSyntax).id, "E0101");
  EXPECT_EQ(info(Code::PathEscape).id, "E0201");
  EXPECT_EQ(info(Code::ModelRange).id, "E0303");
  EXPECT_EQ(info(Code::PackInvalid).id, "E0600");
}

TEST(Diagnostics, EveryCodeIsDocumented) {
  std::ifstream in(std::string(DIORAMA_SOURCE_DIR) + "/docs/diagnostics.md");
  ASSERT_TRUE(in) << "docs/diagnostics.md is missing";
  std::stringstream text;
  text << in.rdbuf();
  for (const CodeInfo& c : all_codes())
    EXPECT_NE(text.str().find("`" + std::string(c.id) + "`"), std::string::npos) << c.id << " is not in docs/diagnostics.md";
}

TEST(Diagnostics, WorstCategoryDecidesExit) {
  Diagnostics d;
  EXPECT_FALSE(d.has_errors());
  d.warning(Code::ModelIgnored, {}, "w");
  EXPECT_FALSE(d.has_errors());
  d.error(Code::SceneSchema, {}, "a");
  EXPECT_EQ(d.worst_category(), Category::Input);
  d.error(Code::OutputWrite, {}, "b");
  EXPECT_EQ(d.worst_category(), Category::Io);
  d.error(Code::SceneSchema, {}, "c");
  EXPECT_EQ(d.worst_category(), Category::Io);
  EXPECT_EQ(d.error_count(), 3u);
  EXPECT_TRUE(d.contains(Code::OutputWrite));
  EXPECT_FALSE(d.contains(Code::ParentCycle));
}

TEST(Diagnostics, SuggestsCloseNamesOnly) {
  const std::vector<std::string> names = {"duck", "teapot", "ground_plane"};
  EXPECT_EQ(closest_match("duk", names), "duck");
  EXPECT_EQ(closest_match("teapto", names), "teapot");
  EXPECT_EQ(closest_match("ground_plan", names), "ground_plane");
  EXPECT_EQ(closest_match("spaceship", names), "");
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

}  // namespace
}  // namespace diorama
