#include "player/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <tuple>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "player/camera.h"
#include "player/gl_util.h"

namespace diorama::play {

namespace {

using Clock = std::chrono::steady_clock;  // only for the --verbose timings, never for drawing

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

glm::vec3 vec3_of(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

// Texture units: fixed for every program by the catalogue, so no two bindings share one.
constexpr GLint kDiffuseUnit = shading::kDiffuseUnit;
constexpr GLint kEnvironmentUnit = shading::kEnvironmentUnit;
constexpr GLint kMorphUnit = shading::kMorphUnit;
constexpr GLint kJointUnit = shading::kJointUnit;

// MAX_MORPHS in mesh.vert.
constexpr std::uint32_t kMaxMorphs = pack::kMaxActiveMorphTargets;

bool flag(const pack::MaterialRecord& m, std::uint32_t bit) { return (m.flags & bit) != 0; }

// The colour pass's program key of a part drawn with material `m`.
shading::ProgramKey color_key(const pack::MaterialRecord& m, bool instanced) {
  shading::ProgramKey k;
  k.shading = static_cast<pack::Shading>(m.shading);
  k.instanced = instanced;
  k.pass = shading::Pass::Color;
  k.texgen = static_cast<pack::TexGen>(m.texgen);
  k.alpha = static_cast<pack::AlphaMode>(m.alpha_mode);
  k.shader = k.shading == pack::Shading::Custom ? m.shader : pack::kNone;
  return k;
}

// A pass that does not shade needs only how vertices are placed (and alpha-mask holes): one
// program serves every model.
shading::ProgramKey geometry_key(shading::ProgramKey k, shading::Pass pass) {
  k.pass = pass;
  k.shading = pack::Shading::Lambert;
  k.shader = pack::kNone;
  if (pass == shading::Pass::OutlineHull || pass == shading::Pass::OutlineEdges) k.alpha = pack::AlphaMode::Opaque;
  return k;
}

// A scale animated through zero flattens a part to nothing; its normals are undefined and it
// is not drawn.
bool degenerate(const glm::mat3& linear) { return std::abs(glm::determinant(linear)) < 1e-12f; }

}  // namespace

Result<std::unique_ptr<Renderer>> Renderer::create(const GladGLContext& gl, const pack::PackView& pack,
                                                   const RendererOptions& options) {
  if (pack.lights.size() > kMaxLights) {
    return PlayError{PlayCode::Unsupported, "lights", "the pack has " + std::to_string(pack.lights.size()) +
                                                          " lights; this player shades with at most " +
                                                          std::to_string(kMaxLights)};
  }
  GLint max_attributes = 0;
  gl.GetIntegerv(GL_MAX_VERTEX_ATTRIBS, &max_attributes);
  if (max_attributes < static_cast<GLint>(attribute::kCount)) {
    return PlayError{PlayCode::Unsupported, "vertex attributes",
                     "this OpenGL driver has " + std::to_string(max_attributes) + " vertex attributes; the player needs " +
                         std::to_string(attribute::kCount)};
  }
  const auto upload_start = Clock::now();
  auto scene = GpuScene::upload(gl, pack);
  if (!scene) return scene.error();
  gl.Finish();  // so the upload time includes the driver's copy
  const double upload_seconds = seconds_since(upload_start);

  std::unique_ptr<Renderer> r(new Renderer(gl, pack, std::move(*scene)));
  r->upload_seconds_ = upload_seconds;
  r->plan(options.instancing);
  if (auto fits = r->check_joint_capacity(); !fits) return fits.error();
  if (auto maps = r->create_shadow_maps(); !maps) return maps.error();
  const auto shader_start = Clock::now();
  if (auto built = r->build_programs(); !built) return built.error();
  r->shader_seconds_ = seconds_since(shader_start);
  return r;
}

Renderer::Renderer(const GladGLContext& gl, const pack::PackView& pack, GpuScene scene)
    : gl_(gl), pack_(pack), scene_(std::move(scene)), poser_(pack), pose_(poser_.make_pose()) {
  gl_.GenVertexArrays(1, &empty_vertex_array_);
  gl_.GenBuffers(1, &instance_buffer_);
  gl_.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texture_buffer_texels_);
  // Generic attribute values are context state: what a mesh without the stream reads. A mesh
  // without texture coordinates reads (0, 0), what the interleaved vertices of pack 2 held.
  gl_.VertexAttrib4f(attribute::kTexCoord, 0.0f, 0.0f, 0.0f, 1.0f);
  gl_.VertexAttrib4f(attribute::kColor, 1.0f, 1.0f, 1.0f, 1.0f);
  gl_.VertexAttribI4ui(attribute::kJoints, 0, 0, 0, 0);
  gl_.VertexAttrib4f(attribute::kWeights, 1.0f, 0.0f, 0.0f, 0.0f);
}

Renderer::~Renderer() {
  for (const ShadowMap& m : shadows_) {
    if (m.framebuffer) gl_.DeleteFramebuffers(1, &m.framebuffer);
    if (m.texture) gl_.DeleteTextures(1, &m.texture);
  }
  if (edge_framebuffer_) gl_.DeleteFramebuffers(1, &edge_framebuffer_);
  if (edge_textures_[0]) gl_.DeleteTextures(2, edge_textures_.data());
  if (edge_depth_) gl_.DeleteRenderbuffers(1, &edge_depth_);
  if (joint_texture_) gl_.DeleteTextures(1, &joint_texture_);
  if (joint_buffer_) gl_.DeleteBuffers(1, &joint_buffer_);
  if (instance_buffer_) gl_.DeleteBuffers(1, &instance_buffer_);
  if (empty_vertex_array_) gl_.DeleteVertexArrays(1, &empty_vertex_array_);
}

// The draw list: parts grouped by colour-pass program, entities and their parts in pack
// order within each; a rigid part joins the instanced batch of its (mesh, material), made
// where the first such part is met. Blended parts are always drawn one by one, since they are
// sorted back to front every frame.
void Renderer::plan(bool instancing) {
  std::vector<std::vector<std::uint32_t>> part_members;  // per batch, while planning
  const std::span<const PartSlot> slots = poser_.parts();
  // Every colour-pass key the pack uses, in a fixed order (std::map: sorted by key).
  std::map<shading::ProgramKey, std::vector<std::size_t>> by_key;  // key -> batches
  std::map<std::tuple<shading::ProgramKey, std::uint32_t, const pack::MaterialRecord*>, std::size_t> open;
  for (std::uint32_t e = 0; e < pack_.entities.size(); ++e) {
    const pack::EntityRecord& entity = pack_.entities[e];
    const EntitySlots& ranges = poser_.entity(e);
    if (entity.model == pack::kNone) continue;  // a pivot: posed for its children, not drawn
    for (std::uint32_t k = 0; k < ranges.part_count; ++k) {
      const std::uint32_t slot = ranges.first_part + k;
      const pack::PartRecord& part = pack_.parts[slots[slot].part];
      const std::uint32_t m = entity.material != pack::kNone ? entity.material : part.material;
      const pack::MaterialRecord* material = m != pack::kNone ? &pack_.materials[m] : &default_material_;
      const pack::MeshRecord& mesh = pack_.meshes[part.mesh];
      const bool rigid = part.skin == pack::kNone && mesh.morph_count == 0 && mesh.frame_count == 0;
      const bool blended = material->alpha_mode == static_cast<std::uint32_t>(pack::AlphaMode::Blend);
      // Without instancing a rigid part is a draw of its own with its matrices in
      // uniforms: the renderer as it was before instancing, for comparing the two.
      // A part whose entity opts out of its materials' shadows is drawn alone, so that every
      // part of an instanced batch casts and receives as its material says.
      const bool instanced = rigid && instancing && !blended && entity.shadow_flags == 0;
      const shading::ProgramKey key = color_key(*material, instanced);
      const bool casts = !blended && flag(*material, pack::kMaterialCastShadows) &&
                         (entity.shadow_flags & pack::kEntityNoCastShadows) == 0;
      const bool receives = flag(*material, pack::kMaterialReceiveShadows) &&
                            (entity.shadow_flags & pack::kEntityNoReceiveShadows) == 0;
      if (instanced) {
        auto [at, inserted] = open.try_emplace(std::make_tuple(key, part.mesh, material), batches_.size());
        if (inserted) {
          batches_.push_back(Batch{key, 0, part.mesh, material, 0, 0});
          batches_.back().casts = casts;
          batches_.back().receives = receives;
          part_members.emplace_back();
          by_key[key].push_back(at->second);
        }
        part_members[at->second].push_back(slot);
      } else {
        by_key[key].push_back(batches_.size());
        batches_.push_back(Batch{key, 0, part.mesh, material, 0, 0});
        batches_.back().casts = casts;
        batches_.back().receives = receives;
        part_members.push_back({slot});
      }
    }
  }
  // Batches in key order, each key's in the order they were met; members contiguous.
  std::vector<Batch> ordered;
  ordered.reserve(batches_.size());
  for (const auto& [key, list] : by_key) {
    for (std::size_t b : list) {
      Batch batch = batches_[b];
      batch.first_member = static_cast<std::uint32_t>(members_.size());
      batch.member_count = static_cast<std::uint32_t>(part_members[b].size());
      members_.insert(members_.end(), part_members[b].begin(), part_members[b].end());
      ordered.push_back(batch);
    }
  }
  batches_ = std::move(ordered);
  for (std::uint32_t b = 0; b < batches_.size(); ++b) {
    if (batches_[b].key.alpha == pack::AlphaMode::Blend) blended_.push_back(b);
  }

  // Instanced batches read their matrices from the instance buffer: those attributes advance
  // per instance in every vertex array that is drawn instanced.
  std::vector<bool> done(scene_.mesh_count(), false);
  for (const Batch& b : batches_) {
    if (!b.key.instanced || done[b.mesh]) continue;
    done[b.mesh] = true;
    gl_.BindVertexArray(scene_.mesh(b.mesh).vertex_array);
    for (GLuint a = 0; a < 7; ++a) {
      gl_.EnableVertexAttribArray(attribute::kInstanceModel + a);
      gl_.VertexAttribDivisor(attribute::kInstanceModel + a, 1);
    }
  }
  gl_.BindVertexArray(0);
}

// The joint matrices of one frame must fit one texture buffer (4 texels a matrix).
Result<bool> Renderer::check_joint_capacity() const {
  const std::uint64_t texels = 4ull * pose_.joints.size();
  if (texels > static_cast<std::uint64_t>(std::max(max_texture_buffer_texels_, 0))) {
    return PlayError{PlayCode::Unsupported, "skins",
                     "the pack's skinned parts need " + std::to_string(texels) +
                         " texels of joint matrices a frame; this OpenGL driver's texture buffers hold at most " +
                         std::to_string(max_texture_buffer_texels_)};
  }
  return true;
}

// The program of `key`, built the first time it is asked for.
Result<std::uint32_t> Renderer::program_for(const shading::ProgramKey& key) {
  for (std::uint32_t i = 0; i < programs_.size(); ++i) {
    if (programs_[i].key == key) return i;
  }
  shading::ProgramText text;
  if (key.shading == pack::Shading::Custom && key.pass == shading::Pass::Color) {
    // The author's uniforms are the material's parameters the catalogue does not know; every
    // material sharing a ShaderRecord declares the same ones (the compiler makes it so).
    const pack::ShaderRecord& record = pack_.shaders[key.shader];
    // The names are views into the pack's Strings, which outlive the assembly.
    std::vector<shading::UniformDecl> uniforms;
    const shading::ModelSpec& custom = shading::model(pack::Shading::Custom);
    for (const Batch& b : batches_) {
      if (b.key != key) continue;
      for (std::uint32_t p = 0; p < b.material->param_count; ++p) {
        const pack::ParamRecord& r = pack_.params[b.material->first_param + p];
        const std::string_view name = pack_.str(r.name);
        if (shading::find_param(custom, name) == nullptr) uniforms.push_back({name, static_cast<pack::ParamType>(r.type)});
      }
      break;
    }
    const shading::CustomShader shader{pack_.str(record.name), pack_.str(record.source), uniforms};
    text = shading::assemble(key, &shader);
  } else {
    text = shading::assemble(key);
  }
  auto p = ShaderProgram::build(gl_, text);
  if (!p) return p.error();
  Program& entry = programs_.emplace_back(Program{key, std::move(*p), {}});
  const ShaderProgram& q = *entry.program;
  ShadingUniforms& u = entry.u;
  u.view_projection = q.uniform("u_view_projection");
  u.eye = q.uniform("u_eye");
  u.model = q.uniform("u_model");
  u.normal_matrix = q.uniform("u_normal_matrix");
  u.diffuse = q.uniform("u_diffuse");
  u.specular = q.uniform("u_specular");
  u.shininess = q.uniform("u_shininess");
  u.reflectivity = q.uniform("u_reflectivity");
  u.has_diffuse_texture = q.uniform("u_has_diffuse_texture");
  u.emissive = q.uniform("u_emissive");
  u.uv_row0 = q.uniform("u_uv_row0");
  u.uv_row1 = q.uniform("u_uv_row1");
  u.texgen_rows = q.uniform("u_texgen_rows[0]");
  u.texgen_space = q.uniform("u_texgen_space");
  u.vertex_color = q.uniform("u_vertex_color");
  u.alpha_cutoff = q.uniform("u_alpha_cutoff");
  u.double_sided = q.uniform("u_double_sided");
  u.outline_color = q.uniform("u_outline_color");
  u.outline_width = q.uniform("u_outline_width");
  u.viewport = q.uniform("u_viewport");
  u.frames = q.uniform("u_frames");
  u.frame_blend = q.uniform("u_frame_blend");
  u.morph_count = q.uniform("u_morph_count");
  u.morph_offset = q.uniform("u_morph_offset[0]");
  u.morph_weight = q.uniform("u_morph_weight[0]");
  u.morph_vertex_count = q.uniform("u_morph_vertex_count");
  u.skinned = q.uniform("u_skinned");
  u.joint_base = q.uniform("u_joint_base");
  u.receive_shadows = q.uniform("u_receive_shadows");
  u.shadow_matrix = q.uniform("u_shadow_matrix[0]");
  u.shadow_texel = q.uniform("u_shadow_texel[0]");
  u.opacity = q.uniform("u_opacity");
  set_constant_uniforms(q);
  return static_cast<std::uint32_t>(programs_.size() - 1);
}

Result<bool> Renderer::build_programs() {
  for (Batch& b : batches_) {
    auto p = program_for(b.key);
    if (!p) return p.error();
    b.program = *p;
    bind_params(b, *programs_[b.program].program);
    if (b.material->outline_mode == static_cast<std::uint32_t>(pack::OutlineMode::Hull) &&
        b.material->outline_width > 0.0f) {
      auto hull = program_for(geometry_key(b.key, shading::Pass::OutlineHull));
      if (!hull) return hull.error();
      b.outline_program = *hull;
    }
    if (b.casts && !shadows_.empty()) {
      auto depth = program_for(geometry_key(b.key, shading::Pass::ShadowDepth));
      if (!depth) return depth.error();
      b.shadow_program = *depth;
    }
  }
  // The screen-space outline needs every opaque part in its target, outlined or not, so that
  // a part in front hides the lines of one behind it.
  const bool screen = std::any_of(batches_.begin(), batches_.end(), [](const Batch& b) {
    return b.material->outline_mode == static_cast<std::uint32_t>(pack::OutlineMode::Screen) &&
           b.material->outline_width > 0.0f;
  });
  if (screen) {
    for (Batch& b : batches_) {
      if (b.key.alpha == pack::AlphaMode::Blend) continue;
      auto edges = program_for(geometry_key(b.key, shading::Pass::OutlineEdges));
      if (!edges) return edges.error();
      b.edge_program = *edges;
    }
    auto edges = ShaderProgram::build(gl_, shading::assemble_outline_screen());
    if (!edges) return edges.error();
    outline_screen_program_.emplace(std::move(*edges));
    gl_.UseProgram(outline_screen_program_->id());
    gl_.Uniform1i(outline_screen_program_->uniform("u_edge_geometry"), shading::kFrameUnit);
    gl_.Uniform1i(outline_screen_program_->uniform("u_edge_outline"), kDiffuseUnit);
    gl_.UseProgram(0);
  }
  auto sky = ShaderProgram::build(gl_, shading::assemble_sky(pack_.scene.sky_kind));
  if (!sky) return sky.error();
  sky_program_.emplace(std::move(*sky));
  const ShaderProgram& k = *sky_program_;
  sky_inverse_view_projection_ = k.uniform("u_inverse_view_projection");
  gl_.UseProgram(k.id());
  gl_.Uniform3fv(k.uniform("u_sky_color"), 1, pack_.scene.sky_color.data());
  gl_.Uniform3fv(k.uniform("u_sky_top"), 1, pack_.scene.sky_top.data());
  gl_.Uniform3fv(k.uniform("u_sky_bottom"), 1, pack_.scene.sky_bottom.data());
  gl_.Uniform1i(k.uniform("u_environment"), kEnvironmentUnit);
  gl_.UseProgram(0);
  return true;
}

// The batch's parameter-block uniforms: each of its model's block parameters and the common
// ones, from the material's ParamRecord of that name or the catalogue's default, then (custom
// shaders) the author's uniforms. Texture parameters take units from kFirstParamUnit on.
void Renderer::bind_params(Batch& b, const ShaderProgram& p) {
  b.first_param = static_cast<std::uint32_t>(params_.size());
  const pack::MaterialRecord& m = *b.material;
  const auto record = [&](std::string_view name) -> const pack::ParamRecord* {
    for (std::uint32_t i = 0; i < m.param_count; ++i) {
      const pack::ParamRecord& r = pack_.params[m.first_param + i];
      if (pack_.str(r.name) == name) return &r;
    }
    return nullptr;
  };
  GLint unit = shading::kFirstParamUnit;
  const auto add = [&](std::string_view name, pack::ParamType type, const std::array<float, 4>& fallback) {
    ParamBinding pb;
    pb.type = type;
    const std::string n(name);
    pb.location = p.uniform(("u_" + n).c_str());
    pb.value = fallback;
    if (const pack::ParamRecord* r = record(name); r != nullptr && r->type == static_cast<std::uint32_t>(type)) {
      pb.value = r->value;
      pb.texture = r->texture;
      pb.uv = r->uv_transform;
    }
    if (type == pack::ParamType::Texture) {
      pb.has = p.uniform(("u_has_" + n).c_str());
      pb.uv0 = p.uniform(("u_" + n + "_uv0").c_str());
      pb.uv1 = p.uniform(("u_" + n + "_uv1").c_str());
      if (unit >= shading::kFirstParamUnit + shading::kMaxParamTextures) return;  // the catalogue keeps below this
      pb.unit = unit++;
    }
    params_.push_back(pb);
  };
  const shading::ModelSpec& spec = shading::model(static_cast<pack::Shading>(m.shading));
  for (const shading::ParamSpec& ps : spec.params) {
    if (ps.storage == shading::Storage::Block) add(ps.name, ps.type, ps.default_value);
  }
  for (const shading::ParamSpec& ps : shading::common_params()) add(ps.name, ps.type, ps.default_value);
  if (spec.id == pack::Shading::Custom) {
    for (std::uint32_t i = 0; i < m.param_count; ++i) {
      const pack::ParamRecord& r = pack_.params[m.first_param + i];
      if (shading::find_param(spec, pack_.str(r.name)) == nullptr) add(pack_.str(r.name), static_cast<pack::ParamType>(r.type), r.value);
    }
  }
  b.param_count = static_cast<std::uint32_t>(params_.size()) - b.first_param;
}

// Uniform values live in the program object, so what the pack fixes is set once.
void Renderer::set_constant_uniforms(const ShaderProgram& p) {
  gl_.UseProgram(p.id());
  gl_.Uniform3fv(p.uniform("u_ambient_top"), 1, pack_.scene.ambient_top.data());
  gl_.Uniform3fv(p.uniform("u_ambient_bottom"), 1, pack_.scene.ambient_bottom.data());
  gl_.Uniform1i(p.uniform("u_light_count"), static_cast<GLint>(pack_.lights.size()));
  for (std::size_t i = 0; i < pack_.lights.size(); ++i) {
    const pack::LightRecord& l = pack_.lights[i];
    const std::string at = "[" + std::to_string(i) + "]";
    const glm::vec3 radiance = vec3_of(l.color) * l.intensity;
    gl_.Uniform1i(p.uniform(("u_light_kind" + at).c_str()), static_cast<GLint>(l.kind));
    gl_.Uniform3fv(p.uniform(("u_light_radiance" + at).c_str()), 1, glm::value_ptr(radiance));
    gl_.Uniform3fv(p.uniform(("u_light_position" + at).c_str()), 1, l.position.data());
    gl_.Uniform3fv(p.uniform(("u_light_direction" + at).c_str()), 1, l.direction.data());
    gl_.Uniform3fv(p.uniform(("u_light_attenuation" + at).c_str()), 1, l.attenuation.data());
    const float to_radians = 3.14159265358979323846f / 180.0f;
    const glm::vec2 spot_cos(std::cos(l.spot_inner_degrees * to_radians), std::cos(l.spot_outer_degrees * to_radians));
    gl_.Uniform2fv(p.uniform(("u_light_spot_cos" + at).c_str()), 1, glm::value_ptr(spot_cos));
  }
  gl_.Uniform1i(p.uniform("u_has_environment"), pack_.scene.environment != pack::kNone ? 1 : 0);
  // Image-based lighting (docs/rendering.md): the prefiltered cube on its own unit, its level
  // count for the roughness-to-level map, and the irradiance polynomial's 9 RGB coefficients.
  const bool ibl = pack_.scene.ibl_specular != pack::kNone;
  gl_.Uniform1i(p.uniform("u_has_ibl"), ibl ? 1 : 0);
  gl_.Uniform1i(p.uniform("u_ibl_specular"), shading::kIblSpecularUnit);
  gl_.Uniform1f(p.uniform("u_ibl_levels"),
                ibl ? static_cast<float>(pack_.textures[pack_.scene.ibl_specular].mip_count) : 1.0f);
  gl_.Uniform3fv(p.uniform("u_irradiance_sh"), 9, pack_.scene.irradiance_sh.data());
  gl_.Uniform1i(p.uniform("u_diffuse_texture"), kDiffuseUnit);
  gl_.Uniform1i(p.uniform("u_environment"), kEnvironmentUnit);
  gl_.Uniform1i(p.uniform("u_morph_deltas"), kMorphUnit);
  gl_.Uniform1i(p.uniform("u_joint_matrices"), kJointUnit);
  // Shadows: which map each light has (-1: none) and each map's unit and filter settings.
  for (std::size_t i = 0; i < pack_.lights.size(); ++i) {
    GLint map = -1;
    for (std::size_t k = 0; k < shadows_.size(); ++k) {
      if (shadows_[k].light == i) map = static_cast<GLint>(k);
    }
    gl_.Uniform1i(p.uniform(("u_light_shadow[" + std::to_string(i) + "]").c_str()), map);
  }
  // Every shadow sampler on its own unit even without maps: left at unit 0 it would share the
  // diffuse texture's unit with another sampler type, which makes draws fail.
  for (int k = 0; k < shading::kMaxShadowMaps; ++k) {
    gl_.Uniform1i(p.uniform(("u_shadow_map[" + std::to_string(k) + "]").c_str()), shading::kFirstShadowUnit + k);
  }
  for (std::size_t k = 0; k < shadows_.size(); ++k) {
    const pack::LightRecord& l = pack_.lights[shadows_[k].light];
    const std::string at = "[" + std::to_string(k) + "]";
    gl_.Uniform1f(p.uniform(("u_shadow_bias" + at).c_str()), l.shadow_bias);
    gl_.Uniform1f(p.uniform(("u_shadow_softness" + at).c_str()), l.shadow_softness);
    gl_.Uniform1f(p.uniform(("u_shadow_inverse_size" + at).c_str()), 1.0f / static_cast<float>(shadows_[k].resolution));
  }
  gl_.UseProgram(0);
}

void Renderer::set_material(const Batch& b, const ShadingUniforms& u, const GpuMesh& mesh) {
  const pack::MaterialRecord& m = *b.material;
  gl_.Uniform3fv(u.diffuse, 1, m.diffuse.data());
  gl_.Uniform3fv(u.specular, 1, m.specular.data());
  gl_.Uniform1f(u.shininess, m.shininess);
  gl_.Uniform1f(u.reflectivity, m.reflectivity);
  gl_.Uniform3fv(u.emissive, 1, m.emissive.data());
  gl_.Uniform3fv(u.uv_row0, 1, m.uv_transform.data());
  gl_.Uniform3fv(u.uv_row1, 1, m.uv_transform.data() + 3);
  gl_.Uniform4fv(u.texgen_rows, 3, m.texgen_matrix.data());  // row-major 3x4: three vec4 rows
  gl_.Uniform1i(u.texgen_space, static_cast<GLint>(m.texgen_space));
  gl_.Uniform1i(u.vertex_color, mesh.has_color ? 1 : 0);
  gl_.Uniform1f(u.alpha_cutoff, m.alpha_cutoff);
  gl_.Uniform1i(u.double_sided, flag(m, pack::kMaterialDoubleSided) ? 1 : 0);
  const bool textured = m.diffuse_texture != pack::kNone;
  gl_.Uniform1i(u.has_diffuse_texture, textured ? 1 : 0);
  gl_.ActiveTexture(GL_TEXTURE0 + kDiffuseUnit);
  gl_.BindTexture(GL_TEXTURE_2D, textured ? scene_.texture(m.diffuse_texture).id : 0);
  gl_.Uniform1i(u.receive_shadows, b.receives ? 1 : 0);
  if (u.opacity >= 0 && &u != &programs_[b.program].u) {
    // The shadow pass's alpha mask: the material's opacity, which the colour pass takes
    // from the bindings below.
    float opacity = 1.0f;
    for (std::uint32_t i = 0; i < m.param_count; ++i) {
      const pack::ParamRecord& r = pack_.params[m.first_param + i];
      if (pack_.str(r.name) == "opacity" && r.type == static_cast<std::uint32_t>(pack::ParamType::Float)) opacity = r.value[0];
    }
    gl_.Uniform1f(u.opacity, opacity);
  }
  // The bindings' locations are those of the batch's colour program; another pass's program
  // (shadow, outline) has its own, and must not be written through them.
  if (&u != &programs_[b.program].u) return;
  for (std::uint32_t i = 0; i < b.param_count; ++i) {
    const ParamBinding& pb = params_[b.first_param + i];
    switch (pb.type) {
      case pack::ParamType::Float: gl_.Uniform1f(pb.location, pb.value[0]); break;
      case pack::ParamType::Vec2: gl_.Uniform2fv(pb.location, 1, pb.value.data()); break;
      case pack::ParamType::Vec3:
      case pack::ParamType::Color: gl_.Uniform3fv(pb.location, 1, pb.value.data()); break;
      case pack::ParamType::Vec4: gl_.Uniform4fv(pb.location, 1, pb.value.data()); break;
      case pack::ParamType::Choice: gl_.Uniform1i(pb.location, static_cast<GLint>(pb.value[0])); break;
      case pack::ParamType::Texture: {
        const bool set = pb.texture != pack::kNone;
        gl_.Uniform1i(pb.has, set ? 1 : 0);
        gl_.Uniform1i(pb.location, pb.unit);
        gl_.Uniform3fv(pb.uv0, 1, pb.uv.data());
        gl_.Uniform3fv(pb.uv1, 1, pb.uv.data() + 3);
        gl_.ActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(pb.unit));
        gl_.BindTexture(GL_TEXTURE_2D, set ? scene_.texture(pb.texture).id : 0);
        break;
      }
    }
  }
}

