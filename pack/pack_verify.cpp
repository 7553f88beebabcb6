// Record verification: everything read_pack() promises about a pack's records once its
// framing is known to be sound (see pack_reader.h for the promise).
#include "pack/pack_verify.h"

#include "pack/expression.h"
#include "pack/pack_streams.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <queue>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

namespace diorama::pack::detail {
namespace {

// Per record type: its section and a word for messages (field names come from visit_fields).
struct RecordInfo {
  Slot slot;
  const char* label;
};
template <class R> constexpr RecordInfo kInfo{};
template <> constexpr RecordInfo kInfo<SceneRecord> = {kScene, "scene"};
template <> constexpr RecordInfo kInfo<CameraRecord> = {kCameras, "camera"};
template <> constexpr RecordInfo kInfo<LightRecord> = {kLights, "light"};
template <> constexpr RecordInfo kInfo<TextureRecord> = {kTextures, "texture"};
template <> constexpr RecordInfo kInfo<MaterialRecord> = {kMaterials, "material"};
template <> constexpr RecordInfo kInfo<MeshRecord> = {kMeshes, "mesh"};
template <> constexpr RecordInfo kInfo<ModelRecord> = {kModels, "model"};
template <> constexpr RecordInfo kInfo<PartRecord> = {kParts, "part"};
template <> constexpr RecordInfo kInfo<EntityRecord> = {kEntities, "entity"};
template <> constexpr RecordInfo kInfo<AnimatorRecord> = {kAnimators, "animator"};
template <> constexpr RecordInfo kInfo<KeyframeRecord> = {kKeyframes, "keyframe"};
template <> constexpr RecordInfo kInfo<StreamRecord> = {kStreams, "stream"};
template <> constexpr RecordInfo kInfo<MorphTargetRecord> = {kMorphs, "morph target"};
template <> constexpr RecordInfo kInfo<VertexFrameRecord> = {kFrames, "vertex frame"};
template <> constexpr RecordInfo kInfo<NodeRecord> = {kNodes, "node"};
template <> constexpr RecordInfo kInfo<SkinRecord> = {kSkins, "skin"};
template <> constexpr RecordInfo kInfo<JointRecord> = {kJoints, "joint"};
template <> constexpr RecordInfo kInfo<ClipRecord> = {kClips, "clip"};
template <> constexpr RecordInfo kInfo<ChannelRecord> = {kChannels, "channel"};
template <> constexpr RecordInfo kInfo<SamplerRecord> = {kSamplers, "sampler"};
template <> constexpr RecordInfo kInfo<TagRecord> = {kTags, "tag"};
template <> constexpr RecordInfo kInfo<ParamRecord> = {kParams, "parameter"};
template <> constexpr RecordInfo kInfo<ShaderRecord> = {kShaders, "shader"};

template <class R> constexpr bool slot_matches() {
  return kKinds[kInfo<R>.slot].kind == SectionOf<R>::kind;
}
static_assert(slot_matches<SceneRecord>() && slot_matches<CameraRecord>() &&
              slot_matches<LightRecord>() && slot_matches<TextureRecord>() &&
              slot_matches<MaterialRecord>() && slot_matches<MeshRecord>() &&
              slot_matches<ModelRecord>() && slot_matches<PartRecord>() &&
              slot_matches<EntityRecord>() && slot_matches<AnimatorRecord>() &&
              slot_matches<KeyframeRecord>() && slot_matches<StreamRecord>() &&
              slot_matches<MorphTargetRecord>() && slot_matches<VertexFrameRecord>() &&
              slot_matches<NodeRecord>() && slot_matches<SkinRecord>() &&
              slot_matches<JointRecord>() && slot_matches<ClipRecord>() &&
              slot_matches<ChannelRecord>() && slot_matches<SamplerRecord>() &&
              slot_matches<TagRecord>() && slot_matches<ParamRecord>() && slot_matches<ShaderRecord>(),
              "kInfo disagrees with kKinds");

// ---------------------------------------------------------------------------------------------
// Record verification, after the section table has been accepted and every record decoded.
// Each check returns true to go on, or records the first failure and returns false, so checks
// chain with &&. Messages are built only on failure: a large valid pack costs no string work.

class Verifier {
 public:
  Verifier(const PackView& v, const SectionPlaces& places) : v_(v), places_(places) {}

  Failure run() {
    increasing_from_ = increasing_runs();
    const bool ok =
        common<SceneRecord>(1) && common<CameraRecord>(v_.cameras.size()) &&
        common<LightRecord>(v_.lights.size()) && common<TextureRecord>(v_.textures.size()) &&
        common<MaterialRecord>(v_.materials.size()) && common<MeshRecord>(v_.meshes.size()) &&
        common<ModelRecord>(v_.models.size()) && common<PartRecord>(v_.parts.size()) &&
        common<EntityRecord>(v_.entities.size()) && common<AnimatorRecord>(v_.animators.size()) &&
        common<KeyframeRecord>(v_.keyframes.size()) && common<StreamRecord>(v_.streams.size()) &&
        common<MorphTargetRecord>(v_.morphs.size()) && common<VertexFrameRecord>(v_.frames.size()) &&
        common<NodeRecord>(v_.nodes.size()) && common<SkinRecord>(v_.skins.size()) &&
        common<JointRecord>(v_.joints.size()) && common<ClipRecord>(v_.clips.size()) &&
        common<ChannelRecord>(v_.channels.size()) && common<SamplerRecord>(v_.samplers.size()) &&
        common<TagRecord>(v_.tags.size()) && common<ParamRecord>(v_.params.size()) &&
        common<ShaderRecord>(v_.shaders.size()) && scene() &&
        each(v_.cameras.size(), &Verifier::camera) && each(v_.lights.size(), &Verifier::light) &&
        each(v_.textures.size(), &Verifier::texture) &&
        each(v_.materials.size(), &Verifier::material) &&
        each(v_.streams.size(), &Verifier::stream) && owners() && stream_floats() &&
        each(v_.meshes.size(), &Verifier::mesh) && mesh_indices() && each(v_.models.size(), &Verifier::model) &&
        each(v_.parts.size(), &Verifier::part) && each(v_.entities.size(), &Verifier::entity) &&
        each(v_.animators.size(), &Verifier::animator) && keyframe_easings() && anim_data() && models_v3() &&
        nodes_v3() && skins_v3() && parts_v3() && samplers_v3() && clips_v3() && vertex_frame_values() &&
        tags_v3() && entities_v3() && scene_v4() && lights_v4() && each(v_.params.size(), &Verifier::param) &&
        each(v_.shaders.size(), &Verifier::shader) && materials_v4() && entities_v4();
    return ok ? Failure() : Failure(failure_);
  }

 private:
  bool each(std::size_t count, bool (Verifier::*check)(std::size_t)) {
    for (std::size_t i = 0; i < count; ++i) {
      if (!(this->*check)(i)) return false;
    }
    return true;
  }

  template <class R> const R& rec(std::size_t i) const {
    if constexpr (std::is_same_v<R, SceneRecord>) {
      return v_.scene;
    } else {
      return std::get<const std::vector<R>&>(
          std::tie(v_.cameras, v_.lights, v_.textures, v_.materials, v_.meshes, v_.models,
                   v_.parts, v_.entities, v_.animators, v_.keyframes, v_.streams, v_.morphs,
                   v_.frames, v_.nodes, v_.skins, v_.joints, v_.clips, v_.channels, v_.samplers,
                   v_.tags, v_.params, v_.shaders))[i];
    }
  }

  template <class R> std::uint64_t at(std::size_t i, std::size_t field_offset) const {
    return places_.offset[kInfo<R>.slot] + i * places_.stride[kInfo<R>.slot] + field_offset;
  }

  // "camera 1 \"main\"": which record, with its name once names are known to be valid.
  template <class R> std::string who(std::size_t i, bool with_name = true) const {
    std::string s = std::is_same_v<R, SceneRecord> ? "scene" : cat(kInfo<R>.label, " ", i);
    if constexpr (requires { rec<R>(i).name; }) {
      if (with_name && rec<R>(i).name.length > 0) s += " " + quoted(v_.str(rec<R>(i).name));
    }
    return s;
  }

  bool fail_at(std::uint64_t at, std::string message) {
    failure_ = failure(ReadError::BadRecord, at, std::move(message));
    return false;
  }

