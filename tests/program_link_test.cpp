// "A pack can never hold a shader the player fails to compile": every program the catalogue
// can assemble (each built-in model, both vertex paths, every pass, every texture-coordinate
// generation mode and alpha mode, the sky) passes the compiler's glslang check AND compiles
// and links on the driver (llvmpipe here), so the check and the driver agree on all of them.
// Then a custom shader end to end: compiled by diorama-compile, drawn by diorama-play, its
// uniforms of every type read back at named pixels.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "compiler/glsl/glsl_check.h"
#include "diff/image.h"
#include "diff/png_io.h"
#include "player/gl_context.h"
#include "player/shader_program.h"
#include "player_test_util.h"
#include "shading/catalogue.h"
#include "shading/program_source.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::q;
using testing::TempDir;

// Every built-in model with each vertex path and pass; and the colour pass (and the shadow
// pass, which discards masked texels the same way) with each texgen and alpha mode. The
// features are independent defines, so each is combined with every model and path rather than
// with every other feature.
std::set<shading::ProgramKey> builtin_keys() {
  std::set<shading::ProgramKey> keys;
  for (const shading::ModelSpec& m : shading::models()) {
    if (m.id == pack::Shading::Custom) continue;
    for (const bool instanced : {false, true}) {
      for (std::uint32_t p = 0; p < shading::kPassCount; ++p) {
        shading::ProgramKey k;
        k.shading = m.id;
        k.instanced = instanced;
        k.pass = static_cast<shading::Pass>(p);
        keys.insert(k);
        for (std::uint32_t t = 0; t < pack::kTexGenCount; ++t) {
          shading::ProgramKey g = k;
          g.texgen = static_cast<pack::TexGen>(t);
          keys.insert(g);
        }
        for (std::uint32_t a = 0; a < pack::kAlphaModeCount; ++a) {
          shading::ProgramKey g = k;
          g.alpha = static_cast<pack::AlphaMode>(a);
          keys.insert(g);
        }
      }
    }
  }
  return keys;
}

std::string errors_of(const GlslCheckResult& r) {
  std::string s;
  for (const GlslError& e : r.errors) s += "  " + std::to_string(e.line) + ":" + std::to_string(e.column) + " " + e.message + "\n";
  return s + r.log;
}

class Driver : public ::testing::Test {
 protected:
  void SetUp() override {
    auto c = play::open_headless_context(play::ContextOptions{});
    ASSERT_TRUE(c) << play::format_error(c.error());
    context_ = std::move(*c);
  }
  const GladGLContext& gl() const { return context_->gl(); }

  // Both the glslang check and the driver accept `text`.
  void expect_accepted(const shading::ProgramText& text) {
    const GlslCheckResult checked = check_glsl_program(front_end_, text.vertex, text.fragment);
    EXPECT_TRUE(checked.ok()) << text.label << ": glslang refuses it\n" << errors_of(checked);
    auto built = play::ShaderProgram::build(gl(), text);
    EXPECT_TRUE(built) << text.label << ": the driver refuses it\n" << (built ? "" : play::format_error(built.error()));
  }

  GlslFrontEnd front_end_;
  std::unique_ptr<play::GlContext> context_;
};

TEST_F(Driver, EveryBuiltInProgramPassesTheCheckAndLinks) {
  const std::set<shading::ProgramKey> keys = builtin_keys();
  // 11 built-in models, 2 paths, 3 passes at least; a catalogue that lost its models would
  // otherwise pass by checking nothing.
  ASSERT_GE(keys.size(), std::size_t{66});
  for (const shading::ProgramKey& k : keys) expect_accepted(shading::assemble(k));
  for (std::uint32_t sky = 0; sky < pack::kSkyKindCount; ++sky) expect_accepted(shading::assemble_sky(sky));
}

TEST_F(Driver, TheExampleCustomShaderPassesTheCheckAndLinks) {
  const std::string source = [] {
    const auto bytes = testing::read_bytes(testing::source_dir() / "scenes" / "shaders" / "stripes.glsl");
    return std::string(bytes.begin(), bytes.end());
  }();
  ASSERT_FALSE(source.empty());
  const shading::UniformDecl uniforms[] = {{"width", pack::ParamType::Float}, {"tint", pack::ParamType::Color}};
  const shading::CustomShader custom{"stripes.glsl", source, uniforms};
  for (const bool instanced : {false, true}) {
    shading::ProgramKey k;
    k.shading = pack::Shading::Custom;
    k.instanced = instanced;
    expect_accepted(shading::assemble(k, &custom));
  }
}

