// The Diorama pack format, version 4: the one contract between the compiler
// and the player. Every record is defined here and nowhere else.
//
// Layout (all integers and floats little-endian, IEEE-754 binary32 floats):
//
//   Header            64 bytes at offset 0
//   SectionEntry[]    header.section_count entries of 32 bytes at header.section_table_offset
//   sections          each starting at a multiple of kSectionAlignment, zero padding between
//
// A section is either a table of fixed-size records (record_size > 0, count records) or a
// blob of bytes (record_size == 1, count == size). Records refer to each other by index
// into their section and to blobs by byte offset into the blob section; a missing
// reference is kNone. Strings are StringRef slices of the STRS blob (UTF-8, no terminator).
//
// Records are serialised field by field through the visit_fields() functions below, never
// by copying structs, so the bytes do not depend on the compiler's struct layout or the
// host's byte order. The structs still mirror the on-disk layout exactly (checked by the
// static_asserts), which is what lets a little-endian reader use a mapped file in place.
// Padding is always an explicit, zero-filled field.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace diorama::pack {

inline constexpr std::array<char, 8> kMagic = {'D', 'I', 'O', 'R', 'P', 'A', 'C', 'K'};
// The version rule (docs/pack-format.md, "Versions"): a change an older reader of the same
// major version can safely ignore -- a new section kind, or fields appended at the end of a
// record -- bumps the minor version; anything else (a field moved, removed or re-meant, a new
// enumeration value a reader must understand to draw correctly) bumps the major version. A
// reader accepts a record size at least as large as the one it knows and ignores the tail, and
// refuses a major version other than its own with a message saying to recompile the pack.
inline constexpr std::uint16_t kVersionMajor = 4;  // bumped on any incompatible change
inline constexpr std::uint16_t kVersionMinor = 0;  // bumped on additions old readers may ignore
inline constexpr std::uint32_t kSectionAlignment = 16;
inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;

// Four-character section tags, stored as a little-endian uint32 ("STRS" reads as text in a hex dump).
constexpr std::uint32_t fourcc(char a, char b, char c, char d) {
  return std::uint32_t(std::uint8_t(a)) | std::uint32_t(std::uint8_t(b)) << 8 |
         std::uint32_t(std::uint8_t(c)) << 16 | std::uint32_t(std::uint8_t(d)) << 24;
}

enum class SectionKind : std::uint32_t {
  Strings = fourcc('S', 'T', 'R', 'S'),    // blob: UTF-8 names
  Scene = fourcc('S', 'C', 'N', 'E'),      // exactly one SceneRecord
  Cameras = fourcc('C', 'A', 'M', 'S'),    // CameraRecord[]
  Lights = fourcc('L', 'G', 'H', 'T'),     // LightRecord[]
  Textures = fourcc('T', 'E', 'X', 'R'),   // TextureRecord[]
  Materials = fourcc('M', 'A', 'T', 'L'),  // MaterialRecord[]
  Meshes = fourcc('M', 'E', 'S', 'H'),     // MeshRecord[]
  Models = fourcc('M', 'O', 'D', 'L'),     // ModelRecord[]
  Parts = fourcc('P', 'A', 'R', 'T'),      // PartRecord[]
  Entities = fourcc('E', 'N', 'T', 'S'),   // EntityRecord[]
  Animators = fourcc('A', 'N', 'I', 'M'),  // AnimatorRecord[]
  Keyframes = fourcc('K', 'E', 'Y', 'S'),  // KeyframeRecord[]
  Vertices = fourcc('V', 'T', 'X', 'S'),   // blob: the data of every StreamRecord
  Indices = fourcc('I', 'D', 'X', 'S'),    // blob: uint32 indices of all meshes
  TexelData = fourcc('T', 'E', 'X', 'D'),  // blob: RGBA8 texels of all textures
  // Version 3: vertex streams and what posing needs.
  Streams = fourcc('S', 'T', 'R', 'M'),    // StreamRecord[]
  Morphs = fourcc('M', 'R', 'P', 'H'),     // MorphTargetRecord[]
  Frames = fourcc('F', 'R', 'M', 'S'),     // VertexFrameRecord[]
  Nodes = fourcc('N', 'O', 'D', 'E'),      // NodeRecord[]
  Skins = fourcc('S', 'K', 'I', 'N'),      // SkinRecord[]
  Joints = fourcc('J', 'N', 'T', 'S'),     // JointRecord[]
  Clips = fourcc('C', 'L', 'I', 'P'),      // ClipRecord[]
  Channels = fourcc('C', 'H', 'A', 'N'),   // ChannelRecord[]
  Samplers = fourcc('S', 'M', 'P', 'L'),   // SamplerRecord[]
  Tags = fourcc('T', 'A', 'G', 'S'),       // TagRecord[]
  AnimData = fourcc('A', 'N', 'M', 'D'),   // blob: float32 sampler keys, tag frames, node weights
  Expressions = fourcc('E', 'X', 'P', 'R'),  // blob: expression bytecode (pack/expression.h)
  // Version 4: the shading catalogue's parameter blocks and custom shaders.
  Params = fourcc('P', 'A', 'R', 'M'),     // ParamRecord[]
  Shaders = fourcc('S', 'H', 'D', 'R'),    // ShaderRecord[]
};

// ---------------------------------------------------------------------------------------------
// File framing

struct Header {
  std::array<char, 8> magic;      // kMagic
  std::uint16_t version_major;    // a reader refuses any major version but its own
  std::uint16_t version_minor;    // a reader accepts any minor version of its major
  std::uint32_t flags;            // 0; reserved
  std::uint64_t file_size;        // total bytes, header included
  std::uint64_t checksum;         // XXH3-64 of the whole file with this field read as zero
  std::uint32_t section_count;
  std::uint32_t section_table_offset;
  std::array<std::uint8_t, 24> reserved;  // zero
};

struct SectionEntry {
  std::uint32_t kind;         // SectionKind
  std::uint32_t record_size;  // bytes per record; 1 for blobs
  std::uint64_t offset;       // from the start of the file, a multiple of kSectionAlignment
  std::uint64_t size;         // bytes, == count * record_size
  std::uint64_t count;        // records (or bytes, for blobs)
};

struct StringRef {
  std::uint32_t offset;  // into the Strings blob
  std::uint32_t length;  // bytes
};

// ---------------------------------------------------------------------------------------------
// Enumerations stored in records. New values are added at the end; readers refuse values
// they do not know, so an old player never draws a pack it would misread.

