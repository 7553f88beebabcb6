// EGL without any surface or window system: Mesa's surfaceless platform, or an EGL device when
// that platform is missing or fails. No X server or Wayland compositor is involved, so this runs
// under CI with DISPLAY unset.
//
// EGL displays are per process and eglTerminate is not reference-counted, so at most one
// EglContext may exist at a time (the gl_context.h contract already asks for one current
// context per thread, and the player opens one).
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <string>
#include <string_view>
#include <vector>

#include "player/context_backends.h"

namespace diorama::play::detail {
namespace {

const char* egl_error_name(EGLint e) {
  switch (e) {
#define DIORAMA_EGL_ERROR(name) \
  case name: return #name;
    DIORAMA_EGL_ERROR(EGL_SUCCESS)
    DIORAMA_EGL_ERROR(EGL_NOT_INITIALIZED)
    DIORAMA_EGL_ERROR(EGL_BAD_ACCESS)
    DIORAMA_EGL_ERROR(EGL_BAD_ALLOC)
    DIORAMA_EGL_ERROR(EGL_BAD_ATTRIBUTE)
    DIORAMA_EGL_ERROR(EGL_BAD_CONFIG)
    DIORAMA_EGL_ERROR(EGL_BAD_CONTEXT)
    DIORAMA_EGL_ERROR(EGL_BAD_CURRENT_SURFACE)
    DIORAMA_EGL_ERROR(EGL_BAD_DISPLAY)
    DIORAMA_EGL_ERROR(EGL_BAD_MATCH)
    DIORAMA_EGL_ERROR(EGL_BAD_NATIVE_PIXMAP)
    DIORAMA_EGL_ERROR(EGL_BAD_NATIVE_WINDOW)
    DIORAMA_EGL_ERROR(EGL_BAD_PARAMETER)
    DIORAMA_EGL_ERROR(EGL_BAD_SURFACE)
    DIORAMA_EGL_ERROR(EGL_CONTEXT_LOST)
#undef DIORAMA_EGL_ERROR
  }
  return "unknown EGL error";
}

std::string failed(const char* call) {
  return std::string(call) + " failed: " + egl_error_name(eglGetError());
}

// Extension strings are space-separated tokens; a substring match would take
// "EGL_EXT_platform_device" for "EGL_EXT_platform_devices".
bool has_extension(const char* list, std::string_view name) {
  if (!list) return false;
  std::string_view rest(list);
  while (!rest.empty()) {
    const auto space = rest.find(' ');
    if (rest.substr(0, space) == name) return true;
    if (space == std::string_view::npos) break;
    rest.remove_prefix(space + 1);
  }
  return false;
}

class EglContext final : public GlContext {
 public:
  explicit EglContext(EGLDisplay display) : display_(display) {}
  ~EglContext() override {
    if (context_ != EGL_NO_CONTEXT) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display_, context_);
    }
    if (initialized_) eglTerminate(display_);
    // Frees libEGL's per-thread state, which would otherwise outlive the context.
    eglReleaseThread();
  }

  Backend backend() const override { return Backend::Egl; }
  const GladGLContext& gl() const override { return gl_; }
  bool has_window() const override { return false; }

  // Everything after eglGetPlatformDisplay; on failure the destructor undoes what was done.
  Status open() {
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor)) return error(failed("eglInitialize"));
    initialized_ = true;
    pin_loaded_drivers();
    const char* extensions = eglQueryString(display_, EGL_EXTENSIONS);
    if (!has_extension(extensions, "EGL_KHR_surfaceless_context"))
      return error("the EGL display lacks EGL_KHR_surfaceless_context, needed to draw without a surface");
    // Asking for a version and the core profile needs EGL 1.5 or EGL_KHR_create_context.
    if ((major == 1 && minor < 5) && !has_extension(extensions, "EGL_KHR_create_context"))
      return error("EGL " + std::to_string(major) + "." + std::to_string(minor) +
                   " without EGL_KHR_create_context cannot ask for an OpenGL core profile");
    if (!eglBindAPI(EGL_OPENGL_API)) return error(failed("eglBindAPI(EGL_OPENGL_API)"));

    // The surface type defaults to EGL_WINDOW_BIT, which no surfaceless config has; 0 accepts
    // any config, since nothing is ever drawn to a surface of it.
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(display_, config_attribs, &config, 1, &count))
      return error(failed("eglChooseConfig"));
    if (count == 0) return error("the EGL display offers no config that can render OpenGL");

    const EGLint context_attribs[] = {
        EGL_CONTEXT_MAJOR_VERSION,       3,
        EGL_CONTEXT_MINOR_VERSION,       3,
        EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
        EGL_NONE,
    };
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, context_attribs);
    if (context_ == EGL_NO_CONTEXT) return error(failed("eglCreateContext(OpenGL 3.3 core)"));
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      return error(failed("eglMakeCurrent(EGL_NO_SURFACE)"));
    return load_gl(Backend::Egl, gl_, eglGetProcAddress);
  }

 private:
  static PlayError error(std::string message) { return context_error(Backend::Egl, std::move(message)); }

  EGLDisplay display_;
  bool initialized_ = false;
  EGLContext context_ = EGL_NO_CONTEXT;
  GladGLContext gl_{};
};

