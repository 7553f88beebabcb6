// The scene tree libfyaml builds (compiler/scene/scene_tree.h): the same nodes, tags and
// marks yaml-cpp gave, which every scene diagnostic is placed by; aliases shared, not copied;
// and scenes far past the old 16 MiB limit loading in time linear in their size.
#include <chrono>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "compiler/scene/scene_stages.h"
#include "compiler/scene/scene_tree.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;

std::string at(int line, int column) { return "@" + std::to_string(line) + ":" + std::to_string(column); }

// Node kinds, text, tags and marks, one node a line.
void walk(const YAML::Node& n, int depth, std::string& out) {
  const std::string pad(static_cast<std::size_t>(depth) * 2, ' ');
  const std::string tag = n.Tag().empty() ? "?" : n.Tag();
  out += pad + std::to_string(static_cast<int>(n.Type())) + " " + tag + " '" + (n.IsScalar() ? n.Scalar() : "") + "' " +
         at(n.Mark().line, n.Mark().column) + "\n";
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it) {
      walk(it->first, depth + 1, out);
      walk(it->second, depth + 2, out);
    }
  } else if (n.IsSequence()) {
    for (const YAML::Node& item : n) walk(item, depth + 1, out);
  }
}

int yaml_cpp_type(yaml::NodeType t) {  // YAML::NodeType's numbering
  switch (t) {
    case yaml::NodeType::Undefined: return YAML::NodeType::Undefined;
    case yaml::NodeType::Null: return YAML::NodeType::Null;
    case yaml::NodeType::Scalar: return YAML::NodeType::Scalar;
    case yaml::NodeType::Sequence: return YAML::NodeType::Sequence;
    case yaml::NodeType::Map: return YAML::NodeType::Map;
  }
  return -1;
}

void walk(const yaml::Node& n, int depth, std::string& out) {
  const std::string pad(static_cast<std::size_t>(depth) * 2, ' ');
  out += pad + std::to_string(yaml_cpp_type(n.Type())) + " " + n.Tag() + " '" + n.Scalar() + "' " +
         at(n.Mark().line, n.Mark().column) + "\n";
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it) {
      walk(it->first, depth + 1, out);
      walk(it->second, depth + 2, out);
    }
  } else if (n.IsSequence()) {
    for (const yaml::Node& item : n) walk(item, depth + 1, out);
  }
}

std::string yaml_cpp_view(const std::string& text) {
  std::string out;
  walk(YAML::Load(text), 0, out);
  return out;
}

std::string tree_view(const std::string& text) {
  yaml::BuildFailure failure;
  const auto tree = yaml::build_tree(text, 1000, failure);
  if (!tree) return "failed at " + at(failure.at.line, failure.at.column);
  std::string out;
  walk((*tree)->root, 0, out);
  return out;
}

TEST(SceneTree, SameNodesTagsAndMarksAsYamlCpp) {
  const char* const texts[] = {
      "scene: {name: x, duration: 2}\n",
      "a:\n  b: \"q\\u00e9\"\n  c:\n  d: !!str 1\n  e: [1, 'two', {x: y}]\nl:\n- 1\n- {x: y}\n- - nested\n",
      "a: |\n  hello\n  world\nb: >-\n  folded\n  text\nc: ~\nd: null\ne: ''\n",
      "a: &z [1, 2]\nb: &y\n  k: v\nc: *z\nd: *y\ne: !!str &w \"x\"\nf: &s plain\ng: *s\n",
      "entities:\n  ball:\n    translate: [0, 1, 0]\n    animators:\n      - oscillate: {target: translate.y, amplitude: 1}\n"
      "      - expression:\n          target: rotate.z\n          value: \"30 * sin(tau * t)\"\n",
      "{\"scene\": {\"name\": \"\\u00e9\"}, \"cameras\": {\"c\": {\"fov\": 200, \"near\": null}}}",
      "k: \xc3\xa9t\xc3\xa9  # bytes, not characters, in columns\nl: [\xc3\xa9, x]\n",
      "? [1, 2]\n: x\n",
      "a:\n  - b\n  -\n  - c\n",
  };
  for (const char* text : texts) {
    SCOPED_TRACE(text);
    EXPECT_EQ(tree_view(text), yaml_cpp_view(text));
  }
}