  // A failure in the field at `field_offset` of record `i` of type R.
  template <class R, class... A> bool fail(std::size_t i, std::size_t field_offset, const A&... what) {
    return fail_at(at<R>(i, field_offset), cat(who<R>(i), ": ", what...));
  }

  // An index field: below `count`, or kNone where `none_ok`.
  template <class R> bool index(std::size_t i, std::size_t field_offset, const char* field,
                                std::uint32_t value, std::size_t count, const char* plural,
                                bool none_ok = false) {
    if (value < count || (none_ok && value == kNone)) return true;
    return fail<R>(i, field_offset, field, " is ", value == kNone ? "none" : cat(value),
                   "; expected an index below ", count,
                   none_ok ? cat(" or none (", hex(kNone), ")") : "", " (the pack has ", count,
                   " ", plural, ")");
  }

  // An enumeration field: one of the `count` values this version defines.
  template <class R> bool known(std::size_t i, std::size_t field_offset, const char* field,
                                std::uint32_t value, std::uint32_t count, const char* type) {
    if (value < count) return true;
    return fail<R>(i, field_offset, field, " is ", value, ", not a known ", type, " (expected 0 to ",
                   count - 1, ")");
  }

  // A range [first, first + count) of records: empty, or inside `size`.
  template <class R> bool range(std::size_t i, std::size_t field_offset, const char* what,
                                std::uint32_t first, std::uint32_t count, std::size_t size,
                                const char* plural) {
    if (count == 0 || range_inside(first, count, size)) return true;
    return fail<R>(i, field_offset, what, " [", first, ", ", std::uint64_t(first) + count,
                   ") must lie inside the ", size, " ", plural, " of the pack");
  }

  // Names inside Strings and only finite floats, for every record, before anything compares
  // values (a NaN would make later range checks pass or fail misleadingly).
  template <class R> bool common(std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      R r = rec<R>(i);
      if constexpr (requires { r.name; }) {
        if (!range_inside(r.name.offset, r.name.length, v_.strings.size())) {
          return fail_at(at<R>(i, offsetof(R, name)),
                         cat(who<R>(i, false), ": name (offset ", r.name.offset, ", length ",
                             r.name.length, ") must lie inside the ", v_.strings.size(),
                             "-byte Strings section"));
        }
      }
      bool ok = true;
      std::size_t offset = 0;
      const auto check = [&](float value, const char* name, std::size_t element, const std::string& suffix) {
        if (!ok || std::isfinite(value)) return;
        ok = fail<R>(i, offset + element, std::string_view(name), suffix, " is ", value,
                     "; expected a finite number");
      };
      visit_fields(r, [&](auto& value, const char* name) {
        using T = std::remove_cvref_t<decltype(value)>;
        if constexpr (std::is_same_v<T, float>) {
          check(value, name, 0, "");
        } else if constexpr (IsStdArray<T>::value) {
          if constexpr (std::is_same_v<typename T::value_type, float>) {
            for (std::size_t k = 0; k < value.size(); ++k) {
              if (!std::isfinite(value[k])) check(value[k], name, 4 * k, cat("[", k, "]"));
            }
          }
        }
        offset += field_size<T>();
      });
      if (!ok) return false;
    }
    return true;
  }

  bool scene() {
    using R = SceneRecord;
    const R& s = v_.scene;
    if (!(s.duration > 0)) {
      return fail<R>(0, offsetof(R, duration), "duration is ", s.duration, "; expected more than 0 seconds");
    }
    if (!(s.frame_rate > 0)) {
      return fail<R>(0, offsetof(R, frame_rate), "frame_rate is ", s.frame_rate, "; expected more than 0");
    }
    if (!index<R>(0, offsetof(R, default_camera), "default_camera", s.default_camera,
                  v_.cameras.size(), "cameras") ||
        !known<R>(0, offsetof(R, sky_kind), "sky_kind", s.sky_kind, kSkyKindCount, "SkyKind")) {
      return false;
    }
    constexpr std::size_t env = offsetof(R, environment);
    if (s.sky_kind != static_cast<std::uint32_t>(SkyKind::Environment)) {
      if (s.environment == kNone) return true;
      return fail<R>(0, env, "environment is ", s.environment, "; expected none (", hex(kNone),
                     ") for a sky that is not an environment");
    }
    if (!index<R>(0, env, "environment", s.environment, v_.textures.size(), "textures")) return false;
    if (v_.textures[s.environment].kind == static_cast<std::uint32_t>(TextureKind::Cube)) return true;
    return fail<R>(0, env, "environment is texture ", s.environment,
                   ", which is not a cube texture; expected a cube texture");
  }

  bool camera(std::size_t i) {
    using R = CameraRecord;
    const R& c = v_.cameras[i];
    if (!(c.yfov_degrees > 0 && c.yfov_degrees < 180)) {
      return fail<R>(i, offsetof(R, yfov_degrees), "yfov_degrees is ", c.yfov_degrees,
                     "; expected between 0 and 180, exclusive");
    }
    if (!(c.near_plane > 0)) {
      return fail<R>(i, offsetof(R, near_plane), "near_plane is ", c.near_plane, "; expected more than 0");
    }
    if (!(c.far_plane > c.near_plane)) {
      return fail<R>(i, offsetof(R, far_plane), "far_plane is ", c.far_plane,
                     "; expected more than near_plane (", c.near_plane, ")");
    }
    return true;
  }

  bool light(std::size_t i) {
    return known<LightRecord>(i, offsetof(LightRecord, kind), "kind", v_.lights[i].kind, kLightKindCount, "LightKind");
  }

  bool texture(std::size_t i) {
    using R = TextureRecord;
    const R& t = v_.textures[i];
    if (!known<R>(i, offsetof(R, kind), "kind", t.kind, kTextureKindCount, "TextureKind")) return false;
    const bool cube = t.kind == static_cast<std::uint32_t>(TextureKind::Cube);
    const std::uint32_t faces = cube ? 6 : 1;
    if (t.faces != faces) {
      return fail<R>(i, offsetof(R, faces), "faces is ", t.faces, "; expected ", faces, " for a ",
                     cube ? "cube" : "2D", " texture");
    }
    if (t.width == 0 || t.height == 0 || t.width > kMaxTextureSize || t.height > kMaxTextureSize) {
      return fail<R>(i, offsetof(R, width), "size is ", t.width, "x", t.height,
                     "; expected each edge from 1 to ", kMaxTextureSize);
    }
    if (cube && t.width != t.height) {  // GL cube maps need square faces
      return fail<R>(i, offsetof(R, width), "cube faces are ", t.width, "x", t.height,
                     "; expected square faces");
    }
    const std::uint32_t full = full_mip_count(t.width, t.height);
    if (t.mip_count == 0 || t.mip_count > full) {
      return fail<R>(i, offsetof(R, mip_count), "mip_count is ", t.mip_count, "; expected 1 to ",
                     full, " for ", t.width, "x", t.height);
    }
    if (!known<R>(i, offsetof(R, color_space), "color_space", t.color_space, kColorSpaceCount, "ColorSpace") ||
        !known<R>(i, offsetof(R, wrap_s), "wrap_s", t.wrap_s, kWrapCount, "Wrap") ||
        !known<R>(i, offsetof(R, wrap_t), "wrap_t", t.wrap_t, kWrapCount, "Wrap") ||
        !known<R>(i, offsetof(R, min_filter), "min_filter", t.min_filter, kFilterCount, "Filter") ||
        !known<R>(i, offsetof(R, mag_filter), "mag_filter", t.mag_filter, kFilterCount, "Filter")) {
      return false;
    }
    const std::uint64_t expected = texel_data_size(t.width, t.height, t.faces, t.mip_count);
    if (t.data_size != expected) {
      return fail<R>(i, offsetof(R, data_size), "data_size is ", t.data_size, "; expected ", expected,
                     " bytes for ", t.faces, " face(s) of ", t.width, "x", t.height, " with ",
                     t.mip_count, " level(s)");
    }
    if (range_inside(t.data_offset, t.data_size, v_.texel_data.size())) return true;
    return fail<R>(i, offsetof(R, data_offset), "texel data (offset ", t.data_offset, ", ",
                   t.data_size, " bytes) must lie inside the ", v_.texel_data.size(),
                   "-byte TexelData section");
  }

