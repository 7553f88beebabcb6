// Draws a verified pack at a scene time: sky, then every entity's parts with its material's
// shading model. An entity without a model (a pivot or group) is posed, so its children follow
// it, and draws nothing. The renderer sees only the GL function table and the pack; it does not know
// which context backend it runs on, or whether the image goes to a window or a file.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <glad/gl.h>
#include <glm/glm.hpp>

#include "pack/pack_contents.h"
#include "player/gpu_scene.h"
#include "player/play_error.h"
#include "player/shader_program.h"

namespace diorama::play {

// The most lights one draw shades with; a pack with more is refused (PlayCode::Unsupported),
// never drawn with some silently missing. Keep in step with MAX_LIGHTS in shading.frag.
inline constexpr std::size_t kMaxLights = 16;

struct FrameRequest {
  std::uint32_t camera = 0;  // index into the pack's cameras
  double time = 0.0;         // scene seconds
  int width = 0;             // viewport in pixels, > 0
  int height = 0;
};

class Renderer {
 public:
  // Uploads the pack and builds the programs. `pack` (and the bytes it views) must outlive
  // the renderer: entities are posed from it every frame.
  static Result<std::unique_ptr<Renderer>> create(const GladGLContext& gl, const pack::PackView& pack);

  // Draws into `framebuffer` (0: the window's), which must be sRGB-capable.
  void draw(GLuint framebuffer, const FrameRequest& request);

  std::uint64_t uploaded_bytes() const { return scene_.uploaded_bytes(); }
  double upload_seconds() const { return upload_seconds_; }
  double shader_seconds() const { return shader_seconds_; }

 private:
  Renderer(const GladGLContext& gl, const pack::PackView& pack, GpuScene scene,
           std::vector<ShaderProgram> shading, ShaderProgram sky);
  // Where a shading program takes what changes between frames and draws; the uniforms that
  // never change (lights, ambient, samplers) are set once when the renderer is made.
  struct ShadingUniforms {
    GLint view_projection, eye, model, normal_matrix;
    GLint diffuse, specular, shininess, reflectivity, has_diffuse_texture;
    GLint emissive, uv_row0, uv_row1;
  };
  // One part of one entity, with what the pack says it is drawn with. The list is fixed by the
  // pack, so it is built once, sorted by shading model (few program switches) and in pack order
  // within each (the same frame always rasterises the same way).
  struct Draw {
    std::uint32_t entity;
    std::uint32_t shading;
    const pack::PartRecord* part;
    const pack::MaterialRecord* material;
  };

  void set_constant_uniforms();
  void draw_sky(const glm::mat4& view, const glm::mat4& projection);
  void set_material(const ShadingUniforms& u, const pack::MaterialRecord& m);

  const GladGLContext& gl_;
  const pack::PackView& pack_;
  GpuScene scene_;
  std::vector<ShaderProgram> shading_;  // indexed by pack::Shading
  std::vector<ShadingUniforms> shading_uniforms_;  // likewise
  ShaderProgram sky_;
  GLint sky_inverse_view_projection_ = -1;
  pack::MaterialRecord default_material_ = pack::default_material();
  std::vector<Draw> draws_;
  GLuint empty_vertex_array_ = 0;  // core profile needs one bound to draw the sky triangle
  std::vector<glm::mat4> world_;   // per entity, reused each frame
  double upload_seconds_ = 0.0;
  double shader_seconds_ = 0.0;
};

}  // namespace diorama::play
