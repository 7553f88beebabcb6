// Small GL helpers shared by the renderer's files.
#pragma once

#include <string>

#include <glad/gl.h>

namespace diorama::play {

// "GL_OUT_OF_MEMORY (0x0505)" and the like, for messages.
std::string gl_error_name(GLenum error);

}  // namespace diorama::play