  bool material(std::size_t i) {
    using R = MaterialRecord;
    const R& m = v_.materials[i];
    constexpr std::size_t tex = offsetof(R, diffuse_texture);
    if (!known<R>(i, offsetof(R, shading), "shading", m.shading, kShadingCount, "Shading") ||
        !index<R>(i, tex, "diffuse_texture", m.diffuse_texture, v_.textures.size(), "textures", true)) {
      return false;
    }
    // Emission adds light; a negative one would subtract it, which no scene can ask for.
    for (std::size_t k = 0; k < 3; ++k) {
      if (!(m.emissive[k] >= 0)) {
        return fail<R>(i, offsetof(R, emissive) + 4 * k, "emissive[", k, "] is ", m.emissive[k],
                       "; expected 0 or more (linear radiance)");
      }
    }
    if (m.diffuse_texture == kNone ||
        v_.textures[m.diffuse_texture].kind == static_cast<std::uint32_t>(TextureKind::Texture2D)) {
      return true;
    }
    return fail<R>(i, tex, "diffuse_texture is texture ", m.diffuse_texture,
                   ", which is not a 2D texture; expected a 2D texture");
  }

  // A stream's own framing: a known semantic with a format and component count it allows,
  // its set, and its bytes inside Vertices. Its size against a vertex count is checked by
  // its owner (owners()), which knows the count.
  bool stream(std::size_t i) {
    using R = StreamRecord;
    const R& s = v_.streams[i];
    if (!known<R>(i, offsetof(R, semantic), "semantic", s.semantic, kStreamSemanticCount, "StreamSemantic") ||
        !known<R>(i, offsetof(R, format), "format", s.format, kComponentTypeCount, "ComponentType")) {
      return false;
    }
    const auto semantic = static_cast<StreamSemantic>(s.semantic);
    const auto format = static_cast<ComponentType>(s.format);
    const bool is_float = format == ComponentType::Float32;
    const bool is_unorm = format == ComponentType::Unorm8 || format == ComponentType::Unorm16;
    const bool is_uint = format == ComponentType::Uint8 || format == ComponentType::Uint16;
    std::uint32_t components = 0;
    bool format_ok = false;
    const char* allowed = "";
    switch (semantic) {
      case StreamSemantic::Position:
      case StreamSemantic::Normal: components = 3, format_ok = is_float, allowed = "Float32"; break;
      case StreamSemantic::Tangent: components = 4, format_ok = is_float, allowed = "Float32"; break;
      case StreamSemantic::TexCoord: components = 2, format_ok = is_float, allowed = "Float32"; break;
      case StreamSemantic::Color:
      case StreamSemantic::Weights:
        components = 4, format_ok = is_float || is_unorm, allowed = "Float32, Unorm8 or Unorm16";
        break;
      case StreamSemantic::Joints: components = 4, format_ok = is_uint, allowed = "Uint8 or Uint16"; break;
    }
    if (!format_ok) {
      return fail<R>(i, offsetof(R, format), "format is ", s.format, ", which semantic ", s.semantic,
                     " does not allow (expected ", allowed, ")");
    }
    if (s.components != components) {
      return fail<R>(i, offsetof(R, components), "components is ", s.components, "; semantic ",
                     s.semantic, " has ", components);
    }
    const std::uint32_t max_set = semantic == StreamSemantic::TexCoord ? 1 : 0;
    if (s.set > max_set) {
      return fail<R>(i, offsetof(R, set), "set is ", s.set, "; expected ",
                     max_set == 0 ? "0 for this semantic" : "0 or 1 for TexCoord");
    }
    if (s.offset % kSectionAlignment != 0) {
      return fail<R>(i, offsetof(R, offset), "offset ", s.offset, " is not a multiple of ", kSectionAlignment);
    }
    if (!range_inside(s.offset, s.size, v_.vertex_data.size())) {
      return fail<R>(i, offsetof(R, offset), s.size, " bytes at offset ", s.offset,
                     " must lie inside the ", v_.vertex_data.size(), "-byte Vertices section");
    }
    return true;
  }

  // Bit of a (semantic, set) pair in a mask; stream() bounds both.
  static std::uint32_t key_bit(const StreamRecord& s) { return 1u << (s.semantic * 2 + s.set); }
  static std::uint32_t key_bit(StreamSemantic semantic) { return 1u << (static_cast<std::uint32_t>(semantic) * 2); }

  // The streams [first, first + count) of one owner (a mesh, a morph target or a frame):
  // inside Streams, none used by another owner, at most one per (semantic, set), each holding
  // exactly `vertex_count` elements. Returns their (semantic, set) mask through `present`.
  // Because every stream, morph target and frame has at most one owner, the owners' checks
  // cost one visit per record, however the ranges are laid out.
  template <class R> bool owned_streams(std::size_t i, std::size_t field, std::uint32_t first,
                                        std::uint32_t count, std::uint32_t vertex_count,
                                        std::uint32_t& present) {
    present = 0;
    if (!range<R>(i, field, "streams", first, count, v_.streams.size(), "streams")) return false;
    for (std::uint32_t k = first; k < first + count; ++k) {
      const StreamRecord& s = v_.streams[k];
      if (stream_claimed_[k]) {
        return fail<R>(i, field, "stream ", k, " already belongs to another mesh, morph target or frame; ",
                       "expected every stream to have one owner");
      }
      stream_claimed_[k] = true;
      if (present & key_bit(s)) {
        return fail<R>(i, field, "stream ", k, " repeats semantic ", s.semantic, " set ", s.set,
                       "; expected at most one stream per semantic and set");
      }
      present |= key_bit(s);
      const std::uint64_t expected = std::uint64_t(vertex_count) * stream_stride(s);
      if (s.size != expected) {
        return fail_at(at<StreamRecord>(k, offsetof(StreamRecord, size)),
                       cat(who<StreamRecord>(k), ": size is ", s.size, "; expected ", expected, " (",
                           vertex_count, " vertices of ", stream_stride(s), " bytes) for ", who<R>(i)));
      }
    }
    return true;
  }

  // Every mesh's streams, morph targets and frames, and theirs: ranges, single ownership,
  // required and allowed semantics, sizes against the mesh's vertex count.
  bool owners() {
    stream_claimed_.assign(v_.streams.size(), false);
    mesh_max_joint_.assign(v_.meshes.size(), kNone);
    std::vector<bool> morph_claimed(v_.morphs.size(), false), frame_claimed(v_.frames.size(), false);
    const std::uint32_t position = key_bit(StreamSemantic::Position), normal = key_bit(StreamSemantic::Normal);
    const std::uint32_t tangent = key_bit(StreamSemantic::Tangent);
    const std::uint32_t joints = key_bit(StreamSemantic::Joints), weights = key_bit(StreamSemantic::Weights);
    for (std::size_t i = 0; i < v_.meshes.size(); ++i) {
      using R = MeshRecord;
      const R& m = v_.meshes[i];
      std::uint32_t present = 0;
      if (!owned_streams<R>(i, offsetof(R, first_stream), m.first_stream, m.stream_count, m.vertex_count, present)) {
        return false;
      }
      if ((present & position) == 0 || (present & normal) == 0) {
        return fail<R>(i, offsetof(R, first_stream), "has no ", (present & position) ? "Normal" : "Position",
                       " stream; expected Position and Normal streams");
      }
      if (((present & joints) == 0) != ((present & weights) == 0)) {
        return fail<R>(i, offsetof(R, first_stream), "has a ", (present & joints) ? "Joints" : "Weights",
                       " stream without a ", (present & joints) ? "Weights" : "Joints",
                       " stream; expected both or neither");
      }
      if (!mesh_skin(i)) return false;
      if (m.morph_count > kMaxMorphTargets) {
        return fail<R>(i, offsetof(R, morph_count), "morph_count is ", m.morph_count, "; expected at most ",
                       kMaxMorphTargets);
      }
      if (!range<R>(i, offsetof(R, first_morph), "morph targets", m.first_morph, m.morph_count, v_.morphs.size(),
                    "morph targets") ||
          !range<R>(i, offsetof(R, first_frame), "vertex frames", m.first_frame, m.frame_count, v_.frames.size(),
                    "vertex frames")) {
        return false;
      }
      for (std::uint32_t k = m.first_morph; k < m.first_morph + m.morph_count; ++k) {
        using M = MorphTargetRecord;
        if (morph_claimed[k]) {
          return fail<R>(i, offsetof(R, first_morph), "morph target ", k,
                         " already belongs to another mesh; expected every morph target to have one mesh");
        }
        morph_claimed[k] = true;
        const M& t = v_.morphs[k];
        if (t.stream_count == 0 || t.stream_count > 3) {
          return fail<M>(k, offsetof(M, stream_count), "stream_count is ", t.stream_count,
                         "; expected 1 to 3 (Position, Normal and/or Tangent deltas)");
        }
        if (!owned_streams<M>(k, offsetof(M, first_stream), t.first_stream, t.stream_count, m.vertex_count,
                              present)) {
          return false;
        }
        if ((present & ~(position | normal | tangent)) != 0) {
          return fail<M>(k, offsetof(M, first_stream),
                         "has a stream other than Position, Normal or Tangent; a morph target holds only those deltas");
        }
      }
      for (std::uint32_t k = m.first_frame; k < m.first_frame + m.frame_count; ++k) {
        using F = VertexFrameRecord;
        if (frame_claimed[k]) {
          return fail<R>(i, offsetof(R, first_frame), "vertex frame ", k,
                         " already belongs to another mesh; expected every frame to have one mesh");
        }
        frame_claimed[k] = true;
        const F& f = v_.frames[k];
        if (f.stream_count != 2) {
          return fail<F>(k, offsetof(F, stream_count), "stream_count is ", f.stream_count,
                         "; expected 2 (a Position and a Normal stream)");
        }
        if (!owned_streams<F>(k, offsetof(F, first_stream), f.first_stream, f.stream_count, m.vertex_count,
                              present)) {
          return false;
        }
        if (present != (position | normal)) {
          return fail<F>(k, offsetof(F, first_stream), "expected exactly a Position and a Normal stream");
        }
      }
    }
    return true;
  }

