// Building GL programs from the complete texts shading/program_source.h assembles.
#pragma once

#include <string>
#include <string_view>

#include <glad/gl.h>

#include "player/play_error.h"
#include "shading/program_source.h"

namespace diorama::play {

// A linked program; deleted with the GL table it was made with.
class ShaderProgram {
 public:
  // A compile or link failure is PlayCode::Gl with the driver's log, naming the program.
  static Result<ShaderProgram> build(const GladGLContext& gl, const shading::ProgramText& text);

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