// The screen-space outline's target at the frame's size: two RGBA16F colour attachments
// (outline_edges.frag's outputs) and a depth buffer of its own. Half floats hold the relative
// distance to 1 part in 2000, far finer than the edge test's 5 % per pixel.
void Renderer::resize_edge_target(int width, int height) {
  if (edge_framebuffer_ != 0 && width == edge_width_ && height == edge_height_) return;
  if (edge_framebuffer_ == 0) {
    gl_.GenFramebuffers(1, &edge_framebuffer_);
    gl_.GenTextures(2, edge_textures_.data());
    gl_.GenRenderbuffers(1, &edge_depth_);
  }
  edge_width_ = width;
  edge_height_ = height;
  gl_.BindFramebuffer(GL_FRAMEBUFFER, edge_framebuffer_);
  gl_.ActiveTexture(GL_TEXTURE0 + shading::kFrameUnit);
  for (GLuint i = 0; i < 2; ++i) {
    gl_.BindTexture(GL_TEXTURE_2D, edge_textures_[i]);
    gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, width, height, 0, GL_RGBA, GL_FLOAT, nullptr);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, GL_TEXTURE_2D, edge_textures_[i], 0);
  }
  gl_.BindRenderbuffer(GL_RENDERBUFFER, edge_depth_);
  gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, edge_depth_);
  const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  gl_.DrawBuffers(2, buffers);
}