  // Every Float32 stream value is finite. Ranges are visited in offset order and bytes
  // already covered are skipped, so streams sharing bytes cost nothing extra.
  bool stream_floats() {
    struct Range { std::uint64_t begin, end; std::size_t stream; };
    std::vector<Range> ranges;
    for (std::size_t i = 0; i < v_.streams.size(); ++i) {
      const StreamRecord& s = v_.streams[i];
      if (s.format == static_cast<std::uint32_t>(ComponentType::Float32) && s.size > 0) {
        ranges.push_back({s.offset, s.offset + s.size, i});
      }
    }
    std::sort(ranges.begin(), ranges.end(), [](const Range& a, const Range& b) {
      return a.begin != b.begin ? a.begin < b.begin : a.stream < b.stream;
    });
    std::uint64_t done = 0;
    for (const Range& r : ranges) {
      // Stream offsets are multiples of 16 and float streams whole floats: `done` stays on a float.
      for (std::uint64_t p = std::max(r.begin, done); p < r.end; p += sizeof(float)) {
        const float value = load<float>(v_.vertex_data.data() + p);
        if (std::isfinite(value)) continue;
        const std::uint32_t stride = stream_stride(v_.streams[r.stream]);
        return fail_at(places_.offset[kVertices] + p,
                       cat(who<StreamRecord>(r.stream), " (semantic ", v_.streams[r.stream].semantic, "): element ",
                           (p - r.begin) / stride, " component ", (p - r.begin) % stride / sizeof(float), " holds ",
                           value, "; expected finite numbers"));
      }
      done = std::max(done, r.end);
    }
    return true;
  }

  // Framing of one mesh's indices; the index values, which meshes may share, are checked
  // once for all meshes afterwards.
  bool mesh(std::size_t i) {
    using R = MeshRecord;
    const R& m = v_.meshes[i];
    if (m.index_offset % kSectionAlignment != 0) {
      return fail<R>(i, offsetof(R, index_offset), "index_offset ", m.index_offset,
                     " is not a multiple of ", kSectionAlignment);
    }
    if (m.index_count % 3 != 0) {
      return fail<R>(i, offsetof(R, index_count), "index_count is ", m.index_count,
                     "; expected a multiple of 3 (a triangle list)");
    }
    if (range_inside(m.index_offset, std::uint64_t(m.index_count) * 4, v_.index_data.size())) return true;
    return fail<R>(i, offsetof(R, index_offset), m.index_count, " indices at offset ", m.index_offset,
                   " must lie inside the ", v_.index_data.size(), "-byte Indices section");
  }

  // Every index is below its mesh's vertex count. Where index ranges overlap, an index must
  // satisfy the smallest vertex count among the meshes using it; a sweep over the blob with
  // the active meshes in a min-heap checks each index once, so the cost stays linear in the
  // blob however the ranges overlap.
  bool mesh_indices() {
    struct Range { std::uint64_t begin, end; std::uint32_t vertex_count; std::size_t mesh; };
    std::vector<Range> ranges;  // in index units
    for (std::size_t i = 0; i < v_.meshes.size(); ++i) {
      const MeshRecord& m = v_.meshes[i];
      const std::uint64_t first = m.index_offset / sizeof(std::uint32_t);
      if (m.index_count > 0) ranges.push_back({first, first + m.index_count, m.vertex_count, i});
    }
    std::sort(ranges.begin(), ranges.end(), [](const Range& a, const Range& b) {
      return a.begin != b.begin ? a.begin < b.begin : a.mesh < b.mesh;
    });
    const auto looser = [](const Range& a, const Range& b) {
      return a.vertex_count != b.vertex_count ? a.vertex_count > b.vertex_count : a.mesh > b.mesh;
    };
    std::priority_queue<Range, std::vector<Range>, decltype(looser)> active(looser);
    std::size_t next = 0;
    std::uint64_t p = 0;
    while (next < ranges.size() || !active.empty()) {
      if (active.empty()) p = std::max(p, ranges[next].begin);
      while (next < ranges.size() && ranges[next].begin <= p) active.push(ranges[next++]);
      while (!active.empty() && active.top().end <= p) active.pop();
      if (active.empty()) continue;
      const Range& r = active.top();
      const auto value = load<std::uint32_t>(v_.index_data.data() + p * sizeof(std::uint32_t));
      if (value >= r.vertex_count) {
        return fail_at(places_.offset[kIndices] + p * sizeof(std::uint32_t),
                       cat("mesh ", r.mesh, ": index ", p - r.begin, " is ", value,
                           "; expected below the mesh's vertex_count (", r.vertex_count, ")"));
      }
      ++p;
    }
    return true;
  }

  bool model(std::size_t i) {
    const ModelRecord& m = v_.models[i];
    return range<ModelRecord>(i, offsetof(ModelRecord, first_part), "parts", m.first_part,
                              m.part_count, v_.parts.size(), "parts");
  }

  bool part(std::size_t i) {
    using R = PartRecord;
    const R& p = v_.parts[i];
    return index<R>(i, offsetof(R, mesh), "mesh", p.mesh, v_.meshes.size(), "meshes") &&
           index<R>(i, offsetof(R, material), "material", p.material, v_.materials.size(),
                    "materials", true) &&
           index<R>(i, offsetof(R, node), "node", p.node, v_.nodes.size(), "nodes", true) &&
           index<R>(i, offsetof(R, skin), "skin", p.skin, v_.skins.size(), "skins", true);
  }

  bool entity(std::size_t i) {
    using R = EntityRecord;
    const R& e = v_.entities[i];
    // Parents come first, which rules out cycles and lets a player resolve transforms in order.
    if (e.parent != kNone && e.parent >= i) {
      return fail<R>(i, offsetof(R, parent), "parent is ", e.parent,
                     "; expected an entity before this one (below ", i, ") or none (", hex(kNone), ")");
    }
    // A model of none is a pivot or group: posed, parent to others, drawn as nothing.
    return index<R>(i, offsetof(R, model), "model", e.model, v_.models.size(), "models", true) &&
           index<R>(i, offsetof(R, material), "material", e.material, v_.materials.size(),
                    "materials", true) &&
           known<R>(i, offsetof(R, rotation_mode), "rotation_mode", e.rotation_mode, kRotationModeCount, "RotationMode") &&
           range<R>(i, offsetof(R, first_animator), "animators", e.first_animator, e.animator_count,
                    v_.animators.size(), "animators") &&
           index<R>(i, offsetof(R, clip), "clip", e.clip, v_.clips.size(), "clips", true) &&
           index<R>(i, offsetof(R, fade_clip), "fade_clip", e.fade_clip, v_.clips.size(), "clips", true);
  }

  // For each keyframe j, the first keyframe of the longest strictly increasing run ending at
  // j: a track [f, f + n) is increasing exactly when the run ending at f + n - 1 starts at or
  // before f. One pass, then O(1) per track, however tracks overlap.
  std::vector<std::size_t> increasing_runs() const {
    std::vector<std::size_t> from(v_.keyframes.size());
    for (std::size_t j = 0; j < from.size(); ++j) {
      from[j] = (j > 0 && v_.keyframes[j - 1].time < v_.keyframes[j].time) ? from[j - 1] : j;
    }
    return from;
  }