TEST(SceneTree, AliasesShareTheirAnchorsNode) {
  yaml::BuildFailure failure;
  const auto tree = yaml::build_tree("a: &x {k: [1, 2]}\nb: *x\n", 1000, failure);
  ASSERT_TRUE(tree);
  EXPECT_TRUE((*tree)->root["a"].is((*tree)->root["b"]));
  EXPECT_EQ(yaml::dump((*tree)->root), "{\"a\": {\"k\": [\"1\", \"2\"]}, \"b\": {\"k\": [\"1\", \"2\"]}}");
}

// The classic bomb: nine levels of ten aliases each, 10^9 values expanded. Refused at the
// alias that passes the limit, without expanding anything, so at once.
TEST(SceneTree, AliasBombIsRefusedWithoutExpanding) {
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 10; ++i) {
    const std::string prev = "*a" + std::to_string(i - 1);
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) bomb += (k ? ", " : "") + prev;
    bomb += "]\n";
  }
  yaml::BuildFailure failure;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(yaml::build_tree(bomb, std::size_t{1} << 20, failure));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_EQ(failure.kind, yaml::BuildFailure::Kind::TooManyAliasValues);
  EXPECT_EQ(failure.at.line, 5);  // a5's aliases: 11 + 111 + ... passes 2^20 there

  EXPECT_FALSE(yaml::build_tree("a: &x [1, *x]\n", 1000, failure));
  EXPECT_EQ(failure.kind, yaml::BuildFailure::Kind::Cycle);
  EXPECT_FALSE(yaml::build_tree("a: 1\n---\nb: 2\n", 1000, failure));
  EXPECT_EQ(failure.kind, yaml::BuildFailure::Kind::Documents);
  EXPECT_FALSE(yaml::build_tree("a: [1, 2\n", 1000, failure));
  EXPECT_EQ(failure.kind, yaml::BuildFailure::Kind::Syntax);
}

std::string crowd(int entities) {
  std::string text = "models:\n  box: {primitive: {type: cube, size: 0.5}}\nentities:\n";
  for (int i = 0; i < entities; ++i) {
    text += "  e" + std::to_string(i) + ":\n    model: box\n    translate: [" + std::to_string(i % 100) +
            ", 0, 1.5]\n    animators:\n      - expression: {target: translate.y, value: \"0.5 * cos(t + " +
            std::to_string(i % 7) + ")\"}\n      - path: {mode: pingpong, keys: [{time: 0, scale: [1, 1, 1]}, "
            "{time: 2, scale: [1, 1.5, 1]}]}\n";
  }
  return text;
}

// 100,000 entities are about 24 MB: more than the 16 MiB the limit was, within what it is.
TEST(SceneTree, HundredThousandEntitiesFitTheLimit) {
  testing::TempDir dir;
  const std::string text = crowd(100000);
  ASSERT_GT(text.size(), std::size_t{16} << 20);
  // Loading alone (the stages after it are linear too, bench/scene_bench.sh times them all):
  // this also runs under the sanitizers.
  Diagnostics diags;
  const std::optional<SceneSource> source = load_scene(dir.write("crowd.yaml", text), SceneLimits{}, diags);
  ASSERT_TRUE(source) << (diags.items().empty() ? std::string() : diags.items().front().message);
  EXPECT_EQ(source->root["entities"].size(), 100000u);
  EXPECT_EQ(source->root["entities"]["e99999"]["animators"].size(), 2u);
  EXPECT_EQ(source->root["entities"]["e99999"]["model"].Mark().line + 1, 3 + 6 * 99999 + 2);  // 6 lines an entity
}

}  // namespace
}  // namespace diorama