enum class SkyKind : std::uint32_t { Color = 0, Gradient = 1, Environment = 2 };
enum class LightKind : std::uint32_t { Point = 0, Directional = 1, Spot = 2 };
// The shading models. Their names, parameters, needs and GLSL live in one catalogue,
// shading/catalogue.h, which the schema, the compiler and the player all take them from.
enum class Shading : std::uint32_t {
  Lambert = 0,
  Phong = 1,
  PhongHemisphereTexture = 2,
  PhongEnvironment = 3,
  Unlit = 4,  // diffuse (times its texture) plus emissive; no lights, no ambient
  // Version 4.
  BlinnPhong = 5,
  Toon = 6,
  CookTorrance = 7,
  Ward = 8,
  AshikhminShirley = 9,
  Pbr = 10,      // glTF metallic-roughness
  Custom = 11,   // the material's own GLSL (MaterialRecord::shader)
};
inline constexpr std::uint32_t kShadingCount = 12;
inline constexpr std::uint32_t kSkyKindCount = 3;
inline constexpr std::uint32_t kLightKindCount = 3;
// The type of a material parameter (ParamRecord::type) and of the GLSL uniform it sets.
enum class ParamType : std::uint32_t {
  Float = 0,    // value[0]; uniform float
  Vec2 = 1,     // value[0..1]
  Vec3 = 2,     // value[0..2]
  Vec4 = 3,     // value[0..3]
  Color = 4,    // value[0..2], linear RGB; uniform vec3
  Texture = 5,  // `texture`, a 2D texture; uniform sampler2D plus its uv transform and set
  Choice = 6,   // value[0] holds a small whole number, the option's index; uniform int
};
inline constexpr std::uint32_t kParamTypeCount = 7;
// glTF's alpha modes. Blend parts are drawn after every opaque one, sorted back to front.
enum class AlphaMode : std::uint32_t { Opaque = 0, Mask = 1, Blend = 2 };
inline constexpr std::uint32_t kAlphaModeCount = 3;
// Texture coordinates made in the vertex stage from the position q = texgen_matrix * (p, 1)
// (p in object or world space): Planar (q.x, q.y); Cylindrical (atan(q.x, q.z) / 2pi + 0.5,
// q.y); Spherical (atan(q.x, q.z) / 2pi + 0.5, acos(-q.y / |q|) / pi) ; Triplanar: three planar
// lookups (from q.zy, q.xz, q.xy, signed so no face is mirrored) blended by |n|^4 in q's axes; Projector (q.x / q.z, q.y / q.z)
// for a projector looking down +z of q's space. docs/rendering.md has the details.
enum class TexGen : std::uint32_t {
  None = 0, Planar = 1, Cylindrical = 2, Spherical = 3, Triplanar = 4, Projector = 5,
};
inline constexpr std::uint32_t kTexGenCount = 6;
enum class TexGenSpace : std::uint32_t { Object = 0, World = 1 };
inline constexpr std::uint32_t kTexGenSpaceCount = 2;
// How a material's outline is drawn (docs/rendering.md): the inverted hull (back faces pushed
// out along the normal by a width in pixels) or a screen-space pass on depth and normals.
enum class OutlineMode : std::uint32_t { None = 0, Hull = 1, Screen = 2 };
inline constexpr std::uint32_t kOutlineModeCount = 3;
// MaterialRecord::flags.
inline constexpr std::uint32_t kMaterialDoubleSided = 1u << 0;    // both faces lit, no culling
inline constexpr std::uint32_t kMaterialCastShadows = 1u << 1;
inline constexpr std::uint32_t kMaterialReceiveShadows = 1u << 2;
inline constexpr std::uint32_t kMaterialFlagsKnown = 0x7u;
// EntityRecord::shadow_flags: an entity may opt out of what its materials say.
inline constexpr std::uint32_t kEntityNoCastShadows = 1u << 0;
inline constexpr std::uint32_t kEntityNoReceiveShadows = 1u << 1;
inline constexpr std::uint32_t kEntityShadowFlagsKnown = 0x3u;
// Shadow map edge limits, texels (LightRecord::shadow_resolution, a power of two).
inline constexpr std::uint32_t kMinShadowResolution = 64;
inline constexpr std::uint32_t kMaxShadowResolution = 8192;
enum class ColorSpace : std::uint32_t { Linear = 0, Srgb = 1 };
inline constexpr std::uint32_t kColorSpaceCount = 2;
enum class Wrap : std::uint32_t { Repeat = 0, ClampToEdge = 1, MirroredRepeat = 2 };
inline constexpr std::uint32_t kWrapCount = 3;
enum class Filter : std::uint32_t { Nearest = 0, Linear = 1 };
inline constexpr std::uint32_t kFilterCount = 2;
enum class TextureKind : std::uint32_t { Texture2D = 0, Cube = 1 };
inline constexpr std::uint32_t kTextureKindCount = 2;
enum class AnimatorKind : std::uint32_t { Oscillate = 0, Spin = 1, Path = 2, Expression = 3, Ballistic = 4 };
inline constexpr std::uint32_t kAnimatorKindCount = 5;
enum class Channel : std::uint32_t { Translate = 0, Rotate = 1, Scale = 2 };
inline constexpr std::uint32_t kChannelCount = 3;
// How a path or a clip repeats: Loop wraps, Once holds the last value, PingPong runs back and forth.
enum class PathMode : std::uint32_t { Loop = 0, Once = 1, PingPong = 2 };
inline constexpr std::uint32_t kPathModeCount = 3;
enum class RotationMode : std::uint32_t { EulerXYZ = 0, Quaternion = 1 };
inline constexpr std::uint32_t kRotationModeCount = 2;
// A path animator's translation track between two keys.
enum class PathInterpolation : std::uint32_t { Linear = 0, Step = 1, CatmullRom = 2, Bezier = 3 };
inline constexpr std::uint32_t kPathInterpolationCount = 4;
// Easing of the segment that starts at a key: the segment fraction u in [0, 1] is remapped
// before interpolating. EaseIn u^2, EaseOut 1-(1-u)^2, EaseInOut smoothstep 3u^2-2u^3.
enum class Easing : std::uint32_t { Linear = 0, EaseIn = 1, EaseOut = 2, EaseInOut = 3 };
inline constexpr std::uint32_t kEasingCount = 4;
enum class Orient : std::uint32_t { None = 0, AlongPath = 1 };
inline constexpr std::uint32_t kOrientCount = 2;

// What a vertex stream holds. Position, Normal and Tangent of morph targets and vertex frames
// are the same semantics: a morph target's are deltas, a frame's are absolute.
enum class StreamSemantic : std::uint32_t {
  Position = 0,  // Float32 x3, model space
  Normal = 1,    // Float32 x3, unit length
  Tangent = 2,   // Float32 x4: xyz unit, w = +-1 handedness (a morph delta has w = 0)
  TexCoord = 3,  // Float32 x2, (0, 0) top-left of the image, as in glTF; set 0 or 1
  Color = 4,     // Float32 x4 or Unorm8/Unorm16 x4, linear RGBA, multiplies the diffuse colour
  Joints = 5,    // Uint8/Uint16 x4: indices into the part's skin's joints
  Weights = 6,   // Float32 x4 or Unorm8/Unorm16 x4: sum to 1 (checked within 1e-3 for Float32)
};
inline constexpr std::uint32_t kStreamSemanticCount = 7;
enum class ComponentType : std::uint32_t { Float32 = 0, Unorm8 = 1, Unorm16 = 2, Uint8 = 3, Uint16 = 4 };
inline constexpr std::uint32_t kComponentTypeCount = 5;
constexpr std::uint32_t component_size(ComponentType t) {
  switch (t) {
    case ComponentType::Float32: return 4;
    case ComponentType::Unorm8: case ComponentType::Uint8: return 1;
    case ComponentType::Unorm16: case ComponentType::Uint16: return 2;
  }
  return 0;
}