  bool animator(std::size_t i) {
    using R = AnimatorRecord;
    const R& a = v_.animators[i];
    if (!known<R>(i, offsetof(R, kind), "kind", a.kind, kAnimatorKindCount, "AnimatorKind")) return false;
    // Fields a kind does not use are not checked: the player never reads them.
    const bool expression = a.kind == static_cast<std::uint32_t>(AnimatorKind::Expression);
    if (a.kind == static_cast<std::uint32_t>(AnimatorKind::Oscillate) || expression) {
      if (!known<R>(i, offsetof(R, channel), "channel", a.channel, kChannelCount, "Channel")) return false;
      if (a.component > 2) {
        return fail<R>(i, offsetof(R, component), "component is ", a.component,
                       "; expected 0, 1 or 2 (x, y, z)");
      }
    }
    if (a.kind == static_cast<std::uint32_t>(AnimatorKind::Path) &&
        (!known<R>(i, offsetof(R, path_mode), "path_mode", a.path_mode, kPathModeCount, "PathMode") ||
         !known<R>(i, offsetof(R, interpolation), "interpolation", a.interpolation, kPathInterpolationCount,
                   "PathInterpolation") ||
         !known<R>(i, offsetof(R, orient), "orient", a.orient, kOrientCount, "Orient"))) {
      return false;
    }
    if (expression) {
      if (!range_inside(a.expression_offset, a.expression_size, v_.expression_data.size())) {
        return fail<R>(i, offsetof(R, expression_offset), "expression [", a.expression_offset, ", ",
                       std::uint64_t(a.expression_offset) + a.expression_size, ") must lie inside the ",
                       v_.expression_data.size(), "-byte Expressions section");
      }
      // At most kMaxExpressionBytes per animator, so the cost stays linear in the file.
      std::string why;
      if (!verify_expression(v_.expression_data.subspan(a.expression_offset, a.expression_size), why)) {
        return fail<R>(i, offsetof(R, expression_offset), "expression code is invalid: ", why);
      }
    }
    if (a.kind == static_cast<std::uint32_t>(AnimatorKind::Ballistic)) {
      if (a.ground > 1) {
        return fail<R>(i, offsetof(R, ground), "ground is ", a.ground, "; expected 0 (none) or 1");
      }
      if (!(a.restitution >= 0 && a.restitution <= 1)) {
        return fail<R>(i, offsetof(R, restitution), "restitution is ", a.restitution, "; expected 0 to 1");
      }
      if (a.max_bounces > kMaxBounces) {
        return fail<R>(i, offsetof(R, max_bounces), "max_bounces is ", a.max_bounces, "; expected at most ",
                       kMaxBounces);
      }
    }
    // Track ranges are checked for every kind, so no record ever points outside Keyframes.
    static constexpr std::array<const char*, 3> kTracks = {"translate track", "rotate track",
                                                          "scale track"};
    for (std::size_t c = 0; c < 3; ++c) {
      const std::uint32_t first = a.track_first[c];
      const std::uint32_t count = a.track_count[c];
      if (!range<R>(i, offsetof(R, track_first) + 4 * c, kTracks[c], first, count,
                    v_.keyframes.size(), "keyframes")) {
        return false;
      }
      if (count == 0) continue;
      const std::size_t j = increasing_from_[std::size_t(first) + count - 1];
      if (j > first) {  // keyframe j is the first one not after its predecessor
        return fail_at(at<KeyframeRecord>(j, offsetof(KeyframeRecord, time)),
                       cat(who<R>(i), ": ", kTracks[c], " keyframe ", j, " has time ",
                           v_.keyframes[j].time, ", not after the previous key's ",
                           v_.keyframes[j - 1].time, "; expected strictly increasing times"));
      }
    }
    return true;
  }

  // ---------------------------------------------------------------------------------------------
  // Version 3: what posing reads. Every node, skin, clip, tag and part belongs to at most one
  // model, every joint to one skin, every channel to one clip, every sampler to one channel:
  // each check then visits each record once, and "inside the owner's ranges" is a lookup.

  static constexpr std::uint32_t kUnset = kNone;
  static constexpr std::uint32_t kMixed = kNone - 1;

  // `count` floats at float index `offset` inside AnimData.
  template <class R> bool anim_range(std::size_t i, std::size_t field, const char* what, std::uint64_t offset,
                                     std::uint64_t count) {
    if (range_inside(offset, count, v_.anim_data.size())) return true;
    return fail<R>(i, field, what, " (offset ", offset, ", ", count, " floats) must lie inside the ",
                   v_.anim_data.size(), " floats of AnimData");
  }

  bool anim_data() {
    for (std::size_t k = 0; k < v_.anim_data.size(); ++k) {
      if (!std::isfinite(v_.anim_data[k])) {
        return fail_at(places_.offset[kAnimData] + 4 * k,
                       cat("AnimData float ", k, " is ", v_.anim_data[k], "; expected a finite number"));
      }
    }
    // For each float j, the first float of the longest strictly increasing run ending at j, so a
    // sampler's times are checked in O(1) however samplers share AnimData.
    anim_from_.resize(v_.anim_data.size());
    for (std::size_t j = 0; j < anim_from_.size(); ++j) {
      anim_from_[j] = (j > 0 && v_.anim_data[j - 1] < v_.anim_data[j]) ? anim_from_[j - 1] : j;
    }
    return true;
  }

  bool keyframe_easings() {
    for (std::size_t j = 0; j < v_.keyframes.size(); ++j) {
      if (!known<KeyframeRecord>(j, offsetof(KeyframeRecord, easing), "easing", v_.keyframes[j].easing, kEasingCount,
                                 "Easing")) {
        return false;
      }
    }
    return true;
  }

  // Claims [first, first + count) of `owner` for record `i` of type R; `noun` names the claimed kind.
  template <class R> bool claim(std::size_t i, std::size_t field, std::vector<std::uint32_t>& owner, std::uint32_t first,
                                std::uint32_t count, const char* noun, const char* owner_noun) {
    for (std::uint32_t k = first; k < first + count; ++k) {
      if (owner[k] != kUnset) {
        return fail<R>(i, field, noun, " ", k, " already belongs to ", owner_noun, " ", owner[k], "; expected every ",
                       noun, " to have one ", owner_noun);
      }
      owner[k] = static_cast<std::uint32_t>(i);
    }
    return true;
  }

  bool models_v3() {
    using R = ModelRecord;
    part_model_.assign(v_.parts.size(), kUnset);
    node_model_.assign(v_.nodes.size(), kUnset);
    skin_model_.assign(v_.skins.size(), kUnset);
    clip_model_.assign(v_.clips.size(), kUnset);
    tag_model_.assign(v_.tags.size(), kUnset);
    model_frames_.assign(v_.models.size(), 0);
    for (std::size_t i = 0; i < v_.models.size(); ++i) {
      const R& m = v_.models[i];
      if (!range<R>(i, offsetof(R, first_node), "nodes", m.first_node, m.node_count, v_.nodes.size(), "nodes") ||
          !range<R>(i, offsetof(R, first_skin), "skins", m.first_skin, m.skin_count, v_.skins.size(), "skins") ||
          !range<R>(i, offsetof(R, first_clip), "clips", m.first_clip, m.clip_count, v_.clips.size(), "clips") ||
          !range<R>(i, offsetof(R, first_tag), "tags", m.first_tag, m.tag_count, v_.tags.size(), "tags") ||
          !claim<R>(i, offsetof(R, first_part), part_model_, m.first_part, m.part_count, "part", "model") ||
          !claim<R>(i, offsetof(R, first_node), node_model_, m.first_node, m.node_count, "node", "model") ||
          !claim<R>(i, offsetof(R, first_skin), skin_model_, m.first_skin, m.skin_count, "skin", "model") ||
          !claim<R>(i, offsetof(R, first_clip), clip_model_, m.first_clip, m.clip_count, "clip", "model") ||
          !claim<R>(i, offsetof(R, first_tag), tag_model_, m.first_tag, m.tag_count, "tag", "model")) {
        return false;
      }
      // The model's vertex frame count: every vertex-animated mesh of it has the same frames
      // (an MD2 model, an MD3 model's surfaces), which its tags and VertexFrame channels index.
      std::uint32_t frames = 0, first_mesh = kNone;
      for (std::uint32_t k = m.first_part; k < m.first_part + m.part_count; ++k) {
        const std::uint32_t mesh = v_.parts[k].mesh;
        const std::uint32_t f = v_.meshes[mesh].frame_count;
        if (f == 0) continue;
        if (frames == 0) {
          frames = f;
          first_mesh = mesh;
        } else if (f != frames) {
          return fail<R>(i, offsetof(R, first_part), "mesh ", mesh, " has ", f, " vertex frames but mesh ", first_mesh,
                         " has ", frames, "; expected every vertex-animated mesh of a model to have the same frames");
        }
      }
      model_frames_[i] = frames;
    }
    return true;
  }

