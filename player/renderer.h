// Draws a verified pack at a scene time, in passes (docs/rendering.md): shadow maps, opaque
// and alpha-masked parts, outlines, the sky, then blended parts back to front, each part with
// its material's shading model from the catalogue (shading/catalogue.h). An entity without a model (a pivot or group) is posed, so its children follow
// it, and draws nothing. The renderer sees only the GL function table and the pack; it does not know
// which context backend it runs on, or whether the image goes to a window or a file.
//
// Draw calls (docs/rendering.md):
//  - rigid parts (no skin, no morph targets, no vertex frames) that share a mesh, a material
//    and so a shading model are one instanced draw, their world and normal matrices in a
//    per-instance buffer rewritten once per frame;
//  - every other part is a draw of its own, posed in the vertex shader: vertex frames blended,
//    morph targets added (the kMaxActiveMorphTargets largest weights), then skinned by its
//    joints' matrices, which are uploaded once per frame into a texture buffer.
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
#include "player/pose.h"
#include "player/shader_program.h"
#include "shading/catalogue.h"
#include "shading/program_source.h"

namespace diorama::play {

// The most lights one draw shades with; a pack with more is refused (PlayCode::Unsupported),
// never drawn with some silently missing. GLSL's MAX_LIGHTS is defined from the same constant.
inline constexpr std::size_t kMaxLights = shading::kMaxLights;

struct FrameRequest {
  std::uint32_t camera = 0;  // index into the pack's cameras
  double time = 0.0;         // scene seconds
  int width = 0;             // viewport in pixels, > 0
  int height = 0;
};

struct RendererOptions {
  // false: every part is a draw call of its own, as before instancing; for measuring what
  // instancing saves (bench/) and for tests that compare the two. Pixels are the same.
  bool instancing = true;
};

// What the last draw() issued, for --verbose, the benchmark and tests.
struct DrawStats {
  std::uint32_t draw_calls = 0;
  std::uint32_t instances = 0;  // parts drawn, instanced or not
  std::uint32_t skinned = 0;
  std::uint32_t morphed = 0;
  std::uint32_t frame_blended = 0;
  std::uint32_t shadow_draw_calls = 0;  // of the shadow pass, not counted above
};

class Renderer {
 public:
  // Uploads the pack and builds the programs it needs. `pack` (and the bytes it views) must
  // outlive the renderer: entities are posed from it every frame.
  static Result<std::unique_ptr<Renderer>> create(const GladGLContext& gl, const pack::PackView& pack,
                                                  const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws into `framebuffer` (0: the window's), which must be sRGB-capable.
  void draw(GLuint framebuffer, const FrameRequest& request);

  std::uint64_t uploaded_bytes() const { return scene_.uploaded_bytes(); }
  double upload_seconds() const { return upload_seconds_; }
  double shader_seconds() const { return shader_seconds_; }
  const DrawStats& last_stats() const { return stats_; }

 private:
  // Where a program takes what changes between frames and draws; the uniforms that never
  // change (lights, ambient, samplers) are set once when the program is made.
  struct ShadingUniforms {
    GLint view_projection = -1, eye = -1, model = -1, normal_matrix = -1;
    GLint diffuse = -1, specular = -1, shininess = -1, reflectivity = -1, has_diffuse_texture = -1;
    GLint emissive = -1, uv_row0 = -1, uv_row1 = -1, vertex_color = -1;
    GLint texgen_rows = -1, texgen_space = -1;  // u_texgen_rows[3], u_texgen_space
    GLint alpha_cutoff = -1, double_sided = -1, outline_color = -1, outline_width = -1, viewport = -1;
    GLint frames = -1, frame_blend = -1;
    GLint morph_count = -1, morph_offset = -1, morph_weight = -1, morph_vertex_count = -1;
    GLint skinned = -1, joint_base = -1;
    GLint receive_shadows = -1, shadow_matrix = -1, shadow_texel = -1, opacity = -1;
  };
  struct Program {
    shading::ProgramKey key;
    std::optional<ShaderProgram> program;
    ShadingUniforms u;
  };
  // One parameter-block uniform of one batch's material: a value from the material's
  // ParamRecord, or the catalogue's default where the block leaves it out. Uniform values live
  // in the program, which batches share, so every draw sets all of its material's.
  struct ParamBinding {
    pack::ParamType type;
    GLint location = -1;               // u_<name>
    GLint has = -1, uv0 = -1, uv1 = -1;  // Texture: u_has_<name>, u_<name>_uv0/_uv1
    std::array<float, 4> value{};
    std::array<float, 6> uv = pack::kIdentityUvTransform;
    std::uint32_t texture = pack::kNone;  // Texture: index into the pack's textures, or none
    GLint unit = 0;                       // Texture: its texture unit
  };
  // One draw call: an instanced batch of rigid parts sharing mesh and material (members
  // [first_member, first_member + member_count) of members_, each an index into
  // Poser::parts()), or one posed part (member_count 1). The list is fixed by the pack, so it
  // is built once: sorted by program (few switches), and within each in pack order of each
  // batch's first part (the same frame always rasterises the same way).
  struct Batch {
    shading::ProgramKey key;  // of its colour pass
    std::uint32_t program;    // index into programs_ of the colour pass
    std::uint32_t mesh;
    const pack::MaterialRecord* material;
    std::uint32_t first_member;
    std::uint32_t member_count;
    std::uint32_t first_param = 0;  // its material's bindings: params_[first_param, + param_count)
    std::uint32_t param_count = 0;
    std::uint32_t outline_program = pack::kNone;  // OutlineMode::Hull: the hull pass's program
    std::uint32_t edge_program = pack::kNone;     // any screen outline in the pack: OutlineEdges's
    std::uint32_t first_instance = 0;  // per frame: into instances_
    std::uint32_t instance_count = 0;
    float sort_depth = 0.0f;           // per frame, blended batches: view depth of the part
    // Shadows: whether its parts are drawn into the shadow maps, and whether shadows fall on
    // them (material flags, and for a part drawn alone its entity's opt-outs; a part whose
    // entity opts out is never instanced, so an instanced batch's parts all agree).
    bool casts = false;
    bool receives = false;
    std::uint32_t shadow_program = pack::kNone;  // casts: the shadow pass's program
  };
  // One shadow-mapped light: its depth texture and framebuffer, and this frame's
  // texture-from-world matrix (docs/rendering.md "Shadows").
  struct ShadowMap {
    std::uint32_t light = 0;  // index into the pack's lights
    GLsizei resolution = 0;
    GLuint texture = 0;
    GLuint framebuffer = 0;
    glm::mat4 light_view_projection{1.0f};  // clip-from-world of the light, this frame
    glm::mat4 texture_from_world{1.0f};
    float texel = 0.0f;  // directional: world size of a texel; spot: the same per unit of distance
  };
  // Per-instance attributes (attribute::kInstanceModel, kInstanceNormal), tightly packed.
  struct Instance {
    std::array<float, 16> model;   // world-from-model, column-major
    std::array<float, 9> normal;   // inverse transpose of its upper 3x3, column-major
  };

  Renderer(const GladGLContext& gl, const pack::PackView& pack, GpuScene scene);
  void plan(bool instancing);
  Result<bool> check_joint_capacity() const;
  Result<std::uint32_t> program_for(const shading::ProgramKey& key);
  Result<bool> build_programs();
  void bind_params(Batch& b, const ShaderProgram& p);
  void set_constant_uniforms(const ShaderProgram& p);
  void draw_sky(const glm::mat4& view, const glm::mat4& projection);
  void resize_edge_target(int width, int height);
  void set_material(const Batch& b, const ShadingUniforms& u, const GpuMesh& mesh);
  glm::mat4 part_matrix(const PartSlot& slot) const;
  void fill_instances();
  void draw_batch(const Batch& b, const ShadingUniforms& u);
  void draw_instanced(const Batch& b, const ShadingUniforms& u);
  void draw_posed(const Batch& b, const ShadingUniforms& u);
  Result<bool> create_shadow_maps();
  void fit_shadow_frusta();
  void draw_shadow_maps();

  const GladGLContext& gl_;
  const pack::PackView& pack_;
  GpuScene scene_;
  std::vector<Program> programs_;  // every program a batch uses, each key once
  std::vector<ParamBinding> params_;  // batch by batch
  std::optional<ShaderProgram> sky_program_;
  GLint sky_inverse_view_projection_ = -1;
  // The screen-space outline (docs/rendering.md): built when a material asks for one. Its
  // target is single-sampled whatever the frame's --msaa, so the lines are not antialiased.
  std::optional<ShaderProgram> outline_screen_program_;
  GLuint edge_framebuffer_ = 0;
  std::array<GLuint, 2> edge_textures_{};  // normal + distance, outline colour + width (RGBA16F)
  GLuint edge_depth_ = 0;
  int edge_width_ = 0, edge_height_ = 0;
  pack::MaterialRecord default_material_ = pack::default_material();
  Poser poser_;
  std::vector<std::uint32_t> members_;  // indices into poser_.parts(), batch by batch
  std::vector<Batch> batches_;
  std::vector<std::uint32_t> blended_;  // indices into batches_ of blended parts, sorted per frame
  std::vector<ShadowMap> shadows_;       // at most shading::kMaxShadowMaps, in light order
  int viewport_width_ = 1, viewport_height_ = 1;  // of the frame being drawn
  GLuint empty_vertex_array_ = 0;  // core profile needs one bound to draw the sky triangle
  GLuint instance_buffer_ = 0;
  GLuint joint_buffer_ = 0;
  GLuint joint_texture_ = 0;
  GLint max_texture_buffer_texels_ = 0;

  // Reused each frame.
  ScenePose pose_;
  std::vector<Instance> instances_;
  DrawStats stats_;

  double upload_seconds_ = 0.0;
  double shader_seconds_ = 0.0;
};

}  // namespace diorama::play
