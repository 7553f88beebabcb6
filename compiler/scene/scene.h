// The scene as plain data: what the load and validate stages produce from a scene file and
// what the import and bake stages consume. Units and conventions are those of
// docs/scene-format.md: right-handed, y up, metres, degrees, seconds, linear RGB.
// Every element keeps the place in the scene file it came from, for diagnostics.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "compiler/base/diagnostics.h"
#include "pack/pack_format.h"

namespace diorama {

struct Rotation {
  pack::RotationMode mode = pack::RotationMode::EulerXYZ;
  glm::vec3 euler_degrees{0.0f};         // when mode == EulerXYZ
  glm::quat quaternion{1, 0, 0, 0};      // when mode == Quaternion (glm order: w, x, y, z)
};

struct CameraDesc {
  std::string name;
  SourceLoc loc;
  glm::vec3 position{0.0f, 1.0f, 5.0f};
  std::optional<glm::vec3> look_at;  // exactly one of look_at and rotation rules
  std::optional<Rotation> rotation;
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float yfov_degrees = 50.0f;
  float near_plane = 0.1f;
  float far_plane = 1000.0f;
  bool is_default = false;
  // Set only for the automatic camera (scene_for_model(), or a scene without cameras): the
  // bake stage places it after import so that it frames every entity, as `framing` says.
  bool frame_bounds = false;
};

// How the automatic camera frames the scene's bounds at t = 0: it looks along
// `view_direction` at the centre of the bounding box, from where the box's bounding sphere
// fills the vertical field of view once, times `margin`.
struct CameraFraming {
  float margin = 1.1f;                                  // > 0; 1 touches the sphere
  glm::vec3 view_direction{0.0f, -0.35f, -1.0f};        // the way the camera looks; non-zero
};

struct LightDesc {
  std::string name;
  SourceLoc loc;
  pack::LightKind kind = pack::LightKind::Point;
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
  glm::vec3 position{0.0f};
  glm::vec3 direction{0.0f, -1.0f, 0.0f};  // the way the light travels
  glm::vec3 attenuation{1.0f, 0.0f, 0.0f};  // constant, linear, quadratic
  // Spot: half-angles in degrees from the axis, 0 <= inner <= outer < 90.
  float spot_inner_degrees = 20.0f;
  float spot_outer_degrees = 30.0f;
  // `shadow:` (directional and spot only): a shadow map with these settings (docs/rendering.md).
  bool shadow = false;
  std::uint32_t shadow_resolution = 1024;  // a power of two in [64, 8192]
  float shadow_bias = 1.0f;                // texels, >= 0
  float shadow_slope_bias = 2.0f;          // >= 0
  float shadow_softness = 1.5f;            // PCF radius in texels, >= 0
};

struct AmbientDesc {
  glm::vec3 top{0.2f};
  glm::vec3 bottom{0.05f};
};

struct SkyDesc {
  enum class Kind { Color, Gradient, CubeFaces, Equirect };
  Kind kind = Kind::Color;
  SourceLoc loc;
  glm::vec3 color{0.0f};
  glm::vec3 top{0.0f};
  glm::vec3 bottom{0.0f};
  std::array<std::string, 6> faces;  // +x, -x, +y, -y, +z, -z, relative to the scene file
  std::array<SourceLoc, 6> face_locs;
  std::string equirect;  // relative to the scene file
  SourceLoc equirect_loc;
};

struct PrimitiveDesc {
  enum class Kind { Cube, Sphere, Plane, Cylinder, Torus };
  Kind kind = Kind::Cube;
  float size = 1.0f;          // cube edge, plane edge
  float radius = 0.5f;        // sphere, cylinder
  float height = 1.0f;        // cylinder
  float major_radius = 0.5f;  // torus: centre of the tube
  float minor_radius = 0.2f;  // torus: tube radius
  int segments = 32;          // around the y axis (sphere, cylinder, torus ring)
  int rings = 16;             // sphere latitude bands; torus tube segments
};

struct ImportOptions {
  enum class UpAxis { Y, Z };
  float scale = 1.0f;
  UpAxis up = UpAxis::Y;  // Z: the file is z-up and is rotated to y-up
  bool recompute_normals = false;
  float frame_rate = 10.0f;  // vertex-frame models (MD2, MD3 without animation.cfg): clip rate