// What an animation channel drives.
enum class ChannelPath : std::uint32_t {
  Translation = 0,  // node translation, 3 components
  Rotation = 1,     // node rotation, unit quaternion xyzw, 4 components (slerp for Linear)
  Scale = 2,        // node scale, 3 components
  Weights = 3,      // the morph weights of the node's parts, one component per morph target
  VertexFrame = 4,  // the model's vertex frame, 1 component holding a frame index; Linear
                    // blends the vertices of the two key frames with the segment fraction
};
inline constexpr std::uint32_t kChannelPathCount = 5;
enum class Interpolation : std::uint32_t { Step = 0, Linear = 1, CubicSpline = 2 };
inline constexpr std::uint32_t kInterpolationCount = 3;
// What an entity is attached to on its parent entity (EntityRecord::attach_kind).
enum class AttachKind : std::uint32_t {
  None = 0,  // plain parenting: the parent's world matrix
  Tag = 1,   // attach_index is a TagRecord of the parent's model: follows its per-frame transform
  Node = 2,  // attach_index is a NodeRecord (a glTF joint or node) of the parent's model
};
inline constexpr std::uint32_t kAttachKindCount = 3;
// The most joints one skin may have; the compiler refuses more (never clips a skin).
inline constexpr std::uint32_t kMaxSkinJoints = 256;
// The most morph targets a mesh may carry; at most kMaxActiveMorphTargets non-zero weights
// are applied per primitive per frame (the largest ones).
inline constexpr std::uint32_t kMaxMorphTargets = 64;
inline constexpr std::uint32_t kMaxActiveMorphTargets = 8;
// The most bounces a ballistic animator may ask for (the scene schema's limit).
inline constexpr std::uint32_t kMaxBounces = 1000;

// ---------------------------------------------------------------------------------------------
// Records

struct SceneRecord {
  StringRef name;
  float duration;             // seconds, > 0
  float frame_rate;           // frames per second, > 0
  std::uint32_t default_camera;  // index into Cameras
  std::uint32_t sky_kind;     // SkyKind
  std::array<float, 3> sky_color;   // Color: the colour; Gradient: unused
  std::uint32_t environment;  // Environment: index of a Cube texture, else kNone
  std::array<float, 3> sky_top;     // Gradient: colour straight up
  std::uint32_t pad0;
  std::array<float, 3> sky_bottom;  // Gradient: colour straight down
  std::uint32_t pad1;
  std::array<float, 3> ambient_top;     // hemisphere ambient, linear RGB
  std::uint32_t pad2;
  std::array<float, 3> ambient_bottom;
  std::uint32_t pad3;
  // Version 4: image-based lighting from the environment sky, computed by the compiler.
  // ibl_specular: a Cube texture whose level k is the environment prefiltered with the GGX
  // lobe of roughness k / (mip_count - 1), or kNone (no environment, or no pbr or custom
  // material to read it: the player then reads the sky's own mips). irradiance_sh: 9
  // order-2 spherical-harmonic coefficients (RGB, in the order of docs/rendering.md) of the
  // cosine-weighted environment radiance, all zero without an environment.
  std::uint32_t ibl_specular = kNone;
  std::array<float, 27> irradiance_sh;
};

struct CameraRecord {
  StringRef name;
  std::array<float, 3> position;
  float yfov_degrees;            // vertical field of view, (0, 180)
  std::array<float, 4> rotation; // world-from-camera unit quaternion (x, y, z, w); camera looks down -z
  float near_plane;              // > 0
  float far_plane;               // > near_plane
  std::array<std::uint32_t, 2> pad;
};

struct LightRecord {
  StringRef name;
  std::uint32_t kind;           // LightKind
  float intensity;              // multiplies color: Llight = color * intensity
  std::array<float, 3> color;   // linear RGB
  std::uint32_t pad0;
  std::array<float, 3> position;   // Point: world position
  std::uint32_t pad1;
  std::array<float, 3> direction;  // Directional: unit vector the light travels along
  std::uint32_t pad2;
  std::array<float, 3> attenuation;  // Point and Spot: constant, linear, quadratic; (1, 0, 0) is none
  std::uint32_t pad3;
  // Version 4. Spot: `position` and `direction` as for Point and Directional; full radiance
  // inside spot_inner_degrees of the axis, none beyond spot_outer_degrees, smoothstep between.
  float spot_inner_degrees;       // Spot: 0 <= inner <= outer
  float spot_outer_degrees;       // Spot: (0, 90)
  std::uint32_t shadow;           // 1: Directional and Spot lights cast shadow maps; 0: none
  std::uint32_t shadow_resolution;  // shadow map edge in texels, a power of two in [64, 8192]
  float shadow_bias;              // constant depth bias, in shadow-map texels, >= 0
  float shadow_slope_bias;        // slope-scaled bias factor, >= 0
  float shadow_softness;          // percentage-closer filter radius in texels, >= 0
  std::uint32_t pad4;
};

struct TextureRecord {
  StringRef name;
  std::uint32_t kind;          // TextureKind
  std::uint32_t width;         // level 0, texels
  std::uint32_t height;
  std::uint32_t faces;         // 1 for Texture2D, 6 for Cube (+x, -x, +y, -y, +z, -z)
  std::uint32_t mip_count;     // full chain down to 1x1
  std::uint32_t color_space;   // ColorSpace: Srgb texels are sRGB-encoded, mips filtered in linear
  std::uint32_t wrap_s;        // Wrap
  std::uint32_t wrap_t;
  std::uint32_t min_filter;    // Filter, with linear filtering between mip levels
  std::uint32_t mag_filter;    // Filter
  std::uint64_t data_offset;   // into TexelData; RGBA8, face-major then level, tightly packed
  std::uint64_t data_size;     // == texel_data_size(width, height, faces, mip_count)
};

struct MaterialRecord {
  StringRef name;
  std::uint32_t shading;            // Shading
  std::uint32_t diffuse_texture;    // index into Textures, or kNone
  std::array<float, 3> diffuse;     // rho_d, linear RGB; multiplies the texture when both are set
  float shininess;                  // Phong exponent s
  std::array<float, 3> specular;    // rho_s
  float reflectivity;               // rho_r, scalar
  std::array<float, 3> emissive;    // linear RGB radiance added to the shaded colour, >= 0
  std::uint32_t pad0;
  // Texture coordinates seen by diffuse_texture: (u', v') = (m[0] u + m[1] v + m[2],
  // m[3] u + m[4] v + m[5]), row-major 2x3. Identity when the scene sets no uv transform.
  std::array<float, 6> uv_transform;
  // Version 4. The fields above are the parameters every shading model shares (the seed
  // models' own); everything else a model takes is its parameter block: ParamRecords
  // [first_param, first_param + param_count), each naming one of the model's catalogue
  // parameters (or, for Custom, one of the author's uniforms). A parameter the block leaves
  // out has the catalogue's default.
  std::uint32_t first_param;
  std::uint32_t param_count;
  std::uint32_t shader;          // Custom: index into Shaders; every other model: kNone
  std::uint32_t alpha_mode;      // AlphaMode; alpha is diffuse texture alpha times vertex alpha times `alpha` param
  float alpha_cutoff;            // Mask: fragments with alpha below it are discarded; [0, 1]
  std::uint32_t flags;           // kMaterial* bits
  std::uint32_t texgen;          // TexGen; None: the mesh's own texture coordinates
  std::uint32_t texgen_space;    // TexGenSpace the position is taken in
  std::array<float, 12> texgen_matrix;  // row-major 3x4: q = M * (p, 1)
  std::uint32_t outline_mode;    // OutlineMode
  float outline_width;           // pixels, >= 0, the same at any distance and resolution
  std::array<float, 3> outline_color;  // linear RGB
  std::uint32_t pad1;
};