void Renderer::draw_sky(const glm::mat4& view, const glm::mat4& projection) {
  // The sky is infinitely far: only the camera's rotation matters.
  const glm::mat4 rotation_only = glm::mat4(glm::mat3(view));
  const glm::mat4 inverse = glm::inverse(projection * rotation_only);
  gl_.UseProgram(sky_program_->id());
  gl_.UniformMatrix4fv(sky_inverse_view_projection_, 1, GL_FALSE, glm::value_ptr(inverse));
  // Drawn last, where nothing else was: depth 1.0 passes only on cleared pixels.
  gl_.DepthFunc(GL_LEQUAL);
  gl_.DepthMask(GL_FALSE);
  gl_.BindVertexArray(empty_vertex_array_);
  gl_.DrawArrays(GL_TRIANGLES, 0, 3);
  gl_.DepthMask(GL_TRUE);
  gl_.DepthFunc(GL_LESS);
}

// World-from-part: the entity's world matrix times model-from-part (the part's posed node and
// its own transform; the identity for a skinned part, which its joints place).
glm::mat4 Renderer::part_matrix(const PartSlot& slot) const {
  return pose_.world[slot.entity] * poser_.part_matrix(pose_, slot);
}

// Every instanced batch's matrices for this frame, one buffer for all batches.
void Renderer::fill_instances() {
  instances_.clear();
  for (Batch& b : batches_) {
    if (!b.key.instanced) continue;
    b.first_instance = static_cast<std::uint32_t>(instances_.size());
    for (std::uint32_t k = 0; k < b.member_count; ++k) {
      const glm::mat4 model = part_matrix(poser_.parts()[members_[b.first_member + k]]);
      const glm::mat3 linear(model);
      if (degenerate(linear)) continue;
      const glm::mat3 normal = glm::inverseTranspose(linear);
      Instance& i = instances_.emplace_back();
      std::copy_n(glm::value_ptr(model), 16, i.model.begin());
      std::copy_n(glm::value_ptr(normal), 9, i.normal.begin());
    }
    b.instance_count = static_cast<std::uint32_t>(instances_.size()) - b.first_instance;
  }
  gl_.BindBuffer(GL_ARRAY_BUFFER, instance_buffer_);
  gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances_.size() * sizeof(Instance)),
                 instances_.empty() ? nullptr : instances_.data(), GL_STREAM_DRAW);
}

