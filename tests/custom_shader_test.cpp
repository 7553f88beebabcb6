// Custom shaders through diorama-compile, as an author meets them: every kind of bad shader is
// refused at compile time at the shader file's own line and column (never the generated
// program's), bad uniform declarations at the scene's line, and a good shader's checked source
// and uniforms reach the pack.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <string>
#include <variant>

#include "compiler/glsl/custom_shader.h"
#include "pack/pack_reader.h"
#include "test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::q;
using testing::TempDir;

constexpr std::string_view kGoodShader =
    "// Two colours either side of u = split.\n"
    "vec3 shade(Surface s) {\n"
    "  vec3 c = s.texcoord.x < u_split ? s.base_color : u_tint;\n"
    "  return c * max(dot(s.normal, vec3(0.0, 1.0, 0.0)), 0.0);\n"
    "}\n";

constexpr std::string_view kGoodUniforms =
    "        split: {type: float, value: 0.5}\n"
    "        tint: {type: color, value: [1, 0.2, 0.1]}\n";

// A scene drawing a plane with material `m`, shading: custom with `shader` (its uniforms block
// as YAML at 8 spaces' indent, may be empty). The material's `shader:` is on line 9.
std::string scene(std::string_view uniforms, std::string_view file = "shaders/s.glsl",
                  std::string_view extra_material = "") {
  std::string s =
      "scene: {name: t, duration: 1, frame_rate: 1}\n"                                   // 1
      "cameras: {top: {position: [0, 2, 0.5], look_at: [0, 0, 0]}}\n"                     // 2
      "lights: {sun: {type: directional, direction: [0, -1, 0]}}\n"                        // 3
      "models: {floor: {primitive: {type: plane, size: 2}}}\n"                             // 4
      "entities: {e: {model: floor, material: m}}\n"                                       // 5
      "materials:\n"                                                                       // 6
      "  m:\n"                                                                             // 7
      "    shading: custom\n";                                                             // 8
  s += "    shader:\n";                                                                    // 9
  s += "      file: " + std::string(file) + "\n";                                          // 10
  if (!uniforms.empty()) s += "      uniforms:\n" + std::string(uniforms);                 // 11...
  s += extra_material;
  return s;
}

struct Compiled {
  CliRun run;
  fs::path pack;
};

Compiled compile(const TempDir& tmp, const std::string& scene_text, std::string_view shader) {
  tmp.write("shaders/s.glsl", std::string(shader));
  const fs::path src = tmp.write("scene.yaml", scene_text);
  const fs::path pack = tmp / "scene.pack";
  return {testing::run_program(DIORAMA_COMPILE_EXE, q(src) + " -o " + q(pack), tmp), pack};
}

// The diagnostic lines of `err` with `code`.
std::vector<std::string> lines_with(const std::string& err, std::string_view code) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < err.size()) {
    const std::size_t end = std::min(err.find('\n', start), err.size());
    const std::string line = err.substr(start, end - start);
    if (line.find("[" + std::string(code) + "]") != std::string::npos) out.push_back(line);
    start = end + 1;
  }
  return out;
}

// The run failed with exactly one `code` error at `where` ("s.glsl:3:11"), whose message holds
// `words`, and wrote no pack.
void expect_refused_at(const Compiled& c, std::string_view code, std::string_view where, std::string_view words) {
  EXPECT_EQ(c.run.exit_code, 1) << c.run.err;
  EXPECT_FALSE(fs::exists(c.pack)) << "a refused shader must leave no pack";
  const std::vector<std::string> found = lines_with(c.run.err, code);
  ASSERT_EQ(found.size(), 1u) << c.run.err;
  const std::string& line = found.front();
  const std::string at = std::string(where) + ": error[" + std::string(code) + "]: ";
  EXPECT_NE(line.find(at), std::string::npos) << "expected at " << at << "\n" << c.run.err;
  EXPECT_NE(line.find(words), std::string::npos) << line;
  // Never the generated program's place.
  EXPECT_EQ(c.run.err.find("generated"), std::string::npos) << c.run.err;
}