// One entry of a material's parameter block. Named, so the block does not depend on the
// order of the catalogue's parameters, and the player sets the uniform u_<name>.
struct ParamRecord {
  StringRef name;                // a catalogue parameter of the material's model, or a custom uniform
  std::uint32_t type;            // ParamType
  std::uint32_t texture;         // Texture: index into Textures (a 2D texture); else kNone
  std::array<float, 4> value;    // as ParamType says; unused components 0
  std::uint32_t texcoord_set;    // Texture: 0 or 1
  std::uint32_t pad0;
  std::array<float, 6> uv_transform;  // Texture: as MaterialRecord::uv_transform
};

// A custom shading function, checked by the compiler against the program it is part of
// (shading/program_source.h). The source is UTF-8 in the Strings blob.
struct ShaderRecord {
  StringRef name;    // the author's file, as the scene names it, for messages
  StringRef source;  // the GLSL text as checked
};

inline constexpr std::array<float, 6> kIdentityUvTransform = {1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f};

// What a part whose material is kNone, on an entity without an override, is drawn with: the
// scene format's defaults for a material (Lambertian, diffuse 0.8 grey, no texture).
constexpr MaterialRecord default_material() {
  MaterialRecord m{};
  m.shading = static_cast<std::uint32_t>(Shading::Lambert);
  m.diffuse_texture = kNone;
  m.diffuse = {0.8f, 0.8f, 0.8f};
  m.shininess = 32.0f;
  m.specular = {0.0f, 0.0f, 0.0f};
  m.reflectivity = 0.0f;
  m.emissive = {0.0f, 0.0f, 0.0f};
  m.uv_transform = kIdentityUvTransform;
  m.first_param = 0;
  m.param_count = 0;
  m.shader = kNone;
  m.alpha_mode = static_cast<std::uint32_t>(AlphaMode::Opaque);
  m.alpha_cutoff = 0.5f;
  m.flags = kMaterialCastShadows | kMaterialReceiveShadows;
  m.texgen = static_cast<std::uint32_t>(TexGen::None);
  m.texgen_space = static_cast<std::uint32_t>(TexGenSpace::Object);
  m.texgen_matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  m.outline_mode = static_cast<std::uint32_t>(OutlineMode::None);
  m.outline_width = 0.0f;
  m.outline_color = {0.0f, 0.0f, 0.0f};
  return m;
}

// The compiler's in-memory interleaved form of a mesh's three base streams (Position, Normal,
// TexCoord set 0). Not a record: the writer never stores it; meshes are stored as streams.
struct Vertex {
  std::array<float, 3> position;
  std::array<float, 3> normal;  // unit length
  std::array<float, 2> uv;      // (0, 0) top-left of the image, as in glTF
};

// One array of per-vertex values: vertex_count elements of `components` values of `format`,
// tightly packed, at `offset` in the Vertices blob. Owned by a mesh, a morph target or a frame,
// which gives the vertex count.
struct StreamRecord {
  std::uint32_t semantic;    // StreamSemantic
  std::uint32_t set;         // TexCoord: 0 or 1; Color, Joints, Weights: 0; others 0
  std::uint32_t format;      // ComponentType, as the semantic allows
  std::uint32_t components;  // as the semantic requires (see StreamSemantic)
  std::uint64_t offset;      // bytes into Vertices, a multiple of kSectionAlignment
  std::uint64_t size;        // == vertex_count * components * component_size(format)
};

struct MeshRecord {
  std::uint32_t vertex_count;
  std::uint32_t index_count;     // a multiple of 3: triangle list
  std::uint64_t index_offset;    // bytes into Indices, a multiple of kSectionAlignment
  // Streams [first_stream, first_stream + stream_count): at most one per (semantic, set);
  // Position and Normal always, the others only when the mesh has them. Joints and Weights
  // come together or not at all.
  std::uint32_t first_stream;
  std::uint32_t stream_count;
  std::uint32_t first_morph;     // Morphs [first_morph, first_morph + morph_count)
  std::uint32_t morph_count;     // <= kMaxMorphTargets
  std::uint32_t first_frame;     // Frames [first_frame, first_frame + frame_count); 0 = rigid
  std::uint32_t frame_count;
  std::array<float, 3> bounds_min;  // of the base positions (and of every frame, when it has frames)
  std::array<float, 3> bounds_max;
};

// A glTF morph target: deltas added to the mesh's base streams, weighted.
struct MorphTargetRecord {
  StringRef name;
  std::uint32_t first_stream;  // Position, Normal and/or Tangent deltas, Float32, same vertex count
  std::uint32_t stream_count;  // 1..3, at most one per semantic
  float default_weight;        // the mesh's `weights` (0 when it has none)
  std::uint32_t pad0;
};

// One pose of a vertex-animated mesh (MD2, MD3): absolute positions and normals. The mesh's
// own Position and Normal streams hold frame 0.
struct VertexFrameRecord {
  StringRef name;              // e.g. "run3"
  std::uint32_t first_stream;  // exactly a Position and a Normal stream, Float32 x3
  std::uint32_t stream_count;  // 2
  std::array<float, 3> bounds_min;
  std::array<float, 3> bounds_max;
};

struct ModelRecord {
  StringRef name;
  std::uint32_t first_part;  // Parts [first_part, first_part + part_count)
  std::uint32_t part_count;
  std::array<float, 3> bounds_min;  // of all parts in the bind pose, in model space
  std::uint32_t pad0;
  std::array<float, 3> bounds_max;
  std::uint32_t pad1;
  // Version 3. Ranges a model owns; records never refer outside their model's ranges.
  std::uint32_t first_node;  // Nodes: the model's own hierarchy, kept when anything animates it
  std::uint32_t node_count;
  std::uint32_t first_skin;  // Skins
  std::uint32_t skin_count;
  std::uint32_t first_clip;  // Clips, in file order; the first is what a model compiled alone plays
  std::uint32_t clip_count;
  std::uint32_t first_tag;   // Tags (MD3 attachment points)
  std::uint32_t tag_count;
};

struct PartRecord {
  std::uint32_t mesh;      // index into Meshes
  std::uint32_t material;  // the model's own material, or kNone for the default material
  // Model-from-part, column-major. When `node` is set, the part is at node_model * transform,
  // node_model being the posed node's model-space matrix.
  std::array<float, 16> transform;
  // Version 3.
  std::uint32_t node;  // index into Nodes (in the model's range), or kNone: fixed at `transform`
  // Index into Skins (in the model's range), or kNone. A skinned part is placed by its joints
  // only: model-space position = sum_i w_i * joint_model_i * inverse_bind_i * p, and `node`
  // and `transform` are ignored, as glTF says. Its mesh has Joints and Weights streams, every
  // joint index below the skin's joint_count.
  std::uint32_t skin;
};

