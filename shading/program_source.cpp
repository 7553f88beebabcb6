#include "shading/program_source.h"

#include <algorithm>

#include "shading/catalogue.h"
#include "shading/glsl_files.h"

namespace diorama::shading {
namespace {

constexpr std::string_view kVersion = "#version 330 core\n";

std::string_view pass_name(Pass p) {
  switch (p) {
    case Pass::Color: return "color";
    case Pass::ShadowDepth: return "shadow depth";
    case Pass::OutlineHull: return "outline hull";
    case Pass::OutlineEdges: return "outline edges";
  }
  return "?";
}

std::string_view pass_define(Pass p) {
  switch (p) {
    case Pass::Color: return "PASS_COLOR";
    case Pass::ShadowDepth: return "PASS_SHADOW_DEPTH";
    case Pass::OutlineHull: return "PASS_OUTLINE_HULL";
    case Pass::OutlineEdges: return "PASS_OUTLINE_EDGES";
  }
  return "PASS_COLOR";
}

// Each embedded file behind a comment naming it and "#line 1 0", so a driver's message gives
// the line in that file.
std::string file_part(std::string_view name) {
  std::string s = "// ---- shading/glsl/";
  s += name;
  s += "\n#line 1 0\n";
  s += glsl_file(name);
  if (!s.empty() && s.back() != '\n') s += '\n';
  return s;
}

std::string header(const ProgramKey& key) {
  std::string s(kVersion);
  s += glsl_constants();
  s += "#define ";
  s += pass_define(key.pass);
  s += " 1\n";
  if (key.instanced) s += "#define VERTEX_INSTANCED 1\n";
  s += "#define TEXGEN " + std::to_string(static_cast<std::uint32_t>(key.texgen)) + "\n";
  s += "#define ALPHA_MODE " + std::to_string(static_cast<std::uint32_t>(key.alpha)) + "\n";
  std::string upper(model(key.shading).name);
  std::transform(upper.begin(), upper.end(), upper.begin(), [](char c) { return c >= 'a' && c <= 'z' ? char(c - 32) : c; });
  s += "#define SHADING_" + upper + " 1\n";
  return s;
}

// Every library file (glsl/lib/), in name order: helpers any model or custom shader may call.
std::string library_parts() {
  std::string s;
  for (const auto& f : embedded::kGlslFiles) {
    if (f.name.starts_with("lib/")) s += file_part(f.name);
  }
  return s;
}

std::string block_declarations(const ModelSpec& m, const CustomShader* custom) {
  std::string s = "// ---- the parameter block\n";
  for (const ParamSpec& p : m.params) {
    if (p.storage == Storage::Block) s += uniform_declarations(p.name, p.type);
  }
  for (const ParamSpec& p : common_params()) s += uniform_declarations(p.name, p.type);
  if (custom != nullptr) {
    for (const UniformDecl& u : custom->uniforms) s += uniform_declarations(u.name, u.type);
  }
  return s;
}

}  // namespace

std::string_view glsl_file(std::string_view name) {
  for (const auto& f : embedded::kGlslFiles) {
    if (f.name == name) return f.text;
  }
  return {};
}

std::string uniform_declarations(std::string_view name, pack::ParamType type) {
  const std::string n(name);
  switch (type) {
    case pack::ParamType::Float: return "uniform float u_" + n + ";\n";
    case pack::ParamType::Vec2: return "uniform vec2 u_" + n + ";\n";
    case pack::ParamType::Vec3:
    case pack::ParamType::Color: return "uniform vec3 u_" + n + ";\n";
    case pack::ParamType::Vec4: return "uniform vec4 u_" + n + ";\n";
    case pack::ParamType::Choice: return "uniform int u_" + n + ";\n";
    case pack::ParamType::Texture:
      // The texture's own uv transform applies to the raw coordinates, as glTF's
      // KHR_texture_transform does per texture.
      return "uniform sampler2D u_" + n + ";\nuniform bool u_has_" + n + ";\nuniform vec3 u_" + n +
             "_uv0;\nuniform vec3 u_" + n + "_uv1;\nvec4 sample_" + n + "(Surface s) {\n  if (!u_has_" + n +
             ") return vec4(1.0);\n#if TEXGEN == TEXGEN_NONE\n  vec3 t = vec3(s.texcoord, 1.0);\n  return texture(u_" + n +
             ", vec2(dot(u_" + n + "_uv0, t), dot(u_" + n + "_uv1, t)));\n#else\n  return texgen_texture(u_" + n +
             ", u_" + n + "_uv0, u_" + n + "_uv1);\n#endif\n}\n";
  }
  return {};
}

ProgramText assemble(const ProgramKey& key, const CustomShader* custom) {
  const ModelSpec& m = model(key.shading);
  const bool is_custom = key.shading == pack::Shading::Custom;
  ProgramText out;
  out.label = std::string(m.name) + (key.instanced ? " (instanced, " : " (") + std::string(pass_name(key.pass)) + " pass)";
  if (is_custom && custom != nullptr) out.label += " with " + std::string(custom->file);

  const std::string head = header(key);
  out.vertex = head + file_part("mesh.vert");

  switch (key.pass) {
    case Pass::ShadowDepth:
      out.fragment = head + file_part("depth.frag");
      break;
    case Pass::OutlineHull:
      out.fragment = head + file_part("outline.frag");
      break;
    case Pass::OutlineEdges:
      out.fragment = head + file_part("outline_edges.frag");
      break;
    case Pass::Color: {
      out.fragment = head + file_part("surface.glsl") + block_declarations(m, is_custom ? custom : nullptr) +
                     library_parts();
      if (is_custom) {
        out.fragment += "#line 1 " + std::to_string(kAuthorSourceString) + "\n";
        if (custom != nullptr) out.fragment += custom->source;
        out.fragment += "\n";
      } else {
        out.fragment += file_part(m.glsl);
      }
      out.fragment += file_part("main.frag");
      break;
    }
  }
  return out;
}

ProgramText assemble_sky(std::uint32_t sky_kind) {
  ProgramText out;
  out.label = "sky";
  std::string head(kVersion);
  head += glsl_constants();
  head += "#define SKY " + std::to_string(sky_kind) + "\n";
  out.vertex = head + file_part("sky.vert");
  out.fragment = head + file_part("sky.frag");
  return out;
}

ProgramText assemble_outline_screen() {
  ProgramText out;
  out.label = "screen-space outline";
  std::string head(kVersion);
  head += glsl_constants();
  out.vertex = head + file_part("outline_screen.vert");
  out.fragment = head + file_part("outline_screen.frag");
  return out;
}

}  // namespace diorama::shading
