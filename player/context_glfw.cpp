// GLFW: the interactive window. The context object owns GLFW's whole lifetime (glfwInit in
// open, glfwTerminate in the destructor), so there is one window per process and at most one
// GlfwContext at a time; the player never needs more.
//
// GLFW errors are read back with glfwGetError after each call that can fail, instead of
// through an error callback, which would need a global to carry the text to the caller.
#define GLFW_INCLUDE_NONE  // the GL declarations come from glad
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <string>

#include "player/context_backends.h"

namespace diorama::play::detail {
namespace {

PlayError glfw_error(const char* call) {
  const char* description = nullptr;
  glfwGetError(&description);
  return context_error(Backend::Glfw,
                       std::string(call) + " failed: " + (description ? description : "GLFW gave no reason"));
}

bool env_set(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

class GlfwContext final : public GlContext {
 public:
  ~GlfwContext() override {
    if (window_) glfwDestroyWindow(window_);
    if (initialized_) glfwTerminate();
  }

  Backend backend() const override { return Backend::Glfw; }
  const GladGLContext& gl() const override { return gl_; }
  bool has_window() const override { return true; }

  void present() override { glfwSwapBuffers(window_); }
  bool poll_events() override {
    glfwPollEvents();
    return !glfwWindowShouldClose(window_);
  }
  void framebuffer_size(int& w, int& h) const override { glfwGetFramebufferSize(window_, &w, &h); }

  Status open(const ContextOptions& options) {
    glfwGetError(nullptr);  // an error left from an earlier context must not be reported as ours
    if (!glfwInit()) return glfw_error("glfwInit");
    initialized_ = true;

    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SRGB_CAPABLE, GLFW_TRUE);
    // Multisampling, when asked for, happens in the renderer's own framebuffer; the window
    // only receives the resolved image.
    glfwWindowHint(GLFW_SAMPLES, 0);

    GLFWmonitor* monitor = nullptr;
    int width = options.width, height = options.height;
    if (options.fullscreen) {
      monitor = glfwGetPrimaryMonitor();
      if (!monitor) return glfw_error("glfwGetPrimaryMonitor");
      const GLFWvidmode* mode = glfwGetVideoMode(monitor);
      if (!mode) return glfw_error("glfwGetVideoMode");
      // The monitor's current mode: a mode switch would be slow and could leave the desktop
      // at another resolution if the player were killed.
      glfwWindowHint(GLFW_RED_BITS, mode->redBits);
      glfwWindowHint(GLFW_GREEN_BITS, mode->greenBits);
      glfwWindowHint(GLFW_BLUE_BITS, mode->blueBits);
      glfwWindowHint(GLFW_REFRESH_RATE, mode->refreshRate);
      width = mode->width;
      height = mode->height;
    }
    if (width <= 0 || height <= 0)
      return context_error(Backend::Glfw, "the window size must be positive, got " + std::to_string(width) +
                                              "x" + std::to_string(height));
    window_ = glfwCreateWindow(width, height, options.title.c_str(), monitor, nullptr);
    if (!window_) return glfw_error("glfwCreateWindow(OpenGL 3.3 core)");
    glfwMakeContextCurrent(window_);
    pin_loaded_drivers();
    glfwSwapInterval(options.vsync ? 1 : 0);
    // Only the window changes, so the callback needs no state: no user pointer is set.
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int) {
      if (key == GLFW_KEY_ESCAPE && action == GLFW_PRESS) glfwSetWindowShouldClose(w, GLFW_TRUE);
    });
    return load_gl(Backend::Glfw, gl_, glfwGetProcAddress);
  }

 private:
  bool initialized_ = false;
  GLFWwindow* window_ = nullptr;
  GladGLContext gl_{};
};

}  // namespace

Result<std::unique_ptr<GlContext>> open_glfw_context(const ContextOptions& options) {
  // Without a display glfwInit would fail anyway, but only after probing; this says why.
  if (!env_set("DISPLAY") && !env_set("WAYLAND_DISPLAY"))
    return context_error(Backend::Glfw,
                         "no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); "
                         "use a headless backend (egl or osmesa) to render without one");
  auto context = std::make_unique<GlfwContext>();
  Status s = context->open(options);
  if (!s) return s.error();
  return std::unique_ptr<GlContext>(std::move(context));
}

}  // namespace diorama::play::detail
