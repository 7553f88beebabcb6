// Internal to the diorama_pack library: what read_pack() (pack_reader.cpp) and the record
// verifier (pack_verify.cpp) share. Not part of the pack API; only those two files include it,
// and nothing here is stable.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <locale>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "pack/pack_reader.h"

namespace diorama::pack::detail {

using Failure = std::optional<ReadFailure>;

// ---------------------------------------------------------------------------------------------
// Sections this version knows, in the writer's order.

struct KindInfo {
  SectionKind kind;
  const char* name;
  std::uint32_t record_size;  // 1 for blobs
};

enum Slot : std::size_t {
  kStrings, kScene, kCameras, kLights, kTextures, kMaterials, kMeshes, kModels, kParts,
  kEntities, kAnimators, kKeyframes, kVertices, kIndices, kTexelData, kStreams, kMorphs,
  kFrames, kNodes, kSkins, kJoints, kClips, kChannels, kSamplers, kTags, kAnimData,
  kExpressions, kParams, kShaders, kSlotCount
};

template <class R> constexpr KindInfo records(const char* name) {
  return {SectionOf<R>::kind, name, std::uint32_t(serialized_size<R>())};
}
inline constexpr std::array<KindInfo, kSlotCount> kKinds = {{
    {SectionKind::Strings, "Strings", 1}, records<SceneRecord>("Scene"),
    records<CameraRecord>("Cameras"), records<LightRecord>("Lights"),
    records<TextureRecord>("Textures"), records<MaterialRecord>("Materials"),
    records<MeshRecord>("Meshes"), records<ModelRecord>("Models"), records<PartRecord>("Parts"),
    records<EntityRecord>("Entities"), records<AnimatorRecord>("Animators"),
    records<KeyframeRecord>("Keyframes"), {SectionKind::Vertices, "Vertices", 1},
    {SectionKind::Indices, "Indices", 1}, {SectionKind::TexelData, "TexelData", 1},
    records<StreamRecord>("Streams"), records<MorphTargetRecord>("Morphs"),
    records<VertexFrameRecord>("Frames"), records<NodeRecord>("Nodes"),
    records<SkinRecord>("Skins"), records<JointRecord>("Joints"), records<ClipRecord>("Clips"),
    records<ChannelRecord>("Channels"), records<SamplerRecord>("Samplers"),
    records<TagRecord>("Tags"), {SectionKind::AnimData, "AnimData", 1},
    {SectionKind::Expressions, "Expressions", 1}, records<ParamRecord>("Params"),
    records<ShaderRecord>("Shaders"),
}};

// ---------------------------------------------------------------------------------------------
// Reading the buffer

// A little-endian value at `p`, byte by byte: neither the host's byte order nor the buffer's
// alignment matters.
template <class T> T load(const std::uint8_t* p) {
  if constexpr (std::is_same_v<T, float>) {
    return std::bit_cast<float>(load<std::uint32_t>(p));
  } else {
    using U = std::make_unsigned_t<T>;
    U u = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i) u = U(u | U(U(p[i]) << (8 * i)));
    return static_cast<T>(u);
  }
}

// `[first, first + count)` lies inside `[0, size)`, without overflow.
inline bool range_inside(std::uint64_t first, std::uint64_t count, std::uint64_t size) {
  return first <= size && count <= size - first;
}

// ---------------------------------------------------------------------------------------------
// Messages

template <class... A> std::string cat(const A&... a) {
  std::ostringstream os;
  os.imbue(std::locale::classic());  // messages must not change with the user's locale
  (os << ... << a);
  return os.str();
}

inline std::string hex(std::uint64_t v) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << "0x" << std::hex << v;
  return os.str();
}

// Text from the file is untrusted: keep it short and printable in a message.
inline std::string quoted(std::string_view s) {
  constexpr std::size_t kMax = 48;
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      out += char(c);
    } else {
      static constexpr char kDigits[] = "0123456789abcdef";
      out += "\\x";
      out += kDigits[c >> 4];
      out += kDigits[c & 15];
    }
  }
  if (s.size() > kMax) out += "...";
  return out + "\"";
}

inline ReadFailure failure(ReadError code, std::uint64_t offset, std::string message) {
  return ReadFailure{code, offset, std::move(message)};
}

// ---------------------------------------------------------------------------------------------
// Record verification

// Where each section lies in the file: its offset and its records' size (at least the size
// this reader knows; a newer minor version's records may be longer).
struct SectionPlaces {
  std::array<std::uint64_t, kSlotCount> offset;
  std::array<std::uint64_t, kSlotCount> stride;
};

// Checks every record of `view` once the section table has been accepted and every record
// decoded: indices, ranges, enumerations and floats, as pack_reader.h promises. `places` says
// where each section's records lie, so that a failure names the offending field's byte.
// Returns the first failure found, or nothing when the pack can be drawn.
Failure verify_records(const PackView& view, const SectionPlaces& places);

}  // namespace diorama::pack::detail