void Renderer::draw_instanced(const Batch& b, const ShadingUniforms& u) {
  if (b.instance_count == 0) return;
  const GpuMesh& mesh = scene_.mesh(b.mesh);
  set_material(b, u, mesh);
  gl_.BindVertexArray(mesh.vertex_array);
  gl_.BindBuffer(GL_ARRAY_BUFFER, instance_buffer_);
  constexpr auto stride = static_cast<GLsizei>(sizeof(Instance));
  const std::uintptr_t base = std::uintptr_t{b.first_instance} * sizeof(Instance);
  for (GLuint c = 0; c < 4; ++c) {
    gl_.VertexAttribPointer(attribute::kInstanceModel + c, 4, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<const void*>(base + offsetof(Instance, model) + c * 4 * sizeof(float)));
  }
  for (GLuint c = 0; c < 3; ++c) {
    gl_.VertexAttribPointer(attribute::kInstanceNormal + c, 3, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<const void*>(base + offsetof(Instance, normal) + c * 3 * sizeof(float)));
  }
  gl_.DrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT,
                            reinterpret_cast<const void*>(mesh.index_offset), static_cast<GLsizei>(b.instance_count));
  ++stats_.draw_calls;
  stats_.instances += b.instance_count;
}

void Renderer::draw_posed(const Batch& b, const ShadingUniforms& u) {
  const PartSlot& slot = poser_.parts()[members_[b.first_member]];
  const glm::mat4 model = part_matrix(slot);
  const glm::mat3 linear(model);
  if (degenerate(linear)) return;
  const GpuMesh& mesh = scene_.mesh(b.mesh);
  set_material(b, u, mesh);
  const glm::mat3 normal_matrix = glm::inverseTranspose(linear);
  gl_.UniformMatrix4fv(u.model, 1, GL_FALSE, glm::value_ptr(model));
  gl_.UniformMatrix3fv(u.normal_matrix, 1, GL_FALSE, glm::value_ptr(normal_matrix));
  gl_.BindVertexArray(mesh.vertex_array);

  // Vertex frames: two frames of the mesh and the fraction between them.
  const bool frames = !mesh.frames.empty() && slot.frames != pack::kNone;
  gl_.Uniform1i(u.frames, frames ? 1 : 0);
  if (frames) {
    const FrameBlend& f = pose_.frames[slot.frames];
    const auto last = static_cast<std::uint32_t>(mesh.frames.size() - 1);
    scene_.bind_frames(mesh, std::min(f.a, last), std::min(f.b, last));
    gl_.Uniform1f(u.frame_blend, f.fraction);
    ++stats_.frame_blended;
  }

  // Morph targets: the pose's active ones (at most kMaxMorphs, zero weights left out).
  std::uint32_t active = 0;
  if (mesh.morph_count > 0 && slot.morphs != pack::kNone) {
    const ActiveMorphs& m = pose_.morphs[slot.morphs];
    std::array<GLint, kMaxMorphs> offsets{};
    std::array<float, kMaxMorphs> weights{};
    for (std::uint32_t i = 0; i < std::min(m.count, kMaxMorphs); ++i) {
      if (m.index[i] >= mesh.morph_count || m.weight[i] == 0.0f || !std::isfinite(m.weight[i])) continue;
      offsets[active] = static_cast<GLint>(mesh.morph_base + 2 * m.index[i] * mesh.vertex_count);
      weights[active] = m.weight[i];
      ++active;
    }
    if (active > 0) {
      gl_.Uniform1iv(u.morph_offset, static_cast<GLsizei>(active), offsets.data());
      gl_.Uniform1fv(u.morph_weight, static_cast<GLsizei>(active), weights.data());
      gl_.Uniform1i(u.morph_vertex_count, static_cast<GLint>(mesh.vertex_count));
      ++stats_.morphed;
    }
  }
  gl_.Uniform1i(u.morph_count, static_cast<GLint>(active));

  const bool skinned = slot.joints != pack::kNone && mesh.has_joints;
  gl_.Uniform1i(u.skinned, skinned ? 1 : 0);
  if (skinned) {
    gl_.Uniform1i(u.joint_base, static_cast<GLint>(slot.joints));
    ++stats_.skinned;
  }
  gl_.DrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, reinterpret_cast<const void*>(mesh.index_offset));
  ++stats_.draw_calls;
  ++stats_.instances;
}

