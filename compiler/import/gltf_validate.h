// Internal to the glTF importer (import_gltf.cpp and gltf_*.cpp): the checks that run on the
// raw JSON before tinygltf sees it. tinygltf 2.7 indexes its arrays with the document's own
// numbers and trusts every length, so a reference or range it is handed must already be known
// to hold; the glTF-Validator's issue list is the model for what is checked. The checks see the
// whole document (not only the default scene), so a file is refused for any error in it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "compiler/base/diagnostics.h"
#include "compiler/import/import.h"
#include "compiler/base/paths.h"

namespace tinygltf {
class Model;
}

namespace diorama::gltf {

using Json = nlohmann::json;

// GL enums used by glTF.
inline constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
                     kUnsignedInt = 5125, kFloat = 5126;
inline constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// Bytes of one component, 0 for a type glTF does not define.
int component_size(int component_type);
std::string_view component_name(int component_type);  // "FLOAT", or "" when unknown

// Every message names the model file and the place in its JSON:
// "Box.gltf: accessors[3]: byteOffset 120 + 36 x 12 bytes exceeds bufferView 1 (400 bytes)".
class Reporter {
 public:
  // A hostile file can hold a million mistakes; past this many, they are counted, not listed.
  static constexpr std::size_t kMaxListed = 64;

  Reporter(std::string file_label, SourceLoc at, Diagnostics& diags)
      : label_(std::move(file_label)),
        at_(std::move(at)),
        diags_(diags),
        base_(diags.error_count()) {}

  void error(Code code, std::string_view place, std::string_view message);
  void warning(std::string_view place, std::string_view message);  // W0306
  void warning(Code code, std::string_view place, std::string_view message);
  // A warning given once per distinct `key`, so a feature used a thousand times warns once.
  void warning_once(std::string_view key, std::string_view place, std::string_view message);
  // Errors reported since construction, also those that resolve_file or decode_image added,
  // and those past the listing limit.
  std::size_t errors() const { return diags_.error_count() - base_ + suppressed_; }
  // True once errors are no longer listed; callers then skip costly checks (file lookups).
  bool saturated() const { return errors() >= kMaxListed; }
  const std::string& label() const { return label_; }
  const SourceLoc& at() const { return at_; }
  Diagnostics& diags() { return diags_; }

 private:
  std::string label_;
  SourceLoc at_;
  Diagnostics& diags_;
  std::size_t base_;
  std::size_t suppressed_ = 0;
  std::size_t warnings_ = 0;
  std::vector<std::string> warned_;
};

// "accessors" + 3 -> "accessors[3]"; "meshes[0]" + "primitives" -> "meshes[0].primitives".
std::string item(std::string_view array_place, std::size_t i);
std::string member(std::string_view place, std::string_view name);
// 'name': how messages quote a name or value taken from the file.
std::string in_quotes(std::string_view s);

// Reads the properties of one glTF object, reporting schema errors at its place. Integers
// accept integral floats (5126.0), as the glTF schema does.
class Object {
 public:
  Object(Reporter& r, const Json* j, std::string place);
  bool valid() const { return j_ != nullptr; }
  const std::string& place() const { return place_; }
  std::string at(std::string_view key) const { return member(place_, key); }
  const Json* get(std::string_view key) const;  // nullptr when absent
  bool has(std::string_view key) const { return get(key) != nullptr; }

  std::optional<std::uint64_t> uint(std::string_view key, bool required, std::uint64_t min = 0,
                                    std::uint64_t max = std::uint64_t{1} << 53);
  // An index into an array of `count` elements named `target` ("accessors").
  std::optional<std::size_t> index(std::string_view key, std::size_t count, std::string_view target,
                                   bool required);
  std::optional<double> number(std::string_view key, bool required);
  std::optional<std::string> string(std::string_view key, bool required);
  std::optional<bool> boolean(std::string_view key);
  // Arrays and objects: `non_empty` reports an empty array as malformed (EMPTY_ENTITY).
  const Json* array(std::string_view key, bool required, bool non_empty = true);
  const Json* object(std::string_view key, bool required);
  // A fixed-length array of finite numbers.
  std::optional<std::vector<double>> numbers(std::string_view key, std::size_t length,
                                             bool required);
  // An array of distinct indices into `count` elements named `target`.
  std::optional<std::vector<std::size_t>> indices(std::string_view key, std::size_t count,
                                                  std::string_view target, bool required);
  void require_missing(std::string_view key, std::string_view because);

  Reporter& reporter() { return r_; }

 private:
  // get(key), reporting a missing member when it is `required` (and this object is valid).
  const Json* present(std::string_view key, bool required);

