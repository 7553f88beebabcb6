// The scene format's motion keys (issue 8): entity `animation` with its cross-fade, `attach`,
// the `expression` and `ballistic` animators, the path's interpolation, easing, handles and
// orient, a model's `frame_rate` and `scene.camera`. First the front end (every key parsed,
// every error at its line and column, YAML and JSON alike), then the pack the compiler bakes
// from them (clips, tags and joints resolved against an imported model).
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "authoring_test.h"
#include "compiler/scene/expression_parse.h"
#include "compiler/scene/scene_stages.h"
#include "compiler/scene/yaml_scalar.h"
#include "pack/expression.h"
#include "tests/quake_test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

struct Front {
  std::optional<SceneDesc> scene;
  Diagnostics diags;
  std::string text() const {
    std::string s;
    for (const Diagnostic& d : diags.items()) s += "  " + format(d) + "\n";
    return s;
  }
  std::vector<Diagnostic> errors() const {
    std::vector<Diagnostic> out;
    for (const Diagnostic& d : diags.items())
      if (d.severity == Severity::Error) out.push_back(d);
    return out;
  }
};

Front validate_text(const TempDir& dir, const std::string& name, const std::string& text) {
  Front f;
  f.scene = load_and_validate(dir.write(name, text), SceneLimits{}, f.diags);
  return f;
}

// The scene's only error is `code` at line:column and says `words`.
void expect_error(const TempDir& dir, const std::string& name, const std::string& text, Code code, int line,
                  int column, const std::string& words) {
  const Front f = validate_text(dir, name, text);
  EXPECT_FALSE(f.scene);
  const std::vector<Diagnostic> e = f.errors();
  ASSERT_EQ(e.size(), 1u) << f.text();
  EXPECT_EQ(info(e[0].code).id, info(code).id) << f.text();
  EXPECT_EQ(e[0].loc.line, line) << f.text();
  EXPECT_EQ(e[0].loc.column, column) << f.text();
  EXPECT_NE(e[0].message.find(words), std::string::npos) << f.text();
}

const std::string kModels = "models:\n  rig: {file: rig.gltf}\n  box: {primitive: {type: cube}}\n";

// A scene folder with a file for model `rig` (the front end only checks that it exists).
struct Folder {
  TempDir dir;
  Folder() { dir.write("rig.gltf", "{}"); }
};

// ---------------------------------------------------------------------------------------------
// Every new key, parsed

const char* const kEverything = R"(scene:
  camera: rig/closeup
models:
  rig: {file: rig.gltf, import: {frame_rate: 12.5}}
  box: {primitive: {type: cube}}
entities:
  hero:
    model: rig
    animation: {clip: stand, speed: -0.5, mode: pingpong, start: 1.25, then: {clip: run, at: 2, fade: 0.3, speed: 2, mode: once}}
  runner: {model: rig, animation: walk}
  sword: {model: box, attach: {to: hero, tag: tag_weapon}}
  hat: {model: box, parent: hero, attach: {to: hero, joint: head}}
  ball:
    model: box
    animators:
      - expression: {target: rotate.z, value: "0.5 * abs(cos(2 * t)) + 1"}
      - ballistic: {velocity: [1, 5, 0], acceleration: [0, -10, 0], start: 0.5, ground: -1, restitution: 0.5, max_bounces: 7}
      - ballistic: {}
      - path:
          interpolation: bezier
          orient: along_path
          keys:
            - {time: 0, translate: [0, 0, 0], easing: ease_in, handle_out: [1, 0, 0]}
            - {time: 1, translate: [2, 0, 0], easing: ease_in_out, handle_in: [0, 1, 0], handle_out: [0, 0, 1]}
            - {time: 2, translate: [4, 0, 0]}
)";

const char* const kEverythingJson = R"({"scene": {"camera": "rig/closeup"},
 "models": {"rig": {"file": "rig.gltf", "import": {"frame_rate": 12.5}}, "box": {"primitive": {"type": "cube"}}},
 "entities": {
  "hero": {"model": "rig", "animation": {"clip": "stand", "speed": -0.5, "mode": "pingpong", "start": 1.25,
           "then": {"clip": "run", "at": 2, "fade": 0.3, "speed": 2, "mode": "once"}}},
  "runner": {"model": "rig", "animation": "walk"},
  "sword": {"model": "box", "attach": {"to": "hero", "tag": "tag_weapon"}},
  "hat": {"model": "box", "parent": "hero", "attach": {"to": "hero", "joint": "head"}},
  "ball": {"model": "box", "animators": [
    {"expression": {"target": "rotate.z", "value": "0.5 * abs(cos(2 * t)) + 1"}},
    {"ballistic": {"velocity": [1, 5, 0], "acceleration": [0, -10, 0], "start": 0.5, "ground": -1, "restitution": 0.5, "max_bounces": 7}},
    {"ballistic": {}},
    {"path": {"interpolation": "bezier", "orient": "along_path", "keys": [
      {"time": 0, "translate": [0, 0, 0], "easing": "ease_in", "handle_out": [1, 0, 0]},
      {"time": 1, "translate": [2, 0, 0], "easing": "ease_in_out", "handle_in": [0, 1, 0], "handle_out": [0, 0, 1]},
      {"time": 2, "translate": [4, 0, 0]}]}}]}
 }
})";