// A node of a model's own hierarchy (glTF nodes; empty for formats without one). Its local
// matrix is T * R * S of the fields below unless a clip animates them.
struct NodeRecord {
  StringRef name;              // as in the source file ("" when it had none)
  std::uint32_t parent;        // index into Nodes, before this one and in the same model, or kNone
  std::uint32_t weight_count;  // the node's own default morph weights, 0 = its meshes' defaults
  std::array<float, 3> translate;
  std::array<float, 4> rotation;  // unit quaternion (x, y, z, w)
  std::array<float, 3> scale;
  std::uint32_t weights_offset;   // float index into AnimData of weight_count floats
  std::uint32_t pad0;
};

struct SkinRecord {
  StringRef name;
  std::uint32_t first_joint;  // Joints [first_joint, first_joint + joint_count)
  std::uint32_t joint_count;  // 1..kMaxSkinJoints
  std::uint32_t skeleton;     // index into Nodes (the common root), or kNone
  std::uint32_t pad0;
};

struct JointRecord {
  std::uint32_t node;  // index into Nodes, in the skin's model
  std::uint32_t pad0;
  std::array<float, 16> inverse_bind;  // column-major, joint-from-model in the bind pose
};

// A named animation of a model: channels driving its nodes (glTF) or its vertex frames (MD2,
// MD3). Sampled at clip time c in [0, duration]; how scene time maps to c is the entity's
// playback (EntityRecord::clip_*).
struct ClipRecord {
  StringRef name;
  float duration;              // seconds, >= 0: the largest key time of its samplers
  std::uint32_t first_channel; // Channels [first_channel, first_channel + channel_count)
  std::uint32_t channel_count;
  float frame_rate;            // vertex-frame clips: frames per second they were built at; else 0
};

struct ChannelRecord {
  std::uint32_t sampler;  // index into Samplers
  std::uint32_t node;     // index into Nodes of the clip's model; kNone for VertexFrame
  std::uint32_t path;     // ChannelPath
  std::uint32_t pad0;
};

// Keys of one channel in AnimData: key_count strictly increasing times (>= 0) at
// input_offset, then key_count * components output values at output_offset (three times as
// many for CubicSpline: in-tangent, value, out-tangent per key, as glTF stores them).
struct SamplerRecord {
  std::uint32_t interpolation;  // Interpolation
  std::uint32_t key_count;      // >= 1
  std::uint32_t input_offset;   // float index into AnimData
  std::uint32_t output_offset;  // float index into AnimData
  std::uint32_t components;     // 3 (Translation, Scale), 4 (Rotation), 1 (VertexFrame), targets (Weights)
  std::uint32_t pad0;
};

// An attachment point of a vertex-animated model (MD3 tag): one transform per vertex frame of
// the model, frame_count * 12 floats at data_offset: origin xyz, then the x, y and z axes.
struct TagRecord {
  StringRef name;               // e.g. "tag_weapon"
  std::uint32_t data_offset;    // float index into AnimData
  std::uint32_t frame_count;    // the model's vertex frame count
};

struct EntityRecord {
  StringRef name;
  std::uint32_t parent;          // index into Entities, < this entity's index, or kNone
  std::uint32_t model;           // index into Models, or kNone: a pivot or group, drawn as nothing
  std::uint32_t material;        // overrides every part's material, or kNone
  std::uint32_t rotation_mode;   // RotationMode: which of euler/quaternion is authoritative
  std::array<float, 3> translate;
  std::uint32_t first_animator;  // Animators [first_animator, first_animator + animator_count)
  std::array<float, 3> euler_degrees;  // rotation about x, then y, then z (R = Rz * Ry * Rx)
  std::uint32_t animator_count;
  std::array<float, 4> rotation;  // unit quaternion (x, y, z, w), equal to the euler angles when those rule
  std::array<float, 3> scale;
  std::uint32_t pad0;
  // Version 3: clip playback. Clip time c at scene time t >= clip_start: u = (t - clip_start) *
  // clip_speed, then Loop wraps u into [0, duration) (floored, so negative u wraps too), Once
  // clamps it to [0, duration], PingPong reflects it into [0, duration]. Before clip_start,
  // c = 0. A clip of duration 0 is always at c = 0.
  std::uint32_t clip;        // index into Clips of the entity's model, or kNone: bind pose
  float clip_speed;          // any finite value; negative plays backwards
  std::uint32_t clip_mode;   // PathMode
  float clip_start;          // scene seconds
  // Cross-fade: from fade_start for fade_duration seconds the pose is the mix of `clip` and
  // `fade_clip` (its own playback starting at fade_start), then `fade_clip` alone.
  std::uint32_t fade_clip;   // index into Clips of the entity's model, or kNone: no fade
  float fade_start;          // scene seconds
  float fade_duration;       // seconds, >= 0
  float fade_speed;
  std::uint32_t fade_mode;   // PathMode
  // Attachment to `parent` (which must then be set): world = parent_world * attach * local.
  std::uint32_t attach_kind;   // AttachKind
  std::uint32_t attach_index;  // a TagRecord or NodeRecord of the parent's model, as attach_kind says
  std::uint32_t shadow_flags;  // Version 4: kEntity* bits, opting out of its materials' shadows
};

struct AnimatorRecord {
  std::uint32_t kind;       // AnimatorKind
  std::uint32_t channel;    // Oscillate: Channel it drives
  std::uint32_t component;  // Oscillate: 0, 1 or 2 (x, y, z)
  std::uint32_t path_mode;  // Path: PathMode
  // Oscillate: value = amplitude * cos(2*pi*frequency*t + phase) + offset, replacing the
  // component (for Rotate, the Euler angle in degrees).
  float amplitude;
  float frequency;      // Hz
  float phase_radians;
  float offset;
  // Spin: rotation of degrees_per_second * t about axis, applied after the entity's own rotation.
  std::array<float, 3> axis;  // unit vector
  float degrees_per_second;
  // Path: one keyframe track per channel, Keyframes [first, first + count); count 0 = none.
  std::array<std::uint32_t, 3> track_first;  // indexed by Channel
  std::array<std::uint32_t, 3> track_count;
  // Version 3.
  // Path: how translation moves between keys, and whether the entity turns to face along it
  // (its +z, a model's front as glTF defines it, towards the direction of travel, y up), replacing the rotation.
  std::uint32_t interpolation;  // PathInterpolation
  std::uint32_t orient;         // Orient
  // Expression: value = f(t) replaces `component` of `channel` (Rotate: Euler degrees), the
  // bytecode being Expressions [expression_offset, expression_offset + expression_size).
  // A non-finite value leaves the component as the animators before it left it.
  std::uint32_t expression_offset;
  std::uint32_t expression_size;
  // Ballistic: translate(t) = translate0 + v0 (t - start) + a (t - start)^2 / 2 from `start`
  // seconds, translate0 being the translation before this animator. With a ground (ground != 0)
  // the entity bounces off the plane y = ground_height, its speed along y times restitution
  // each time, in closed form per bounce; after max_bounces, or once a bounce would last less
  // than 1 ms, it rests on the ground.
  std::array<float, 3> velocity;
  float start;
  std::array<float, 3> acceleration;
  std::uint32_t ground;
  float ground_height;
  float restitution;            // [0, 1]
  std::uint32_t max_bounces;
  std::uint32_t pad0;
};

