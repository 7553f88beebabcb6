#include "player/offscreen.h"

#include <string>
#include <utility>

#include "player/gl_util.h"

namespace diorama::play {

namespace {

// Colour and depth renderbuffers attached to a new framebuffer; returns the completeness status.
GLenum make_framebuffer(const GladGLContext& gl, int w, int h, int samples, GLuint& fbo, GLuint& color, GLuint& depth) {
  gl.GenFramebuffers(1, &fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.GenRenderbuffers(1, &color);
  gl.BindRenderbuffer(GL_RENDERBUFFER, color);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_SRGB8_ALPHA8, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  gl.GenRenderbuffers(1, &depth);
  gl.BindRenderbuffer(GL_RENDERBUFFER, depth);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  return status;
}

}  // namespace

Result<OffscreenTarget> OffscreenTarget::create(const GladGLContext& gl, int width, int height, int samples) {
  OffscreenTarget t(gl);
  t.width_ = width;
  t.height_ = height;
  t.samples_ = samples;
  GLint max_size = 0, max_samples = 0;
  gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width > max_size || height > max_size) {
    return PlayError{PlayCode::Gl, "--size", size + " is larger than this driver's limit of " + std::to_string(max_size)};
  }
  if (samples > max_samples) {
    return PlayError{PlayCode::Gl, "--msaa", std::to_string(samples) + " samples asked for; this driver offers at most " +
                                                 std::to_string(max_samples)};
  }
  while (gl.GetError() != GL_NO_ERROR) {
  }
  GLenum status = make_framebuffer(gl, width, height, 0, t.resolve_fbo_, t.resolve_color_, t.resolve_depth_);
  if (status == GL_FRAMEBUFFER_COMPLETE && samples > 0) {
    status = make_framebuffer(gl, width, height, samples, t.multisample_fbo_, t.multisample_color_, t.multisample_depth_);
  }
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    return PlayError{PlayCode::Gl, "framebuffer", "a " + size + " sRGB framebuffer is incomplete (status " +
                                                      gl_error_name(status) + ")"};
  }
  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
    return PlayError{PlayCode::Gl, "framebuffer", "OpenGL reported " + gl_error_name(e) + " creating a " + size + " framebuffer"};
  }
  return t;
}

OffscreenTarget::OffscreenTarget(OffscreenTarget&& o) noexcept
    : gl_(o.gl_), width_(o.width_), height_(o.height_), samples_(o.samples_),
      resolve_fbo_(std::exchange(o.resolve_fbo_, 0)), resolve_color_(std::exchange(o.resolve_color_, 0)),
      resolve_depth_(std::exchange(o.resolve_depth_, 0)), multisample_fbo_(std::exchange(o.multisample_fbo_, 0)),
      multisample_color_(std::exchange(o.multisample_color_, 0)),
      multisample_depth_(std::exchange(o.multisample_depth_, 0)) {}

OffscreenTarget::~OffscreenTarget() {
  const GLuint fbos[] = {resolve_fbo_, multisample_fbo_};
  const GLuint rbs[] = {resolve_color_, resolve_depth_, multisample_color_, multisample_depth_};
  for (GLuint f : fbos) if (f) gl_->DeleteFramebuffers(1, &f);
  for (GLuint r : rbs) if (r) gl_->DeleteRenderbuffers(1, &r);
}

void OffscreenTarget::blit_to(GLuint framebuffer) const {
  gl_->BindFramebuffer(GL_READ_FRAMEBUFFER, draw_framebuffer());
  gl_->BindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
  gl_->BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl_->BindFramebuffer(GL_FRAMEBUFFER, 0);
}

void OffscreenTarget::read_back(Frame& f) const {
  const GladGLContext& gl = *gl_;
  if (samples_ > 0) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, multisample_fbo_);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
    gl.BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  f.width = width_;
  f.height = height_;
  f.rgba.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 4);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, f.rgba.data());
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace diorama::play