void expect_everything(const SceneDesc& s) {
  EXPECT_EQ(s.camera, "rig/closeup");
  ASSERT_EQ(s.models.size(), 2u);
  EXPECT_EQ(s.models[0].options.frame_rate, 12.5f);
  EXPECT_EQ(s.models[1].options.frame_rate, 10.0f);  // the default
  ASSERT_EQ(s.entities.size(), 5u);

  const EntityDesc& hero = s.entities[0];
  ASSERT_TRUE(hero.animation);
  EXPECT_EQ(hero.animation->clip, "stand");
  EXPECT_EQ(hero.animation->speed, -0.5f);
  EXPECT_EQ(hero.animation->mode, pack::PathMode::PingPong);
  EXPECT_EQ(hero.animation->start, 1.25f);
  ASSERT_TRUE(hero.fade);
  EXPECT_EQ(hero.fade->clip, "run");
  EXPECT_EQ(hero.fade->start, 2.0f);
  EXPECT_EQ(hero.fade_duration, 0.3f);
  EXPECT_EQ(hero.fade->speed, 2.0f);
  EXPECT_EQ(hero.fade->mode, pack::PathMode::Once);

  const EntityDesc& runner = s.entities[1];
  ASSERT_TRUE(runner.animation);  // the shorthand: a clip name alone
  EXPECT_EQ(runner.animation->clip, "walk");
  EXPECT_EQ(runner.animation->speed, 1.0f);
  EXPECT_EQ(runner.animation->mode, pack::PathMode::Loop);
  EXPECT_EQ(runner.animation->start, 0.0f);
  EXPECT_FALSE(runner.fade);

  const EntityDesc& sword = s.entities[2];
  ASSERT_TRUE(sword.attach);
  EXPECT_EQ(sword.attach->to, "hero");
  EXPECT_EQ(sword.attach->kind, pack::AttachKind::Tag);
  EXPECT_EQ(sword.attach->target, "tag_weapon");
  EXPECT_EQ(sword.parent, "hero");  // attach sets the parent
  const EntityDesc& hat = s.entities[3];
  ASSERT_TRUE(hat.attach);
  EXPECT_EQ(hat.attach->kind, pack::AttachKind::Node);
  EXPECT_EQ(hat.attach->target, "head");
  EXPECT_EQ(hat.parent, "hero");

  const std::vector<AnimatorDesc>& a = s.entities[4].animators;
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0].kind, pack::AnimatorKind::Expression);
  EXPECT_EQ(a[0].channel, pack::Channel::Rotate);
  EXPECT_EQ(a[0].component, 2);
  EXPECT_EQ(a[0].expression, "0.5 * abs(cos(2 * t)) + 1");
  const auto compiled = parse_expression(a[0].expression);
  ASSERT_TRUE(compiled.ok());
  EXPECT_EQ(a[0].expression_code, compiled->code);  // compiled by the validate stage
  EXPECT_FALSE(a[0].expression_code.empty());

  EXPECT_EQ(a[1].kind, pack::AnimatorKind::Ballistic);
  EXPECT_TRUE(a[1].velocity == glm::vec3(1, 5, 0));
  EXPECT_TRUE(a[1].acceleration == glm::vec3(0, -10, 0));
  EXPECT_EQ(a[1].start, 0.5f);
  ASSERT_TRUE(a[1].ground_height);
  EXPECT_EQ(*a[1].ground_height, -1.0f);
  EXPECT_EQ(a[1].restitution, 0.5f);
  EXPECT_EQ(a[1].max_bounces, 7);
  // The defaults.
  EXPECT_TRUE(a[2].velocity == glm::vec3(0.0f));
  EXPECT_TRUE(a[2].acceleration == glm::vec3(0, -9.81f, 0));
  EXPECT_EQ(a[2].start, 0.0f);
  EXPECT_FALSE(a[2].ground_height);
  EXPECT_EQ(a[2].restitution, 0.6f);
  EXPECT_EQ(a[2].max_bounces, 32);

  EXPECT_EQ(a[3].kind, pack::AnimatorKind::Path);
  EXPECT_EQ(a[3].interpolation, pack::PathInterpolation::Bezier);
  EXPECT_EQ(a[3].orient, pack::Orient::AlongPath);
  ASSERT_EQ(a[3].keys.size(), 3u);
  EXPECT_EQ(a[3].keys[0].easing, pack::Easing::EaseIn);
  EXPECT_TRUE(a[3].keys[0].handle_in == glm::vec3(0.0f));
  EXPECT_TRUE(a[3].keys[0].handle_out == glm::vec3(1, 0, 0));
  EXPECT_EQ(a[3].keys[1].easing, pack::Easing::EaseInOut);
  EXPECT_TRUE(a[3].keys[1].handle_in == glm::vec3(0, 1, 0));
  EXPECT_TRUE(a[3].keys[1].handle_out == glm::vec3(0, 0, 1));
  EXPECT_EQ(a[3].keys[2].easing, pack::Easing::Linear);
}

TEST(SceneMotion, EveryNewKeyIsReadFromYaml) {
  const Folder f;
  const Front r = validate_text(f.dir, "s.yaml", kEverything);
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_TRUE(r.diags.items().empty()) << r.text();
  expect_everything(*r.scene);
  // Places: the clip names (for the bake stage's E0104) and the attachment's target.
  const EntityDesc& hero = r.scene->entities[0];
  EXPECT_EQ(hero.animation->loc.line, 9);
  EXPECT_EQ(hero.animation->loc.column, 23);
  EXPECT_EQ(hero.fade->loc.line, 9);
  EXPECT_EQ(hero.fade->loc.column, 85);
  EXPECT_EQ(r.scene->entities[1].animation->loc.column, 35);  // the shorthand's name
  EXPECT_EQ(r.scene->entities[2].attach->target_loc.line, 11);
  EXPECT_EQ(r.scene->entities[2].attach->target_loc.column, 47);
  EXPECT_EQ(r.scene->camera_loc.line, 2);
  EXPECT_EQ(r.scene->camera_loc.column, 11);
}

TEST(SceneMotion, EveryNewKeyIsReadFromJsonAlike) {
  const Folder f;
  const Front r = validate_text(f.dir, "s.json", kEverythingJson);
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_TRUE(r.diags.items().empty()) << r.text();
  expect_everything(*r.scene);
}

// ---------------------------------------------------------------------------------------------
// Expression errors, at the character inside the string

// "0.5 * abs(cos(2 * t)) + 1" with a stray '$' at byte 10 of the formula.
const std::string kBad = "0.5 * abs($cos(2 * t)) + 1";
constexpr std::size_t kBadAt = 10;

std::string expression_scene(const std::string& value) {
  return "models: {box: {primitive: {type: cube}}}\n"
         "entities:\n"
         "  ball:\n"
         "    model: box\n"
         "    animators:\n"
         "      - expression: {target: translate.y, value: " + value + "}\n";
}
// Column of the first character after "value: " on line 6.
constexpr int kValueColumn = 50;

TEST(SceneMotionExpression, TheParserFindsTheBadCharacterWhereTheTestsExpect) {
  const auto r = parse_expression(kBad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::ExpressionSyntax);
  EXPECT_EQ(r.error().offset, kBadAt);
}

TEST(SceneMotionExpression, PlainScalarColumnIsTheMarkPlusTheOffset) {
  TempDir dir;
  // A plain scalar cannot hold ", " inside flow braces; write it in block style.
  const std::string text = "models: {box: {primitive: {type: cube}}}\n"
                           "entities:\n"
                           "  ball:\n"
                           "    model: box\n"
                           "    animators:\n"
                           "      - expression:\n"
                           "          target: translate.y\n"
                           "          value: " + kBad + "\n";
  expect_error(dir, "s.yaml", text, Code::ExpressionSyntax, 8, 18 + static_cast<int>(kBadAt),
               "entities.ball.animators[0].expression.value: ");
}

TEST(SceneMotionExpression, DoubleQuotedColumnCountsTheQuote) {
  TempDir dir;
  expect_error(dir, "s.yaml", expression_scene("\"" + kBad + "\""), Code::ExpressionSyntax, 6,
               kValueColumn + 1 + static_cast<int>(kBadAt), "expression.value");
}

