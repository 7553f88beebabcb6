// The context backends on Mesa's software rasteriser: each headless backend gives a 3.3 core
// context that renders into a framebuffer object, EGL and OSMesa agree to the byte, the probe
// prefers EGL, and failures say which backend failed and why.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "player/context_backends.h"
#include "player/gl_context.h"
#include "tests/test_util.h"

extern "C" const char* __lsan_default_suppressions();  // tests/gl_test_support.cpp

namespace diorama::play {

// Test names and failure messages show "egl" rather than the enum's bytes (found by ADL).
void PrintTo(Backend b, std::ostream* os) { *os << backend_name(b); }

namespace {

constexpr int kSize = 32;

ContextOptions small_options() {
  ContextOptions o;
  o.width = 64;
  o.height = 48;
  o.vsync = false;
  o.title = "gl_context_test";
  return o;
}

std::unique_ptr<GlContext> open_or_fail(Backend b) {
  auto r = open_context(b, small_options());
  if (!r) {
    ADD_FAILURE() << format_error(r.error());
    return nullptr;
  }
  EXPECT_EQ(r.value()->backend(), b);
  return std::move(r.value());
}

// An RGBA8 colour target of kSize x kSize, bound for drawing and reading while it lives.
class Fbo {
 public:
  explicit Fbo(const GladGLContext& gl) : gl_(gl) {
    gl_.GenRenderbuffers(1, &rb_);
    gl_.BindRenderbuffer(GL_RENDERBUFFER, rb_);
    gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kSize, kSize);
    gl_.GenFramebuffers(1, &fb_);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fb_);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_);
    gl_.Viewport(0, 0, kSize, kSize);
  }
  ~Fbo() {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.DeleteFramebuffers(1, &fb_);
    gl_.DeleteRenderbuffers(1, &rb_);
  }
  Fbo(const Fbo&) = delete;
  Fbo& operator=(const Fbo&) = delete;

  bool complete() const { return gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE; }

 private:
  const GladGLContext& gl_;
  GLuint rb_ = 0, fb_ = 0;
};

std::vector<std::uint8_t> read_rgba(const GladGLContext& gl, int w, int h) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * 4, 0xAB);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  return px;
}

std::string gl_string(const GladGLContext& gl, GLenum name) {
  const auto* s = reinterpret_cast<const char*>(gl.GetString(name));
  return s ? s : "";
}

// Channel values k/255 convert back to exactly k in a UNORM8 target.
void clear_to(const GladGLContext& gl, std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t a) {
  gl.ClearColor(r / 255.0f, g / 255.0f, b / 255.0f, a / 255.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT);
}

void expect_filled(const std::vector<std::uint8_t>& px, std::uint8_t r, std::uint8_t g, std::uint8_t b,
                   std::uint8_t a) {
  for (std::size_t i = 0; i < px.size(); i += 4) {
    const std::uint8_t want[4] = {r, g, b, a};
    ASSERT_EQ(std::memcmp(&px[i], want, 4), 0)
        << "pixel " << i / 4 << " is " << int(px[i]) << "," << int(px[i + 1]) << "," << int(px[i + 2]) << ","
        << int(px[i + 3]);
  }
}

GLuint compile(const GladGLContext& gl, GLenum type, const char* source) {
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &source, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    ADD_FAILURE() << "shader does not compile: " << log;
  }
  return s;
}

// A triangle with a colour per corner, so coverage and interpolation both show in the pixels.
std::vector<std::uint8_t> draw_triangle(const GladGLContext& gl) {
  const char* vs = R"(#version 330 core
out vec3 colour;
void main() {
  const vec2 p[3] = vec2[3](vec2(-0.8, -0.7), vec2(0.9, -0.3), vec2(-0.2, 0.85));
  const vec3 c[3] = vec3[3](vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0), vec3(0.0, 0.0, 1.0));
  gl_Position = vec4(p[gl_VertexID], 0.0, 1.0);
  colour = c[gl_VertexID];
})";
  const char* fs = R"(#version 330 core
in vec3 colour;
out vec4 frag;
void main() { frag = vec4(colour, 1.0); })";
  Fbo fbo(gl);
  EXPECT_TRUE(fbo.complete());
  const GLuint v = compile(gl, GL_VERTEX_SHADER, vs), f = compile(gl, GL_FRAGMENT_SHADER, fs);
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, v);
  gl.AttachShader(program, f);
  gl.LinkProgram(program);
  GLint linked = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &linked);
  EXPECT_TRUE(linked);
  GLuint vao = 0;  // core profile draws need a vertex array, even an empty one
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  clear_to(gl, 0, 0, 0, 0);
  gl.UseProgram(program);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  auto px = read_rgba(gl, kSize, kSize);
  EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
  gl.DeleteVertexArrays(1, &vao);
  gl.DeleteProgram(program);
  gl.DeleteShader(v);
  gl.DeleteShader(f);
  return px;
}

class HeadlessTest : public ::testing::TestWithParam<Backend> {};

