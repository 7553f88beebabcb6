// A pack held in memory as plain arrays of records: what the writer serialises and what the
// reader hands back after verification.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "pack/pack_format.h"

namespace diorama::pack {

// The records both forms hold, decoded: one list per section, in file order, plus the AnimData
// blob as floats (every value finite once verified).
struct PackRecords {
  SceneRecord scene{};
  std::vector<CameraRecord> cameras;
  std::vector<LightRecord> lights;
  std::vector<TextureRecord> textures;
  std::vector<MaterialRecord> materials;
  std::vector<MeshRecord> meshes;
  std::vector<ModelRecord> models;
  std::vector<PartRecord> parts;
  std::vector<EntityRecord> entities;
  std::vector<AnimatorRecord> animators;
  std::vector<KeyframeRecord> keyframes;
  std::vector<StreamRecord> streams;
  std::vector<MorphTargetRecord> morphs;
  std::vector<VertexFrameRecord> frames;
  std::vector<NodeRecord> nodes;
  std::vector<SkinRecord> skins;
  std::vector<JointRecord> joints;
  std::vector<ClipRecord> clips;
  std::vector<ChannelRecord> channels;
  std::vector<SamplerRecord> samplers;
  std::vector<TagRecord> tags;
  std::vector<float> anim_data;
  std::vector<ParamRecord> params;
  std::vector<ShaderRecord> shaders;
};

// Owning form, built by the compiler.
struct PackContents : PackRecords {
  std::vector<std::uint8_t> expression_data;  // the Expressions blob
  std::string strings;                      // the Strings blob
  std::vector<std::uint8_t> vertex_data;    // stream data, each stream 16-byte aligned
  std::vector<std::uint8_t> index_data;     // uint32 little-endian, each mesh 16-byte aligned
  std::vector<std::uint8_t> texel_data;     // RGBA8
};

// Appends strings to a Strings blob, storing each distinct string added through this table
// once. Lookup is by whole string in a hash map, so a scene of N names costs O(N) however
// large it is; a name that happens to occur inside another is stored again (searching the
// blob for substrings made a 333,000-entity scene take over ten minutes).
class StringTable {
 public:
  explicit StringTable(std::string& blob) : blob_(blob) {}
  StringRef add(std::string_view s);

 private:
  std::string& blob_;
  std::unordered_map<std::string, StringRef> known_;
};

// Non-owning form, returned by the reader: records are decoded copies (small), blobs are
// views into the caller's buffer, which must outlive the view.
struct PackView : PackRecords {
  Header header{};
  std::span<const std::uint8_t> expression_data;
  std::vector<SectionEntry> sections;  // as found in the file, for --info
  std::string_view strings;
  std::span<const std::uint8_t> vertex_data;
  std::span<const std::uint8_t> index_data;
  std::span<const std::uint8_t> texel_data;

  // A verified StringRef's text.
  std::string_view str(StringRef r) const { return strings.substr(r.offset, r.length); }
};

}  // namespace diorama::pack