void Renderer::draw(GLuint framebuffer, const FrameRequest& request) {
  const GladGLContext& gl = gl_;
  stats_ = DrawStats{};
  gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  gl.Viewport(0, 0, request.width, request.height);
  gl.Enable(GL_FRAMEBUFFER_SRGB);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  gl.Disable(GL_BLEND);
  // Models may be open, or wound inconsistently (OBJ, OFF, STL files often are): both faces are
  // drawn, and depth sorts closed ones. A double-sided material lights its back faces as the
  // other side (main.frag).
  gl.Disable(GL_CULL_FACE);
  gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  gl.ClearDepth(1.0);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  const float aspect = static_cast<float>(request.width) / static_cast<float>(request.height);
  const CameraMatrices cam = camera_matrices(pack_.cameras[request.camera], aspect);
  const glm::mat4 view_projection = cam.projection * cam.view;

  gl.ActiveTexture(GL_TEXTURE0 + kEnvironmentUnit);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP,
                 pack_.scene.environment != pack::kNone ? scene_.texture(pack_.scene.environment).id : 0);
  gl.ActiveTexture(GL_TEXTURE0 + shading::kIblSpecularUnit);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP,
                 pack_.scene.ibl_specular != pack::kNone ? scene_.texture(pack_.scene.ibl_specular).id : 0);
  gl.ActiveTexture(GL_TEXTURE0 + kMorphUnit);
  gl.BindTexture(GL_TEXTURE_BUFFER, scene_.morph_deltas());

  poser_.pose(request.time, pose_);
  fill_instances();

  // Every skinned part's joint matrices (model space: joint_model * inverse_bind), one
  // texture buffer for the frame.
  gl.ActiveTexture(GL_TEXTURE0 + kJointUnit);
  if (!pose_.joints.empty()) {
    if (joint_buffer_ == 0) {
      gl.GenBuffers(1, &joint_buffer_);
      gl.GenTextures(1, &joint_texture_);
    }
    gl.BindBuffer(GL_TEXTURE_BUFFER, joint_buffer_);
    gl.BufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(pose_.joints.size() * sizeof(glm::mat4)),
                  pose_.joints.data(), GL_STREAM_DRAW);
    gl.BindTexture(GL_TEXTURE_BUFFER, joint_texture_);
    gl.TexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, joint_buffer_);
    gl.BindBuffer(GL_TEXTURE_BUFFER, 0);
  } else {
    gl.BindTexture(GL_TEXTURE_BUFFER, 0);
  }

  // Shadow maps (docs/rendering.md "Shadows"): each shadowed light's depth from its own
  // frustum, fitted to this frame's scene; then the colour target again.
  std::array<glm::mat4, shading::kMaxShadowMaps> shadow_matrices{};
  std::array<float, shading::kMaxShadowMaps> shadow_texels{};
  if (!shadows_.empty()) {
    fit_shadow_frusta();
    draw_shadow_maps();
    gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    gl.Viewport(0, 0, request.width, request.height);
    for (std::size_t k = 0; k < shadows_.size(); ++k) {
      gl.ActiveTexture(GL_TEXTURE0 + shading::kFirstShadowUnit + static_cast<GLenum>(k));
      gl.BindTexture(GL_TEXTURE_2D, shadows_[k].texture);
      shadow_matrices[k] = shadows_[k].texture_from_world;
      shadow_texels[k] = shadows_[k].texel;
    }
  }

  // Opaque and alpha-masked parts.
  std::uint32_t current = pack::kNone;
  const auto use = [&](std::uint32_t index) -> const ShadingUniforms& {
    const Program& p = programs_[index];
    if (index != current) {
      gl.UseProgram(p.program->id());
      gl.UniformMatrix4fv(p.u.view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
      gl.Uniform3fv(p.u.eye, 1, glm::value_ptr(cam.position));
      gl.Uniform2f(p.u.viewport, static_cast<float>(request.width), static_cast<float>(request.height));
      if (!shadows_.empty()) {
        gl.UniformMatrix4fv(p.u.shadow_matrix, static_cast<GLsizei>(shadows_.size()), GL_FALSE, glm::value_ptr(shadow_matrices[0]));
        gl.Uniform1fv(p.u.shadow_texel, static_cast<GLsizei>(shadows_.size()), shadow_texels.data());
      }
      current = index;
    }
    return p.u;
  };
  for (const Batch& b : batches_) {
    if (b.key.alpha == pack::AlphaMode::Blend) continue;
    draw_batch(b, use(b.program));
  }

  // Outlines, inverted hull: the back faces of each outlined part pushed out by the width in
  // pixels (mesh.vert, PASS_OUTLINE_HULL), drawn where they are not behind the part itself.
  bool culling = false;
  for (const Batch& b : batches_) {
    if (b.outline_program == pack::kNone) continue;
    if (!culling) {
      gl.Enable(GL_CULL_FACE);
      gl.CullFace(GL_FRONT);
      culling = true;
    }
    const ShadingUniforms& u = use(b.outline_program);
    gl.Uniform3fv(u.outline_color, 1, b.material->outline_color.data());
    gl.Uniform1f(u.outline_width, b.material->outline_width);
    draw_batch(b, u);
  }
  if (culling) {
    gl.CullFace(GL_BACK);
    gl.Disable(GL_CULL_FACE);
  }

  // Outlines, screen-space: every opaque part's normal and distance into the edge target (a
  // part without a screen outline with width 0: it hides, draws no line), then one full-screen
  // pass over the frame that draws the lines (outline_screen.frag). The frame's own depth
  // buffer is not read: it may be multisampled, and the pass works the same either way.
  if (outline_screen_program_) {
    resize_edge_target(request.width, request.height);
    gl.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);  // distance 0: nothing drawn there
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    for (const Batch& b : batches_) {
      if (b.edge_program == pack::kNone) continue;
      const ShadingUniforms& u = use(b.edge_program);
      const bool outlined = b.material->outline_mode == static_cast<std::uint32_t>(pack::OutlineMode::Screen);
      gl.Uniform3fv(u.outline_color, 1, b.material->outline_color.data());
      gl.Uniform1f(u.outline_width, outlined ? b.material->outline_width : 0.0f);
      draw_batch(b, u);
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    gl.ActiveTexture(GL_TEXTURE0 + shading::kFrameUnit);
    gl.BindTexture(GL_TEXTURE_2D, edge_textures_[0]);
    gl.ActiveTexture(GL_TEXTURE0 + kDiffuseUnit);  // every later draw binds its own texture here
    gl.BindTexture(GL_TEXTURE_2D, edge_textures_[1]);
    gl.UseProgram(outline_screen_program_->id());
    current = pack::kNone;
    gl.Disable(GL_DEPTH_TEST);
    gl.BindVertexArray(empty_vertex_array_);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.Enable(GL_DEPTH_TEST);
    ++stats_.draw_calls;
  }

  // The sky where nothing opaque was drawn, before anything blends over it.
  draw_sky(cam.view, cam.projection);
  current = pack::kNone;

  // Blended parts, back to front by the view depth of their origin, over everything else;
  // they test depth but do not write it, so they never hide each other.
  if (!blended_.empty()) {
    for (std::uint32_t i : blended_) {
      Batch& b = batches_[i];
      const glm::vec4 origin = cam.view * part_matrix(poser_.parts()[members_[b.first_member]])[3];
      b.sort_depth = origin.z;  // more negative is farther
    }
    std::stable_sort(blended_.begin(), blended_.end(),
                     [&](std::uint32_t a, std::uint32_t c) { return batches_[a].sort_depth < batches_[c].sort_depth; });
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl.DepthMask(GL_FALSE);
    for (std::uint32_t i : blended_) draw_batch(batches_[i], use(batches_[i].program));
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_BLEND);
  }
  gl.BindVertexArray(0);
  gl.UseProgram(0);
}