TEST_P(HeadlessTest, OpensCoreContextOnLlvmpipe) {
  auto ctx = open_or_fail(GetParam());
  ASSERT_TRUE(ctx);
  const GladGLContext& gl = ctx->gl();
  EXPECT_FALSE(ctx->has_window());
  GLint major = 0, minor = 0, mask = 0;
  gl.GetIntegerv(GL_MAJOR_VERSION, &major);
  gl.GetIntegerv(GL_MINOR_VERSION, &minor);
  gl.GetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
  EXPECT_TRUE(major > 3 || (major == 3 && minor >= 3)) << major << "." << minor;
  EXPECT_TRUE(mask & GL_CONTEXT_CORE_PROFILE_BIT) << mask;
  const std::string renderer = gl_string(gl, GL_RENDERER);
  EXPECT_NE(renderer.find("llvmpipe"), std::string::npos) << renderer;
  RecordProperty("gl_renderer", renderer);
  RecordProperty("gl_version", gl_string(gl, GL_VERSION));

  // Headless backends ignore the window calls.
  ctx->present();
  EXPECT_TRUE(ctx->poll_events());
  int w = -1, h = -1;
  ctx->framebuffer_size(w, h);
  EXPECT_EQ(w, 0);
  EXPECT_EQ(h, 0);
}

TEST_P(HeadlessTest, ClearsFramebufferObjectToExactColour) {
  auto ctx = open_or_fail(GetParam());
  ASSERT_TRUE(ctx);
  const GladGLContext& gl = ctx->gl();
  Fbo fbo(gl);
  ASSERT_TRUE(fbo.complete());
  clear_to(gl, 12, 34, 200, 255);
  expect_filled(read_rgba(gl, kSize, kSize), 12, 34, 200, 255);
  clear_to(gl, 255, 0, 77, 5);
  expect_filled(read_rgba(gl, kSize, kSize), 255, 0, 77, 5);
  EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
}

INSTANTIATE_TEST_SUITE_P(Backends, HeadlessTest, ::testing::Values(Backend::Egl, Backend::OsMesa),
                         [](const auto& p) { return std::string(backend_name(p.param)); });

TEST(GlContextTest, EglAndOsMesaDrawIdenticalPixels) {
  std::vector<std::uint8_t> egl_px, osmesa_px;
  {
    auto ctx = open_or_fail(Backend::Egl);
    ASSERT_TRUE(ctx);
    egl_px = draw_triangle(ctx->gl());
  }
  {
    auto ctx = open_or_fail(Backend::OsMesa);
    ASSERT_TRUE(ctx);
    osmesa_px = draw_triangle(ctx->gl());
  }
  // The draw must have done something for the comparison to mean anything: part of the
  // target covered, part not, and blended colours inside.
  int covered = 0, mixed = 0;
  for (std::size_t i = 0; i < egl_px.size(); i += 4) {
    if (egl_px[i + 3] == 255) ++covered;
    if (egl_px[i] > 20 && egl_px[i + 1] > 20 && egl_px[i + 2] > 20) ++mixed;
  }
  EXPECT_GT(covered, kSize * kSize / 5);
  EXPECT_LT(covered, kSize * kSize * 4 / 5);
  EXPECT_GT(mixed, 0);
  EXPECT_TRUE(egl_px == osmesa_px) << "EGL and OSMesa rendered different pixels";
}

TEST(GlContextTest, ProbePrefersEgl) {
  auto r = open_headless_context(small_options());
  ASSERT_TRUE(r) << format_error(r.error());
  EXPECT_EQ(r.value()->backend(), Backend::Egl);
}

TEST(GlContextTest, ContextsOpenOneAfterAnother) {
  // Each backend tears down completely: the next one, of the same kind or not, works.
  for (Backend b : {Backend::Egl, Backend::Egl, Backend::OsMesa, Backend::OsMesa, Backend::Egl}) {
    SCOPED_TRACE(backend_name(b));
    auto ctx = open_or_fail(b);
    ASSERT_TRUE(ctx);
    Fbo fbo(ctx->gl());
    ASSERT_TRUE(fbo.complete());
    clear_to(ctx->gl(), 1, 2, 3, 4);
    expect_filled(read_rgba(ctx->gl(), kSize, kSize), 1, 2, 3, 4);
  }
}

// Breaking the driver needs a fresh process: Mesa and glvnd read their environment once. The
// threadsafe style re-executes this test binary instead of forking one that holds contexts.
// _Exit skips the leak check in the child; the other tests check for leaks.
TEST(GlContextDeathTest, ProbeFallsBackToOsMesaWhenEglHasNoDriver) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        // An empty vendor list leaves glvnd's libEGL without any driver.
        setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1);
        auto egl = open_context(Backend::Egl, small_options());
        if (egl || egl.error().where != "egl") std::_Exit(1);
        auto r = open_headless_context(small_options());
        std::_Exit(r && r.value()->backend() == Backend::OsMesa ? 0 : 2);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(GlContextDeathTest, ProbeListsEveryBackendsReason) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        // A driver capped below 3.3 fails every headless backend.
        setenv("MESA_GL_VERSION_OVERRIDE", "3.1", 1);
        auto r = open_headless_context(small_options());
        if (r) std::_Exit(1);
        std::fprintf(stderr, "%s\n", format_error(r.error()).c_str());
        std::_Exit(0);
      },
      ::testing::ExitedWithCode(0),
      "headless: error\\[E0703\\]: no headless OpenGL context: egl: .+; osmesa: .+");
}

