#include "player/renderer.h"

#include <chrono>
#include <string>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "player/camera.h"
#include "player/pose.h"
#include "shader_mesh_vert.h"
#include "shader_shading_frag.h"
#include "shader_sky_frag.h"
#include "shader_sky_vert.h"

namespace diorama::play {

namespace {

using Clock = std::chrono::steady_clock;  // only for the --verbose timings, never for drawing

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

constexpr ShaderSource kMeshVert{"player/shaders/mesh.vert", embedded::kShader_mesh_vert};
constexpr ShaderSource kShadingFrag{"player/shaders/shading.frag", embedded::kShader_shading_frag};
constexpr ShaderSource kSkyVert{"player/shaders/sky.vert", embedded::kShader_sky_vert};
constexpr ShaderSource kSkyFrag{"player/shaders/sky.frag", embedded::kShader_sky_frag};

glm::vec3 vec3_of(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

// Texture units: the diffuse texture and the environment never share one.
constexpr GLint kDiffuseUnit = 0;
constexpr GLint kEnvironmentUnit = 1;

}  // namespace

Result<std::unique_ptr<Renderer>> Renderer::create(const GladGLContext& gl, const pack::PackView& pack) {
  if (pack.lights.size() > kMaxLights) {
    return PlayError{PlayCode::Unsupported, "lights", "the pack has " + std::to_string(pack.lights.size()) +
                                                          " lights; this player shades with at most " +
                                                          std::to_string(kMaxLights)};
  }
  const auto upload_start = Clock::now();
  auto scene = GpuScene::upload(gl, pack);
  if (!scene) return scene.error();
  gl.Finish();  // so the upload time includes the driver's copy
  const double upload_seconds = seconds_since(upload_start);

  const auto shader_start = Clock::now();
  std::vector<ShaderProgram> shading;
  for (std::uint32_t s = 0; s < pack::kShadingCount; ++s) {
    auto p = ShaderProgram::build(gl, kMeshVert, kShadingFrag, "#define SHADING " + std::to_string(s) + "\n");
    if (!p) return p.error();
    shading.push_back(std::move(*p));
  }
  auto sky = ShaderProgram::build(gl, kSkyVert, kSkyFrag, "#define SKY " + std::to_string(pack.scene.sky_kind) + "\n");
  if (!sky) return sky.error();
  const double shader_seconds = seconds_since(shader_start);

  std::unique_ptr<Renderer> r(new Renderer(gl, pack, std::move(*scene), std::move(shading), std::move(*sky)));
  r->upload_seconds_ = upload_seconds;
  r->shader_seconds_ = shader_seconds;
  return r;
}

Renderer::Renderer(const GladGLContext& gl, const pack::PackView& pack, GpuScene scene,
                   std::vector<ShaderProgram> shading, ShaderProgram sky)
    : gl_(gl), pack_(pack), scene_(std::move(scene)), shading_(std::move(shading)), sky_(std::move(sky)) {
  gl_.GenVertexArrays(1, &empty_vertex_array_);
  for (const ShaderProgram& p : shading_) {
    shading_uniforms_.push_back(ShadingUniforms{
        p.uniform("u_view_projection"), p.uniform("u_eye"), p.uniform("u_model"), p.uniform("u_normal_matrix"),
        p.uniform("u_diffuse"), p.uniform("u_specular"), p.uniform("u_shininess"), p.uniform("u_reflectivity"),
        p.uniform("u_has_diffuse_texture"), p.uniform("u_emissive"), p.uniform("u_uv_row0"),
        p.uniform("u_uv_row1")});
  }
  sky_inverse_view_projection_ = sky_.uniform("u_inverse_view_projection");
  set_constant_uniforms();

  for (std::uint32_t s = 0; s < pack::kShadingCount; ++s) {
    for (std::uint32_t e = 0; e < pack_.entities.size(); ++e) {
      const pack::EntityRecord& entity = pack_.entities[e];
      if (entity.model == pack::kNone) continue;  // a pivot: posed for its children, not drawn
      const pack::ModelRecord& model = pack_.models[entity.model];
      for (std::uint32_t k = 0; k < model.part_count; ++k) {
        const pack::PartRecord& part = pack_.parts[model.first_part + k];
        const std::uint32_t m = entity.material != pack::kNone ? entity.material : part.material;
        const pack::MaterialRecord& material = m != pack::kNone ? pack_.materials[m] : default_material_;
        if (material.shading == s) draws_.push_back(Draw{e, s, &part, &material});
      }
    }
  }
}

// Uniform values live in the program object, so what the pack fixes is set once.
void Renderer::set_constant_uniforms() {
  for (const ShaderProgram& p : shading_) {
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
    }
    gl_.Uniform1i(p.uniform("u_diffuse_texture"), kDiffuseUnit);
    gl_.Uniform1i(p.uniform("u_environment"), kEnvironmentUnit);
  }
  gl_.UseProgram(sky_.id());
  gl_.Uniform3fv(sky_.uniform("u_sky_color"), 1, pack_.scene.sky_color.data());
  gl_.Uniform3fv(sky_.uniform("u_sky_top"), 1, pack_.scene.sky_top.data());
  gl_.Uniform3fv(sky_.uniform("u_sky_bottom"), 1, pack_.scene.sky_bottom.data());
  gl_.Uniform1i(sky_.uniform("u_environment"), kEnvironmentUnit);
  gl_.UseProgram(0);
}

void Renderer::set_material(const ShadingUniforms& u, const pack::MaterialRecord& m) {
  gl_.Uniform3fv(u.diffuse, 1, m.diffuse.data());
  gl_.Uniform3fv(u.specular, 1, m.specular.data());
  gl_.Uniform1f(u.shininess, m.shininess);
  gl_.Uniform1f(u.reflectivity, m.reflectivity);
  gl_.Uniform3fv(u.emissive, 1, m.emissive.data());
  gl_.Uniform3fv(u.uv_row0, 1, m.uv_transform.data());
  gl_.Uniform3fv(u.uv_row1, 1, m.uv_transform.data() + 3);
  const bool textured = m.diffuse_texture != pack::kNone;
  gl_.Uniform1i(u.has_diffuse_texture, textured ? 1 : 0);
  gl_.ActiveTexture(GL_TEXTURE0 + kDiffuseUnit);
  gl_.BindTexture(GL_TEXTURE_2D, textured ? scene_.texture(m.diffuse_texture).id : 0);
}

void Renderer::draw_sky(const glm::mat4& view, const glm::mat4& projection) {
  // The sky is infinitely far: only the camera's rotation matters.
  const glm::mat4 rotation_only = glm::mat4(glm::mat3(view));
  const glm::mat4 inverse = glm::inverse(projection * rotation_only);
  gl_.UseProgram(sky_.id());
  gl_.UniformMatrix4fv(sky_inverse_view_projection_, 1, GL_FALSE, glm::value_ptr(inverse));
  // Drawn last, where nothing else was: depth 1.0 passes only on cleared pixels.
  gl_.DepthFunc(GL_LEQUAL);
  gl_.DepthMask(GL_FALSE);
  gl_.BindVertexArray(empty_vertex_array_);
  gl_.DrawArrays(GL_TRIANGLES, 0, 3);
  gl_.DepthMask(GL_TRUE);
  gl_.DepthFunc(GL_LESS);
}

void Renderer::draw(GLuint framebuffer, const FrameRequest& request) {
  const GladGLContext& gl = gl_;
  gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  gl.Viewport(0, 0, request.width, request.height);
  gl.Enable(GL_FRAMEBUFFER_SRGB);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  gl.Disable(GL_BLEND);
  // Models may be open or double-sided (glTF): draw both faces; depth sorts closed ones.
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

  pose_entities(pack_, request.time, world_);
  std::uint32_t current = pack::kShadingCount;  // no program yet
  for (const Draw& d : draws_) {
    const glm::mat4 model_matrix = world_[d.entity] * glm::make_mat4(d.part->transform.data());
    const glm::mat3 linear(model_matrix);
    // A scale animated through zero flattens the part to nothing; its normals are undefined.
    if (std::abs(glm::determinant(linear)) < 1e-12f) continue;
    const ShadingUniforms& u = shading_uniforms_[d.shading];
    if (d.shading != current) {
      gl.UseProgram(shading_[d.shading].id());
      gl.UniformMatrix4fv(u.view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
      gl.Uniform3fv(u.eye, 1, glm::value_ptr(cam.position));
      current = d.shading;
    }
    set_material(u, *d.material);
    const glm::mat3 normal_matrix = glm::inverseTranspose(linear);
    gl.UniformMatrix4fv(u.model, 1, GL_FALSE, glm::value_ptr(model_matrix));
    gl.UniformMatrix3fv(u.normal_matrix, 1, GL_FALSE, glm::value_ptr(normal_matrix));
    const GpuMesh& mesh = scene_.mesh(d.part->mesh);
    gl.BindVertexArray(mesh.vertex_array);
    gl.DrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, reinterpret_cast<const void*>(mesh.index_offset));
  }
  draw_sky(cam.view, cam.projection);
  gl.BindVertexArray(0);
  gl.UseProgram(0);
}

}  // namespace diorama::play
