#include "compiler/glsl/custom_shader.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <string_view>

#include <utf8.h>

namespace diorama {
namespace {

constexpr std::string_view kRequired[] = {"vec3 shade(Surface s)"};

bool is_ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// 1-based line and column of byte `at` of `text`.
SourceLoc place(const std::string& file, std::string_view text, std::size_t at) {
  SourceLoc l{file, 1, 1};
  for (std::size_t i = 0; i < at && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++l.line;
      l.column = 1;
    } else {
      ++l.column;
    }
  }
  return l;
}

// A preprocessor directive the program reserves: its name after '#', else empty.
std::string_view reserved_directive(std::string_view line) {
  std::size_t i = 0;
  while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
  if (i == line.size() || line[i] != '#') return {};
  ++i;
  while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
  std::size_t end = i;
  while (end < line.size() && is_ident_char(line[end])) ++end;
  const std::string_view name = line.substr(i, end - i);
  return name == "version" || name == "line" ? name : std::string_view{};
}

// What makes the text unusable before glslang sees it, each reported at its place: a NUL
// (GLSL text cannot hold one, and the driver's API would cut the source there), bytes that
// are not UTF-8, and the directives the program's assembly owns.
bool usable_text(std::string_view text, const std::string& file, Diagnostics& diags) {
  bool ok = true;
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
    diags.error(Code::ShaderText, place(file, text, nul), "the shader holds a NUL byte; GLSL source is text");
    ok = false;
  }
  if (const auto bad = utf8::find_invalid(text.begin(), text.end()); bad != text.end()) {
    diags.error(Code::ShaderText, place(file, text, static_cast<std::size_t>(bad - text.begin())),
                "the shader is not valid UTF-8 here; save it as UTF-8 (or ASCII) text");
    ok = false;
  }
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view name = reserved_directive(text.substr(start, end - start));
    if (name == "version") {
      diags.error(Code::ShaderText, place(file, text, start),
                  "a custom shader has no #version: the program it is part of starts with #version 330 core");
      ok = false;
    } else if (name == "line") {
      diags.error(Code::ShaderText, place(file, text, start),
                  "a custom shader may not use #line: the compiler uses it to report errors at this file's lines");
      ok = false;
    }
    start = end + 1;
  }
  return ok;
}

}  // namespace

std::vector<shading::UniformDecl> uniform_decls(const ShaderDesc& shader) {
  std::vector<shading::UniformDecl> out;
  out.reserve(shader.uniforms.size());
  for (const ParamDesc& u : shader.uniforms) out.push_back({u.name, u.type});
  return out;
}

std::vector<std::string> taken_uniform_names() {
  shading::ProgramKey key;
  key.shading = pack::Shading::Custom;
  const shading::CustomShader none{"", "", {}};
  const shading::ProgramText text = shading::assemble(key, &none);
  std::set<std::string> names;
  for (const std::string* part : {&text.vertex, &text.fragment}) {
    const std::string& s = *part;
    for (std::size_t i = 0; i < s.size();) {
      if (!is_ident_char(s[i]) || (i > 0 && is_ident_char(s[i - 1]))) {
        ++i;
        continue;
      }
      std::size_t end = i;
      while (end < s.size() && is_ident_char(s[end])) ++end;
      const std::string word = s.substr(i, end - i);
      if (word.starts_with("u_") || word.starts_with("sample_")) names.insert(word);
      i = end;
    }
  }
  return {names.begin(), names.end()};
}

std::optional<std::string> load_custom_shader(const GlslFrontEnd& front_end, const SceneDesc& scene,
                                              const MaterialDesc& m, const PathPolicy& policy,
                                              Diagnostics& diags) {
  const ShaderDesc& shader = *m.shader;
  PathPolicy capped = policy;
  capped.max_file_bytes = std::min(policy.max_file_bytes, kMaxShaderBytes);
  const std::string what = "material '" + m.name + "': shader";
  const auto resolved = resolve_file(capped, scene.root, shader.file, shader.file_loc, what, diags);
  if (!resolved) return std::nullopt;
  const auto bytes = read_resolved(capped, *resolved, shader.file_loc, diags);
  if (!bytes) return std::nullopt;
  std::string source(bytes->begin(), bytes->end());
  // Messages name the file as the author reaches it: the scene's folder as the scene was
  // given on the command line, then the path the scene writes.
  const std::string file = (scene.file.parent_path() / shader.file).lexically_normal().string();
  const auto note = [&] { diags.note(shader.file_loc, "in the shader of material '" + m.name + "'"); };
  if (!usable_text(source, file, diags)) {
    note();
    return std::nullopt;
  }

  // Every program the player may draw the material's surface with: its alpha mode and texture-
  // coordinate generation as set, one vertex path for rigid parts drawn instanced, one for the
  // rest. The shadow and outline passes do not run the author's code.
  const std::vector<shading::UniformDecl> uniforms = uniform_decls(shader);
  const shading::CustomShader custom{shader.file, source, uniforms};
  for (const bool instanced : {false, true}) {
    shading::ProgramKey key;
    key.shading = pack::Shading::Custom;
    key.instanced = instanced;
    key.pass = shading::Pass::Color;
    key.texgen = m.texgen;
    key.alpha = m.alpha_mode;
    const shading::ProgramText text = shading::assemble(key, &custom);
    const GlslCheckResult result = check_glsl_program(front_end, text.vertex, text.fragment, kRequired);
    if (result.ok()) continue;
    // The author's code is the same in every variant: the first one's errors are all there is.
    for (const GlslError& e : result.errors) diags.error(Code::ShaderCompile, {file, e.line, e.column}, e.message);
    note();
    return std::nullopt;
  }
  return source;
}

}  // namespace diorama
