// The GLSL programs the player draws with, assembled from the catalogue and the files under
// shading/glsl/. The player compiles exactly these texts, and the compiler checks a custom
// shader by assembling the same program around it, so a pack can never hold a shader that is
// checked against one program and drawn in another.
//
// A fragment program is, in order (docs/custom-shaders.md documents what a shading function
// may use):
//   #version 330 core
//   the shared constants (catalogue.h glsl_constants()) and the key's feature defines
//   surface.glsl: the Surface struct, the record uniforms, lights, ambient, environment
//   the parameter block's uniforms: u_<name> for each parameter (textures: sampler2D u_<name>,
//     bool u_has_<name>, vec3 u_<name>_uv0 / _uv1 (the uv transform's rows) and
//     vec4 sample_<name>(Surface s), which is vec4(1) when the texture is not set)
//   the model's file, or the author's shader: `vec3 shade(Surface s)`, the outgoing radiance
//     before emission
//   main.frag: builds the Surface, calls shade(), adds emission, applies the alpha mode
// Each part starts with a #line directive. The author's code is GLSL source-string number
// kAuthorSourceString from line 1, so a driver's or glslang's "1:LINE" is the author's line;
// everything generated or built in is source string 0.
#pragma once

#include <compare>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "pack/pack_format.h"

namespace diorama::shading {

inline constexpr int kAuthorSourceString = 1;

// Which pass a program draws (the renderer's passes, docs/rendering.md).
enum class Pass : std::uint32_t {
  Color = 0,        // the lit surface (opaque, masked and blended parts)
  ShadowDepth = 1,  // depth only, from a light (alpha-masked parts discard as in Color)
  OutlineHull = 2,  // the inverted hull: back faces pushed out along the normal, flat colour
  OutlineEdges = 3,  // the screen-space outline's input: each opaque part's normal, distance, outline
};
inline constexpr std::uint32_t kPassCount = 4;

// Everything that selects a distinct program. Materials that agree on all of it share one.
struct ProgramKey {
  pack::Shading shading = pack::Shading::Lambert;
  bool instanced = false;  // rigid parts, matrices per instance (VERTEX_INSTANCED)
  Pass pass = Pass::Color;
  pack::TexGen texgen = pack::TexGen::None;
  pack::AlphaMode alpha = pack::AlphaMode::Opaque;
  std::uint32_t shader = pack::kNone;  // Custom: the pack's ShaderRecord index
  auto operator<=>(const ProgramKey&) const = default;
};

// A uniform of a custom shader, as the scene declares it (the uniform is u_<name>).
struct UniformDecl {
  std::string_view name;
  pack::ParamType type;
};

struct CustomShader {
  std::string_view file;    // as the scene names it, for messages
  std::string_view source;  // the author's GLSL: defines `vec3 shade(Surface s)`
  std::span<const UniformDecl> uniforms;
};

struct ProgramText {
  std::string label;     // e.g. "cook_torrance (instanced, color pass)", for messages
  std::string vertex;    // complete, from #version
  std::string fragment;  // complete, from #version
};

// The program for `key`. `custom` is required for Shading::Custom and ignored otherwise.
ProgramText assemble(const ProgramKey& key, const CustomShader* custom = nullptr);

// The sky's program for a pack::SkyKind value.
ProgramText assemble_sky(std::uint32_t sky_kind);

// The screen-space outline's full-screen pass (outline_screen.frag): reads the OutlineEdges
// pass's two targets and draws each outlined part's colour where depth or normal changes.
ProgramText assemble_outline_screen();

// The text of an embedded file under shading/glsl/ ("mesh.vert", "models/toon.glsl"), or
// empty when there is none.
std::string_view glsl_file(std::string_view name);

// The GLSL declarations of one parameter's uniforms (see above), for the block's parameters.
std::string uniform_declarations(std::string_view name, pack::ParamType type);

}  // namespace diorama::shading
