// Internal to the context library: one factory per backend, and the checks they share. The
// player reaches them only through gl_context.h; tests may include this header to check the
// version policy without a driver that lacks 3.3.
#pragma once

#include <memory>
#include <string>

#include "player/gl_context.h"

namespace diorama::play::detail {

Result<std::unique_ptr<GlContext>> open_egl_context(const ContextOptions& options);
Result<std::unique_ptr<GlContext>> open_osmesa_context(const ContextOptions& options);
Result<std::unique_ptr<GlContext>> open_glfw_context(const ContextOptions& options);

// The error every backend reports: code NoContext, `where` the backend's name.
PlayError context_error(Backend backend, std::string message);

// Decides whether a context is good enough: `glad_version` is what gladLoadGLContext returned
// (0 when it could not even read GL_VERSION), `profile_mask` the GL_CONTEXT_PROFILE_MASK value.
// Needs 3.3 or later with the core bit set.
Status check_gl_version(Backend backend, int glad_version, int profile_mask);

// Loads `table` through `loader` from the context current on this thread and applies
// check_gl_version to it.
Status load_gl(Backend backend, GladGLContext& table, GLADloadfunc loader);

// Mesa's EGL and GLX unload the DRI driver (swrast_dri.so, or libgallium in later Mesa) when
// the display is terminated, while memory that the driver's own globals still point to stays
// allocated (Mesa 22.3, after any draw). LeakSanitizer then reports that memory as leaked from
// an unknown module, which no suppression can name, in every sanitizer run of the tests and
// of the player. Marking the loaded drivers RTLD_NODELETE keeps them mapped until exit, so the
// memory stays reachable; it also spares a reload of the driver for a later context. Call it
// once the backend has loaded its driver.
void pin_loaded_drivers();

}  // namespace diorama::play::detail
