// raw-gl-floor: the floor the player's frame times are measured against. One straight-line
// program that draws a pack's entities with the player's own shaders, uniforms and GL state
// into a 1280x720 sRGB framebuffer and reads every frame back, as diorama-play does headless,
// but with the least GL work that gives the same image: uniform locations looked up once,
// the camera, lights and sky set once per program, only the per-draw uniforms set per frame,
// and only the shading models the pack uses compiled. It shares the pack reader and the
// posing math with the player (diorama_pack, diorama_pose) and no GL code.
//
// usage: raw-gl-floor PACK [--frames N] [--png FRAME0.png] [--player-uniforms]
//   --frames N         frames to draw, frame n at scene time n / frame_rate (default 300)
//   --png PATH         write frame 0 as an RGB PNG, as diorama-play writes it, for diorama-diff
//   --player-uniforms  set uniforms the way player/renderer.cpp does: every location looked
//                      up by name at every use, the scene's uniforms set again every frame
// Prints the time from main() to frame 0's pixels in memory, and the mean and median time
// per frame (draw + glReadPixels) over frames 2..N, with the part of it spent issuing the GL
// calls (llvmpipe rasterises when glReadPixels flushes).

// stb_image_write compiled in Debian's libstb, as diorama-play uses it: frame 0 costs both the
// same to encode.
#include <stb/stb_image_write.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <glad/gl.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "common/atomic_write.h"
#include "pack/pack_reader.h"
#include "pack/pack_streams.h"
#include "player/camera.h"
#include "player/pose.h"
#include "shading/catalogue.h"
#include "shading/program_source.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace pack = diorama::pack;

constexpr int kWidth = 1280;
constexpr int kHeight = 720;
constexpr std::size_t kMaxLights = diorama::shading::kMaxLights;  // MAX_LIGHTS in surface.glsl
constexpr GLint kDiffuseUnit = diorama::shading::kDiffuseUnit;    // the catalogue's units, as the player
constexpr GLint kEnvironmentUnit = diorama::shading::kEnvironmentUnit;
constexpr GLint kIblSpecularUnit = diorama::shading::kIblSpecularUnit;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Args {
  std::string pack_path;
  int frames = 300;
  std::string png;
  bool player_uniforms = false;
};

// An empty string is success; anything else is the sentence main() prints.
using Error = std::string;

Error parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--frames" && has_value) {
      const std::string_view v = argv[++i];
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), a.frames);
      if (v.empty() || ec != std::errc() || end != v.data() + v.size() || a.frames < 1)
        return "--frames: '" + std::string(v) + "' is not a whole number >= 1";
    } else if (arg == "--png" && has_value) {
      a.png = argv[++i];
    } else if (arg == "--player-uniforms") {
      a.player_uniforms = true;
    } else if (!arg.starts_with("-") && a.pack_path.empty()) {
      a.pack_path = std::string(arg);
    } else {
      return "unexpected argument '" + std::string(arg) + "'";
    }
  }
  if (a.pack_path.empty()) return "no pack given";
  return {};
}

Error read_file(const std::string& path, std::vector<std::uint8_t>& bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return path + ": cannot open";
  const std::streamoff size = in.tellg();
  if (size < 0) return path + ": cannot tell its size";
  bytes.resize(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) return path + ": cannot read";
  return {};
}

// EGL on Mesa's surfaceless platform, the player's first choice (player/context_egl.cpp).
struct Egl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  bool initialized = false;
};

Error egl_failed(const char* call) {
  return std::string(call) + " failed (EGL error 0x" + [] {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04x", static_cast<unsigned>(eglGetError()));
    return std::string(buf);
  }() + ")";
}

Error open_egl(Egl& egl, GladGLContext& gl) {
  egl.display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (egl.display == EGL_NO_DISPLAY) return egl_failed("eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA)");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(egl.display, &major, &minor)) return egl_failed("eglInitialize");
  egl.initialized = true;
  if (!eglBindAPI(EGL_OPENGL_API)) return egl_failed("eglBindAPI");
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(egl.display, config_attribs, &config, 1, &count) || count == 0)
    return egl_failed("eglChooseConfig");
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  egl.context = eglCreateContext(egl.display, config, EGL_NO_CONTEXT, context_attribs);
  if (egl.context == EGL_NO_CONTEXT) return egl_failed("eglCreateContext(OpenGL 3.3 core)");
  if (!eglMakeCurrent(egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl.context))
    return egl_failed("eglMakeCurrent(EGL_NO_SURFACE)");
  const int version = gladLoadGLContext(&gl, eglGetProcAddress);
  if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 33)
    return "the EGL context is not OpenGL 3.3 or later";
  return {};
}