TEST(CustomShader, GoodShaderCompilesAndThePackHoldsItsSourceAndUniforms) {
  TempDir tmp;
  const Compiled c = compile(tmp, scene(kGoodUniforms), kGoodShader);
  ASSERT_EQ(c.run.exit_code, 0) << c.run.err;
  const std::vector<std::uint8_t> bytes = testing::read_bytes(c.pack);
  const pack::ReadResult read = pack::read_pack(bytes);
  const auto* view = std::get_if<pack::PackView>(&read);
  ASSERT_NE(view, nullptr);
  ASSERT_EQ(view->shaders.size(), 1u);
  EXPECT_EQ(view->str(view->shaders[0].source), kGoodShader);
  EXPECT_EQ(view->str(view->shaders[0].name), "shaders/s.glsl");
  const auto material = std::find_if(view->materials.begin(), view->materials.end(),
                                     [&](const pack::MaterialRecord& m) { return view->str(m.name) == "m"; });
  ASSERT_NE(material, view->materials.end());
  EXPECT_EQ(material->shading, static_cast<std::uint32_t>(pack::Shading::Custom));
  EXPECT_EQ(material->shader, 0u);
  bool split = false, tint = false;
  for (std::uint32_t i = 0; i < material->param_count; ++i) {
    const pack::ParamRecord& p = view->params[material->first_param + i];
    if (view->str(p.name) == "split") {
      split = true;
      EXPECT_EQ(p.type, static_cast<std::uint32_t>(pack::ParamType::Float));
      EXPECT_EQ(p.value[0], 0.5f);
    }
    if (view->str(p.name) == "tint") {
      tint = true;
      EXPECT_EQ(p.type, static_cast<std::uint32_t>(pack::ParamType::Color));
      EXPECT_EQ(p.value[1], 0.2f);
    }
  }
  EXPECT_TRUE(split && tint);
}

TEST(CustomShader, SyntaxErrorAtTheShadersLineAndColumn) {
  TempDir tmp;
  const Compiled c = compile(tmp, scene(kGoodUniforms),
                             "vec3 shade(Surface s) {\n"
                             "  vec3 c = s.base_color * u_split);\n"
                             "  return c;\n"
                             "}\n");
  expect_refused_at(c, "E0450", "shaders/s.glsl:2:34", "syntax error");
  EXPECT_NE(c.run.err.find("scene.yaml:10:13: note: in the shader of material 'm'"), std::string::npos) << c.run.err;
}

TEST(CustomShader, TypeErrorAtTheShadersLineAndColumn) {
  TempDir tmp;
  const Compiled c = compile(tmp, scene(kGoodUniforms),
                             "vec3 shade(Surface s) {\n"
                             "  float f = u_tint;\n"
                             "  return vec3(f);\n"
                             "}\n");
  expect_refused_at(c, "E0450", "shaders/s.glsl:2:11", "cannot convert");
}

TEST(CustomShader, UndeclaredUniformAtItsUse) {
  TempDir tmp;
  // u_tint is used but the scene declares only split.
  const Compiled c = compile(tmp, scene("        split: {type: float, value: 0.5}\n"), kGoodShader);
  expect_refused_at(c, "E0450", "shaders/s.glsl:3:52", "'u_tint': undeclared identifier");
}

TEST(CustomShader, MissingFunctionAtLineOneNamingTheSignature) {
  TempDir tmp;
  const Compiled c = compile(tmp, scene(kGoodUniforms), "vec3 shading(Surface s) { return s.base_color; }\n");
  expect_refused_at(c, "E0450", "shaders/s.glsl:1:1", "'vec3 shade(Surface s)' is not defined");
}

TEST(CustomShader, VersionAndLineDirectivesAreRefused) {
  TempDir tmp;
  Compiled c = compile(tmp, scene(kGoodUniforms), std::string("#version 450\n") + std::string(kGoodShader));
  expect_refused_at(c, "E0451", "shaders/s.glsl:1:1", "#version");
  c = compile(tmp, scene(kGoodUniforms), std::string(kGoodShader) + "  #line 3\n");
  expect_refused_at(c, "E0451", "shaders/s.glsl:6:1", "#line");
}

TEST(CustomShader, TextThatIsNotUtf8IsRefusedAtItsPlace) {
  TempDir tmp;
  Compiled c = compile(tmp, scene(kGoodUniforms), "vec3 shade(Surface s) {\n  // caf\xe9\n  return s.base_color;\n}\n");
  expect_refused_at(c, "E0451", "shaders/s.glsl:2:9", "UTF-8");
  c = compile(tmp, scene(kGoodUniforms), std::string("vec3 shade(Surface s) {\n  return s.base_color;") + '\0' + "\n}\n");
  expect_refused_at(c, "E0451", "shaders/s.glsl:2:23", "NUL");
}

TEST(CustomShader, MissingOrEscapingFileIsReportedAtTheScene) {
  TempDir tmp;
  tmp.write("shaders/s.glsl", std::string(kGoodShader));
  Compiled c = compile(tmp, scene(kGoodUniforms, "shaders/nope.glsl"), kGoodShader);
  EXPECT_EQ(c.run.exit_code, 1);
  EXPECT_NE(c.run.err.find("scene.yaml:10:13: error[E0200]"), std::string::npos) << c.run.err;
  c = compile(tmp, scene(kGoodUniforms, "../s.glsl"), kGoodShader);
  EXPECT_NE(c.run.err.find("scene.yaml:10:13: error[E0201]"), std::string::npos) << c.run.err;
}