// One depth texture and framebuffer per shadowed light. More than the shaders have units for
// is refused rather than drawn with some shadows missing.
Result<bool> Renderer::create_shadow_maps() {
  for (std::uint32_t i = 0; i < pack_.lights.size(); ++i) {
    const pack::LightRecord& l = pack_.lights[i];
    if (l.shadow == 0 || l.kind == static_cast<std::uint32_t>(pack::LightKind::Point)) continue;
    if (shadows_.size() == static_cast<std::size_t>(shading::kMaxShadowMaps)) {
      return PlayError{PlayCode::Unsupported, "shadows",
                       "the pack has more than " + std::to_string(shading::kMaxShadowMaps) +
                           " lights with shadow maps; this player draws at most " + std::to_string(shading::kMaxShadowMaps)};
    }
    GLint max_size = 0;
    gl_.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
    ShadowMap& m = shadows_.emplace_back();
    m.light = i;
    m.resolution = static_cast<GLsizei>(std::min<std::uint32_t>(l.shadow_resolution, static_cast<std::uint32_t>(std::max(max_size, 64))));
    gl_.GenTextures(1, &m.texture);
    gl_.BindTexture(GL_TEXTURE_2D, m.texture);
    gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, m.resolution, m.resolution, 0, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, nullptr);
    // Linear filtering with depth comparison: the hardware's 2x2 percentage-closer filter.
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    gl_.GenFramebuffers(1, &m.framebuffer);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, m.framebuffer);
    gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, m.texture, 0);
    gl_.DrawBuffer(GL_NONE);
    gl_.ReadBuffer(GL_NONE);
    const GLenum status = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.BindTexture(GL_TEXTURE_2D, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      return PlayError{PlayCode::Unsupported, "shadows",
                       "this OpenGL driver cannot render into a " + std::to_string(m.resolution) + "x" +
                           std::to_string(m.resolution) + " depth texture (framebuffer status " + std::to_string(status) + ")"};
    }
  }
  return true;
}