  bool nodes_v3() {
    using R = NodeRecord;
    for (std::size_t i = 0; i < v_.nodes.size(); ++i) {
      const R& n = v_.nodes[i];
      // Parents first: no cycles, and model-space matrices resolve in one pass.
      if (n.parent != kNone && n.parent >= i) {
        return fail<R>(i, offsetof(R, parent), "parent is ", n.parent, "; expected a node before this one (below ", i,
                       ") or none (", hex(kNone), ")");
      }
      if (n.parent != kNone && node_model_[n.parent] != node_model_[i]) {
        return fail<R>(i, offsetof(R, parent), "parent is ", n.parent, ", which is not in the node's model");
      }
      if (!anim_range<R>(i, offsetof(R, weights_offset), "weights", n.weights_offset, n.weight_count)) return false;
    }
    return true;
  }

  bool skins_v3() {
    using R = SkinRecord;
    std::vector<std::uint32_t> joint_skin(v_.joints.size(), kUnset);
    for (std::size_t i = 0; i < v_.skins.size(); ++i) {
      const R& s = v_.skins[i];
      if (s.joint_count == 0 || s.joint_count > kMaxSkinJoints) {
        return fail<R>(i, offsetof(R, joint_count), "joint_count is ", s.joint_count, "; expected 1 to ", kMaxSkinJoints);
      }
      const std::uint32_t model = skin_model_[i];
      if (!range<R>(i, offsetof(R, first_joint), "joints", s.first_joint, s.joint_count, v_.joints.size(), "joints") ||
          !claim<R>(i, offsetof(R, first_joint), joint_skin, s.first_joint, s.joint_count, "joint", "skin")) {
        return false;
      }
      if (s.skeleton != kNone && (s.skeleton >= v_.nodes.size() || node_model_[s.skeleton] != model)) {
        return fail<R>(i, offsetof(R, skeleton), "skeleton is ", s.skeleton, "; expected a node of its model or none");
      }
      for (std::uint32_t k = s.first_joint; k < s.first_joint + s.joint_count; ++k) {
        const std::uint32_t node = v_.joints[k].node;
        if (node >= v_.nodes.size() || node_model_[node] != model) {
          return fail<JointRecord>(k, offsetof(JointRecord, node), "node is ", node, "; expected a node of skin ", i,
                                   "'s model");
        }
      }
    }
    return true;
  }

  bool parts_v3() {
    using R = PartRecord;
    node_morphs_.assign(v_.nodes.size(), kUnset);
    for (std::size_t i = 0; i < v_.parts.size(); ++i) {
      const R& p = v_.parts[i];
      const std::uint32_t model = part_model_[i];
      if (p.node != kNone) {
        if (node_model_[p.node] != model) {
          return fail<R>(i, offsetof(R, node), "node is ", p.node, "; expected a node of its model or none");
        }
        const std::uint32_t morphs = v_.meshes[p.mesh].morph_count;
        std::uint32_t& known_morphs = node_morphs_[p.node];
        known_morphs = known_morphs == kUnset || known_morphs == morphs ? morphs : kMixed;
      }
      if (p.skin == kNone) continue;
      if (skin_model_[p.skin] != model) {
        return fail<R>(i, offsetof(R, skin), "skin is ", p.skin, "; expected a skin of its model or none");
      }
      if (mesh_max_joint_[p.mesh] == kNone) {
        return fail<R>(i, offsetof(R, skin), "skin is ", p.skin, ", but mesh ", p.mesh,
                       " has no Joints and Weights streams; a skinned part's mesh has both");
      }
      if (mesh_max_joint_[p.mesh] >= v_.skins[p.skin].joint_count) {
        return fail<R>(i, offsetof(R, skin), "mesh ", p.mesh, " has joint index ", mesh_max_joint_[p.mesh],
                       ", not below skin ", p.skin, "'s joint_count (", v_.skins[p.skin].joint_count, ")");
      }
    }
    for (std::size_t i = 0; i < v_.nodes.size(); ++i) {
      const NodeRecord& n = v_.nodes[i];
      if (n.weight_count != 0 && n.weight_count != node_morphs_[i]) {
        return fail<NodeRecord>(i, offsetof(NodeRecord, weight_count), "weight_count is ", n.weight_count,
                                "; expected 0 or the morph target count of the node's meshes");
      }
    }
    return true;
  }

  // The largest joint index of mesh i's Joints stream (kNone when it has none), and its Float32
  // weights summing to 1. Each stream has one owner, so this reads each byte once.
  bool mesh_skin(std::size_t i) {
    const MeshRecord& m = v_.meshes[i];
    mesh_max_joint_[i] = kNone;
    for (std::uint32_t k = m.first_stream; k < m.first_stream + m.stream_count; ++k) {
      const StreamRecord& s = v_.streams[k];
      const std::uint8_t* p = v_.vertex_data.data() + s.offset;
      if (s.semantic == static_cast<std::uint32_t>(StreamSemantic::Joints)) {
        std::uint32_t most = 0;
        const bool wide = s.format == static_cast<std::uint32_t>(ComponentType::Uint16);
        for (std::uint64_t e = 0; e < std::uint64_t(m.vertex_count) * 4; ++e) {
          most = std::max<std::uint32_t>(most, wide ? load<std::uint16_t>(p + 2 * e) : p[e]);
        }
        mesh_max_joint_[i] = most;
      }
      if (s.semantic == static_cast<std::uint32_t>(StreamSemantic::Weights) &&
          s.format == static_cast<std::uint32_t>(ComponentType::Float32)) {
        for (std::uint32_t vtx = 0; vtx < m.vertex_count; ++vtx) {
          double sum = 0;
          for (int c = 0; c < 4; ++c) sum += load<float>(p + 16 * std::uint64_t(vtx) + 4 * c);
          if (!(std::fabs(sum - 1.0) <= 1e-3)) {
            return fail_at(places_.offset[kVertices] + s.offset + 16 * std::uint64_t(vtx),
                           cat("mesh ", i, ": the weights of vertex ", vtx, " sum to ", sum,
                               "; expected 1 (within 0.001)"));
          }
        }
      }
    }
    return true;
  }

  bool clips_v3() {
    using R = ClipRecord;
    std::vector<std::uint32_t> channel_clip(v_.channels.size(), kUnset);
    std::vector<std::uint32_t> sampler_channel(v_.samplers.size(), kUnset);
    for (std::size_t i = 0; i < v_.clips.size(); ++i) {
      const R& c = v_.clips[i];
      if (!(c.duration >= 0)) {
        return fail<R>(i, offsetof(R, duration), "duration is ", c.duration, "; expected 0 or more seconds");
      }
      if (!(c.frame_rate >= 0)) {
        return fail<R>(i, offsetof(R, frame_rate), "frame_rate is ", c.frame_rate, "; expected 0 or more");
      }
      if (!range<R>(i, offsetof(R, first_channel), "channels", c.first_channel, c.channel_count, v_.channels.size(),
                    "channels") ||
          !claim<R>(i, offsetof(R, first_channel), channel_clip, c.first_channel, c.channel_count, "channel", "clip")) {
        return false;
      }
      const std::uint32_t model = clip_model_[i];
      for (std::uint32_t k = c.first_channel; k < c.first_channel + c.channel_count; ++k) {
        if (!channel(k, i, model, sampler_channel)) return false;
      }
    }
    return true;
  }