struct KeyframeRecord {
  float time;                  // seconds, strictly increasing within a track
  std::array<float, 4> value;  // Translate/Scale: xyz, w = 0; Rotate: unit quaternion xyzw
  // Version 3.
  std::uint32_t easing;        // Easing of the segment from this key to the next
  // Bezier translation: control points value + handle_out of this key and next value +
  // handle_in of the next key (zero handles make the segment a straight line).
  std::array<float, 3> handle_in;
  std::array<float, 3> handle_out;
};

// ---------------------------------------------------------------------------------------------
// Field lists: the one place that says in which order the bytes of a record are written.
// visit_fields(record, f) calls f(field, "name") on every field in file order; the writer,
// the reader and the verifier's messages all walk these, so a field added here is written,
// read and named alike. They are constexpr so the
// size checks at the end of this file run at compile time.

template <class F> constexpr void visit_fields(Header& r, F&& f) {
  f(r.magic, "magic"); f(r.version_major, "version_major"); f(r.version_minor, "version_minor");
  f(r.flags, "flags"); f(r.file_size, "file_size"); f(r.checksum, "checksum");
  f(r.section_count, "section_count"); f(r.section_table_offset, "section_table_offset");
  f(r.reserved, "reserved");
}
template <class F> constexpr void visit_fields(SectionEntry& r, F&& f) {
  f(r.kind, "kind"); f(r.record_size, "record_size"); f(r.offset, "offset"); f(r.size, "size");
  f(r.count, "count");
}
template <class F> constexpr void visit_fields(StringRef& r, F&& f) {
  f(r.offset, "offset"); f(r.length, "length");
}
template <class F> constexpr void visit_fields(SceneRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.duration, "duration");
  f(r.frame_rate, "frame_rate"); f(r.default_camera, "default_camera"); f(r.sky_kind, "sky_kind");
  f(r.sky_color, "sky_color"); f(r.environment, "environment"); f(r.sky_top, "sky_top");
  f(r.pad0, "pad0"); f(r.sky_bottom, "sky_bottom"); f(r.pad1, "pad1");
  f(r.ambient_top, "ambient_top"); f(r.pad2, "pad2"); f(r.ambient_bottom, "ambient_bottom");
  f(r.pad3, "pad3"); f(r.ibl_specular, "ibl_specular"); f(r.irradiance_sh, "irradiance_sh");
}
template <class F> constexpr void visit_fields(CameraRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.position, "position");
  f(r.yfov_degrees, "yfov_degrees"); f(r.rotation, "rotation"); f(r.near_plane, "near_plane");
  f(r.far_plane, "far_plane"); f(r.pad, "pad");
}
template <class F> constexpr void visit_fields(LightRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.kind, "kind");
  f(r.intensity, "intensity"); f(r.color, "color"); f(r.pad0, "pad0"); f(r.position, "position");
  f(r.pad1, "pad1"); f(r.direction, "direction"); f(r.pad2, "pad2");
  f(r.attenuation, "attenuation"); f(r.pad3, "pad3");
  f(r.spot_inner_degrees, "spot_inner_degrees"); f(r.spot_outer_degrees, "spot_outer_degrees");
  f(r.shadow, "shadow"); f(r.shadow_resolution, "shadow_resolution"); f(r.shadow_bias, "shadow_bias");
  f(r.shadow_slope_bias, "shadow_slope_bias"); f(r.shadow_softness, "shadow_softness"); f(r.pad4, "pad4");
}
template <class F> constexpr void visit_fields(TextureRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.kind, "kind");
  f(r.width, "width"); f(r.height, "height"); f(r.faces, "faces"); f(r.mip_count, "mip_count");
  f(r.color_space, "color_space"); f(r.wrap_s, "wrap_s"); f(r.wrap_t, "wrap_t");
  f(r.min_filter, "min_filter"); f(r.mag_filter, "mag_filter"); f(r.data_offset, "data_offset");
  f(r.data_size, "data_size");
}
template <class F> constexpr void visit_fields(MaterialRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.shading, "shading");
  f(r.diffuse_texture, "diffuse_texture"); f(r.diffuse, "diffuse"); f(r.shininess, "shininess");
  f(r.specular, "specular"); f(r.reflectivity, "reflectivity"); f(r.emissive, "emissive");
  f(r.pad0, "pad0"); f(r.uv_transform, "uv_transform");
  f(r.first_param, "first_param"); f(r.param_count, "param_count"); f(r.shader, "shader");
  f(r.alpha_mode, "alpha_mode"); f(r.alpha_cutoff, "alpha_cutoff"); f(r.flags, "flags");
  f(r.texgen, "texgen"); f(r.texgen_space, "texgen_space"); f(r.texgen_matrix, "texgen_matrix");
  f(r.outline_mode, "outline_mode"); f(r.outline_width, "outline_width");
  f(r.outline_color, "outline_color"); f(r.pad1, "pad1");
}
template <class F> constexpr void visit_fields(ParamRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.type, "type");
  f(r.texture, "texture"); f(r.value, "value"); f(r.texcoord_set, "texcoord_set"); f(r.pad0, "pad0");
  f(r.uv_transform, "uv_transform");
}
template <class F> constexpr void visit_fields(ShaderRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length");
  f(r.source.offset, "source.offset"); f(r.source.length, "source.length");
}
template <class F> constexpr void visit_fields(Vertex& r, F&& f) {
  f(r.position, "position"); f(r.normal, "normal"); f(r.uv, "uv");
}
template <class F> constexpr void visit_fields(StreamRecord& r, F&& f) {
  f(r.semantic, "semantic"); f(r.set, "set"); f(r.format, "format"); f(r.components, "components");
  f(r.offset, "offset"); f(r.size, "size");
}
template <class F> constexpr void visit_fields(MeshRecord& r, F&& f) {
  f(r.vertex_count, "vertex_count"); f(r.index_count, "index_count");
  f(r.index_offset, "index_offset"); f(r.first_stream, "first_stream");
  f(r.stream_count, "stream_count"); f(r.first_morph, "first_morph"); f(r.morph_count, "morph_count");
  f(r.first_frame, "first_frame"); f(r.frame_count, "frame_count");
  f(r.bounds_min, "bounds_min"); f(r.bounds_max, "bounds_max");
}
template <class F> constexpr void visit_fields(MorphTargetRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length");
  f(r.first_stream, "first_stream"); f(r.stream_count, "stream_count");
  f(r.default_weight, "default_weight"); f(r.pad0, "pad0");
}
template <class F> constexpr void visit_fields(VertexFrameRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length");
  f(r.first_stream, "first_stream"); f(r.stream_count, "stream_count");
  f(r.bounds_min, "bounds_min"); f(r.bounds_max, "bounds_max");
}
template <class F> constexpr void visit_fields(ModelRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.first_part, "first_part");
  f(r.part_count, "part_count"); f(r.bounds_min, "bounds_min"); f(r.pad0, "pad0");
  f(r.bounds_max, "bounds_max"); f(r.pad1, "pad1");
  f(r.first_node, "first_node"); f(r.node_count, "node_count"); f(r.first_skin, "first_skin");
  f(r.skin_count, "skin_count"); f(r.first_clip, "first_clip"); f(r.clip_count, "clip_count");
  f(r.first_tag, "first_tag"); f(r.tag_count, "tag_count");
}
template <class F> constexpr void visit_fields(PartRecord& r, F&& f) {
  f(r.mesh, "mesh"); f(r.material, "material"); f(r.transform, "transform"); f(r.node, "node");
  f(r.skin, "skin");
}
template <class F> constexpr void visit_fields(NodeRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.parent, "parent");
  f(r.weight_count, "weight_count"); f(r.translate, "translate"); f(r.rotation, "rotation");
  f(r.scale, "scale"); f(r.weights_offset, "weights_offset"); f(r.pad0, "pad0");
}
template <class F> constexpr void visit_fields(SkinRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length");
  f(r.first_joint, "first_joint"); f(r.joint_count, "joint_count"); f(r.skeleton, "skeleton");
  f(r.pad0, "pad0");
}
template <class F> constexpr void visit_fields(JointRecord& r, F&& f) {
  f(r.node, "node"); f(r.pad0, "pad0"); f(r.inverse_bind, "inverse_bind");
}
template <class F> constexpr void visit_fields(ClipRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.duration, "duration");
  f(r.first_channel, "first_channel"); f(r.channel_count, "channel_count");
  f(r.frame_rate, "frame_rate");
}
template <class F> constexpr void visit_fields(ChannelRecord& r, F&& f) {
  f(r.sampler, "sampler"); f(r.node, "node"); f(r.path, "path"); f(r.pad0, "pad0");
}
template <class F> constexpr void visit_fields(SamplerRecord& r, F&& f) {
  f(r.interpolation, "interpolation"); f(r.key_count, "key_count");
  f(r.input_offset, "input_offset"); f(r.output_offset, "output_offset");
  f(r.components, "components"); f(r.pad0, "pad0");
}
template <class F> constexpr void visit_fields(TagRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length");
  f(r.data_offset, "data_offset"); f(r.frame_count, "frame_count");
}
template <class F> constexpr void visit_fields(EntityRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.parent, "parent");
  f(r.model, "model"); f(r.material, "material"); f(r.rotation_mode, "rotation_mode");
  f(r.translate, "translate"); f(r.first_animator, "first_animator");
  f(r.euler_degrees, "euler_degrees"); f(r.animator_count, "animator_count");
  f(r.rotation, "rotation"); f(r.scale, "scale"); f(r.pad0, "pad0");
  f(r.clip, "clip"); f(r.clip_speed, "clip_speed"); f(r.clip_mode, "clip_mode");
  f(r.clip_start, "clip_start"); f(r.fade_clip, "fade_clip"); f(r.fade_start, "fade_start");
  f(r.fade_duration, "fade_duration"); f(r.fade_speed, "fade_speed"); f(r.fade_mode, "fade_mode");
  f(r.attach_kind, "attach_kind"); f(r.attach_index, "attach_index"); f(r.shadow_flags, "shadow_flags");
}
template <class F> constexpr void visit_fields(AnimatorRecord& r, F&& f) {
  f(r.kind, "kind"); f(r.channel, "channel"); f(r.component, "component");
  f(r.path_mode, "path_mode"); f(r.amplitude, "amplitude"); f(r.frequency, "frequency");
  f(r.phase_radians, "phase_radians"); f(r.offset, "offset"); f(r.axis, "axis");
  f(r.degrees_per_second, "degrees_per_second"); f(r.track_first, "track_first");
  f(r.track_count, "track_count"); f(r.interpolation, "interpolation"); f(r.orient, "orient");
  f(r.expression_offset, "expression_offset"); f(r.expression_size, "expression_size");
  f(r.velocity, "velocity"); f(r.start, "start"); f(r.acceleration, "acceleration");
  f(r.ground, "ground"); f(r.ground_height, "ground_height"); f(r.restitution, "restitution");
  f(r.max_bounces, "max_bounces"); f(r.pad0, "pad0");
}
template <class F> constexpr void visit_fields(KeyframeRecord& r, F&& f) {
  f(r.time, "time"); f(r.value, "value"); f(r.easing, "easing"); f(r.handle_in, "handle_in");
  f(r.handle_out, "handle_out");
}