// Each light's frustum around this frame's scene: the corners of every drawn part's mesh
// bounds through its world matrix (a skinned part: its model's bind-pose bounds through the
// entity's), so the fit depends only on the pose. Directional: an orthographic box along the
// light, as tight as the corners allow. Spot: a perspective frustum of the outer cone, its
// near and far planes at the nearest and farthest corner along the axis.
void Renderer::fit_shadow_frusta() {
  std::vector<glm::vec3> corners;
  for (const Batch& b : batches_) {
    for (std::uint32_t k = 0; k < b.member_count; ++k) {
      const PartSlot& slot = poser_.parts()[members_[b.first_member + k]];
      glm::mat4 world = part_matrix(slot);
      std::array<float, 3> lo = pack_.meshes[b.mesh].bounds_min, hi = pack_.meshes[b.mesh].bounds_max;
      if (slot.joints != pack::kNone) {
        const pack::ModelRecord& model = pack_.models[pack_.entities[slot.entity].model];
        lo = model.bounds_min;
        hi = model.bounds_max;
        world = pose_.world[slot.entity];
      }
      for (int c = 0; c < 8; ++c) {
        const glm::vec4 p(c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2], 1.0f);
        const glm::vec4 w = world * p;
        if (std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z)) corners.emplace_back(w);
      }
    }
  }
  if (corners.empty()) corners.emplace_back(0.0f);
  glm::vec3 lo(corners[0]), hi(corners[0]);
  for (const glm::vec3& c : corners) {
    lo = glm::min(lo, c);
    hi = glm::max(hi, c);
  }
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
  // Texture coordinates and depth in [0, 1] from clip space.
  const glm::mat4 to_texture(0.5f, 0, 0, 0, 0, 0.5f, 0, 0, 0, 0, 0.5f, 0, 0.5f, 0.5f, 0.5f, 1.0f);
  for (ShadowMap& m : shadows_) {
    const pack::LightRecord& l = pack_.lights[m.light];
    const glm::vec3 dir = glm::normalize(vec3_of(l.direction));
    const glm::vec3 up = std::abs(dir.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
    glm::mat4 view, projection;
    if (l.kind == static_cast<std::uint32_t>(pack::LightKind::Directional)) {
      view = glm::lookAt(centre - dir * radius, centre, up);
      glm::vec3 vlo(std::numeric_limits<float>::max()), vhi(-std::numeric_limits<float>::max());
      for (const glm::vec3& c : corners) {
        const glm::vec3 v(view * glm::vec4(c, 1.0f));
        vlo = glm::min(vlo, v);
        vhi = glm::max(vhi, v);
      }
      // A little room on every side, so surfaces on the box's faces are inside it.
      const glm::vec3 pad(0.01f * radius + 1e-4f);
      vlo -= pad;
      vhi += pad;
      projection = glm::ortho(vlo.x, vhi.x, vlo.y, vhi.y, -vhi.z, -vlo.z);
      m.texel = std::max(vhi.x - vlo.x, vhi.y - vlo.y) / static_cast<float>(m.resolution);
    } else {
      const glm::vec3 eye = vec3_of(l.position);
      view = glm::lookAt(eye, eye + dir, up);
      float near_d = std::numeric_limits<float>::max(), far_d = 0.0f;
      for (const glm::vec3& c : corners) {
        const float d = glm::dot(c - eye, dir);
        near_d = std::min(near_d, d);
        far_d = std::max(far_d, d);
      }
      far_d = std::max(far_d * 1.01f, 1e-2f);
      // A light inside the scene's box sees corners behind it: the near plane then stays a
      // small fraction of the far one, for depth precision.
      near_d = std::clamp(near_d * 0.99f, far_d * 1e-3f, far_d * 0.5f);
      const float half = glm::radians(std::min(l.spot_outer_degrees, 89.0f));
      projection = glm::perspective(2.0f * half, 1.0f, near_d, far_d);
      m.texel = 2.0f * std::tan(half) / static_cast<float>(m.resolution);
    }
    m.light_view_projection = projection * view;
    m.texture_from_world = to_texture * m.light_view_projection;
  }
}