  // Mesh topology work, done with OpenMesh after the file is read (compiler/import/mesh_topology.h).
  // `normals: {crease_angle: DEG}`: normals smooth within the angle between faces, split
  // across it; unset keeps the file's normals (or recompute_normals' fully smooth ones).
  std::optional<float> crease_angle_degrees;
  // `weld: true` or `weld: {tolerance: D}`: vertices at one position (within D, model units)
  // with equal attributes are merged before the topology work; unset: no welding.
  std::optional<float> weld_tolerance;
  // `simplify: {triangles: N}` or `{ratio: R}` (0 < R <= 1): OpenMesh's decimater down to that
  // many triangles (a level of detail the scene can give its own model name). At most one.
  std::optional<std::uint32_t> simplify_triangles;
  std::optional<float> simplify_ratio;
};

struct ModelDesc {
  std::string name;
  SourceLoc loc;
  std::string file;  // relative to the scene file; empty for primitives
  SourceLoc file_loc;
  std::optional<PrimitiveDesc> primitive;
  ImportOptions options;
};

struct TextureDesc {
  std::string name;
  SourceLoc loc;
  std::string file;
  SourceLoc file_loc;
  pack::ColorSpace color_space = pack::ColorSpace::Srgb;
  pack::Wrap wrap_s = pack::Wrap::Repeat;
  pack::Wrap wrap_t = pack::Wrap::Repeat;
  pack::Filter min_filter = pack::Filter::Linear;
  pack::Filter mag_filter = pack::Filter::Linear;
};

// One value of a material's parameter block (shading/catalogue.h says which names a model
// takes and of what type; the parser has checked the type and range).
struct ParamDesc {
  std::string name;
  SourceLoc loc;
  pack::ParamType type = pack::ParamType::Float;
  std::array<float, 4> value{};  // as pack::ParamRecord::value
  std::string texture;           // Texture: a TextureDesc name
  std::uint32_t texcoord_set = 0;
  std::array<float, 6> uv_transform = pack::kIdentityUvTransform;
};

struct OutlineDesc {
  pack::OutlineMode mode = pack::OutlineMode::None;
  float width = 2.0f;  // pixels
  glm::vec3 color{0.0f};
  SourceLoc loc;
};

// A custom shader (shading: custom; docs/custom-shaders.md): the author's GLSL file, and the
// uniforms the scene declares for it, u_<name> in GLSL, each one ParamRecord of the material's
// parameter block after the catalogue's.
struct ShaderDesc {
  std::string file;  // as written, relative to the scene's folder
  SourceLoc file_loc;
  SourceLoc loc;     // the `shader:` key
  std::vector<ParamDesc> uniforms;  // in file order; loc is the uniform's name
};

struct MaterialDesc {
  std::string name;
  SourceLoc loc;
  pack::Shading shading = pack::Shading::Lambert;
  SourceLoc shading_loc;
  glm::vec3 diffuse{0.8f};
  std::string diffuse_texture;  // a TextureDesc name, or empty
  SourceLoc diffuse_texture_loc;
  glm::vec3 specular{0.0f};
  float shininess = 32.0f;
  float reflectivity = 0.0f;
  glm::vec3 emissive{0.0f};  // linear radiance added to the shaded colour, >= 0
  // The material's use of diffuse_texture: (u', v') = (m0 u + m1 v + m2, m3 u + m4 v + m5),
  // from `uv: {scale, offset, rotation}` (see docs/scene-format.md for the order).
  std::array<float, 6> uv_transform = pack::kIdentityUvTransform;
  // Version 4: the model's own parameters, in file order, and what every model may set.
  std::vector<ParamDesc> params;
  pack::AlphaMode alpha_mode = pack::AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
  bool cast_shadows = true;
  bool receive_shadows = true;
  OutlineDesc outline;
  // Texture-coordinate generation (pack::MaterialRecord::texgen*); None keeps the mesh's own.
  pack::TexGen texgen = pack::TexGen::None;
  pack::TexGenSpace texgen_space = pack::TexGenSpace::Object;
  std::array<float, 12> texgen_matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  SourceLoc texgen_loc;
  std::optional<ShaderDesc> shader;  // shading: custom only
};

struct KeyframeDesc {
  float time = 0.0f;
  SourceLoc loc;
  std::optional<glm::vec3> translate;
  std::optional<Rotation> rotate;
  std::optional<glm::vec3> scale;
  SourceLoc scale_loc;
  pack::Easing easing = pack::Easing::Linear;  // of the segment from this key to the next
  glm::vec3 handle_in{0.0f};                   // bezier translation handles, relative
  glm::vec3 handle_out{0.0f};
};

struct AnimatorDesc {
  pack::AnimatorKind kind = pack::AnimatorKind::Oscillate;
  SourceLoc loc;
  // oscillate
  pack::Channel channel = pack::Channel::Translate;
  int component = 0;  // 0, 1, 2 = x, y, z
  float amplitude = 1.0f;
  float frequency = 1.0f;   // Hz
  float phase_degrees = 0.0f;
  float offset = 0.0f;
  // spin
  glm::vec3 axis{0.0f, 1.0f, 0.0f};
  float degrees_per_second = 90.0f;
  // path
  pack::PathMode mode = pack::PathMode::Loop;
  std::vector<KeyframeDesc> keys;
  pack::PathInterpolation interpolation = pack::PathInterpolation::Linear;
  pack::Orient orient = pack::Orient::None;
  // expression: `channel` and `component` say the target (`translate.y`)
  std::string expression;      // the formula's text, as written
  SourceLoc expression_loc;    // where the text starts in the scene file (for column offsets)
  std::vector<std::uint8_t> expression_code;  // compiled by the validate stage (pack/expression.h)
  // ballistic
  glm::vec3 velocity{0.0f};
  glm::vec3 acceleration{0.0f, -9.81f, 0.0f};
  float start = 0.0f;
  std::optional<float> ground_height;  // no ground when unset
  float restitution = 0.6f;
  int max_bounces = 32;
};

// An entity playing one of its model's clips (`animation:` in the scene file).
struct ClipPlayDesc {
  std::string clip;  // a clip name of the entity's model
  SourceLoc loc;     // of the clip name
  float speed = 1.0f;
  pack::PathMode mode = pack::PathMode::Loop;
  float start = 0.0f;  // scene seconds
};

// `attach: {to: ENTITY, tag: NAME}` or `{to: ENTITY, joint: NAME}`: the entity's parent
// becomes `to` and it follows that tag or joint (node) of the parent's model.
struct AttachDesc {
  std::string to;
  SourceLoc loc;
  pack::AttachKind kind = pack::AttachKind::None;
  std::string target;  // tag or joint/node name
  SourceLoc target_loc;
};

struct EntityDesc {
  std::string name;
  SourceLoc loc;
  std::string model;  // empty: a pivot or group, drawn as nothing
  SourceLoc model_loc;
  std::string material;  // empty: the model's own materials
  SourceLoc material_loc;
  std::string parent;    // empty: a root entity
  SourceLoc parent_loc;
  glm::vec3 translate{0.0f};
  Rotation rotate;
  glm::vec3 scale{1.0f};
  SourceLoc scale_loc;
  std::vector<AnimatorDesc> animators;
  std::optional<ClipPlayDesc> animation;
  // Cross-fade to another clip: from fade_start for fade_duration seconds.
  std::optional<ClipPlayDesc> fade;  // its `start` is the fade's start
  float fade_duration = 0.25f;
  std::optional<AttachDesc> attach;
  bool cast_shadows = true;     // false: casts none, whatever its materials say
  bool receive_shadows = true;  // false: no shadow falls on it, whatever its materials say
};

struct SceneDesc {
  std::filesystem::path file;  // the scene file as given
  std::filesystem::path root;  // its folder: every referenced file must stay under it
  std::string name;
  float duration = 10.0f;
  float frame_rate = 30.0f;
  std::vector<CameraDesc> cameras;
  std::vector<LightDesc> lights;
  AmbientDesc ambient;
  SkyDesc sky;
  std::vector<ModelDesc> models;
  std::vector<TextureDesc> textures;
  std::vector<MaterialDesc> materials;
  std::vector<EntityDesc> entities;
  // Warning codes the author silenced with `scene: {ignore_warnings: [...]}`: the stages
  // drop these warnings instead of reporting them (errors can never be silenced).
  std::vector<Code> ignored_warnings;
  CameraFraming framing;  // for the automatic camera only
  // `scene: {camera: NAME}`: the camera used at start, a scene camera or "MODEL/CAMERA" (a
  // camera of a model file, known after import); empty: the one marked default, else the first.
  std::string camera;
  SourceLoc camera_loc;
  // A model compiled on its own (scene_for_model): once the model is imported, its entity plays
  // the model's first clip in a loop and the duration becomes that clip's length.
  bool play_first_clip = false;
};

inline bool ignores_warning(const SceneDesc& scene, Code code) {
  for (const Code c : scene.ignored_warnings)
    if (c == code) return true;
  return false;
}

}  // namespace diorama
