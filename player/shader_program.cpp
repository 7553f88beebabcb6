#include "player/shader_program.h"

#include <vector>

namespace diorama::play {

namespace {

std::string info_log(const GladGLContext& gl, GLuint object, bool is_program) {
  GLint length = 0;
  if (is_program) gl.GetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  else gl.GetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  if (length <= 1) return "(the driver gave no log)";
  std::vector<char> log(static_cast<std::size_t>(length));
  if (is_program) gl.GetProgramInfoLog(object, length, nullptr, log.data());
  else gl.GetShaderInfoLog(object, length, nullptr, log.data());
  std::string text(log.data());
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

Result<GLuint> compile(const GladGLContext& gl, GLenum stage, const std::string& text, const std::string& label) {
  const GLuint shader = gl.CreateShader(stage);
  const char* ptr = text.c_str();
  const GLint len = static_cast<GLint>(text.size());
  gl.ShaderSource(shader, 1, &ptr, &len);
  gl.CompileShader(shader);
  GLint ok = GL_FALSE;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string log = info_log(gl, shader, false);
    gl.DeleteShader(shader);
    return PlayError{PlayCode::Gl, label + (stage == GL_VERTEX_SHADER ? " vertex shader" : " fragment shader"),
                     "shader does not compile: " + log};
  }
  return shader;
}

}  // namespace

Result<ShaderProgram> ShaderProgram::build(const GladGLContext& gl, const shading::ProgramText& text) {
  auto vs = compile(gl, GL_VERTEX_SHADER, text.vertex, text.label);
  if (!vs) return vs.error();
  auto fs = compile(gl, GL_FRAGMENT_SHADER, text.fragment, text.label);
  if (!fs) {
    gl.DeleteShader(*vs);
    return fs.error();
  }
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, *vs);
  gl.AttachShader(program, *fs);
  gl.LinkProgram(program);
  gl.DeleteShader(*vs);  // flagged for deletion; freed with the program
  gl.DeleteShader(*fs);
  GLint ok = GL_FALSE;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string log = info_log(gl, program, true);
    gl.DeleteProgram(program);
    return PlayError{PlayCode::Gl, text.label, "program does not link: " + log};
  }
  return ShaderProgram(gl, program);
}

ShaderProgram::~ShaderProgram() {
  if (id_ != 0) gl_->DeleteProgram(id_);
}

GLint ShaderProgram::uniform(const char* name) const { return gl_->GetUniformLocation(id_, name); }

}  // namespace diorama::play