struct Candidate {
  std::string label;  // for the error message when every candidate fails
  EGLDisplay display;
};

// EGL devices, Mesa's software device first: goldens are made on llvmpipe, and a GPU's
// rasteriser would not reproduce them.
std::vector<Candidate> device_candidates(std::string& why_none) {
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string =
      reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (!query_devices || !query_device_string) {
    why_none = "eglQueryDevicesEXT is missing";
    return {};
  }
  EGLint n = 0;
  if (!query_devices(0, nullptr, &n) || n <= 0) {
    why_none = n == 0 ? std::string("no EGL device found") : failed("eglQueryDevicesEXT");
    return {};
  }
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(n));
  if (!query_devices(n, devices.data(), &n)) {
    why_none = failed("eglQueryDevicesEXT");
    return {};
  }
  devices.resize(static_cast<std::size_t>(n));
  std::vector<Candidate> software, others;
  for (std::size_t i = 0; i < devices.size(); ++i) {
    const bool is_software =
        has_extension(query_device_string(devices[i], EGL_EXTENSIONS), "EGL_MESA_device_software");
    EGLDisplay d = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (d == EGL_NO_DISPLAY) continue;
    (is_software ? software : others)
        .push_back({"device " + std::to_string(i) + (is_software ? " (software)" : ""), d});
  }
  if (software.empty() && others.empty()) why_none = failed("eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT)");
  software.insert(software.end(), others.begin(), others.end());
  return software;
}

}  // namespace

Result<std::unique_ptr<GlContext>> open_egl_context(const ContextOptions&) {
  // Client extensions are read without a display; NULL means the library has none, and so
  // neither way of getting a display without a window system.
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client)
    return context_error(Backend::Egl,
                         "the EGL library has no client extensions (" + failed("eglQueryString") + ")");

  std::vector<Candidate> candidates;
  std::string reasons;
  if (has_extension(client, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY)
      candidates.push_back({"surfaceless", d});
    else
      reasons = "surfaceless: " + failed("eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA)");
  }
  if (has_extension(client, "EGL_EXT_platform_device") &&
      (has_extension(client, "EGL_EXT_device_enumeration") || has_extension(client, "EGL_EXT_device_base"))) {
    std::string why_none;
    for (auto& c : device_candidates(why_none)) candidates.push_back(std::move(c));
    if (!why_none.empty()) reasons += (reasons.empty() ? "" : "; ") + ("devices: " + why_none);
  }
  if (candidates.empty() && reasons.empty())
    return context_error(Backend::Egl,
                         "the EGL library offers neither EGL_MESA_platform_surfaceless nor "
                         "EGL_EXT_platform_device "
                         "(client extensions: " + (*client ? std::string(client) : std::string("none")) +
                             "); is an EGL vendor library such as Mesa's libegl-mesa0 installed?");

  // The surfaceless platform is tried first; a device only when it fails, so one broken path
  // does not hide a working one. The message keeps every reason.
  for (const Candidate& c : candidates) {
    auto context = std::make_unique<EglContext>(c.display);
    Status s = context->open();
    if (s) return std::unique_ptr<GlContext>(std::move(context));
    reasons += (reasons.empty() ? "" : "; ") + (c.label + ": " + s.error().message);
  }
  return context_error(Backend::Egl, reasons);
}

}  // namespace diorama::play::detail
