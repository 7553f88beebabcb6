// The custom-shader stage: a material with `shading: custom` names its own GLSL file
// (docs/custom-shaders.md). This reads the file, refuses what is not usable GLSL text, places
// it in the exact programs the player will draw the material with (shading/program_source.h)
// and checks them with glslang (compiler/glsl/glsl_check.h), reporting every error at the author's
// file, line and column, with a note at the material's `shader:` in the scene.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "compiler/base/diagnostics.h"
#include "compiler/glsl/glsl_check.h"
#include "compiler/base/paths.h"
#include "compiler/scene/scene.h"
#include "shading/program_source.h"

namespace diorama {

// The largest shader file the compiler reads: a shading function is a page or two; anything
// near this is not one.
inline constexpr std::uint64_t kMaxShaderBytes = 1u << 20;

// The uniform declarations of a material's custom shader, in the order the scene gives them:
// the compiler checks, and the player compiles, the program these declare.
std::vector<shading::UniformDecl> uniform_decls(const ShaderDesc& shader);

// Names a custom shader's uniform may not take because the program around it already uses
// u_<name> (or, for a texture, one of u_has_<name>, u_<name>_uv0/_uv1, sample_<name>): every
// identifier of the custom model's program, with no uniforms of its own. Sorted.
std::vector<std::string> taken_uniform_names();

// The checked source of material `m`'s shader (m.shader must be set), or nullopt after
// reporting why not: E02xx for the file, E0451 for text that is not usable GLSL, E0450 for
// each compile or link error of its programs.
std::optional<std::string> load_custom_shader(const GlslFrontEnd& front_end, const SceneDesc& scene,
                                              const MaterialDesc& m, const PathPolicy& policy,
                                              Diagnostics& diags);

}  // namespace diorama