void close_egl(Egl& egl) {
  if (egl.context != EGL_NO_CONTEXT) {
    eglMakeCurrent(egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(egl.display, egl.context);
  }
  if (egl.initialized) eglTerminate(egl.display);
  eglReleaseThread();
}

// The player's exact source text (shading/program_source.h), so both programs compile the
// same bytes and share Mesa's shader cache entries alike.
Error compile_program(const GladGLContext& gl, const diorama::shading::ProgramText& program_text, GLuint& program) {
  GLuint stages[2] = {0, 0};
  const GLenum kinds[2] = {GL_VERTEX_SHADER, GL_FRAGMENT_SHADER};
  const std::string* texts[2] = {&program_text.vertex, &program_text.fragment};
  const std::string& defines = program_text.label + " ";
  for (int i = 0; i < 2; ++i) {
    const std::string& text = *texts[i];
    const char* ptr = text.c_str();
    const GLint len = static_cast<GLint>(text.size());
    stages[i] = gl.CreateShader(kinds[i]);
    gl.ShaderSource(stages[i], 1, &ptr, &len);
    gl.CompileShader(stages[i]);
    GLint ok = GL_FALSE;
    gl.GetShaderiv(stages[i], GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) return "a shader with " + defines + "does not compile";
  }
  program = gl.CreateProgram();
  gl.AttachShader(program, stages[0]);
  gl.AttachShader(program, stages[1]);
  gl.LinkProgram(program);
  gl.DeleteShader(stages[0]);
  gl.DeleteShader(stages[1]);
  GLint ok = GL_FALSE;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) return "the program with " + defines + "does not link";
  return {};
}

// The uniforms that change between draws.
struct DrawLocations {
  GLint model, normal_matrix, diffuse, specular, shininess, reflectivity, has_diffuse_texture;
  GLint emissive, uv_row0, uv_row1;
  GLint texgen_rows, texgen_space, vertex_color, alpha_cutoff, double_sided, outline_color, outline_width;
};

DrawLocations draw_locations(const GladGLContext& gl, GLuint p) {
  return {gl.GetUniformLocation(p, "u_model"),    gl.GetUniformLocation(p, "u_normal_matrix"),
          gl.GetUniformLocation(p, "u_diffuse"),  gl.GetUniformLocation(p, "u_specular"),
          gl.GetUniformLocation(p, "u_shininess"), gl.GetUniformLocation(p, "u_reflectivity"),
          gl.GetUniformLocation(p, "u_has_diffuse_texture"), gl.GetUniformLocation(p, "u_emissive"),
          gl.GetUniformLocation(p, "u_uv_row0"), gl.GetUniformLocation(p, "u_uv_row1"),
          gl.GetUniformLocation(p, "u_texgen_rows[0]"), gl.GetUniformLocation(p, "u_texgen_space"),
          gl.GetUniformLocation(p, "u_vertex_color"), gl.GetUniformLocation(p, "u_alpha_cutoff"),
          gl.GetUniformLocation(p, "u_double_sided"), gl.GetUniformLocation(p, "u_outline_color"),
          gl.GetUniformLocation(p, "u_outline_width")};
}

// One parameter-block uniform of a draw (player/renderer.cpp bind_params): the model's block
// parameters and the common ones, from the material's ParamRecord or the catalogue's default,
// then a custom shader's own uniforms; texture parameters on units from kFirstParamUnit on.
struct ParamBinding {
  pack::ParamType type = pack::ParamType::Float;
  GLint location = -1, has = -1, uv0 = -1, uv1 = -1, unit = 0;
  std::array<float, 4> value{};
  std::uint32_t texture = pack::kNone;
  std::array<float, 6> uv{1, 0, 0, 0, 1, 0};
};

std::vector<ParamBinding> param_bindings(const GladGLContext& gl, GLuint p, const pack::PackView& v,
                                         const pack::MaterialRecord& m) {
  namespace shading = diorama::shading;
  std::vector<ParamBinding> out;
  const auto record = [&](std::string_view name) -> const pack::ParamRecord* {
    for (std::uint32_t i = 0; i < m.param_count; ++i) {
      if (v.str(v.params[m.first_param + i].name) == name) return &v.params[m.first_param + i];
    }
    return nullptr;
  };
  GLint unit = shading::kFirstParamUnit;
  const auto add = [&](std::string_view name, pack::ParamType type, const std::array<float, 4>& fallback) {
    ParamBinding pb;
    pb.type = type;
    const std::string n(name);
    pb.location = gl.GetUniformLocation(p, ("u_" + n).c_str());
    pb.value = fallback;
    if (const pack::ParamRecord* r = record(name); r != nullptr && r->type == static_cast<std::uint32_t>(type)) {
      pb.value = r->value;
      pb.texture = r->texture;
      pb.uv = r->uv_transform;
    }
    if (type == pack::ParamType::Texture) {
      pb.has = gl.GetUniformLocation(p, ("u_has_" + n).c_str());
      pb.uv0 = gl.GetUniformLocation(p, ("u_" + n + "_uv0").c_str());
      pb.uv1 = gl.GetUniformLocation(p, ("u_" + n + "_uv1").c_str());
      if (unit >= shading::kFirstParamUnit + shading::kMaxParamTextures) return;
      pb.unit = unit++;
    }
    out.push_back(pb);
  };
  const shading::ModelSpec& spec = shading::model(static_cast<pack::Shading>(m.shading));
  for (const shading::ParamSpec& ps : spec.params) {
    if (ps.storage == shading::Storage::Block) add(ps.name, ps.type, ps.default_value);
  }
  for (const shading::ParamSpec& ps : shading::common_params()) add(ps.name, ps.type, ps.default_value);
  if (spec.id == pack::Shading::Custom) {
    for (std::uint32_t i = 0; i < m.param_count; ++i) {
      const pack::ParamRecord& r = v.params[m.first_param + i];
      if (shading::find_param(spec, v.str(r.name)) == nullptr)
        add(v.str(r.name), static_cast<pack::ParamType>(r.type), r.value);
    }
  }
  return out;
}