TEST(GlContextTest, VersionPolicy) {
  using detail::check_gl_version;
  EXPECT_TRUE(check_gl_version(Backend::Egl, GLAD_MAKE_VERSION(3, 3), GL_CONTEXT_CORE_PROFILE_BIT));
  EXPECT_TRUE(check_gl_version(Backend::Egl, GLAD_MAKE_VERSION(4, 5), GL_CONTEXT_CORE_PROFILE_BIT));

  auto old = check_gl_version(Backend::OsMesa, GLAD_MAKE_VERSION(3, 1), 0);
  ASSERT_FALSE(old);
  EXPECT_EQ(old.error().code, PlayCode::NoContext);
  EXPECT_EQ(old.error().where, "osmesa");
  EXPECT_EQ(old.error().message, "OpenGL 3.3 core needed, the driver offers 3.1");

  auto compat =
      check_gl_version(Backend::Glfw, GLAD_MAKE_VERSION(4, 6), GL_CONTEXT_COMPATIBILITY_PROFILE_BIT);
  ASSERT_FALSE(compat);
  EXPECT_EQ(compat.error().where, "glfw");
  EXPECT_EQ(compat.error().message, "OpenGL 3.3 core needed, the driver offers 4.6 without the core profile");

  auto none = check_gl_version(Backend::Egl, 0, 0);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("could not be loaded"), std::string::npos);
}

TEST(GlContextTest, BackendNamesRoundTrip) {
  for (Backend b : {Backend::Egl, Backend::OsMesa, Backend::Glfw}) {
    auto parsed = parse_backend(backend_name(b));
    ASSERT_TRUE(parsed) << backend_name(b);
    EXPECT_EQ(*parsed, b);
  }
  EXPECT_STREQ(backend_name(Backend::OsMesa), "osmesa");
  for (const char* junk : {"", "EGL", "Egl", "egl ", " egl", "gl", "osmesa2", "glfw\n", "headless"})
    EXPECT_FALSE(parse_backend(junk)) << '"' << junk << '"';
}

TEST(GlContextTest, LeakSuppressionFileMatchesTheBuiltInList) {
  // Subprocesses read the file, this binary the function: they must not drift apart.
  const auto file = testing::read_bytes(testing::source_dir() / "tests" / "lsan_gl.supp");
  EXPECT_EQ(std::string(file.begin(), file.end()), __lsan_default_suppressions());
}

bool have_display() {
  for (const char* name : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* v = std::getenv(name);
    if (v && *v) return true;
  }
  return false;
}

TEST(GlfwTest, FailsFastWithoutDisplay) {
  if (have_display()) GTEST_SKIP() << "a display is set; this checks the error without one";
  auto r = open_context(Backend::Glfw, small_options());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, PlayCode::NoContext);
  EXPECT_EQ(r.error().where, "glfw");
  EXPECT_NE(r.error().message.find("DISPLAY"), std::string::npos) << r.error().message;
}

TEST(GlfwTest, OpensClearsPresentsAndCloses) {
  if (!have_display()) GTEST_SKIP() << "DISPLAY is unset; run under xvfb-run -a to test the window";
  auto ctx = open_or_fail(Backend::Glfw);
  ASSERT_TRUE(ctx);
  const GladGLContext& gl = ctx->gl();
  EXPECT_TRUE(ctx->has_window());
  GLint mask = 0;
  gl.GetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
  EXPECT_TRUE(mask & GL_CONTEXT_CORE_PROFILE_BIT);
  int w = 0, h = 0;
  ctx->framebuffer_size(w, h);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);
  GLint encoding = 0;
  gl.GetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, GL_BACK_LEFT,
                                         GL_FRAMEBUFFER_ATTACHMENT_COLOR_ENCODING, &encoding);
  EXPECT_EQ(encoding, GL_SRGB) << "the window's framebuffer is not sRGB-capable";

  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.Viewport(0, 0, w, h);
  clear_to(gl, 40, 80, 120, 255);
  gl.ReadBuffer(GL_BACK);
  const auto px = read_rgba(gl, w, h);
  expect_filled(px, 40, 80, 120, 255);
  ctx->present();
  EXPECT_TRUE(ctx->poll_events());
  EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
  // The window's context renders what the headless ones do (and, under the sanitizers, a draw
  // is what makes the driver keep memory past the window's end).
  const auto window_px = draw_triangle(gl);
  ctx.reset();

  // GLFW was terminated with the window; a second one starts it again.
  auto again = open_or_fail(Backend::Glfw);
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->poll_events());
  again.reset();

  auto egl = open_or_fail(Backend::Egl);
  ASSERT_TRUE(egl);
  EXPECT_TRUE(draw_triangle(egl->gl()) == window_px) << "the window and EGL rendered different pixels";
}

}  // namespace
}  // namespace diorama::play