TEST(SceneMotionExpression, SingleQuotedColumnCountsTheQuote) {
  TempDir dir;
  expect_error(dir, "s.yaml", expression_scene("'" + kBad + "'"), Code::ExpressionSyntax, 6,
               kValueColumn + 1 + static_cast<int>(kBadAt), "expression.value");
}

// An escape before the bad character is longer in the file than in the value: "\t" is two
// characters written, one decoded; a doubled '' in single quotes likewise.
TEST(SceneMotionExpression, EscapesBeforeTheBadCharacterAreCountedAsWritten) {
  TempDir dir;
  expect_error(dir, "s.yaml", expression_scene("\"0.5\\t* abs($cos(2 * t))\""), Code::ExpressionSyntax, 6,
               kValueColumn + 1 + 11, "expression.value");
  expect_error(dir, "s.yaml", expression_scene("\"\\x30.5 * abs($cos(2 * t))\""), Code::ExpressionSyntax, 6,
               kValueColumn + 1 + 13, "expression.value");
}

TEST(SceneMotionExpression, FoldedLinesArePlacedOnTheirOwnLine) {
  TempDir dir;
  const std::string text = "models: {box: {primitive: {type: cube}}}\n"
                           "entities:\n"
                           "  ball:\n"
                           "    model: box\n"
                           "    animators:\n"
                           "      - expression:\n"
                           "          target: translate.y\n"
                           "          value: \"0.5 * abs(cos(2 * t))\n"
                           "                  + $1\"\n";
  expect_error(dir, "s.yaml", text, Code::ExpressionSyntax, 9, 21, "expression.value");
}

TEST(SceneMotionExpression, JsonStringColumnCountsTheQuoteAndEscapes) {
  TempDir dir;
  const std::string json = "{\"models\": {\"box\": {\"primitive\": {\"type\": \"cube\"}}},\n"
                           " \"entities\": {\"ball\": {\"model\": \"box\", \"animators\": [\n"
                           "   {\"expression\": {\"target\": \"translate.y\", \"value\": \"0.5\\u0020* abs($cos(2 * t))\"}}]}}}\n";
  // "value": " starts the string at column 54; \u0020 is six characters for one byte.
  expect_error(dir, "s.json", json, Code::ExpressionSyntax, 3, 54 + 1 + 3 + 6 + 6, "expression.value");
}

TEST(SceneMotionExpression, EndOfTextIsAtTheClosingQuote) {
  TempDir dir;
  // "sin(t" ends early: the error is at its end, the closing quote's column.
  const auto r = parse_expression("sin(t");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().offset, 5u);
  expect_error(dir, "s.yaml", expression_scene("\"sin(t\""), Code::ExpressionSyntax, 6, kValueColumn + 1 + 5,
               "expression.value");
}

TEST(SceneMotionExpression, LimitAndConstantErrorsKeepTheirCodes) {
  TempDir dir;
  expect_error(dir, "s.yaml", expression_scene("\"" + std::string(40, '(') + "t" + std::string(40, ')') + "\""),
               Code::ExpressionLimit, 6, kValueColumn + 1 + 32, "nests more than 32 levels");  // the 33rd '(' 
  const Front f = validate_text(dir, "s.yaml", expression_scene("\"1 + t / (2 - 2)\""));
  const std::vector<Diagnostic> e = f.errors();
  ASSERT_EQ(e.size(), 1u) << f.text();
  EXPECT_EQ(e[0].code, Code::ExpressionConstant);
  EXPECT_EQ(e[0].loc.line, 6);
}

// ---------------------------------------------------------------------------------------------
// Bad motion keys

TEST(SceneMotionErrors, AttachAndAParentThatDisagree) {
  Folder f;
  expect_error(f.dir, "s.yaml",
               kModels + "entities:\n  a: {model: rig}\n  b: {model: box}\n"
                         "  c: {model: box, parent: b, attach: {to: a, tag: tag_head}}\n",
               Code::InvalidValue, 7, 43, "attach sets the parent");
}

TEST(SceneMotionErrors, AttachToAnUnknownEntitySuggestsOne) {
  Folder f;
  expect_error(f.dir, "s.yaml", kModels + "entities:\n  hero: {model: rig}\n  sword: {model: box, attach: {to: heroo, tag: t}}\n",
               Code::UnknownReference, 6, 36, "entity to attach to 'heroo', which is not defined (did you mean 'hero'?)");
}

TEST(SceneMotionErrors, AttachCyclesAreParentCycles) {
  Folder f;
  expect_error(f.dir, "s.yaml",
               kModels + "entities:\n  a: {model: rig, attach: {to: b, joint: j}}\n  b: {model: rig, attach: {to: a, joint: j}}\n",
               Code::ParentCycle, 5, 32, "'a' → 'b' → 'a'");
  expect_error(f.dir, "s.yaml", kModels + "entities:\n  a: {model: rig, attach: {to: a, joint: j}}\n",
               Code::ParentCycle, 5, 32, "its own parent");
}

TEST(SceneMotionErrors, AttachToAnEntityWithoutAModel) {
  Folder f;
  expect_error(f.dir, "s.yaml", kModels + "entities:\n  pivot: {}\n  sword: {model: box, attach: {to: pivot, tag: tag_weapon}}\n",
               Code::InvalidValue, 6, 36, "which has no model");
}

TEST(SceneMotionErrors, AttachNeedsExactlyOneOfTagAndJoint) {
  Folder f;
  const Front r = validate_text(f.dir, "s.yaml", kModels + "entities:\n  a: {model: rig}\n  b: {model: box, attach: {to: a, tag: x, joint: y}}\n");
  EXPECT_FALSE(r.scene);
  ASSERT_FALSE(r.errors().empty());
  EXPECT_EQ(r.errors()[0].code, Code::SceneSchema) << r.text();
  EXPECT_NE(r.text().find("exactly one of 'tag' or 'joint'"), std::string::npos) << r.text();
  const Front none = validate_text(f.dir, "s.yaml", kModels + "entities:\n  a: {model: rig}\n  b: {model: box, attach: {to: a}}\n");
  EXPECT_FALSE(none.scene);
  EXPECT_NE(none.text().find("exactly one of 'tag' or 'joint', found none"), std::string::npos) << none.text();
}

TEST(SceneMotionErrors, AnAnimationNeedsAModel) {
  Folder f;
  expect_error(f.dir, "s.yaml", kModels + "entities:\n  a: {animation: run}\n", Code::SceneSchema, 5, 7,
               "only allowed together with 'model'");
}