  bool channel(std::size_t k, std::size_t clip, std::uint32_t model, std::vector<std::uint32_t>& sampler_channel) {
    using R = ChannelRecord;
    const R& ch = v_.channels[k];
    if (!index<R>(k, offsetof(R, sampler), "sampler", ch.sampler, v_.samplers.size(), "samplers") ||
        !known<R>(k, offsetof(R, path), "path", ch.path, kChannelPathCount, "ChannelPath")) {
      return false;
    }
    if (sampler_channel[ch.sampler] != kUnset) {
      return fail<R>(k, offsetof(R, sampler), "sampler ", ch.sampler, " is already used by channel ",
                     sampler_channel[ch.sampler], "; expected one channel per sampler");
    }
    sampler_channel[ch.sampler] = static_cast<std::uint32_t>(k);
    const auto path = static_cast<ChannelPath>(ch.path);
    const SamplerRecord& s = v_.samplers[ch.sampler];
    std::uint32_t components = 0;
    if (path == ChannelPath::VertexFrame) {
      if (ch.node != kNone) {
        return fail<R>(k, offsetof(R, node), "node is ", ch.node, "; expected none for a VertexFrame channel");
      }
      components = 1;
    } else if (ch.node >= v_.nodes.size() || node_model_[ch.node] != model) {
      return fail<R>(k, offsetof(R, node), "node is ", ch.node, "; expected a node of clip ", clip, "'s model");
    }
    static constexpr std::array<const char*, kChannelPathCount> kPaths = {"Translation", "Rotation", "Scale", "Weights",
                                                                          "VertexFrame"};
    if (path == ChannelPath::Translation || path == ChannelPath::Scale) components = 3;
    if (path == ChannelPath::Rotation) components = 4;
    if (path == ChannelPath::Weights) {
      components = node_morphs_[ch.node];
      if (components == kUnset || components == kMixed || components == 0) {
        return fail<R>(k, offsetof(R, node), "drives the morph weights of node ", ch.node,
                       ", whose parts' meshes have no morph targets or differing counts of them");
      }
      if (s.components != components) {
        return fail<R>(k, offsetof(R, sampler), "sampler ", ch.sampler, " has ", s.components,
                       " components; the node's meshes have ", components, " morph targets");
      }
    }
    if (s.components != components) {
      return fail<R>(k, offsetof(R, sampler), "sampler ", ch.sampler, " has ", s.components, " components; a ",
                     kPaths[ch.path], " channel has ", components);
    }
    if (path == ChannelPath::VertexFrame) {
      if (s.interpolation == static_cast<std::uint32_t>(Interpolation::CubicSpline)) {
        return fail<R>(k, offsetof(R, sampler), "sampler ", ch.sampler,
                       " is CubicSpline; a VertexFrame channel steps or blends between whole frames");
      }
      frame_outputs_.push_back({s.output_offset, std::uint64_t(s.output_offset) + s.key_count,
                                model == kUnset ? 0 : model_frames_[model], static_cast<std::uint32_t>(k)});
    }
    return true;
  }

  bool samplers_v3() {
    using R = SamplerRecord;
    for (std::size_t i = 0; i < v_.samplers.size(); ++i) {
      const R& s = v_.samplers[i];
      if (!known<R>(i, offsetof(R, interpolation), "interpolation", s.interpolation, kInterpolationCount,
                    "Interpolation")) {
        return false;
      }
      if (s.key_count == 0) return fail<R>(i, offsetof(R, key_count), "key_count is 0; expected at least 1");
      const std::uint64_t per_key =
          std::uint64_t(s.components) * (s.interpolation == static_cast<std::uint32_t>(Interpolation::CubicSpline) ? 3 : 1);
      if (!anim_range<R>(i, offsetof(R, input_offset), "inputs", s.input_offset, s.key_count) ||
          !anim_range<R>(i, offsetof(R, output_offset), "outputs", s.output_offset, s.key_count * per_key)) {
        return false;
      }
      const float first = v_.anim_data[s.input_offset];
      if (!(first >= 0)) {
        return fail<R>(i, offsetof(R, input_offset), "the first key time is ", first, "; expected 0 or more");
      }
      const std::size_t j = anim_from_[std::size_t(s.input_offset) + s.key_count - 1];
      if (j > s.input_offset) {
        return fail<R>(i, offsetof(R, input_offset), "key time ", j - s.input_offset, " is ", v_.anim_data[j],
                       ", not after the previous key's ", v_.anim_data[j - 1], "; expected strictly increasing times");
      }
    }
    return true;
  }

  // Every VertexFrame value is a whole frame index below its model's frame count. The ranges
  // (one per channel, each sampler used once) must not overlap, so each float is read once.
  bool vertex_frame_values() {
    std::sort(frame_outputs_.begin(), frame_outputs_.end(),
              [](const FrameOutputs& a, const FrameOutputs& b) { return a.begin < b.begin; });
    for (std::size_t r = 0; r < frame_outputs_.size(); ++r) {
      const FrameOutputs& o = frame_outputs_[r];
      if (r > 0 && o.begin < frame_outputs_[r - 1].end) {
        return fail<ChannelRecord>(o.channel, offsetof(ChannelRecord, sampler),
                                   "its frame indices overlap those of channel ", frame_outputs_[r - 1].channel,
                                   "; expected each VertexFrame channel's keys stored once");
      }
      for (std::uint64_t k = o.begin; k < o.end; ++k) {
        const float value = v_.anim_data[k];
        if (!(value >= 0 && value < float(o.frames) && value == std::floor(value))) {
          return fail<ChannelRecord>(o.channel, offsetof(ChannelRecord, sampler), "sampler ",
                                     v_.channels[o.channel].sampler, " value ", k - o.begin, " is ", value,
                                     "; expected a whole frame index below the model's ", o.frames, " frames");
        }
      }
    }
    return true;
  }

  bool tags_v3() {
    using R = TagRecord;
    for (std::size_t i = 0; i < v_.tags.size(); ++i) {
      const R& t = v_.tags[i];
      const std::uint32_t frames = tag_model_[i] == kUnset ? t.frame_count : model_frames_[tag_model_[i]];
      if (t.frame_count != frames || frames == 0) {
        return fail<R>(i, offsetof(R, frame_count), "frame_count is ", t.frame_count, "; expected the model's ",
                       frames, " vertex frames (at least 1)");
      }
      if (!anim_range<R>(i, offsetof(R, data_offset), "data", t.data_offset, std::uint64_t(t.frame_count) * 12)) {
        return false;
      }
    }
    return true;
  }

  // ---- Version 4: image-based lighting, spot lights and shadows, parameter blocks, shaders.

  bool scene_v4() {
    using R = SceneRecord;
    const R& s = v_.scene;
    constexpr std::size_t at_ibl = offsetof(R, ibl_specular);
    if (s.ibl_specular == kNone) return true;
    if (!index<R>(0, at_ibl, "ibl_specular", s.ibl_specular, v_.textures.size(), "textures", true)) return false;
    if (v_.textures[s.ibl_specular].kind == static_cast<std::uint32_t>(TextureKind::Cube)) return true;
    return fail<R>(0, at_ibl, "ibl_specular is texture ", s.ibl_specular,
                   ", which is not a cube texture; expected a cube texture");
  }

  bool lights_v4() {
    using R = LightRecord;
    for (std::size_t i = 0; i < v_.lights.size(); ++i) {
      const R& l = v_.lights[i];
      if (l.kind == static_cast<std::uint32_t>(LightKind::Spot)) {
        if (!(l.spot_outer_degrees > 0 && l.spot_outer_degrees < 90)) {
          return fail<R>(i, offsetof(R, spot_outer_degrees), "spot_outer_degrees is ", l.spot_outer_degrees,
                         "; expected more than 0 and less than 90");
        }
        if (!(l.spot_inner_degrees >= 0 && l.spot_inner_degrees <= l.spot_outer_degrees)) {
          return fail<R>(i, offsetof(R, spot_inner_degrees), "spot_inner_degrees is ", l.spot_inner_degrees,
                         "; expected 0 to spot_outer_degrees (", l.spot_outer_degrees, ")");
        }
      }
      if (l.shadow > 1) {
        return fail<R>(i, offsetof(R, shadow), "shadow is ", l.shadow, "; expected 0 or 1");
      }
      if (l.shadow == 0) continue;
      if (l.kind == static_cast<std::uint32_t>(LightKind::Point)) {
        return fail<R>(i, offsetof(R, shadow), "a point light casts no shadow map; expected shadow 0");
      }
      const std::uint32_t r = l.shadow_resolution;
      if (r < kMinShadowResolution || r > kMaxShadowResolution || (r & (r - 1)) != 0) {
        return fail<R>(i, offsetof(R, shadow_resolution), "shadow_resolution is ", r, "; expected a power of two from ",
                       kMinShadowResolution, " to ", kMaxShadowResolution);
      }
      if (!(l.shadow_bias >= 0) || !(l.shadow_slope_bias >= 0) || !(l.shadow_softness >= 0)) {
        return fail<R>(i, offsetof(R, shadow_bias), "shadow_bias, shadow_slope_bias and shadow_softness are ",
                       l.shadow_bias, ", ", l.shadow_slope_bias, ", ", l.shadow_softness, "; expected each 0 or more");
      }
    }
    return true;
  }

