// Backend names, dispatch and the headless probe; the backends live in context_*.cpp.
#include "player/gl_context.h"

#include <dlfcn.h>
#include <link.h>

#include <cstring>
#include <string_view>
#include <utility>
#include <vector>

#include "player/context_backends.h"

namespace diorama::play {

const char* backend_name(Backend b) {
  switch (b) {
    case Backend::Egl: return "egl";
    case Backend::OsMesa: return "osmesa";
    case Backend::Glfw: return "glfw";
  }
  return "unknown";
}

std::optional<Backend> parse_backend(const std::string& name) {
  // Exact, lower-case names only: they are command-line values and appear in error messages,
  // so one spelling each keeps scripts and logs greppable.
  for (Backend b : {Backend::Egl, Backend::OsMesa, Backend::Glfw})
    if (name == backend_name(b)) return b;
  return std::nullopt;
}

Result<std::unique_ptr<GlContext>> open_context(Backend backend, const ContextOptions& options) {
  switch (backend) {
    case Backend::Egl: return detail::open_egl_context(options);
    case Backend::OsMesa: return detail::open_osmesa_context(options);
    case Backend::Glfw: return detail::open_glfw_context(options);
  }
  return detail::context_error(backend, "unknown backend");
}

Result<std::unique_ptr<GlContext>> open_headless_context(const ContextOptions& options) {
  auto egl = detail::open_egl_context(options);
  if (egl) return std::move(egl.value());
  auto osmesa = detail::open_osmesa_context(options);
  if (osmesa) return std::move(osmesa.value());
  return PlayError{PlayCode::NoContext, "headless",
                   "no headless OpenGL context: egl: " + egl.error().message +
                       "; osmesa: " + osmesa.error().message};
}

namespace detail {
namespace {

int collect_drivers(dl_phdr_info* info, std::size_t, void* out) {
  const char* name = info->dlpi_name;
  const char* slash = name ? std::strrchr(name, '/') : nullptr;
  if (!slash) return 0;
  const std::string_view file(slash + 1);
  if (file.ends_with("_dri.so") || file.starts_with("libgallium"))
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

}  // namespace

void pin_loaded_drivers() {
  std::vector<std::string> drivers;
  dl_iterate_phdr(collect_drivers, &drivers);  // no dlopen in the callback: it holds the loader lock
  for (const std::string& d : drivers) {
    // NOLOAD only marks what is already mapped; our handle is dropped, the flag stays.
    if (void* h = dlopen(d.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE)) dlclose(h);
  }
}

PlayError context_error(Backend backend, std::string message) {
  return PlayError{PlayCode::NoContext, backend_name(backend), std::move(message)};
}

Status check_gl_version(Backend backend, int glad_version, int profile_mask) {
  if (glad_version == 0)
    return context_error(backend, "the OpenGL functions could not be loaded (glGetString(GL_VERSION) failed)");
  const int major = GLAD_VERSION_MAJOR(glad_version);
  const int minor = GLAD_VERSION_MINOR(glad_version);
  const std::string offered = std::to_string(major) + "." + std::to_string(minor);
  if (major < 3 || (major == 3 && minor < 3))
    return context_error(backend, "OpenGL 3.3 core needed, the driver offers " + offered);
  if ((profile_mask & GL_CONTEXT_CORE_PROFILE_BIT) == 0)
    return context_error(backend,
                         "OpenGL 3.3 core needed, the driver offers " + offered + " without the core profile");
  return Ok{};
}

Status load_gl(Backend backend, GladGLContext& table, GLADloadfunc loader) {
  const int version = gladLoadGLContext(&table, loader);
  GLint mask = 0;
  // GL_CONTEXT_PROFILE_MASK exists from 3.2 on; below that the version check fails first.
  if (version != 0 && table.GetIntegerv) table.GetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
  return check_gl_version(backend, version, mask);
}

}  // namespace detail
}  // namespace diorama::play
