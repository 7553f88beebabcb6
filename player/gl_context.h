// The one interface between the player and the ways it can get an OpenGL context: a GLFW
// window, EGL without any surface, or OSMesa. The renderer never sees which one it runs on;
// it only receives the loaded GL function table.
//
// Contract for every backend:
//  - the context is OpenGL 3.3 core profile or a later core version, current on the calling
//    thread from creation until destruction, and its GL table is loaded through glad;
//  - headless backends (EGL, OSMesa) have no usable default framebuffer: the renderer draws
//    into its own framebuffer object and sets its own viewport, so both produce the same
//    pixels from the same commands;
//  - a window backend's default framebuffer is sRGB-capable and sized by framebuffer_size();
//  - at most one GlContext exists at a time in a process: EGL displays and GLFW's library
//    state are per process, and each context tears them down when it is destroyed. Opening
//    one after another is fine.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <glad/gl.h>

#include "player/play_error.h"

namespace diorama::play {

enum class Backend { Egl, OsMesa, Glfw };

const char* backend_name(Backend b);  // "egl", "osmesa", "glfw"
std::optional<Backend> parse_backend(const std::string& name);

struct ContextOptions {
  int width = 1280;         // Glfw: window size; headless backends ignore it
  int height = 720;
  bool fullscreen = false;  // Glfw: the primary monitor at its current mode
  bool vsync = true;        // Glfw: swap interval 1
  std::string title = "diorama-play";
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  virtual Backend backend() const = 0;
  virtual const GladGLContext& gl() const = 0;
  virtual bool has_window() const = 0;

  // Window backends only; headless ones do nothing and never ask to quit.
  virtual void present() {}                      // swap buffers
  virtual bool poll_events() { return true; }    // false once the user closed the window or pressed ESC
  virtual void framebuffer_size(int& w, int& h) const { w = h = 0; }

 protected:
  GlContext() = default;
};

// Opens the given backend. Errors have code NoContext, `where` the backend's name and a
// message saying which call failed and why.
Result<std::unique_ptr<GlContext>> open_context(Backend backend, const ContextOptions& options);

// Headless probing: EGL (surfaceless, then an EGL device) first, then OSMesa. On failure the
// error has `where` "headless" and lists why each backend failed.
Result<std::unique_ptr<GlContext>> open_headless_context(const ContextOptions& options);

}  // namespace diorama::play
