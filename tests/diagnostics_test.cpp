#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "compiler/base/diagnostics.h"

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

// The list as the X-macro writes it, to hold info() and all_codes() to.
struct Declared {
  Code code;
  std::string_view id;
  Category category;
};
constexpr Declared kDeclared[] = {
#define DIORAMA_X(id, str, cat, summary) {Code::id, str, Category::cat},
    DIORAMA_DIAGNOSTICS(DIORAMA_X)
#undef DIORAMA_X
};

TEST(Diagnostics, CodesAreUniqueAndStable) {
  std::set<std::string_view> ids;
  const std::vector<CodeInfo> codes = all_codes();
  ASSERT_EQ(codes.size(), std::size(kDeclared));
  for (std::size_t i = 0; i < codes.size(); ++i) {
    const CodeInfo& c = codes[i];
    EXPECT_TRUE(ids.insert(c.id).second) << "duplicate code " << c.id;
    ASSERT_EQ(c.id.size(), 5u);
    EXPECT_TRUE(c.id[0] == 'E' || c.id[0] == 'W') << c.id;
    EXPECT_EQ(c.id.find_first_not_of("0123456789", 1), std::string_view::npos) << c.id;
    EXPECT_FALSE(c.summary.empty()) << c.id;
    // info() finds each code's own entry, as declared.
    EXPECT_EQ(c.code, kDeclared[i].code);
    EXPECT_EQ(c.id, kDeclared[i].id);
    EXPECT_EQ(c.category, kDeclared[i].category) << c.id;
    EXPECT_EQ(info(kDeclared[i].code).code, kDeclared[i].code) << kDeclared[i].id;
    EXPECT_EQ(info(kDeclared[i].code).id, kDeclared[i].id);
    EXPECT_EQ(info(kDeclared[i].code).category, kDeclared[i].category) << kDeclared[i].id;
  }
  // Published codes never change meaning.
  EXPECT_EQ(info(Code::SceneSyntax).id, "E0101");
  EXPECT_EQ(info(Code::PathEscape).id, "E0201");
  EXPECT_EQ(info(Code::ModelRange).id, "E0303");
  EXPECT_EQ(info(Code::PackInvalid).id, "E0600");
  EXPECT_EQ(info(Code::FileNotFound).category, Category::Input);  // a missing named file exits 1
  EXPECT_EQ(info(Code::OutputIsInput).id, "E0502");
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
  EXPECT_EQ(edit_distance("abc", "abc"), 0u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

// On a tie the candidate first in the list (file order) is suggested, whatever the order of
// the rest.
TEST(Diagnostics, SuggestionTieGoesToTheFirstCandidate) {
  EXPECT_EQ(closest_match("cat", {"bat", "cut", "car"}), "bat");
  EXPECT_EQ(closest_match("cat", {"cut", "bat", "car"}), "cut");
  EXPECT_EQ(closest_match("cat", {"car", "cut", "bat"}), "car");
  // A closer candidate later in the list still wins.
  EXPECT_EQ(closest_match("teapot", {"teapit", "teapoy", "teapot"}), "teapot");
}

// The limit is a third of the name's length, at least 1: a candidate exactly that far is
// suggested, one more edit is not.
TEST(Diagnostics, SuggestionLimitIsAThirdOfTheName) {
  // "abcdef": limit 2.
  EXPECT_EQ(edit_distance("abcdef", "abcdxy"), 2u);
  EXPECT_EQ(closest_match("abcdef", {"abcdxy"}), "abcdxy");
  EXPECT_EQ(closest_match("abcdef", {"abcxyz"}), "");
  // "abcdefghi": limit 3.
  EXPECT_EQ(closest_match("abcdefghi", {"abcdefxyz"}), "abcdefxyz");
  EXPECT_EQ(closest_match("abcdefghi", {"abcdewxyz"}), "");
  // Short names: limit 1.
  EXPECT_EQ(closest_match("ab", {"xb"}), "xb");
  EXPECT_EQ(closest_match("ab", {"xy"}), "");
  EXPECT_EQ(closest_match("a", {"b"}), "b");
  EXPECT_EQ(closest_match("a", {"bc"}), "");
  EXPECT_EQ(closest_match("x", {}), "");
}

}  // namespace
}  // namespace diorama