// Casters into every map: depth only, slope-scaled bias from the light's settings, both
// faces (open models have no inside to cull), alpha-masked parts with their holes.
void Renderer::draw_shadow_maps() {
  const GladGLContext& gl = gl_;
  const DrawStats colour = stats_;
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  for (const ShadowMap& m : shadows_) {
    const pack::LightRecord& l = pack_.lights[m.light];
    gl.BindFramebuffer(GL_FRAMEBUFFER, m.framebuffer);
    gl.Viewport(0, 0, m.resolution, m.resolution);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    gl.PolygonOffset(l.shadow_slope_bias, l.shadow_bias);
    std::uint32_t current = pack::kNone;
    for (const Batch& b : batches_) {
      if (b.shadow_program == pack::kNone) continue;
      const Program& p = programs_[b.shadow_program];
      if (b.shadow_program != current) {
        gl.UseProgram(p.program->id());
        gl.UniformMatrix4fv(p.u.view_projection, 1, GL_FALSE, glm::value_ptr(m.light_view_projection));
        current = b.shadow_program;
      }
      draw_batch(b, p.u);
    }
  }
  gl.PolygonOffset(0.0f, 0.0f);
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  const std::uint32_t calls = stats_.draw_calls - colour.draw_calls;
  stats_ = colour;
  stats_.shadow_draw_calls = calls;
}

void Renderer::draw_batch(const Batch& b, const ShadingUniforms& u) {
  if (b.key.instanced) draw_instanced(b, u);
  else draw_posed(b, u);
}

}  // namespace diorama::play
