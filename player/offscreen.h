// The framebuffer headless frames are drawn into: an sRGB colour buffer and a depth buffer,
// optionally multisampled and resolved into a single-sampled copy for reading back. EGL and
// OSMesa both draw here, which is why they give the same pixels.
#pragma once

#include <glad/gl.h>

#include "player/frame.h"
#include "player/play_error.h"

namespace diorama::play {

class OffscreenTarget {
 public:
  // `samples` 0 is no multisampling. Fails with PlayCode::Gl when the driver cannot make the
  // framebuffer (size or sample count beyond its limits).
  static Result<OffscreenTarget> create(const GladGLContext& gl, int width, int height, int samples);

  OffscreenTarget(OffscreenTarget&& o) noexcept;
  OffscreenTarget& operator=(OffscreenTarget&&) = delete;
  OffscreenTarget(const OffscreenTarget&) = delete;
  ~OffscreenTarget();

  GLuint draw_framebuffer() const { return samples_ > 0 ? multisample_fbo_ : resolve_fbo_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // Resolves the multisampled buffer if there is one and reads the image back (bottom-up RGBA8,
  // sRGB-encoded) into `frame`, whose storage is reused from one frame to the next.
  void read_back(Frame& frame) const;

  // Copies (and resolves) the image into `framebuffer` of the same size, e.g. a window's (0).
  void blit_to(GLuint framebuffer) const;

 private:
  explicit OffscreenTarget(const GladGLContext& gl) : gl_(&gl) {}
  const GladGLContext* gl_;
  int width_ = 0, height_ = 0, samples_ = 0;
  GLuint resolve_fbo_ = 0, resolve_color_ = 0, resolve_depth_ = 0;
  GLuint multisample_fbo_ = 0, multisample_color_ = 0, multisample_depth_ = 0;
};

}  // namespace diorama::play