  // A parameter's own framing; which material owns it and whether the model has it is the
  // player's business (an unknown name sets no uniform, so it cannot misdraw).
  bool param(std::size_t i) {
    using R = ParamRecord;
    const R& p = v_.params[i];
    if (!known<R>(i, offsetof(R, type), "type", p.type, kParamTypeCount, "ParamType")) return false;
    if (p.name.length == 0) return fail<R>(i, offsetof(R, name), "has no name; expected a uniform name");
    if (p.type == static_cast<std::uint32_t>(ParamType::Texture)) {
      if (!index<R>(i, offsetof(R, texture), "texture", p.texture, v_.textures.size(), "textures")) return false;
      if (v_.textures[p.texture].kind != static_cast<std::uint32_t>(TextureKind::Texture2D)) {
        return fail<R>(i, offsetof(R, texture), "texture is texture ", p.texture,
                       ", which is not a 2D texture; expected a 2D texture");
      }
      if (p.texcoord_set > 1) {
        return fail<R>(i, offsetof(R, texcoord_set), "texcoord_set is ", p.texcoord_set, "; expected 0 or 1");
      }
    } else if (p.texture != kNone) {
      return fail<R>(i, offsetof(R, texture), "texture is ", p.texture, "; expected none for a ",
                     "parameter that is not a texture");
    }
    if (p.type == static_cast<std::uint32_t>(ParamType::Choice) &&
        !(p.value[0] >= 0 && p.value[0] <= 64 && p.value[0] == std::floor(p.value[0]))) {
      return fail<R>(i, offsetof(R, value), "value[0] is ", p.value[0], "; expected a whole option index from 0 to 64");
    }
    return true;
  }

  bool shader(std::size_t i) {
    using R = ShaderRecord;
    const R& h = v_.shaders[i];
    if (range_inside(h.source.offset, h.source.length, v_.strings.size())) return true;
    return fail<R>(i, offsetof(R, source), "source (offset ", h.source.offset, ", length ", h.source.length,
                   ") must lie inside the ", v_.strings.size(), "-byte Strings section");
  }

  bool materials_v4() {
    using R = MaterialRecord;
    for (std::size_t i = 0; i < v_.materials.size(); ++i) {
      const R& m = v_.materials[i];
      const bool custom = m.shading == static_cast<std::uint32_t>(Shading::Custom);
      if (!range<R>(i, offsetof(R, first_param), "parameters", m.first_param, m.param_count, v_.params.size(),
                    "parameters") ||
          !index<R>(i, offsetof(R, shader), "shader", m.shader, v_.shaders.size(), "shaders", !custom) ||
          !known<R>(i, offsetof(R, alpha_mode), "alpha_mode", m.alpha_mode, kAlphaModeCount, "AlphaMode") ||
          !known<R>(i, offsetof(R, texgen), "texgen", m.texgen, kTexGenCount, "TexGen") ||
          !known<R>(i, offsetof(R, texgen_space), "texgen_space", m.texgen_space, kTexGenSpaceCount, "TexGenSpace") ||
          !known<R>(i, offsetof(R, outline_mode), "outline_mode", m.outline_mode, kOutlineModeCount, "OutlineMode")) {
        return false;
      }
      if (!custom && m.shader != kNone) {
        return fail<R>(i, offsetof(R, shader), "shader is ", m.shader, "; expected none for a built-in shading model");
      }
      if (!(m.alpha_cutoff >= 0 && m.alpha_cutoff <= 1)) {
        return fail<R>(i, offsetof(R, alpha_cutoff), "alpha_cutoff is ", m.alpha_cutoff, "; expected 0 to 1");
      }
      if ((m.flags & ~kMaterialFlagsKnown) != 0) {
        return fail<R>(i, offsetof(R, flags), "flags is ", hex(m.flags), "; expected only the bits ", hex(kMaterialFlagsKnown));
      }
      if (!(m.outline_width >= 0 && m.outline_width <= 64)) {
        return fail<R>(i, offsetof(R, outline_width), "outline_width is ", m.outline_width, "; expected 0 to 64 pixels");
      }
    }
    return true;
  }

  bool entities_v4() {
    using R = EntityRecord;
    for (std::size_t i = 0; i < v_.entities.size(); ++i) {
      const std::uint32_t f = v_.entities[i].shadow_flags;
      if ((f & ~kEntityShadowFlagsKnown) == 0) continue;
      return fail<R>(i, offsetof(R, shadow_flags), "shadow_flags is ", hex(f), "; expected only the bits ",
                     hex(kEntityShadowFlagsKnown));
    }
    return true;
  }

  bool entities_v3() {
    using R = EntityRecord;
    for (std::size_t i = 0; i < v_.entities.size(); ++i) {
      const R& e = v_.entities[i];
      if (!known<R>(i, offsetof(R, clip_mode), "clip_mode", e.clip_mode, kPathModeCount, "PathMode") ||
          !known<R>(i, offsetof(R, fade_mode), "fade_mode", e.fade_mode, kPathModeCount, "PathMode") ||
          !known<R>(i, offsetof(R, attach_kind), "attach_kind", e.attach_kind, kAttachKindCount, "AttachKind")) {
        return false;
      }
      if (!(e.fade_duration >= 0)) {
        return fail<R>(i, offsetof(R, fade_duration), "fade_duration is ", e.fade_duration, "; expected 0 or more seconds");
      }
      for (const auto& [clip, field, name] : {std::tuple{e.clip, offsetof(R, clip), "clip"},
                                             std::tuple{e.fade_clip, offsetof(R, fade_clip), "fade_clip"}}) {
        if (clip != kNone && (e.model == kNone || clip_model_[clip] != e.model)) {
          return fail<R>(i, field, name, " is ", clip, "; expected a clip of its model or none");
        }
      }
      const auto kind = static_cast<AttachKind>(e.attach_kind);
      if (kind == AttachKind::None) continue;
      if (e.parent == kNone) {
        return fail<R>(i, offsetof(R, attach_kind), "attach_kind is ", e.attach_kind,
                       " without a parent; expected a parent to attach to");
      }
      const std::uint32_t parent_model = v_.entities[e.parent].model;
      const bool tag = kind == AttachKind::Tag;
      const bool ok = tag ? e.attach_index < v_.tags.size() && tag_model_[e.attach_index] == parent_model
                          : e.attach_index < v_.nodes.size() && node_model_[e.attach_index] == parent_model;
      if (!ok || parent_model == kNone) {
        return fail<R>(i, offsetof(R, attach_index), "attach_index is ", e.attach_index, "; expected a ",
                       tag ? "tag" : "node", " of the parent's model");
      }
    }
    return true;
  }

  struct FrameOutputs {
    std::uint64_t begin, end;  // float indices into AnimData
    std::uint32_t frames;      // the model's vertex frame count
    std::uint32_t channel;
  };

  const PackView& v_;
  const SectionPlaces& places_;
  std::vector<std::size_t> increasing_from_;
  std::vector<bool> stream_claimed_;  // per stream: already taken by an owner (owners())
  std::vector<std::uint32_t> mesh_max_joint_;  // per mesh: largest joint index, kNone without Joints
  std::vector<std::uint32_t> part_model_, node_model_, skin_model_, clip_model_, tag_model_;  // owner or kUnset
  std::vector<std::uint32_t> model_frames_;  // per model: its meshes' vertex frame count (0: none)
  std::vector<std::uint32_t> node_morphs_;   // per node: its parts' meshes' morph count, kUnset or kMixed
  std::vector<std::size_t> anim_from_;       // see anim_data()
  std::vector<FrameOutputs> frame_outputs_;  // VertexFrame channels' keys, from channel()
  ReadFailure failure_{};
};

}  // namespace

Failure verify_records(const PackView& view, const SectionPlaces& places) {
  return Verifier(view, places).run();
}

}  // namespace diorama::pack::detail
