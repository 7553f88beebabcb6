// A GLSL front-end check of a whole program, as the player will compile it, with glslang: both
// stages compile and link as desktop GLSL 3.30 core for OpenGL (not Vulkan, not SPIR-V), and
// every error is mapped back to the author's shader file, so a scene author reads
// "stripes.glsl:4:10" and never the driver's text about a generated file.
//
// The contract with whoever assembles the program (shading/program_source.h):
// - each stage's text starts with `#version 330 core`;
// - the author's code is introduced by `#line 1 1` (source-string number 1 is the author's
//   file, and its first line is line 1) and left with `#line N 0` (string 0 is generated code);
// - the author's code itself contains no `#line` (that would break the mapping; it is reported
//   at the author's line as an error of its own).
// An error glslang reports in string 1 is at the author's line, with the column of the quoted
// token on that line (1 when the token is not on it). An error in string 0, or a link error,
// is either a function the author had to provide and did not (reported at the author's line 1,
// naming the function's signature), a name of the author's that clashes with generated code
// (at the author's first line using it), or our own bug (at line 1, saying so).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace diorama {

// glslang's process-wide tables (InitializeProcess / FinalizeProcess). The caller owns one for
// as long as it checks programs, and passes it to every check so none can run without it.
// glslang counts its clients, so two alive at once are fine; neither copies nor moves.
class GlslFrontEnd {
 public:
  GlslFrontEnd();
  ~GlslFrontEnd();
  GlslFrontEnd(const GlslFrontEnd&) = delete;
  GlslFrontEnd& operator=(const GlslFrontEnd&) = delete;
};

// One error, at the author's file: line and column 1-based (both at least 1).
struct GlslError {
  int line = 1;
  int column = 1;
  std::string message;
};

struct GlslCheckResult {
  std::vector<GlslError> errors;  // empty when both stages compile and the program links
  std::string log;                // glslang's own info logs, for a verbose mode or a bug report
  bool ok() const { return errors.empty(); }
};

// Checks `vertex` and `fragment` (the complete texts) compile and link. `required` are the
// signatures of functions the author must define, as the contract documents them (e.g.
// "vec3 shade(Surface s)"); an error about one of them not being there names its signature.
// Never throws for any input text; never prints.
GlslCheckResult check_glsl_program(const GlslFrontEnd& front_end, std::string_view vertex,
                                   std::string_view fragment,
                                   std::span<const std::string_view> required = {});

}  // namespace diorama