// Which section holds which record type.
template <class R> struct SectionOf;
template <> struct SectionOf<SceneRecord> { static constexpr SectionKind kind = SectionKind::Scene; };
template <> struct SectionOf<CameraRecord> { static constexpr SectionKind kind = SectionKind::Cameras; };
template <> struct SectionOf<LightRecord> { static constexpr SectionKind kind = SectionKind::Lights; };
template <> struct SectionOf<TextureRecord> { static constexpr SectionKind kind = SectionKind::Textures; };
template <> struct SectionOf<MaterialRecord> { static constexpr SectionKind kind = SectionKind::Materials; };
template <> struct SectionOf<MeshRecord> { static constexpr SectionKind kind = SectionKind::Meshes; };
template <> struct SectionOf<ModelRecord> { static constexpr SectionKind kind = SectionKind::Models; };
template <> struct SectionOf<PartRecord> { static constexpr SectionKind kind = SectionKind::Parts; };
template <> struct SectionOf<EntityRecord> { static constexpr SectionKind kind = SectionKind::Entities; };
template <> struct SectionOf<AnimatorRecord> { static constexpr SectionKind kind = SectionKind::Animators; };
template <> struct SectionOf<KeyframeRecord> { static constexpr SectionKind kind = SectionKind::Keyframes; };
template <> struct SectionOf<StreamRecord> { static constexpr SectionKind kind = SectionKind::Streams; };
template <> struct SectionOf<MorphTargetRecord> { static constexpr SectionKind kind = SectionKind::Morphs; };
template <> struct SectionOf<VertexFrameRecord> { static constexpr SectionKind kind = SectionKind::Frames; };
template <> struct SectionOf<NodeRecord> { static constexpr SectionKind kind = SectionKind::Nodes; };
template <> struct SectionOf<SkinRecord> { static constexpr SectionKind kind = SectionKind::Skins; };
template <> struct SectionOf<JointRecord> { static constexpr SectionKind kind = SectionKind::Joints; };
template <> struct SectionOf<ClipRecord> { static constexpr SectionKind kind = SectionKind::Clips; };
template <> struct SectionOf<ChannelRecord> { static constexpr SectionKind kind = SectionKind::Channels; };
template <> struct SectionOf<SamplerRecord> { static constexpr SectionKind kind = SectionKind::Samplers; };
template <> struct SectionOf<TagRecord> { static constexpr SectionKind kind = SectionKind::Tags; };
template <> struct SectionOf<ParamRecord> { static constexpr SectionKind kind = SectionKind::Params; };
template <> struct SectionOf<ShaderRecord> { static constexpr SectionKind kind = SectionKind::Shaders; };

