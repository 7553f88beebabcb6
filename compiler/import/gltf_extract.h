// Internal to the glTF importer: the class that builds an ImportedModel from a validated
// document, split over gltf_extract.cpp (meshes, materials, the node walk) and gltf_motion.cpp
// (nodes kept for posing, skins, morph targets' weights, clips, cameras).
#pragma once

#include <tiny_gltf.h>

#include <array>
#include <map>
#include <set>
#include <optional>
#include <string>
#include <vector>

#include "compiler/import/gltf_validate.h"

namespace diorama::gltf {

class Extractor {
 public:
  Extractor(const tinygltf::Model& model, const Json& root, const Validated& v,
            const std::vector<std::optional<Image>>& images, std::uint64_t max_pixels, Reporter& r)
      : m_(model), root_(root), v_(v), images_(images), pixels_left_(max_pixels), r_(r) {}

  std::optional<ImportedModel> run();

 private:
  // One MeshData per (glTF mesh, primitive, uv set read, skinned or not): the streams it
  // carries depend on all four.
  struct MeshKey {
    std::size_t mesh, primitive;
    int uv_set;
    bool skinned;
    auto operator<=>(const MeshKey&) const = default;
  };

  template <class T>
  bool read(std::size_t accessor, std::vector<T>& out);
  template <class T>
  bool apply_sparse(std::size_t accessor, std::vector<T>& out);
  bool view_bytes(int view, const std::string& place, std::span<const std::uint8_t>& out);
  // An accessor as finite floats (normalized integers mapped to [0, 1] or [-1, 1]), decoded
  // once however many users share it; nullptr after an error, which is reported with `code`
  // at `place` (the accessor's own place when empty).
  const std::vector<float>* decoded(int accessor, Code code = Code::ModelMalformed,
                                    const std::string& place = "");
  const std::vector<float>* attribute(int accessor) { return decoded(accessor); }
  std::optional<std::uint32_t> mesh_for(const tinygltf::Primitive& p, const MeshKey& key,
                                        const std::string& place, int indices);
  // Skin streams of a primitive: every JOINTS_n/WEIGHTS_n set folded into 4 influences per
  // used vertex (gltf_motion.cpp).
  bool skin_streams(const tinygltf::Primitive& p, const std::string& place,
                    const std::vector<std::uint32_t>& used, MeshData& mesh);
  bool morph_targets(const tinygltf::Primitive& p, std::size_t mesh_index,
                     const std::string& place, const std::vector<std::uint32_t>& used,
                     MeshData& mesh);
  bool triangles(int indices, int mode, const std::string& place, std::size_t vertices,
                 std::vector<std::uint32_t>& out);
  int material_for(int index);
  // The uv set the primitives of material `index` carry: its base colour texture's (texCoord,
  // or KHR_texture_transform's texCoord), 0 without one.
  int uv_set_of(int index) const;
  // A textureInfo's KHR_texture_transform as the pack's 2x3 uv transform (identity without);
  // its texCoord, where it has one, replaces `texcoord`.
  std::array<float, 6> texture_transform(const Json* info, const std::string& place, int& texcoord);
  // Warnings about the file's materials wait in the model: report_material_warnings() gives
  // them only if an entity draws the model with them.
  void material_warning(const std::string& key, const std::string& place,
                        const std::string& message) {
    out_.material_warnings.emplace_back(
        key, r_.label() + ": " + (place.empty() ? "" : place + ": ") + message);
  }
  int image_for(int texture, const std::string& place);
  bool place_node(std::size_t node, const glm::mat4& world);

  // gltf_motion.cpp
  // Whether the model keeps its node hierarchy: something animates, skins or weights it.
  bool wants_nodes() const;
  // The JSON object of nodes[i] (validated), for what tinygltf was not handed.
  const Json& node_json(std::size_t i) const;
  // The node's name, parent (index into out_.nodes) and TRS, its matrix decomposed.
  ImportedNode node_record(std::size_t node, int parent) const;
  void add_camera(std::size_t node, const glm::mat4& world);
  bool build_skins();
  bool build_clips();
  bool read_sampler(const Json& sampler, const std::string& place, std::size_t components,
                    bool rotation, ImportedSampler& out);

  const tinygltf::Model& m_;
  const Json& root_;
  const Validated& v_;
  const std::vector<std::optional<Image>>& images_;
  std::uint64_t pixels_left_;
  std::uint64_t vertices_ = 0;
  std::uint64_t indices_ = 0;
  std::uint64_t decoded_ = 0;
  std::map<int, std::vector<float>> attributes_;
  Reporter& r_;
  ImportedModel out_;
  std::map<MeshKey, std::optional<std::uint32_t>> meshes_;
  std::vector<int> max_joint_;  // per out_.meshes: the largest joint index used, -1 for none
  std::map<int, int> materials_;
  std::map<std::pair<int, int>, int> textures_;

  bool keep_nodes_ = false;
  std::vector<int> node_index_;  // glTF node -> index into out_.nodes, -1 when not kept
  struct SkinnedPart {
    std::size_t part, skin, node;  // out_.parts index, glTF skin, glTF node
  };
  std::vector<SkinnedPart> skinned_parts_;
  std::set<std::string> camera_names_;
};

// A node's local matrix: its matrix, or T * R * S.
glm::mat4 local_transform(const tinygltf::Node& n);

// Folds one vertex's (joint, weight) influences into the 4 largest, renormalised to sum 1.
// Equal joints are merged first; zero weights get joint 0. Returns false when the weights sum
// to 0 (`why` says so); `folded` is set when more than 4 non-zero influences were given.
bool fold_influences(std::vector<std::pair<float, std::uint32_t>>& influences,
                     std::array<std::uint16_t, 4>& joints, std::array<float, 4>& weights,
                     bool& folded);

}  // namespace diorama::gltf