TEST(CustomShader, TooLargeFileIsRefused) {
  TempDir tmp;
  std::string big(kGoodShader);
  big += "// " + std::string(kMaxShaderBytes, 'x') + "\n";
  const Compiled c = compile(tmp, scene(kGoodUniforms), big);
  EXPECT_EQ(c.run.exit_code, 1);
  EXPECT_NE(c.run.err.find("scene.yaml:10:13: error[E0204]"), std::string::npos) << c.run.err;
}

TEST(CustomShader, UniformNamesMustBeUsable) {
  TempDir tmp;
  const struct {
    std::string_view name;
    std::string_view words;
  } cases[] = {
      {"gl_thing", "gl_"},     {"u_thing", "u_"},         {"two__under", "__"},
      {"diffuse", "u_diffuse"}, {"light_count", "u_light_count"}, {"\"9lives\"", "identifier"},
  };
  for (const auto& k : cases) {
    const Compiled c = compile(tmp, scene(std::string(kGoodUniforms) + std::string("        ") + std::string(k.name) +
                                          ": {type: float, value: 1}\n"),
                               kGoodShader);
    const std::vector<std::string> found = lines_with(c.run.err, "E0452");
    ASSERT_EQ(found.size(), 1u) << k.name << "\n" << c.run.err;
    EXPECT_NE(found[0].find("scene.yaml:14:9: error[E0452]"), std::string::npos) << found[0];
    EXPECT_NE(found[0].find(k.words), std::string::npos) << found[0];
    EXPECT_EQ(c.run.exit_code, 1);
  }
}

TEST(CustomShader, TextureUniformNamesATextureOfTheScene) {
  TempDir tmp;
  const Compiled c = compile(tmp, scene(std::string(kGoodUniforms) + std::string("        pattern: {type: texture, value: nope}\n")),
                             kGoodShader);
  EXPECT_EQ(c.run.exit_code, 1);
  EXPECT_NE(c.run.err.find("error[E0104]"), std::string::npos) << c.run.err;
  EXPECT_NE(c.run.err.find("'nope'"), std::string::npos) << c.run.err;
}

TEST(CustomShader, ValueMustFitTheType) {
  TempDir tmp;
  const Compiled c = compile(tmp, scene("        split: {type: vec3, value: 0.5}\n        tint: {type: color, value: [1, 0.2, 0.1]}\n"),
                             kGoodShader);
  EXPECT_EQ(c.run.exit_code, 1);
  EXPECT_NE(c.run.err.find("scene.yaml:12:"), std::string::npos) << c.run.err;
}

TEST(CustomShader, ShaderAndShadingCustomGoTogether) {
  TempDir tmp;
  // shading: custom without a shader.
  std::string text = scene("");
  text = text.substr(0, text.find("    shader:"));
  Compiled c = compile(tmp, text, kGoodShader);
  EXPECT_EQ(c.run.exit_code, 1);
  EXPECT_NE(c.run.err.find("scene.yaml:7:3: error[E0109]"), std::string::npos) << c.run.err;
  // A shader on another model.
  text = scene(kGoodUniforms);
  text.replace(text.find("shading: custom"), 15, "shading: phong");
  c = compile(tmp, text, kGoodShader);
  EXPECT_EQ(c.run.exit_code, 1);
  EXPECT_NE(c.run.err.find("scene.yaml:10:7: error[E0109]"), std::string::npos) << c.run.err;
}

TEST(CustomShader, EveryErrorOfTheShaderIsReportedOnce) {
  TempDir tmp;
  // Two independent mistakes in two functions; glslang stops at the first error of a function,
  // so at least the first is reported, and none twice (the instanced program is the same code).
  const Compiled c = compile(tmp, scene(kGoodUniforms),
                             "float a() { return u_nothing; }\n"
                             "vec3 shade(Surface s) { return s.base_color; }\n");
  const std::vector<std::string> found = lines_with(c.run.err, "E0450");
  ASSERT_EQ(found.size(), 1u) << c.run.err;
  EXPECT_NE(found[0].find("shaders/s.glsl:1:20"), std::string::npos) << found[0];
}

TEST(CustomShader, TakenNamesIncludeTheRecordAndLightUniforms) {
  const std::vector<std::string> taken = taken_uniform_names();
  for (const char* name : {"u_diffuse", "u_eye", "u_light_count", "u_opacity", "u_normal_texture", "sample_normal_texture"})
    EXPECT_TRUE(std::binary_search(taken.begin(), taken.end(), name)) << name;
  EXPECT_FALSE(std::binary_search(taken.begin(), taken.end(), "u_tint"));
}

}  // namespace
}  // namespace diorama