  Reporter& r_;
  const Json* j_;
  std::string place_;
};

// Integral JSON numbers (also written as floats) as unsigned; nullopt for anything else.
std::optional<std::uint64_t> as_uint(const Json& j);

// What validation learns about each array, for the later checks and for the import.
struct BufferViewInfo {
  bool usable = false;  // every property present and in range
  std::size_t buffer = 0;
  std::uint64_t byte_offset = 0;
  std::uint64_t byte_length = 0;
  std::uint64_t byte_stride = 0;  // 0 when not given
  int target = 0;
};

struct AccessorInfo {
  bool known_format = false;  // componentType and type are ones glTF defines
  bool usable = false;        // known format and every range checked
  int component_type = 0;
  std::string type;  // "VEC3"
  int components = 0;
  int columns = 1;  // matrices: columns of `components / columns` rows
  bool normalized = false;
  std::uint64_t count = 0;
  std::optional<std::size_t> buffer_view;
  std::uint64_t byte_offset = 0;
  std::uint64_t element_size = 0;  // bytes, with matrix column padding
  bool has_bounds = false;
  bool sparse = false;
  std::string format() const;  // "{VEC3, FLOAT}" or "{VEC2, UNSIGNED_BYTE normalized}"
};

// Where each buffer's bytes come from.
enum class BufferSource : std::uint8_t { Placeholder, GlbBin, DataUri, File };

struct BufferPlan {
  BufferSource source = BufferSource::Placeholder;
  std::uint64_t byte_length = 0;
  std::vector<std::uint8_t> data;  // DataUri: decoded bytes
  ResolvedFile file;               // File
};

enum class ImageSource : std::uint8_t { None, BufferView, DataUri, File };

struct ImagePlan {
  ImageSource source = ImageSource::None;
  std::string name;             // for messages and texture names: its name, file name or "image 2"
  std::string mime_type;        // declared, "" when not
  std::size_t buffer_view = 0;  // BufferView
  std::vector<std::uint8_t> data;  // DataUri: decoded bytes
  ResolvedFile file;               // File
};

// How a bufferView is used; glTF forbids mixing vertex and index data in one view.
enum class ViewUse : std::uint8_t { None, Vertex, Index, Image, Other };

// The document as seen by the checks.
struct Doc {
  Doc(const Json& document, Reporter& reporter) : root(document), r(reporter) {}
  const Json& root;
  Reporter& r;
  std::map<std::string, std::size_t, std::less<>> counts;  // top-level array sizes
  std::vector<BufferViewInfo> views;
  std::vector<AccessorInfo> accessors;
  std::vector<ViewUse> view_use;
  std::vector<std::size_t> view_vertex_accessors;  // distinct vertex accessors per view
  std::vector<std::size_t> mesh_targets;           // morph targets per mesh
  std::vector<std::optional<std::size_t>> node_mesh;
  std::vector<std::optional<std::size_t>> node_parent;
  std::vector<bool> node_has_matrix;
  std::vector<std::optional<std::size_t>> node_skin;
  bool node_graph_ok = false;  // a forest: no loops, one parent at most (set by the node checks)
  std::vector<bool> node_in_loop;  // on some node loop (set by the node checks)
  std::vector<std::vector<std::size_t>> children;     // when node_graph_ok
  std::vector<std::vector<std::size_t>> scene_roots;  // each scene's nodes
  std::vector<bool> mesh_skinned;                     // some primitive has JOINTS_0 and WEIGHTS_0
  std::vector<std::uint64_t> buffer_lengths;
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> viewless_indices;
  // Per material, the TEXCOORD set each of its textures reads, with the texture's place.
  std::vector<std::vector<std::pair<std::string, std::uint64_t>>> material_texcoords;

  std::size_t count(std::string_view array) const;
  // The array's element `i`, or nullptr when the array or element is missing.
  const Json* element(std::string_view array, std::size_t i) const;
  // Marks `view` as used for `use`, reporting a conflicting earlier use.
  void use_view(std::size_t view, ViewUse use, std::string_view place);
};

// Inputs for resolving the document's resources.
struct ResourceInput {
  const PathPolicy& policy;
  std::filesystem::path base_dir;  // the folder of the glTF file
  bool is_glb = false;
  std::optional<std::span<const std::uint8_t>> glb_bin;  // the BIN chunk's data
};

struct Validated {
  // (mesh, primitive) -> indices accessor, for indices accessors without a bufferView: they
  // are zeros (or sparse), which tinygltf refuses, so it never sees them and the import
  // reads them itself.
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> viewless_indices;
  std::vector<BufferPlan> buffers;
  std::vector<ImagePlan> images;
  std::vector<AccessorInfo> accessors;
  std::vector<BufferViewInfo> views;
};

// Runs every check on `root`; reports through `r`. Returns nullopt when any error was found.
std::optional<Validated> validate_document(const Json& root, const ResourceInput& in, Reporter& r);

// The checks by area (gltf_validate.cpp, gltf_validate_mesh.cpp, gltf_validate_nodes.cpp).
void check_asset(Doc& d);
void check_buffers(Doc& d, const ResourceInput& in, std::vector<BufferPlan>& plans);
void check_buffer_views(Doc& d);
void check_accessors(Doc& d);
void check_images(Doc& d, const ResourceInput& in, std::vector<ImagePlan>& plans);
void check_textures_and_samplers(Doc& d);
void check_materials(Doc& d);
void check_meshes(Doc& d);
void check_nodes_and_scenes(Doc& d);
void check_skins(Doc& d);
void check_cameras(Doc& d);
void check_animations(Doc& d);

// Builds the model from what tinygltf parsed out of a validated document, checking the data
// it reads (index ranges, finite values, sparse indices) (gltf_extract.cpp). `images` holds
// the decoded images by glTF image index.
// `root` is the validated JSON, for what tinygltf is not handed (skins, animations, cameras).
std::optional<ImportedModel> extract_model(const tinygltf::Model& model, const Json& root,
                                           const Validated& v,
                                           const std::vector<std::optional<Image>>& images,
                                           std::uint64_t max_image_pixels, Reporter& r);

// Pixels all images of one model may hold together, decoded and again as imported.
inline std::uint64_t total_pixel_budget(const ImageLimits& limits) { return 4 * limits.max_pixels; }

// Decodes an RFC 2397 data URI, base64 or percent-encoded; nullopt with `why` set when malformed.
std::optional<std::vector<std::uint8_t>> decode_data_uri(std::string_view uri,
                                                         std::string& media_type, std::string& why);

}  // namespace diorama::gltf
