// The Diorama pack format, version 2: the one contract between the compiler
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
inline constexpr std::uint16_t kVersionMajor = 2;  // bumped on any incompatible change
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
  Vertices = fourcc('V', 'T', 'X', 'S'),   // blob: Vertex[] of all meshes
  Indices = fourcc('I', 'D', 'X', 'S'),    // blob: uint32 indices of all meshes
  TexelData = fourcc('T', 'E', 'X', 'D'),  // blob: RGBA8 texels of all textures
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
enum class LightKind : std::uint32_t { Point = 0, Directional = 1 };
// The shading catalogue. Keep in step with the schema's `shading` enum and docs/scene-format.md.
enum class Shading : std::uint32_t {
  Lambert = 0,
  Phong = 1,
  PhongHemisphereTexture = 2,
  PhongEnvironment = 3,
  Unlit = 4,  // diffuse (times its texture) plus emissive; no lights, no ambient
};
inline constexpr std::uint32_t kShadingCount = 5;
enum class ColorSpace : std::uint32_t { Linear = 0, Srgb = 1 };
enum class Wrap : std::uint32_t { Repeat = 0, ClampToEdge = 1, MirroredRepeat = 2 };
enum class Filter : std::uint32_t { Nearest = 0, Linear = 1 };
enum class TextureKind : std::uint32_t { Texture2D = 0, Cube = 1 };
enum class AnimatorKind : std::uint32_t { Oscillate = 0, Spin = 1, Path = 2 };
enum class Channel : std::uint32_t { Translate = 0, Rotate = 1, Scale = 2 };
enum class PathMode : std::uint32_t { Loop = 0, Once = 1, PingPong = 2 };
enum class RotationMode : std::uint32_t { EulerXYZ = 0, Quaternion = 1 };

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
  std::array<float, 3> attenuation;  // Point: constant, linear, quadratic; (1, 0, 0) is none
  std::uint32_t pad3;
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
  return m;
}

struct Vertex {
  std::array<float, 3> position;
  std::array<float, 3> normal;  // unit length
  std::array<float, 2> uv;      // (0, 0) top-left of the image, as in glTF
};

struct MeshRecord {
  std::uint64_t vertex_offset;   // bytes into Vertices, a multiple of kSectionAlignment
  std::uint32_t vertex_count;
  std::uint32_t index_count;     // a multiple of 3: triangle list
  std::uint64_t index_offset;    // bytes into Indices, a multiple of kSectionAlignment
  std::array<float, 3> bounds_min;
  std::uint32_t pad0;
  std::array<float, 3> bounds_max;
  std::uint32_t pad1;
};

struct ModelRecord {
  StringRef name;
  std::uint32_t first_part;  // Parts [first_part, first_part + part_count)
  std::uint32_t part_count;
  std::array<float, 3> bounds_min;  // of all parts, in model space
  std::uint32_t pad0;
  std::array<float, 3> bounds_max;
  std::uint32_t pad1;
};

struct PartRecord {
  std::uint32_t mesh;      // index into Meshes
  std::uint32_t material;  // the model's own material, or kNone for the default material
  std::array<float, 16> transform;  // model-from-part, column-major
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
};

struct KeyframeRecord {
  float time;                  // seconds, strictly increasing within a track
  std::array<float, 4> value;  // Translate/Scale: xyz, w = 0; Rotate: unit quaternion xyzw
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
  f(r.pad3, "pad3");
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
}
template <class F> constexpr void visit_fields(Vertex& r, F&& f) {
  f(r.position, "position"); f(r.normal, "normal"); f(r.uv, "uv");
}
template <class F> constexpr void visit_fields(MeshRecord& r, F&& f) {
  f(r.vertex_offset, "vertex_offset"); f(r.vertex_count, "vertex_count");
  f(r.index_count, "index_count"); f(r.index_offset, "index_offset");
  f(r.bounds_min, "bounds_min"); f(r.pad0, "pad0"); f(r.bounds_max, "bounds_max");
  f(r.pad1, "pad1");
}
template <class F> constexpr void visit_fields(ModelRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.first_part, "first_part");
  f(r.part_count, "part_count"); f(r.bounds_min, "bounds_min"); f(r.pad0, "pad0");
  f(r.bounds_max, "bounds_max"); f(r.pad1, "pad1");
}
template <class F> constexpr void visit_fields(PartRecord& r, F&& f) {
  f(r.mesh, "mesh"); f(r.material, "material"); f(r.transform, "transform");
}
template <class F> constexpr void visit_fields(EntityRecord& r, F&& f) {
  f(r.name.offset, "name.offset"); f(r.name.length, "name.length"); f(r.parent, "parent");
  f(r.model, "model"); f(r.material, "material"); f(r.rotation_mode, "rotation_mode");
  f(r.translate, "translate"); f(r.first_animator, "first_animator");
  f(r.euler_degrees, "euler_degrees"); f(r.animator_count, "animator_count");
  f(r.rotation, "rotation"); f(r.scale, "scale"); f(r.pad0, "pad0");
}
template <class F> constexpr void visit_fields(AnimatorRecord& r, F&& f) {
  f(r.kind, "kind"); f(r.channel, "channel"); f(r.component, "component");
  f(r.path_mode, "path_mode"); f(r.amplitude, "amplitude"); f(r.frequency, "frequency");
  f(r.phase_radians, "phase_radians"); f(r.offset, "offset"); f(r.axis, "axis");
  f(r.degrees_per_second, "degrees_per_second"); f(r.track_first, "track_first");
  f(r.track_count, "track_count");
}
template <class F> constexpr void visit_fields(KeyframeRecord& r, F&& f) {
  f(r.time, "time"); f(r.value, "value");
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
DIORAMA_PACK_SIZE(SceneRecord, 104);
DIORAMA_PACK_SIZE(CameraRecord, 56);
DIORAMA_PACK_SIZE(LightRecord, 80);
DIORAMA_PACK_SIZE(TextureRecord, 64);
DIORAMA_PACK_SIZE(MaterialRecord, 88);
DIORAMA_PACK_SIZE(Vertex, 32);
DIORAMA_PACK_SIZE(MeshRecord, 56);
DIORAMA_PACK_SIZE(ModelRecord, 48);
DIORAMA_PACK_SIZE(PartRecord, 72);
DIORAMA_PACK_SIZE(EntityRecord, 88);
DIORAMA_PACK_SIZE(AnimatorRecord, 72);
DIORAMA_PACK_SIZE(KeyframeRecord, 20);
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
#undef DIORAMA_PACK_VISITS_ALL

static_assert(offsetof(Header, checksum) == 24);
static_assert(offsetof(Header, section_table_offset) == 36);
static_assert(offsetof(SectionEntry, offset) == 8);
static_assert(offsetof(TextureRecord, data_offset) == 48);
static_assert(offsetof(MeshRecord, index_offset) == 16);
static_assert(offsetof(EntityRecord, rotation) == 56);
static_assert(offsetof(AnimatorRecord, track_first) == 48);
static_assert(offsetof(Vertex, uv) == 24);

}  // namespace diorama::pack
