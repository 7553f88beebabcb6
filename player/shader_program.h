// Building GLSL programs from the shaders embedded in the binary. Each source is compiled
// with a `#version 330 core` line and the caller's defines in front of it.
#pragma once

#include <string>
#include <string_view>

#include <glad/gl.h>

#include "player/play_error.h"

namespace diorama::play {

struct ShaderSource {
  std::string_view name;  // e.g. "player/shaders/shading.frag", for messages
  std::string_view text;
};

// A linked program; deleted with the GL table it was made with.
class ShaderProgram {
 public:
  // `defines` is inserted after the #version line, e.g. "#define SHADING 2\n". A compile or
  // link failure is PlayCode::Gl with the driver's log, naming the shader and the defines.
  static Result<ShaderProgram> build(const GladGLContext& gl, const ShaderSource& vertex,
                                     const ShaderSource& fragment, std::string_view defines);

  ShaderProgram(ShaderProgram&& o) noexcept : gl_(o.gl_), id_(o.id_) { o.id_ = 0; }
  ShaderProgram& operator=(ShaderProgram&&) = delete;
  ShaderProgram(const ShaderProgram&) = delete;
  ~ShaderProgram();

  GLuint id() const { return id_; }
  // -1 when the program has no active uniform of that name (setting it is then a no-op in GL).
  GLint uniform(const char* name) const;

 private:
  ShaderProgram(const GladGLContext& gl, GLuint id) : gl_(&gl), id_(id) {}
  const GladGLContext* gl_;
  GLuint id_;
};

}  // namespace diorama::play