// Bytes a field or record takes on disk, summed over its field list: what a section's
// record_size holds. Independent of the struct layout the compiler chose.
template <class T> struct IsStdArray : std::false_type {};
template <class T, std::size_t N> struct IsStdArray<std::array<T, N>> : std::true_type {};
template <class T> constexpr std::size_t field_size() {
  if constexpr (IsStdArray<T>::value) {
    return std::tuple_size<T>::value * field_size<typename T::value_type>();
  } else {
    return sizeof(T);
  }
}
template <class R> constexpr std::size_t serialized_size() {
  R r{};
  std::size_t n = 0;
  visit_fields(r, [&n](auto& field, const char*) {
    n += field_size<std::remove_cvref_t<decltype(field)>>();
  });
  return n;
}

// Largest texture edge a pack may hold; the compiler enforces it before decoding.
inline constexpr std::uint32_t kMaxTextureSize = 16384;

// Bytes of a texture's texel data: every face carries the full chain, each level
// max(1, w >> i) x max(1, h >> i) RGBA8 texels. Returns 0 on overflow or an invalid shape.
constexpr std::uint64_t texel_data_size(std::uint32_t width, std::uint32_t height,
                                        std::uint32_t faces, std::uint32_t mip_count) {
  if (width == 0 || height == 0 || width > kMaxTextureSize || height > kMaxTextureSize) return 0;
  if (faces == 0 || faces > 6 || mip_count == 0 || mip_count > 32) return 0;
  std::uint64_t per_face = 0;
  for (std::uint32_t i = 0; i < mip_count; ++i) {
    const std::uint64_t w = (width >> i) ? (width >> i) : 1;
    const std::uint64_t h = (height >> i) ? (height >> i) : 1;
    per_face += w * h * 4;  // <= 2^34 per level given the size cap: no overflow
  }
  return per_face * faces;
}

// Number of levels of a full mip chain for a w x h image.
constexpr std::uint32_t full_mip_count(std::uint32_t width, std::uint32_t height) {
  std::uint32_t n = 1;
  for (std::uint32_t m = width > height ? width : height; m > 1; m >>= 1) ++n;
  return n;
}

// ---------------------------------------------------------------------------------------------
// The structs mirror the file layout exactly; these catch any implicit padding.

#define DIORAMA_PACK_SIZE(T, n) static_assert(sizeof(T) == (n), #T " must be " #n " bytes on disk")
DIORAMA_PACK_SIZE(Header, 64);
DIORAMA_PACK_SIZE(SectionEntry, 32);
DIORAMA_PACK_SIZE(StringRef, 8);
DIORAMA_PACK_SIZE(SceneRecord, 216);
DIORAMA_PACK_SIZE(CameraRecord, 56);
DIORAMA_PACK_SIZE(LightRecord, 112);
DIORAMA_PACK_SIZE(TextureRecord, 64);
DIORAMA_PACK_SIZE(MaterialRecord, 192);
DIORAMA_PACK_SIZE(ParamRecord, 64);
DIORAMA_PACK_SIZE(ShaderRecord, 16);
DIORAMA_PACK_SIZE(Vertex, 32);
DIORAMA_PACK_SIZE(StreamRecord, 32);
DIORAMA_PACK_SIZE(MeshRecord, 64);
DIORAMA_PACK_SIZE(MorphTargetRecord, 24);
DIORAMA_PACK_SIZE(VertexFrameRecord, 40);
DIORAMA_PACK_SIZE(ModelRecord, 80);
DIORAMA_PACK_SIZE(PartRecord, 80);
DIORAMA_PACK_SIZE(NodeRecord, 64);
DIORAMA_PACK_SIZE(SkinRecord, 24);
DIORAMA_PACK_SIZE(JointRecord, 72);
DIORAMA_PACK_SIZE(ClipRecord, 24);
DIORAMA_PACK_SIZE(ChannelRecord, 16);
DIORAMA_PACK_SIZE(SamplerRecord, 24);
DIORAMA_PACK_SIZE(TagRecord, 16);
DIORAMA_PACK_SIZE(EntityRecord, 136);
DIORAMA_PACK_SIZE(AnimatorRecord, 136);
DIORAMA_PACK_SIZE(KeyframeRecord, 48);
#undef DIORAMA_PACK_SIZE

// A field missing from a visit_fields list would silently vanish from the file; agreement with
// the pinned struct sizes proves every byte is visited.
#define DIORAMA_PACK_VISITS_ALL(T) \
  static_assert(serialized_size<T>() == sizeof(T), "visit_fields(" #T ") misses a field")
DIORAMA_PACK_VISITS_ALL(Header);
DIORAMA_PACK_VISITS_ALL(SectionEntry);
DIORAMA_PACK_VISITS_ALL(StringRef);
DIORAMA_PACK_VISITS_ALL(SceneRecord);
DIORAMA_PACK_VISITS_ALL(CameraRecord);
DIORAMA_PACK_VISITS_ALL(LightRecord);
DIORAMA_PACK_VISITS_ALL(TextureRecord);
DIORAMA_PACK_VISITS_ALL(MaterialRecord);
DIORAMA_PACK_VISITS_ALL(Vertex);
DIORAMA_PACK_VISITS_ALL(MeshRecord);
DIORAMA_PACK_VISITS_ALL(ModelRecord);
DIORAMA_PACK_VISITS_ALL(PartRecord);
DIORAMA_PACK_VISITS_ALL(EntityRecord);
DIORAMA_PACK_VISITS_ALL(AnimatorRecord);
DIORAMA_PACK_VISITS_ALL(KeyframeRecord);
DIORAMA_PACK_VISITS_ALL(StreamRecord);
DIORAMA_PACK_VISITS_ALL(MorphTargetRecord);
DIORAMA_PACK_VISITS_ALL(VertexFrameRecord);
DIORAMA_PACK_VISITS_ALL(NodeRecord);
DIORAMA_PACK_VISITS_ALL(SkinRecord);
DIORAMA_PACK_VISITS_ALL(JointRecord);
DIORAMA_PACK_VISITS_ALL(ClipRecord);
DIORAMA_PACK_VISITS_ALL(ChannelRecord);
DIORAMA_PACK_VISITS_ALL(SamplerRecord);
DIORAMA_PACK_VISITS_ALL(TagRecord);
DIORAMA_PACK_VISITS_ALL(ParamRecord);
DIORAMA_PACK_VISITS_ALL(ShaderRecord);
#undef DIORAMA_PACK_VISITS_ALL

static_assert(offsetof(Header, checksum) == 24);
static_assert(offsetof(Header, section_table_offset) == 36);
static_assert(offsetof(SectionEntry, offset) == 8);
static_assert(offsetof(TextureRecord, data_offset) == 48);
static_assert(offsetof(MeshRecord, index_offset) == 8);
static_assert(offsetof(StreamRecord, offset) == 16);
static_assert(offsetof(EntityRecord, rotation) == 56);
static_assert(offsetof(AnimatorRecord, track_first) == 48);
static_assert(offsetof(Vertex, uv) == 24);

}  // namespace diorama::pack