TEST(SceneMotionErrors, ClipModeAndFadeValues) {
  Folder f;
  expect_error(f.dir, "s.yaml", kModels + "entities:\n  a: {model: rig, animation: {clip: run, mode: bounce}}\n",
               Code::SceneSchema, 5, 48, "'bounce' is not one of loop, once, pingpong");
  expect_error(f.dir, "s.yaml", kModels + "entities:\n  a: {model: rig, animation: {clip: run, then: {clip: walk, at: 1, fade: -1}}}\n",
               Code::InvalidValue, 5, 74, "must be at least 0");
  expect_error(f.dir, "s.yaml", kModels + "entities:\n  a: {model: rig, animation: {clip: run, then: {clip: walk}}}\n",
               Code::SceneSchema, 5, 42, "missing required key 'at'");
}

TEST(SceneMotionErrors, HandlesNeedBezier) {
  TempDir dir;
  expect_error(dir, "s.yaml",
               "models: {box: {primitive: {type: cube}}}\nentities:\n  b:\n    model: box\n    animators:\n"
               "      - path: {interpolation: catmull_rom, keys: [{time: 0, translate: [0, 0, 0], handle_out: [1, 0, 0]}, {time: 1, translate: [1, 0, 0]}]}\n",
               Code::InvalidValue, 6, 51, "keys[0].handle_out shapes a bezier curve, but the path's interpolation is catmull_rom");
}

TEST(SceneMotionErrors, AlongPathNeedsTwoTranslateKeysAndNoRotation) {
  TempDir dir;
  const std::string head = "models: {box: {primitive: {type: cube}}}\nentities:\n  b:\n    model: box\n    animators:\n";
  expect_error(dir, "s.yaml", head + "      - path: {orient: along_path, keys: [{time: 0, translate: [0, 0, 0]}, {time: 1, scale: 2}]}\n",
               Code::InvalidValue, 6, 24, "at least 2 keys with translate");
  expect_error(dir, "s.yaml",
               head + "      - path: {orient: along_path, keys: [{time: 0, translate: [0, 0, 0]}, {time: 1, translate: [1, 0, 0], rotate: [0, 90, 0]}]}\n",
               Code::InvalidValue, 6, 24, "no key may give rotate (key 2 does)");
}

// A single key is constant whatever the interpolation: catmull_rom and bezier need no more.
TEST(SceneMotionErrors, OneKeyIsEnoughForEveryInterpolation) {
  TempDir dir;
  for (const char* i : {"linear", "step", "catmull_rom", "bezier"}) {
    const Front f = validate_text(dir, "s.yaml",
                                  std::string("models: {box: {primitive: {type: cube}}}\nentities:\n  b: {model: box, animators: "
                                              "[{path: {interpolation: ") + i + ", keys: [{time: 0, translate: [1, 2, 3]}]}}]}\n");
    EXPECT_TRUE(f.scene) << i << "\n" << f.text();
  }
}

TEST(SceneMotionErrors, BallisticValues) {
  TempDir dir;
  const std::string head = "models: {box: {primitive: {type: cube}}}\nentities:\n  b:\n    model: box\n    animators:\n";
  expect_error(dir, "s.yaml", head + "      - ballistic: {ground: 0, acceleration: [0, 1, 0]}\n", Code::InvalidValue, 6, 9,
               "needs a downward acceleration (acceleration[1] < 0), found 1");
  expect_error(dir, "s.yaml", head + "      - ballistic: {restitution: 1.5}\n", Code::InvalidValue, 6, 34,
               "must be between 0 and 1, found 1.5");
  expect_error(dir, "s.yaml", head + "      - ballistic: {max_bounces: 1001}\n", Code::InvalidValue, 6, 34,
               "must be between 0 and 1000, found 1001");
  expect_error(dir, "s.yaml", head + "      - ballistic: {velocity: [0, .nan, 0]}\n", Code::NonFinite, 6, 35,
               "not a finite number");
}

TEST(SceneMotionErrors, AnExpressionOnARotationNeedsEulerAngles) {
  TempDir dir;
  expect_error(dir, "s.yaml",
               "models: {box: {primitive: {type: cube}}}\nentities:\n  b:\n    model: box\n    rotate: {quaternion: [0, 0, 0, 1]}\n"
               "    animators:\n      - expression: {target: rotate.x, value: t}\n",
               Code::InvalidValue, 7, 9, "an expression driving rotate.x needs the entity's rotate as Euler angles");
}

TEST(SceneMotionErrors, SceneCameraMustNameACamera) {
  Folder f;
  const std::string cams = "cameras:\n  front: {}\n  side: {}\n";
  expect_error(f.dir, "s.yaml", "scene: {camera: sid}\n" + cams, Code::UnknownReference, 1, 17,
               "scene.camera uses camera 'sid', which is not defined (did you mean 'side'?)");
  expect_error(f.dir, "s.yaml", "scene: {camera: sied}\n" + cams, Code::UnknownReference, 1, 17,
               "camera 'sied', which is not defined; the cameras are 'front', 'side'");
  expect_error(f.dir, "s.yaml", "scene: {camera: rg/closeup}\n" + kModels + cams, Code::UnknownReference, 1, 17,
               "scene.camera 'rg/closeup' uses model 'rg', which is not defined (did you mean 'rig'?)");
  expect_error(f.dir, "s.yaml", "scene: {camera: side}\ncameras:\n  front: {default: true}\n  side: {}\n",
               Code::InvalidValue, 3, 3, "camera 'front' is marked default, but scene.camera chooses 'side'");
  // A model's camera is only known after import: the front end lets it through.
  const Front r = validate_text(f.dir, "s.yaml", "scene: {camera: rig/closeup}\n" + kModels + cams);
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_FALSE(r.scene->cameras[0].is_default || r.scene->cameras[1].is_default);
  const Front side = validate_text(f.dir, "s.yaml", "scene: {camera: side}\n" + cams);
  ASSERT_TRUE(side.scene) << side.text();
  EXPECT_FALSE(side.scene->cameras[0].is_default);
  EXPECT_TRUE(side.scene->cameras[1].is_default);
}

TEST(SceneMotionErrors, ModelFrameRateIsPositive) {
  Folder f;
  expect_error(f.dir, "s.yaml", "models:\n  rig: {file: rig.gltf, import: {frame_rate: 0}}\n", Code::InvalidValue, 2, 46,
               "must be greater than 0");
}

// ---------------------------------------------------------------------------------------------
// Baked: clips, tags and joints resolved against the imported model

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = std::uint32_t(bytes[i]) << 16 | (i + 1 < bytes.size() ? std::uint32_t(bytes[i + 1]) << 8 : 0) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += kDigits[n >> 18 & 63];
    out += kDigits[n >> 12 & 63];
    out += i + 1 < bytes.size() ? kDigits[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kDigits[n & 63] : '=';
  }
  return out;
}