TEST_F(Driver, TheCheckRefusesWhatTheDriverRefuses) {
  // The check is not more lenient than the driver on the usual mistakes: both refuse each.
  const std::string_view bad[] = {
      "vec3 shade(Surface s) { return s.base_color }\n",
      "vec3 shade(Surface s) { float f = s.base_color; return vec3(f); }\n",
      "vec3 shade(Surface s) { return u_missing; }\n",
      "vec3 shadez(Surface s) { return s.base_color; }\n",
  };
  for (std::string_view source : bad) {
    const shading::CustomShader custom{"bad.glsl", source, {}};
    shading::ProgramKey k;
    k.shading = pack::Shading::Custom;
    const shading::ProgramText text = shading::assemble(k, &custom);
    EXPECT_FALSE(check_glsl_program(front_end_, text.vertex, text.fragment).ok()) << source;
    EXPECT_FALSE(play::ShaderProgram::build(gl(), text)) << source;
  }
}

// ---- a custom shader end to end ----

using Srgb8 = std::array<int, 3>;

Srgb8 pixel(const diff::Image& img, int x, int y) {
  const std::size_t at = (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x)) *
                         static_cast<std::size_t>(img.channels);
  return {img.pixels[at], img.pixels[at + 1], img.pixels[at + 2]};
}

std::string str(const Srgb8& s) {
  return "(" + std::to_string(s[0]) + ", " + std::to_string(s[1]) + ", " + std::to_string(s[2]) + ")";
}

TEST(CustomShaderRender, UniformsOfEveryTypeReachTheShader) {
  TempDir tmp;
  // A 2x2 magenta texture: 255 is exactly 1.0 in linear light, so the pixel reads back 255.
  diff::Image magenta{2, 2, 3, {}};
  for (int i = 0; i < 4 * 3; ++i) magenta.pixels.push_back(i % 3 == 1 ? 0 : 255);
  ASSERT_TRUE(diff::write_png(tmp / "magenta.png", magenta).ok());
  // One quadrant per uniform type, split by a vec2; unlit, so every value is exact. A uniform
  // the player left unset would read 0 and paint its quadrant black.
  tmp.write("shaders/quadrants.glsl",
            "vec3 shade(Surface s) {\n"
            "  bool right = s.texcoord.x > u_split.x;\n"
            "  bool bottom = s.texcoord.y > u_split.y;\n"
            "  if (!right && !bottom) return u_a * u_gain;\n"
            "  if (right && !bottom) return u_b;\n"
            "  if (!right) return u_c.rgb * u_c.a;\n"
            "  return sample_pattern(s).rgb;\n"
            "}\n");
  const fs::path scene = tmp.write("scene.yaml",
                                   "scene: {name: quadrants, duration: 1, frame_rate: 1}\n"
                                   "cameras: {top: {position: [0, 1, 0], look_at: [0, 0, 0], up: [0, 0, -1], fov: 60, near: 0.1, far: 10}}\n"
                                   "sky: {color: [0, 0, 0]}\n"
                                   "models: {floor: {primitive: {type: plane, size: 4}}}\n"
                                   "textures: {magenta: {file: magenta.png}}\n"
                                   "materials:\n"
                                   "  quads:\n"
                                   "    shading: custom\n"
                                   "    shader:\n"
                                   "      file: shaders/quadrants.glsl\n"
                                   "      uniforms:\n"
                                   "        split: {type: vec2, value: [0.5, 0.5]}\n"
                                   "        a: {type: color, value: [1, 0, 0]}\n"
                                   "        gain: {type: float, value: 1}\n"
                                   "        b: {type: vec3, value: [0, 1, 0]}\n"
                                   "        c: {type: vec4, value: [0, 0, 1, 1]}\n"
                                   "        pattern: {type: texture, value: magenta}\n"
                                   "entities: {f: {model: floor, material: quads}}\n");
  const fs::path pack = tmp / "scene.pack";
  const auto compiled = testing::run_program(DIORAMA_COMPILE_EXE, q(scene) + " -o " + q(pack) + " -q", tmp);
  ASSERT_EQ(compiled.exit_code, 0) << compiled.err;
  const fs::path png = tmp / "frame.png";
  const auto played = testing::run_player(q(pack) + " --size 64x64 -o " + q(png), tmp);
  ASSERT_EQ(played.exit_code, 0) << played.err;
  auto img = diff::read_png(png);
  ASSERT_TRUE(img.ok()) << diff::format_error(img.error());
  ASSERT_GE(img->channels, 3);
  // Seen from above with -z up the image: u grows to the right, v downwards.
  const struct {
    int x, y;
    Srgb8 expected;
    const char* what;
  } probes[] = {
      {12, 12, {255, 0, 0}, "top left: color a times float gain"},
      {52, 12, {0, 255, 0}, "top right: vec3 b"},
      {12, 52, {0, 0, 255}, "bottom left: vec4 c"},
      {52, 52, {255, 0, 255}, "bottom right: texture pattern"},
  };
  for (const auto& p : probes) EXPECT_EQ(pixel(*img, p.x, p.y), p.expected) << p.what << ": " << str(pixel(*img, p.x, p.y));
}

}  // namespace
}  // namespace diorama