// The program text of a colour-pass key, a custom shader's with its declared uniforms.
diorama::shading::ProgramText program_text(const diorama::shading::ProgramKey& key, const pack::PackView& v,
                                           const pack::MaterialRecord& m) {
  namespace shading = diorama::shading;
  if (key.shading != pack::Shading::Custom || key.pass != shading::Pass::Color) return shading::assemble(key);
  const shading::ModelSpec& custom = shading::model(pack::Shading::Custom);
  std::vector<shading::UniformDecl> uniforms;
  for (std::uint32_t i = 0; i < m.param_count; ++i) {
    const pack::ParamRecord& r = v.params[m.first_param + i];
    if (shading::find_param(custom, v.str(r.name)) == nullptr)
      uniforms.push_back({v.str(r.name), static_cast<pack::ParamType>(r.type)});
  }
  const pack::ShaderRecord& record = v.shaders[key.shader];
  const shading::CustomShader shader{v.str(record.name), v.str(record.source), uniforms};
  return shading::assemble(key, &shader);
}

// The uniforms that are the same for every draw of a shading program; `p` must be in use.
// Looks each one up by name, as player/renderer.cpp does.
void set_scene_uniforms(const GladGLContext& gl, GLuint p, const pack::PackView& v, const glm::mat4& view_projection,
                        const glm::vec3& eye) {
  gl.UniformMatrix4fv(gl.GetUniformLocation(p, "u_view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
  gl.Uniform3fv(gl.GetUniformLocation(p, "u_eye"), 1, glm::value_ptr(eye));
  gl.Uniform3fv(gl.GetUniformLocation(p, "u_ambient_top"), 1, v.scene.ambient_top.data());
  gl.Uniform3fv(gl.GetUniformLocation(p, "u_ambient_bottom"), 1, v.scene.ambient_bottom.data());
  gl.Uniform1i(gl.GetUniformLocation(p, "u_light_count"), static_cast<GLint>(v.lights.size()));
  for (std::size_t i = 0; i < v.lights.size(); ++i) {
    const pack::LightRecord& l = v.lights[i];
    const std::string at = "[" + std::to_string(i) + "]";
    const glm::vec3 radiance = glm::vec3(l.color[0], l.color[1], l.color[2]) * l.intensity;
    gl.Uniform1i(gl.GetUniformLocation(p, ("u_light_kind" + at).c_str()), static_cast<GLint>(l.kind));
    gl.Uniform3fv(gl.GetUniformLocation(p, ("u_light_radiance" + at).c_str()), 1, glm::value_ptr(radiance));
    gl.Uniform3fv(gl.GetUniformLocation(p, ("u_light_position" + at).c_str()), 1, l.position.data());
    gl.Uniform3fv(gl.GetUniformLocation(p, ("u_light_direction" + at).c_str()), 1, l.direction.data());
    gl.Uniform3fv(gl.GetUniformLocation(p, ("u_light_attenuation" + at).c_str()), 1, l.attenuation.data());
    const float to_radians = 3.14159265358979323846f / 180.0f;
    const glm::vec2 spot_cos(std::cos(l.spot_inner_degrees * to_radians), std::cos(l.spot_outer_degrees * to_radians));
    gl.Uniform2fv(gl.GetUniformLocation(p, ("u_light_spot_cos" + at).c_str()), 1, glm::value_ptr(spot_cos));
  }
  // The floor draws no shadow maps (a pack with them is refused): every light has none, and the
  // shadow samplers get their own units, as the player's, or they would clash with unit 0's.
  for (std::size_t i = 0; i < v.lights.size(); ++i)
    gl.Uniform1i(gl.GetUniformLocation(p, ("u_light_shadow[" + std::to_string(i) + "]").c_str()), -1);
  for (int k = 0; k < diorama::shading::kMaxShadowMaps; ++k)
    gl.Uniform1i(gl.GetUniformLocation(p, ("u_shadow_map[" + std::to_string(k) + "]").c_str()),
                 diorama::shading::kFirstShadowUnit + k);
  gl.Uniform1i(gl.GetUniformLocation(p, "u_has_environment"), v.scene.environment != pack::kNone ? 1 : 0);
  const bool ibl = v.scene.ibl_specular != pack::kNone;
  gl.Uniform1i(gl.GetUniformLocation(p, "u_has_ibl"), ibl ? 1 : 0);
  gl.Uniform1i(gl.GetUniformLocation(p, "u_ibl_specular"), kIblSpecularUnit);
  gl.Uniform1f(gl.GetUniformLocation(p, "u_ibl_levels"),
               ibl ? static_cast<float>(v.textures[v.scene.ibl_specular].mip_count) : 1.0f);
  gl.Uniform3fv(gl.GetUniformLocation(p, "u_irradiance_sh"), 9, v.scene.irradiance_sh.data());
  gl.Uniform2f(gl.GetUniformLocation(p, "u_viewport"), float(kWidth), float(kHeight));
  gl.Uniform1i(gl.GetUniformLocation(p, "u_diffuse_texture"), kDiffuseUnit);
  gl.Uniform1i(gl.GetUniformLocation(p, "u_environment"), kEnvironmentUnit);
  // mesh.vert's texture buffers (morphs, joints; unused by rigid draws) must not share unit 0
  // with the 2D diffuse sampler, or every draw is GL_INVALID_OPERATION. Units as the player's.
  gl.Uniform1i(gl.GetUniformLocation(p, "u_morph_deltas"), 2);
  gl.Uniform1i(gl.GetUniformLocation(p, "u_joint_matrices"), 3);
}

void set_sky_uniforms(const GladGLContext& gl, GLuint p, const pack::PackView& v, const glm::mat4& inverse) {
  gl.UniformMatrix4fv(gl.GetUniformLocation(p, "u_inverse_view_projection"), 1, GL_FALSE, glm::value_ptr(inverse));
  gl.Uniform3fv(gl.GetUniformLocation(p, "u_sky_color"), 1, v.scene.sky_color.data());
  gl.Uniform3fv(gl.GetUniformLocation(p, "u_sky_top"), 1, v.scene.sky_top.data());
  gl.Uniform3fv(gl.GetUniformLocation(p, "u_sky_bottom"), 1, v.scene.sky_bottom.data());
  gl.Uniform1i(gl.GetUniformLocation(p, "u_environment"), kEnvironmentUnit);
}

// Texture upload as player/gpu_scene.cpp does it: every level given, filters and wraps set.
GLuint upload_texture(const GladGLContext& gl, const pack::TextureRecord& t, const std::uint8_t* texels) {
  const bool cube = static_cast<pack::TextureKind>(t.kind) == pack::TextureKind::Cube;
  const GLenum target = cube ? GL_TEXTURE_CUBE_MAP : GL_TEXTURE_2D;
  const GLint internal = static_cast<pack::ColorSpace>(t.color_space) == pack::ColorSpace::Srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8;
  static constexpr GLint kWraps[] = {GL_REPEAT, GL_CLAMP_TO_EDGE, GL_MIRRORED_REPEAT};  // pack::Wrap order
  const bool nearest_min = static_cast<pack::Filter>(t.min_filter) == pack::Filter::Nearest;
  const bool nearest_mag = static_cast<pack::Filter>(t.mag_filter) == pack::Filter::Nearest;
  GLuint id = 0;
  gl.GenTextures(1, &id);
  gl.BindTexture(target, id);
  std::size_t at = 0;
  for (std::uint32_t face = 0; face < t.faces; ++face) {
    for (std::uint32_t level = 0; level < t.mip_count; ++level) {
      const std::uint32_t w = std::max(1u, t.width >> level);
      const std::uint32_t h = std::max(1u, t.height >> level);
      gl.TexImage2D(cube ? GL_TEXTURE_CUBE_MAP_POSITIVE_X + face : GL_TEXTURE_2D, static_cast<GLint>(level), internal,
                    static_cast<GLsizei>(w), static_cast<GLsizei>(h), 0, GL_RGBA, GL_UNSIGNED_BYTE, texels + at);
      at += std::size_t{w} * h * 4;
    }
  }
  gl.TexParameteri(target, GL_TEXTURE_BASE_LEVEL, 0);
  gl.TexParameteri(target, GL_TEXTURE_MAX_LEVEL, static_cast<GLint>(t.mip_count - 1));
  gl.TexParameteri(target, GL_TEXTURE_MIN_FILTER, nearest_min ? GL_NEAREST_MIPMAP_LINEAR : GL_LINEAR_MIPMAP_LINEAR);
  gl.TexParameteri(target, GL_TEXTURE_MAG_FILTER, nearest_mag ? GL_NEAREST : GL_LINEAR);
  gl.TexParameteri(target, GL_TEXTURE_WRAP_S, cube ? GL_CLAMP_TO_EDGE : kWraps[t.wrap_s]);
  gl.TexParameteri(target, GL_TEXTURE_WRAP_T, cube ? GL_CLAMP_TO_EDGE : kWraps[t.wrap_t]);
  if (cube) gl.TexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  return id;
}

// One part of one entity, in the player's draw order (shading model, then pack order).
struct DrawItem {
  std::uint32_t entity;
  const pack::PartRecord* part;
  pack::MaterialRecord material;
  diorama::shading::ProgramKey key;  // the colour pass's, every part drawn one by one (not instanced)
  std::size_t program = 0;           // index into the programs
  std::size_t hull = SIZE_MAX;       // the outline hull pass's program, when the material has one
  std::vector<ParamBinding> params;  // the colour program's parameter-block uniforms
};

struct FloorProgram {
  diorama::shading::ProgramKey key;
  GLuint id = 0;
  DrawLocations loc{};
};

// Frame 0 as diorama-play writes it: rows top first, RGB.
Error write_png(const std::string& path, const std::vector<std::uint8_t>& rgba) {
  std::vector<std::uint8_t> rgb(std::size_t{kWidth} * kHeight * 3);
  for (int y = 0; y < kHeight; ++y) {
    const std::uint8_t* src = rgba.data() + std::size_t(kHeight - 1 - y) * kWidth * 4;
    std::uint8_t* dst = rgb.data() + std::size_t(y) * kWidth * 3;
    for (int x = 0; x < kWidth; ++x) std::copy_n(src + x * 4, 3, dst + x * 3);
  }
  std::vector<std::uint8_t> png;
  const auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(context);
    out->insert(out->end(), static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
  };
  if (!stbi_write_png_to_func(append, &png, kWidth, kHeight, 3, rgb.data(), kWidth * 3)) return path + ": cannot encode";
  if (auto written = diorama::write_file_atomically(path, png); !written) return path + ": " + written.error();
  return {};
}

int fail(const Error& e) {
  std::fprintf(stderr, "raw-gl-floor: %s\n", e.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  const auto start = Clock::now();
  Args args;
  if (Error e = parse_args(argc, argv, args); !e.empty()) {
    std::fprintf(stderr, "usage: raw-gl-floor PACK [--frames N] [--png FRAME0.png] [--player-uniforms]\n");
    return fail(e);
  }

  std::vector<std::uint8_t> bytes;
  if (Error e = read_file(args.pack_path, bytes); !e.empty()) return fail(e);
  auto read = pack::read_pack(bytes);
  if (auto* failure = std::get_if<pack::ReadFailure>(&read)) return fail(args.pack_path + ": " + failure->message);
  const pack::PackView& v = std::get<pack::PackView>(read);
  if (v.lights.size() > kMaxLights) return fail("the pack has more lights than shading.frag's MAX_LIGHTS");
  for (const pack::LightRecord& l : v.lights) {
    if (l.shadow != 0) return fail("a light with a shadow map: the floor draws none (bench/shadow_bench.sh times them)");
  }
  const auto loaded = Clock::now();

  Egl egl;
  GladGLContext gl{};
  if (Error e = open_egl(egl, gl); !e.empty()) {
    close_egl(egl);
    return fail(e);
  }
  const auto context_ready = Clock::now();

  // Upload: one vertex and one index buffer, a vertex array per mesh, every texture.
  GLuint buffers[2] = {0, 0};
  gl.GenBuffers(2, buffers);
  gl.BindBuffer(GL_ARRAY_BUFFER, buffers[0]);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.vertex_data.size()), v.vertex_data.data(), GL_STATIC_DRAW);
  std::vector<GLuint> vertex_arrays(v.meshes.size());
  std::vector<bool> has_color(v.meshes.size(), false);
  if (!vertex_arrays.empty()) gl.GenVertexArrays(static_cast<GLsizei>(vertex_arrays.size()), vertex_arrays.data());
  for (std::size_t m = 0; m < v.meshes.size(); ++m) {
    gl.BindVertexArray(vertex_arrays[m]);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[1]);
    if (m == 0) {
      gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.index_data.size()), v.index_data.data(),
                    GL_STATIC_DRAW);
    }
    // Position, Normal, TexCoord set 0, Color and Tangent streams at the player's attribute
    // locations (player/gpu_scene.h); the rigid parts the floor draws read nothing else. A mesh
    // without coordinates reads (0, 0), without colours white, as the player's defaults.
    const pack::MeshRecord& mesh = v.meshes[m];
    const std::pair<pack::StreamSemantic, GLuint> semantics[5] = {
        {pack::StreamSemantic::Position, 0}, {pack::StreamSemantic::Normal, 1}, {pack::StreamSemantic::TexCoord, 2},
        {pack::StreamSemantic::Color, 3}, {pack::StreamSemantic::Tangent, 15}};
    for (const auto& [semantic, a] : semantics) {
      const std::uint32_t k = pack::find_stream(v.streams, mesh.first_stream, mesh.stream_count, semantic);
      if (k == pack::kNone) continue;
      if (semantic == pack::StreamSemantic::Color) has_color[m] = true;
      const auto format = static_cast<pack::ComponentType>(v.streams[k].format);
      if (format != pack::ComponentType::Float32) return fail("a vertex stream that is not float: the floor reads only those");
      gl.EnableVertexAttribArray(a);
      gl.VertexAttribPointer(a, static_cast<GLint>(v.streams[k].components), GL_FLOAT, GL_FALSE,
                             static_cast<GLsizei>(pack::stream_stride(v.streams[k])),
                             reinterpret_cast<const void*>(static_cast<std::uintptr_t>(v.streams[k].offset)));
    }
  }
  gl.VertexAttrib4f(2, 0.0f, 0.0f, 0.0f, 1.0f);
  gl.VertexAttrib4f(3, 1.0f, 1.0f, 1.0f, 1.0f);
  gl.VertexAttribI4ui(4, 0, 0, 0, 0);
  gl.VertexAttrib4f(5, 1.0f, 0.0f, 0.0f, 0.0f);
  GLuint empty_vertex_array = 0;
  gl.GenVertexArrays(1, &empty_vertex_array);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  std::vector<GLuint> textures;
  for (const pack::TextureRecord& t : v.textures) textures.push_back(upload_texture(gl, t, v.texel_data.data() + t.data_offset));
  const auto uploaded = Clock::now();

  // What is drawn, in the player's order (colour-pass program key, then pack order); only the
  // programs that occur are compiled.
  namespace shading = diorama::shading;
  std::map<shading::ProgramKey, std::vector<DrawItem>> by_key;
  for (std::uint32_t e = 0; e < v.entities.size(); ++e) {
    if (v.entities[e].model == pack::kNone) continue;  // a pivot, as in the player
    const pack::ModelRecord& model = v.models[v.entities[e].model];
    for (std::uint32_t k = 0; k < model.part_count; ++k) {
      const pack::PartRecord& part = v.parts[model.first_part + k];
      const std::uint32_t mi = v.entities[e].material != pack::kNone ? v.entities[e].material : part.material;
      const pack::MaterialRecord material = mi != pack::kNone ? v.materials[mi] : pack::default_material();
      if (material.alpha_mode == static_cast<std::uint32_t>(pack::AlphaMode::Blend))
        return fail("a blended part: the floor draws opaque and masked parts only");
      if (material.outline_mode == static_cast<std::uint32_t>(pack::OutlineMode::Screen))
        return fail("a screen-space outline: the floor draws hull outlines only");
      shading::ProgramKey key;
      key.shading = static_cast<pack::Shading>(material.shading);
      key.texgen = static_cast<pack::TexGen>(material.texgen);
      key.alpha = static_cast<pack::AlphaMode>(material.alpha_mode);
      key.shader = key.shading == pack::Shading::Custom ? material.shader : pack::kNone;
      by_key[key].push_back({e, &part, material, key, 0, SIZE_MAX, {}});
    }
  }
  std::vector<DrawItem> items;
  for (auto& [key, list] : by_key) {
    for (DrawItem& item : list) items.push_back(std::move(item));
  }
  std::vector<FloorProgram> programs;
  const auto program_of = [&](const shading::ProgramKey& key, const pack::MaterialRecord& m, std::size_t& index) -> Error {
    for (std::size_t i = 0; i < programs.size(); ++i) {
      if (programs[i].key == key) {
        index = i;
        return {};
      }
    }
    FloorProgram fp;
    fp.key = key;
    if (Error e = compile_program(gl, program_text(key, v, m), fp.id); !e.empty()) return e;
    fp.loc = draw_locations(gl, fp.id);
    index = programs.size();
    programs.push_back(fp);
    return {};
  };
  for (DrawItem& item : items) {
    if (Error e = program_of(item.key, item.material, item.program); !e.empty()) return fail(e);
    item.params = param_bindings(gl, programs[item.program].id, v, item.material);
    if (item.material.outline_mode == static_cast<std::uint32_t>(pack::OutlineMode::Hull) &&
        item.material.outline_width > 0.0f) {
      shading::ProgramKey hull = item.key;  // the player's geometry_key(): one program for every model
      hull.pass = shading::Pass::OutlineHull;
      hull.shading = pack::Shading::Lambert;
      hull.shader = pack::kNone;
      hull.alpha = pack::AlphaMode::Opaque;
      if (Error e = program_of(hull, item.material, item.hull); !e.empty()) return fail(e);
    }
  }
  GLuint sky = 0;
  if (Error e = compile_program(gl, diorama::shading::assemble_sky(v.scene.sky_kind), sky); !e.empty())
    return fail(e);
  const auto shaders_built = Clock::now();

  // Framebuffer: sRGB colour and 24-bit depth renderbuffers, as player/offscreen.cpp makes them.
  GLuint fbo = 0, renderbuffers[2] = {0, 0};
  gl.GenFramebuffers(1, &fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.GenRenderbuffers(2, renderbuffers);
  gl.BindRenderbuffer(GL_RENDERBUFFER, renderbuffers[0]);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_SRGB8_ALPHA8, kWidth, kHeight);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, renderbuffers[0]);
  gl.BindRenderbuffer(GL_RENDERBUFFER, renderbuffers[1]);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, kWidth, kHeight);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, renderbuffers[1]);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return fail("the sRGB framebuffer is incomplete");

  // State and uniforms that no frame changes. The camera record has no animation, so the view
  // is the same every frame.
  const pack::CameraRecord& camera = v.cameras[v.scene.default_camera];
  const diorama::play::CameraMatrices cam = diorama::play::camera_matrices(camera, float(kWidth) / float(kHeight));
  const glm::mat4 view_projection = cam.projection * cam.view;
  const glm::mat4 sky_inverse = glm::inverse(cam.projection * glm::mat4(glm::mat3(cam.view)));
  gl.Viewport(0, 0, kWidth, kHeight);
  gl.Enable(GL_FRAMEBUFFER_SRGB);
  gl.Enable(GL_DEPTH_TEST);
  gl.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ActiveTexture(GL_TEXTURE0 + kEnvironmentUnit);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP, v.scene.environment != pack::kNone ? textures[v.scene.environment] : 0);
  gl.ActiveTexture(GL_TEXTURE0 + kDiffuseUnit);
  gl.ActiveTexture(GL_TEXTURE0 + kIblSpecularUnit);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP, v.scene.ibl_specular != pack::kNone ? textures[v.scene.ibl_specular] : 0);
  gl.ActiveTexture(GL_TEXTURE0 + kDiffuseUnit);
  for (const FloorProgram& fp : programs) {
    gl.UseProgram(fp.id);
    set_scene_uniforms(gl, fp.id, v, view_projection, cam.position);
  }
  gl.UseProgram(sky);
  set_sky_uniforms(gl, sky, v, sky_inverse);
  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) return fail("OpenGL error " + std::to_string(e) + " in setup");

  std::vector<std::uint8_t> pixels(std::size_t{kWidth} * kHeight * 4);
  std::vector<std::uint8_t> frame0;
  std::vector<glm::mat4> world;
  std::vector<double> frame_ms;
  double submit_ms = 0.0;  // frames 2..N: issuing the commands, before glReadPixels waits for them
  double first_frame_ms = 0.0;
  for (int n = 0; n < args.frames; ++n) {
    const auto t0 = Clock::now();
    diorama::play::pose_entities(v, diorama::play::frame_time(n, v.scene.frame_rate), world);
    gl.DepthMask(GL_TRUE);
    gl.DepthFunc(GL_LESS);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    std::size_t bound_program = SIZE_MAX;
    const auto draw_item = [&](const DrawItem& item, std::size_t program, bool color) {
      const glm::mat4 model = world[item.entity] * glm::make_mat4(item.part->transform.data());
      const glm::mat3 linear(model);
      if (std::abs(glm::determinant(linear)) < 1e-12f) return;  // as the player: no normals
      const GLuint p = programs[program].id;
      if (program != bound_program) {
        gl.UseProgram(p);
        if (args.player_uniforms) set_scene_uniforms(gl, p, v, view_projection, cam.position);
        bound_program = program;
      }
      const DrawLocations loc = args.player_uniforms ? draw_locations(gl, p) : programs[program].loc;
      const pack::MaterialRecord& m = item.material;
      const bool textured = m.diffuse_texture != pack::kNone;
      const glm::mat3 normal_matrix = glm::inverseTranspose(linear);
      gl.UniformMatrix4fv(loc.model, 1, GL_FALSE, glm::value_ptr(model));
      gl.UniformMatrix3fv(loc.normal_matrix, 1, GL_FALSE, glm::value_ptr(normal_matrix));
      gl.Uniform3fv(loc.diffuse, 1, m.diffuse.data());
      gl.Uniform3fv(loc.specular, 1, m.specular.data());
      gl.Uniform1f(loc.shininess, m.shininess);
      gl.Uniform1f(loc.reflectivity, m.reflectivity);
      gl.Uniform1i(loc.has_diffuse_texture, textured ? 1 : 0);
      gl.Uniform3fv(loc.emissive, 1, m.emissive.data());
      gl.Uniform3fv(loc.uv_row0, 1, m.uv_transform.data());
      gl.Uniform3fv(loc.uv_row1, 1, m.uv_transform.data() + 3);
      gl.Uniform4fv(loc.texgen_rows, 3, m.texgen_matrix.data());
      gl.Uniform1i(loc.texgen_space, static_cast<GLint>(m.texgen_space));
      gl.Uniform1i(loc.vertex_color, has_color[item.part->mesh] ? 1 : 0);
      gl.Uniform1f(loc.alpha_cutoff, m.alpha_cutoff);
      gl.Uniform1i(loc.double_sided, (m.flags & pack::kMaterialDoubleSided) != 0 ? 1 : 0);
      if (!color) {
        gl.Uniform3fv(loc.outline_color, 1, m.outline_color.data());
        gl.Uniform1f(loc.outline_width, m.outline_width);
      }
      gl.ActiveTexture(GL_TEXTURE0 + kDiffuseUnit);
      gl.BindTexture(GL_TEXTURE_2D, textured ? textures[m.diffuse_texture] : 0);
      if (color) {
        for (const ParamBinding& pb : item.params) {
          switch (pb.type) {
            case pack::ParamType::Float: gl.Uniform1f(pb.location, pb.value[0]); break;
            case pack::ParamType::Vec2: gl.Uniform2fv(pb.location, 1, pb.value.data()); break;
            case pack::ParamType::Vec3:
            case pack::ParamType::Color: gl.Uniform3fv(pb.location, 1, pb.value.data()); break;
            case pack::ParamType::Vec4: gl.Uniform4fv(pb.location, 1, pb.value.data()); break;
            case pack::ParamType::Choice: gl.Uniform1i(pb.location, static_cast<GLint>(pb.value[0])); break;
            case pack::ParamType::Texture: {
              const bool set = pb.texture != pack::kNone;
              gl.Uniform1i(pb.has, set ? 1 : 0);
              gl.Uniform1i(pb.location, pb.unit);
              gl.Uniform3fv(pb.uv0, 1, pb.uv.data());
              gl.Uniform3fv(pb.uv1, 1, pb.uv.data() + 3);
              gl.ActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(pb.unit));
              gl.BindTexture(GL_TEXTURE_2D, set ? textures[pb.texture] : 0);
              gl.ActiveTexture(GL_TEXTURE0 + kDiffuseUnit);
              break;
            }
          }
        }
      }
      const pack::MeshRecord& mesh = v.meshes[item.part->mesh];
      gl.BindVertexArray(vertex_arrays[item.part->mesh]);
      gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.index_count), GL_UNSIGNED_INT,
                      reinterpret_cast<const void*>(static_cast<std::uintptr_t>(mesh.index_offset)));
    };
    for (const DrawItem& item : items) draw_item(item, item.program, true);
    // Inverted-hull outlines: front faces culled, as the player's outline pass.
    bool culling = false;
    for (const DrawItem& item : items) {
      if (item.hull == SIZE_MAX) continue;
      if (!culling) {
        gl.Enable(GL_CULL_FACE);
        gl.CullFace(GL_FRONT);
        culling = true;
      }
      draw_item(item, item.hull, false);
    }
    if (culling) {
      gl.CullFace(GL_BACK);
      gl.Disable(GL_CULL_FACE);
    }
    // The sky last, only where the clear left depth 1.0.
    gl.UseProgram(sky);
    if (args.player_uniforms) set_sky_uniforms(gl, sky, v, sky_inverse);
    gl.DepthFunc(GL_LEQUAL);
    gl.DepthMask(GL_FALSE);
    gl.BindVertexArray(empty_vertex_array);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    const auto submitted = Clock::now();
    gl.ReadPixels(0, 0, kWidth, kHeight, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
    const auto t1 = Clock::now();
    if (n == 0) {
      first_frame_ms = ms_between(start, t1);
      frame0 = pixels;
    } else {
      frame_ms.push_back(ms_between(t0, t1));
      submit_ms += ms_between(t0, submitted);
    }
  }
  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) return fail("OpenGL error " + std::to_string(e) + " drawing");

  const GLubyte* renderer = gl.GetString(GL_RENDERER);
  const GLubyte* version = gl.GetString(GL_VERSION);
  std::printf("raw-gl-floor: GL renderer %s, version %s%s\n", renderer ? reinterpret_cast<const char*>(renderer) : "?",
              version ? reinterpret_cast<const char*>(version) : "?",
              args.player_uniforms ? " (player-style uniforms)" : "");
  std::printf("raw-gl-floor: loaded %zu bytes in %.1f ms, context in %.1f ms, uploaded in %.1f ms, shaders built in %.1f ms\n",
              bytes.size(), ms_between(start, loaded), ms_between(loaded, context_ready),
              ms_between(context_ready, uploaded), ms_between(uploaded, shaders_built));
  std::printf("raw-gl-floor: first frame after %.2f ms\n", first_frame_ms);
  if (!frame_ms.empty()) {
    double sum = 0.0;
    for (double t : frame_ms) sum += t;
    std::vector<double> sorted = frame_ms;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t h = sorted.size() / 2;
    const double median = sorted.size() % 2 ? sorted[h] : 0.5 * (sorted[h - 1] + sorted[h]);
    std::printf("raw-gl-floor: %d frames; frames 2..%d per frame (draw + read back): mean %.2f ms, median %.2f ms; "
                "issuing the draws took %.3f ms of it\n",
                args.frames, args.frames, sum / double(frame_ms.size()), median, submit_ms / double(frame_ms.size()));
  }

  close_egl(egl);
  if (!args.png.empty()) {
    if (Error e = write_png(args.png, frame0); !e.empty()) return fail(e);
  }
  return 0;
}