// A glTF rig: a triangle on node "hips" with a child "hand", a camera "closeup" on node "eye",
// and (unless `clips` is false) the clips walk (1.5 s), talk (2 s) and stand_up (1.5 s), in
// that order: walk and talk are one edit from "balk", a tie.
std::string rig_gltf(bool clips = true) {
  std::vector<float> f = {0, 0, 0, 1, 0, 0, 0, 1, 0,  // positions
                          0, 1.5f,                     // walk and stand_up times
                          0, 0, 0, 0, 1, 0,            // translations
                          0, 0, 0, 1, 0, 0.7071068f, 0, 0.7071068f,  // rotations
                          0, 2};                       // talk times
  std::vector<std::uint8_t> bytes(f.size() * 4);
  std::memcpy(bytes.data(), f.data(), bytes.size());
  std::string g = R"({"asset": {"version": "2.0"},
 "buffers": [{"byteLength": )" + std::to_string(bytes.size()) + R"(, "uri": "data:application/octet-stream;base64,)" +
                  base64(bytes) + R"("}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 8},
                 {"buffer": 0, "byteOffset": 44, "byteLength": 24}, {"buffer": 0, "byteOffset": 68, "byteLength": 32},
                 {"buffer": 0, "byteOffset": 100, "byteLength": 8}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
               {"bufferView": 1, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1.5]},
               {"bufferView": 2, "componentType": 5126, "count": 2, "type": "VEC3"},
               {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC4"},
               {"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [2]}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
 "cameras": [{"name": "closeup", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100}}],
 "nodes": [{"name": "hips", "mesh": 0, "children": [1]}, {"name": "hand", "translation": [0, 1, 0]},
           {"name": "eye", "camera": 0, "translation": [0, 1, 5]}],
 "scenes": [{"nodes": [0, 2]}], "scene": 0)";
  if (clips) {
    g += R"(,
 "animations": [
  {"name": "walk", "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}], "samplers": [{"input": 1, "output": 2}]},
  {"name": "talk", "channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}], "samplers": [{"input": 4, "output": 3}]},
  {"name": "stand_up", "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}], "samplers": [{"input": 1, "output": 2}]}])";
  }
  return g + "}\n";
}

const std::string kRigScene = "models:\n  rig: {file: rig.gltf}\n  box: {primitive: {type: cube}}\n";

authoring::Compiled compile_with_rig(const TempDir& dir, const std::string& scene, bool clips = true) {
  dir.write("rig.gltf", rig_gltf(clips));
  return authoring::compile_scene(dir, scene);
}

// The bake stage's records before they are written: what bake_scene_records made of the scene,
// independent of the writer and the verifier.
struct Baked {
  Diagnostics diags;
  std::optional<pack::PackContents> contents;
  std::string messages() const {
    std::string s;
    for (const Diagnostic& d : diags.items()) s += format(d) + "\n";
    return s;
  }
};

Baked bake_with_rig(const TempDir& dir, const std::string& scene_text) {
  dir.write("rig.gltf", rig_gltf());
  Baked b;
  const std::optional<SceneDesc> scene = load_and_validate(dir.write("s.yaml", scene_text), SceneLimits{}, b.diags);
  if (!scene) return b;
  const PathPolicy policy = policy_for_scene(scene->file);
  std::vector<ImportedModel> models;
  for (const ModelDesc& m : scene->models) {
    ImportContext ctx{policy, ImageLimits{}, 64, m.file_loc, b.diags};
    auto imported = import_model(m, *scene, ctx);
    models.push_back(imported ? std::move(*imported) : ImportedModel{});
  }
  if (!b.diags.has_errors()) b.contents = bake(*scene, models, policy, ImageLimits{}, b.diags);
  return b;
}

std::string clip_name(const pack::PackView& v, std::uint32_t clip) {
  return clip < v.clips.size() ? std::string(v.str(v.clips[clip].name)) : "(none)";
}

// The only error of a compile, with its code, place and words.
void expect_compile_error(const authoring::Compiled& c, Code code, int line, int column, const std::string& words) {
  EXPECT_FALSE(c.bytes);
  std::vector<Diagnostic> e;
  for (const Diagnostic& d : c.diags.items())
    if (d.severity == Severity::Error) e.push_back(d);
  ASSERT_EQ(e.size(), 1u) << c.messages();
  EXPECT_EQ(info(e[0].code).id, info(code).id) << c.messages();
  EXPECT_EQ(e[0].loc.line, line) << c.messages();
  EXPECT_EQ(e[0].loc.column, column) << c.messages();
  EXPECT_NE(e[0].message.find(words), std::string::npos) << c.messages();
}

TEST(SceneMotionBake, ClipPlaybackAndCrossFadeAreBaked) {
  TempDir dir;
  const auto c = compile_with_rig(dir, kRigScene + R"(entities:
  hero: {model: rig, animation: {clip: talk, speed: 2, mode: once, start: 0.5, then: {clip: stand_up, at: 3, fade: 0.5, speed: -1, mode: pingpong}}}
  still: {model: rig}
  walker: {model: rig, animation: walk}
)");
  ASSERT_TRUE(c.bytes) << c.messages();
  const pack::PackView v = c.view();
  const auto* hero = authoring::named(v, v.entities, "hero");
  const auto* still = authoring::named(v, v.entities, "still");
  const auto* walker = authoring::named(v, v.entities, "walker");
  ASSERT_TRUE(hero && still && walker);
  const pack::ModelRecord& rig = v.models.at(hero->model);
  ASSERT_EQ(rig.clip_count, 3u);
  EXPECT_EQ(clip_name(v, hero->clip), "talk");
  EXPECT_GE(hero->clip, rig.first_clip);
  EXPECT_LT(hero->clip, rig.first_clip + rig.clip_count);
  EXPECT_EQ(hero->clip_speed, 2.0f);
  EXPECT_EQ(hero->clip_mode, static_cast<std::uint32_t>(pack::PathMode::Once));
  EXPECT_EQ(hero->clip_start, 0.5f);
  EXPECT_EQ(clip_name(v, hero->fade_clip), "stand_up");
  EXPECT_EQ(hero->fade_start, 3.0f);
  EXPECT_EQ(hero->fade_duration, 0.5f);
  EXPECT_EQ(hero->fade_speed, -1.0f);
  EXPECT_EQ(hero->fade_mode, static_cast<std::uint32_t>(pack::PathMode::PingPong));
  // No animation: the bind pose, and no fade.
  EXPECT_EQ(still->clip, pack::kNone);
  EXPECT_EQ(still->fade_clip, pack::kNone);
  EXPECT_EQ(clip_name(v, walker->clip), "walk");
  EXPECT_EQ(walker->clip_speed, 1.0f);
  EXPECT_EQ(walker->clip_mode, static_cast<std::uint32_t>(pack::PathMode::Loop));
  EXPECT_EQ(walker->fade_clip, pack::kNone);
  EXPECT_EQ(v.scene.duration, 10.0f);  // a scene keeps its own duration
}

TEST(SceneMotionBake, AttachingToAJointSetsTheParentAndTheNode) {
  TempDir dir;
  const auto c = compile_with_rig(dir, kRigScene + R"(entities:
  sword: {model: box, attach: {to: hero, joint: hand}}
  hero: {model: rig, animation: walk}
  plain: {model: box, parent: hero}
)");
  ASSERT_TRUE(c.bytes) << c.messages();
  const pack::PackView v = c.view();
  const auto* sword = authoring::named(v, v.entities, "sword");
  const auto* hero = authoring::named(v, v.entities, "hero");
  const auto* plain = authoring::named(v, v.entities, "plain");
  ASSERT_TRUE(sword && hero && plain);
  EXPECT_EQ(sword->parent, static_cast<std::uint32_t>(hero - v.entities.data()));  // parents first in the pack
  EXPECT_EQ(sword->attach_kind, static_cast<std::uint32_t>(pack::AttachKind::Node));
  ASSERT_LT(sword->attach_index, v.nodes.size());
  EXPECT_EQ(v.str(v.nodes[sword->attach_index].name), "hand");
  const pack::ModelRecord& rig = v.models.at(hero->model);
  EXPECT_GE(sword->attach_index, rig.first_node);
  EXPECT_LT(sword->attach_index, rig.first_node + rig.node_count);
  EXPECT_EQ(plain->attach_kind, static_cast<std::uint32_t>(pack::AttachKind::None));
  EXPECT_EQ(plain->attach_index, pack::kNone);
}

// closest_match: within a third of the name's length (at least 1), the first candidate on a tie.
TEST(SceneMotionBake, UnknownClipsSuggestTheFirstOnATie) {
  TempDir dir;
  expect_compile_error(compile_with_rig(dir, kRigScene + "entities:\n  hero: {model: rig, animation: balk}\n"),
                       Code::UnknownReference, 5, 33,
                       "entity 'hero' plays clip 'balk', which model 'rig' does not have (did you mean 'walk'?)");
}

TEST(SceneMotionBake, UnknownClipsSuggestExactlyAtTheDistanceLimit) {
  TempDir dir;
  // "stnd_p": 6 characters, so 2 edits are allowed, and stand_up is 2 away.
  expect_compile_error(compile_with_rig(dir, kRigScene + "entities:\n  hero: {model: rig, animation: {clip: stnd_p}}\n"),
                       Code::UnknownReference, 5, 40, "(did you mean 'stand_up'?)");
  // "stn_p": 5 characters, 1 edit allowed, stand_up is 3 away: the clips are listed instead.
  expect_compile_error(compile_with_rig(dir, kRigScene + "entities:\n  hero: {model: rig, animation: {clip: stn_p}}\n"),
                       Code::UnknownReference, 5, 40, "; model 'rig' has the clips 'walk', 'talk', 'stand_up'");
  // The clip faded to is resolved the same way.
  expect_compile_error(
      compile_with_rig(dir, kRigScene + "entities:\n  hero: {model: rig, animation: {clip: walk, then: {clip: tlak, at: 1}}}\n"),
      Code::UnknownReference, 5, 59, "clip 'tlak', which model 'rig' does not have");
}

TEST(SceneMotionBake, AnAnimationOnAModelWithoutClipsNamesTheModel) {
  TempDir dir;
  expect_compile_error(compile_with_rig(dir, kRigScene + "entities:\n  b: {model: box, animation: spin}\n"),
                       Code::UnknownReference, 5, 30, "entity 'b' plays clip 'spin', but model 'box' has no animation clips");
  expect_compile_error(compile_with_rig(dir, kRigScene + "entities:\n  b: {model: rig, animation: walk}\n", false),
                       Code::UnknownReference, 5, 30, "but model 'rig' has no animation clips");
}

TEST(SceneMotionBake, UnknownJointsAndTagsAreE0104) {
  TempDir dir;
  expect_compile_error(
      compile_with_rig(dir, kRigScene + "entities:\n  hero: {model: rig}\n  s: {model: box, attach: {to: hero, joint: hnd}}\n"),
      Code::UnknownReference, 6, 45, "joint 'hnd' of entity 'hero', which its model 'rig' does not have (did you mean 'hand'?)");
  expect_compile_error(
      compile_with_rig(dir, kRigScene + "entities:\n  hero: {model: rig}\n  s: {model: box, attach: {to: hero, tag: tag_weapon}}\n"),
      Code::UnknownReference, 6, 43, "but its model 'rig' has no tags");
}

TEST(SceneMotionBake, ExpressionCodeIsStoredInThePack) {
  TempDir dir;
  const std::string formula = "0.5 * abs(cos(2 * t)) + 1";
  const Baked c = bake_with_rig(dir, kRigScene + "entities:\n  b:\n    model: box\n    animators:\n"
                                                "      - spin: {}\n"
                                                "      - expression: {target: scale.x, value: \"" + formula + "\"}\n"
                                                "      - expression: {target: translate.z, value: \"t\"}\n");
  ASSERT_TRUE(c.contents) << c.messages();
  const pack::PackContents& v = *c.contents;
  ASSERT_EQ(v.animators.size(), 3u);
  const pack::AnimatorRecord& a = v.animators[1];
  EXPECT_EQ(a.kind, static_cast<std::uint32_t>(pack::AnimatorKind::Expression));
  EXPECT_EQ(a.channel, static_cast<std::uint32_t>(pack::Channel::Scale));
  EXPECT_EQ(a.component, 0u);
  const auto expected = parse_expression(formula);
  ASSERT_TRUE(expected.ok());
  ASSERT_EQ(a.expression_size, expected->code.size());
  ASSERT_LE(a.expression_offset + a.expression_size, v.expression_data.size());
  const std::vector<std::uint8_t> stored(v.expression_data.begin() + a.expression_offset,
                                         v.expression_data.begin() + a.expression_offset + a.expression_size);
  EXPECT_EQ(stored, expected->code);
  EXPECT_NEAR(pack::evaluate_expression(stored, 0.3), 0.5 * std::abs(std::cos(0.6)) + 1, 1e-6);
  // The second formula follows the first in the blob.
  const pack::AnimatorRecord& b = v.animators[2];
  EXPECT_EQ(b.expression_offset, a.expression_offset + a.expression_size);
  EXPECT_EQ(b.component, 2u);
  EXPECT_EQ(v.animators[0].expression_size, 0u);  // a spin has none
}

TEST(SceneMotionBake, BallisticAndPathFieldsAreBaked) {
  TempDir dir;
  const Baked c = bake_with_rig(dir, kRigScene + R"(entities:
  ball:
    model: box
    animators:
      - ballistic: {velocity: [1, 5, 0], acceleration: [0, -10, 0], start: 0.5, ground: -1, restitution: 0.5, max_bounces: 7}
      - ballistic: {}
      - path:
          interpolation: bezier
          orient: along_path
          mode: once
          keys:
            - {time: 0, translate: [0, 0, 0], scale: 1, easing: ease_in, handle_out: [1, 0, 0]}
            - {time: 1, translate: [2, 0, 0], easing: ease_out, handle_in: [0, 1, 0], handle_out: [0, 0, 1]}
            - {time: 2, translate: [4, 0, 0], scale: 2}
      - path: {interpolation: step, keys: [{time: 0, translate: [0, 0, 0]}, {time: 1, translate: [1, 0, 0]}]}
)");
  ASSERT_TRUE(c.contents) << c.messages();
  const pack::PackContents& v = *c.contents;
  ASSERT_EQ(v.animators.size(), 4u);
  const pack::AnimatorRecord& b = v.animators[0];
  EXPECT_EQ(b.kind, static_cast<std::uint32_t>(pack::AnimatorKind::Ballistic));
  EXPECT_EQ(b.velocity, (std::array<float, 3>{1, 5, 0}));
  EXPECT_EQ(b.acceleration, (std::array<float, 3>{0, -10, 0}));
  EXPECT_EQ(b.start, 0.5f);
  EXPECT_EQ(b.ground, 1u);
  EXPECT_EQ(b.ground_height, -1.0f);
  EXPECT_EQ(b.restitution, 0.5f);
  EXPECT_EQ(b.max_bounces, 7u);
  const pack::AnimatorRecord& d = v.animators[1];
  EXPECT_EQ(d.ground, 0u);
  EXPECT_EQ(d.acceleration, (std::array<float, 3>{0, -9.81f, 0}));
  EXPECT_EQ(d.restitution, 0.6f);
  EXPECT_EQ(d.max_bounces, 32u);

  const pack::AnimatorRecord& p = v.animators[2];
  EXPECT_EQ(p.kind, static_cast<std::uint32_t>(pack::AnimatorKind::Path));
  EXPECT_EQ(p.interpolation, static_cast<std::uint32_t>(pack::PathInterpolation::Bezier));
  EXPECT_EQ(p.orient, static_cast<std::uint32_t>(pack::Orient::AlongPath));
  EXPECT_EQ(p.path_mode, static_cast<std::uint32_t>(pack::PathMode::Once));
  ASSERT_EQ(p.track_count[0], 3u);
  const pack::KeyframeRecord* t = &v.keyframes.at(p.track_first[0]);
  EXPECT_EQ(t[0].easing, static_cast<std::uint32_t>(pack::Easing::EaseIn));
  EXPECT_EQ(t[0].handle_in, (std::array<float, 3>{0, 0, 0}));
  EXPECT_EQ(t[0].handle_out, (std::array<float, 3>{1, 0, 0}));
  EXPECT_EQ(t[1].easing, static_cast<std::uint32_t>(pack::Easing::EaseOut));
  EXPECT_EQ(t[1].handle_in, (std::array<float, 3>{0, 1, 0}));
  EXPECT_EQ(t[1].handle_out, (std::array<float, 3>{0, 0, 1}));
  EXPECT_EQ(t[2].easing, static_cast<std::uint32_t>(pack::Easing::Linear));
  // The scale track has its own keys, with their easing.
  ASSERT_EQ(p.track_count[2], 2u);
  EXPECT_EQ(v.keyframes.at(p.track_first[2]).easing, static_cast<std::uint32_t>(pack::Easing::EaseIn));
  EXPECT_EQ(v.keyframes.at(p.track_first[2] + 1).time, 2.0f);
  EXPECT_EQ(v.animators[3].interpolation, static_cast<std::uint32_t>(pack::PathInterpolation::Step));
  EXPECT_EQ(v.animators[3].orient, static_cast<std::uint32_t>(pack::Orient::None));
}

TEST(SceneMotionBake, AModelsCamerasFollowTheScenesAndSceneCameraPicksOne) {
  TempDir dir;
  const auto c = compile_with_rig(dir, "scene: {camera: rig/closeup}\n" + kRigScene +
                                           "cameras:\n  front: {position: [0, 1, 9]}\nentities:\n  hero: {model: rig}\n");
  ASSERT_TRUE(c.bytes) << c.messages();
  const pack::PackView v = c.view();
  ASSERT_EQ(v.cameras.size(), 2u);
  EXPECT_EQ(v.str(v.cameras[0].name), "front");
  EXPECT_EQ(v.str(v.cameras[1].name), "rig/closeup");
  EXPECT_EQ(v.scene.default_camera, 1u);
  EXPECT_EQ(v.cameras[1].position, (std::array<float, 3>{0, 1, 5}));
  EXPECT_NEAR(v.cameras[1].yfov_degrees, 0.8 * 180 / 3.14159265358979, 1e-3);
  // Without scene.camera the scene's own camera stays the default.
  TempDir other;
  const auto d = compile_with_rig(other, kRigScene + "cameras:\n  front: {}\nentities:\n  hero: {model: rig}\n");
  ASSERT_TRUE(d.bytes) << d.messages();
  EXPECT_EQ(d.view().scene.default_camera, 0u);
  EXPECT_EQ(d.view().cameras.size(), 2u);
}

TEST(SceneMotionBake, AnUnknownModelCameraIsE0104) {
  TempDir dir;
  expect_compile_error(compile_with_rig(dir, "scene: {camera: rig/closup}\n" + kRigScene + "entities:\n  hero: {model: rig}\n"),
                       Code::UnknownReference, 1, 17, "(did you mean 'rig/closeup'?)");
}

TEST(SceneMotionBake, AModelCompiledAlonePlaysItsFirstClipForOneCycle) {
  TempDir dir;
  authoring::Compiled c;
  CompileOptions options;
  options.input = dir.write("walker.gltf", rig_gltf());
  options.output = dir / "walker.pack";
  c.bytes = compile(options, c.diags);
  ASSERT_TRUE(c.bytes) << c.messages();
  const pack::PackView v = c.view();
  ASSERT_EQ(v.entities.size(), 1u);
  EXPECT_EQ(clip_name(v, v.entities[0].clip), "walk");
  EXPECT_EQ(v.entities[0].clip, v.models.at(0).first_clip);
  EXPECT_EQ(v.entities[0].clip_mode, static_cast<std::uint32_t>(pack::PathMode::Loop));
  EXPECT_EQ(v.entities[0].clip_speed, 1.0f);
  EXPECT_EQ(v.scene.duration, 1.5f);
  // A model without clips keeps the bind pose and the usual ten seconds.
  options.input = dir.write("still.gltf", rig_gltf(false));
  authoring::Compiled s;
  s.bytes = compile(options, s.diags);
  ASSERT_TRUE(s.bytes) << s.messages();
  EXPECT_EQ(s.view().entities.at(0).clip, pack::kNone);
  EXPECT_EQ(s.view().scene.duration, 10.0f);
}

// A two-frame MD3 with one triangle and the tag "tag_weapon", every frame named alike (so one
// clip, "all"): the layout of md3_import_test.cpp's crafted file.
std::string tiny_md3() {
  testing::Writer w;
  const std::uint32_t nf = 2;
  const std::uint32_t ofs_frames = 108, ofs_tags = ofs_frames + 56 * nf, ofs_surfaces = ofs_tags + 112 * nf;
  const std::uint32_t surface_size = 108 + 12 + 68 + 3 * 8 + 3 * 8 * nf;
  w.text("IDP3", 4);
  w.u32(15);
  w.text("test.md3", 64);
  for (std::uint32_t v : {0u, nf, 1u, 1u, 0u, ofs_frames, ofs_tags, ofs_surfaces, ofs_surfaces + surface_size}) w.u32(v);
  for (std::uint32_t f = 0; f < nf; ++f) {
    for (float v : {0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f, 2.0f}) w.f32(v);
    w.text("(from ASE)", 16);
  }
  for (std::uint32_t f = 0; f < nf; ++f) {
    w.text("tag_weapon", 64);
    for (float v : {1.0f, 2.0f, 3.0f + float(f)}) w.f32(v);
    for (float v : {0.0f, 1.0f, 0.0f, -1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f}) w.f32(v);
  }
  w.text("IDP3", 4);
  w.text("body", 64);
  for (std::uint32_t v : {0u, nf, 1u, 3u, 1u, 108u, 120u, 188u, 212u, surface_size}) w.u32(v);
  for (std::uint32_t i : {0u, 2u, 1u}) w.u32(i);
  w.text("body.tga", 64);
  w.u32(0);
  for (float v : {0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 1.0f}) w.f32(v);
  for (std::uint32_t f = 0; f < nf; ++f) {
    const std::int32_t up = 64 * std::int32_t(f);
    const std::int32_t xyz[3][3] = {{0, 0, up}, {64, 0, up}, {64, 0, 64 + up}};
    for (const auto& q : xyz) {
      for (std::int32_t c : q) w.u16(std::uint32_t(c) & 0xFFFF);
      w.u16(192u << 8 | 64u);
    }
  }
  return w.str();
}

TEST(SceneMotionBake, AttachingToAnMd3TagAndItsFrameRate) {
  TempDir dir;
  dir.write("lower.md3", tiny_md3());
  const auto c = authoring::compile_scene(dir, R"(models:
  legs: {file: lower.md3, import: {frame_rate: 4}}
  box: {primitive: {type: cube}}
entities:
  legs: {model: legs, animation: all}
  gun: {model: box, attach: {to: legs, tag: tag_weapon}, translate: [0, 0.1, 0]}
)");
  ASSERT_TRUE(c.bytes) << c.messages();
  const pack::PackView v = c.view();
  const auto* legs = authoring::named(v, v.entities, "legs");
  const auto* gun = authoring::named(v, v.entities, "gun");
  ASSERT_TRUE(legs && gun);
  EXPECT_EQ(gun->parent, static_cast<std::uint32_t>(legs - v.entities.data()));
  EXPECT_EQ(gun->attach_kind, static_cast<std::uint32_t>(pack::AttachKind::Tag));
  ASSERT_LT(gun->attach_index, v.tags.size());
  EXPECT_EQ(v.str(v.tags[gun->attach_index].name), "tag_weapon");
  const pack::ModelRecord& m = v.models.at(legs->model);
  EXPECT_GE(gun->attach_index, m.first_tag);
  EXPECT_LT(gun->attach_index, m.first_tag + m.tag_count);
  // The model's frame_rate reaches the importer: the clip is built at 4 frames per second.
  EXPECT_EQ(clip_name(v, legs->clip), "all");
  ASSERT_LT(legs->clip, v.clips.size());
  EXPECT_EQ(v.clips[legs->clip].frame_rate, 4.0f);
  // An unknown tag suggests the model's own.
  TempDir other;
  other.write("lower.md3", tiny_md3());
  expect_compile_error(authoring::compile_scene(other, "models:\n  legs: {file: lower.md3}\n  box: {primitive: {type: cube}}\n"
                                                       "entities:\n  legs: {model: legs}\n"
                                                       "  gun: {model: box, attach: {to: legs, tag: tag_weapn}}\n"),
                       Code::UnknownReference, 6, 45, "tag 'tag_weapn' of entity 'legs', which its model 'legs' does not have (did you mean 'tag_weapon'?)");
}

// ---------------------------------------------------------------------------------------------
// place_in_scalar, alone

TEST(ScalarPlace, WithoutTheTextAQuotedScalarStartsOneColumnLate) {
  const ScalarPlace p = place_in_scalar("", {-1, 4, 10}, false, "abc", 2);
  EXPECT_EQ(p.line, 4);
  EXPECT_EQ(p.column, 13);
  const ScalarPlace q = place_in_scalar("", {-1, 4, 10}, true, "abc", 2);
  EXPECT_EQ(q.column, 12);
}

TEST(ScalarPlace, InsideAnEscapeIsTheBackslashAndTheEndIsTheClosingQuote) {
  const std::string text = "k: \"a\\u00e9b\"\n";  // value "a", U+00E9 (2 bytes), "b"
  const ScalarStart at{3, 0, 3};
  EXPECT_EQ(place_in_scalar(text, at, false, "a\xC3\xA9" "b", 1).column, 5);  // the backslash
  EXPECT_EQ(place_in_scalar(text, at, false, "a\xC3\xA9" "b", 2).column, 5);  // inside the escape
  EXPECT_EQ(place_in_scalar(text, at, false, "a\xC3\xA9" "b", 3).column, 11);  // "b"
  EXPECT_EQ(place_in_scalar(text, at, false, "a\xC3\xA9" "b", 4).column, 12);  // the closing quote
  // Past the end of the value is the end.
  EXPECT_EQ(place_in_scalar(text, at, false, "a\xC3\xA9" "b", 99).column, 12);
}

TEST(ScalarPlace, BlockScalarsSkipTheirHeader) {
  const std::string text = "k: |-  # a comment\n    sin(t)\n    + $\n";
  const ScalarPlace p = place_in_scalar(text, {3, 0, 3}, false, "sin(t)\n+ $", 9);
  EXPECT_EQ(p.line, 2);
  EXPECT_EQ(p.column, 6);
}

}  // namespace
}  // namespace diorama
