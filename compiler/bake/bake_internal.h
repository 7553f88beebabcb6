// Shared between the two halves of the bake stage: bake.cpp stores content (meshes,
// textures, materials, models) and bake_scene.cpp lays out the scene records (cameras,
// lights, sky, entities, animators) that refer to it.
#pragma once

#include <compare>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <glm/glm.hpp>

#include "compiler/base/diagnostics.h"
#include "compiler/import/import.h"
#include "compiler/scene/scene.h"
#include "pack/pack_contents.h"

namespace diorama::bake_detail {

// Model-space bounds of each model, indexed like SceneDesc::models; used to frame cameras.
struct Bounds {
  glm::vec3 min{0.0f};
  glm::vec3 max{0.0f};
  bool empty = true;

  // Grows the box to hold the box [lo, hi] after `transform` (all eight corners, so a
  // rotated box is still covered).
  void add_transformed(const glm::mat4& transform, const glm::vec3& lo, const glm::vec3& hi) {
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec3 p((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y, (corner & 4) ? hi.z : lo.z);
      const glm::vec3 w = glm::vec3(transform * glm::vec4(p, 1.0f));
      min = empty ? w : glm::min(min, w);
      max = empty ? w : glm::max(max, w);
      empty = false;
    }
  }
};

// A 128-bit content hash. The content store uses it only to find candidates, never as proof
// that two blobs are equal.
struct Hash128 {
  std::uint64_t high = 0;
  std::uint64_t low = 0;
  auto operator<=>(const Hash128&) const = default;
};

// Hashes the bytes of `parts` as one run (so where the parts split does not matter). A plain
// function pointer: the store's seam, through which a test passes a hash that collides.
using ContentHasher = Hash128 (*)(std::span<const std::span<const std::uint8_t>> parts);

// XXH3-128 of the concatenated parts: the store's default.
Hash128 xxh3_128(std::span<const std::span<const std::uint8_t>> parts);

// Content-addressed storage of the pack's blobs: each distinct mesh (streams and indices) and
// each distinct texture (texels and sampling) is stored once in `out`, however often it is
// added. Equal hashes are confirmed by comparing the bytes, so two different blobs are never
// merged, whatever `hash` returns; only equal blobs are.
class ContentStore {
 public:
  explicit ContentStore(pack::PackContents& out, ContentHasher hash = xxh3_128) : out_(out), hash_(hash) {}

  // The mesh's index in out.meshes: an existing record when one holds the same streams
  // (description and bytes), morph targets, vertex frames and indices, else a new record with
  // its streams (see encode() in bake.cpp for which are stored), morph targets, frames and
  // bounds over the base positions and every frame. Throws std::invalid_argument when an
  // optional stream's length is not the vertex count (an importer bug).
  std::uint32_t add_mesh(const MeshData& mesh);

  // The texture's index in out.textures. `faces` holds one mip chain per face, each level 0
  // first. Reused only when the texels and every sampling field are the same; a reused
  // texture keeps the name it was first added with.
  std::uint32_t add_texture(std::string_view name, pack::TextureKind kind, const std::vector<std::vector<Image>>& faces,
                            pack::ColorSpace space, pack::Wrap wrap_s, pack::Wrap wrap_t, pack::Filter min_filter,
                            pack::Filter mag_filter);

  pack::StringTable& strings() { return strings_; }
  // How many meshes and textures were added, reused ones included (--report's dedup figures).
  std::size_t meshes_added() const { return meshes_added_; }
  std::size_t textures_added() const { return textures_added_; }

 private:
  // Hash, kind, width, height, faces, mip_count, color_space, wrap_s, wrap_t, min_filter, mag_filter.
  using TextureKey = std::tuple<Hash128, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t,
                                std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t>;
  pack::PackContents& out_;
  ContentHasher hash_;
  pack::StringTable strings_{out_.strings};
  std::multimap<Hash128, std::uint32_t> meshes_;
  std::multimap<TextureKey, std::uint32_t> textures_;
  std::size_t meshes_added_ = 0;
  std::size_t textures_added_ = 0;
};

// Fills cameras, lights, the scene record (sky fields except the environment texture, which
// the caller sets), entities, animators and keyframes. `material_index` maps scene material
// names to record indices; `model_bounds` is indexed like scene.models.
// `models` are the imported models, indexed like scene.models: their cameras become scene
// cameras named MODEL/CAMERA. Clip, tag and joint names resolve against the model records
// already in `out` (ModelRecord first_clip, first_tag, first_node); an unknown one is an E0104.
void bake_scene_records(const SceneDesc& scene, const std::map<std::string, std::uint32_t>& material_index,
                        const std::vector<Bounds>& model_bounds, const std::vector<ImportedModel>& models,
                        pack::PackContents& out, pack::StringTable& strings, Diagnostics& diags);

// World-from-local of a scene entity at t = 0 (animators not applied), composing parents.
glm::mat4 local_matrix(const EntityDesc& e);
glm::quat to_quat(const Rotation& r);

// Appends a model's motion records (compiler/bake/bake_motion.cpp): its nodes, skins and joints,
// clips with their channels and samplers (keys into out.anim_data) and tags, and sets
// record's first_node..tag_count. The model's parts must be the last record.part_count of
// out.parts, starting at record.first_part: each gets its node and skin (kNone when none).
// `bounds` becomes the model's bind-pose bounds: node parts at their node's rest matrix,
// skinned parts vertex by vertex through their joints. Throws std::invalid_argument or
// std::out_of_range when the model breaks import.h's contract (a compiler bug).
void bake_motion(const ImportedModel& model, pack::ModelRecord& record, pack::PackContents& out,
                 pack::StringTable& strings, Bounds& bounds);

}  // namespace diorama::bake_detail
