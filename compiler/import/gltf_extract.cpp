// Builds an ImportedModel from a validated glTF document as tinygltf parsed it: the meshes of
// every node of the default scene with their streams (colours, tangents, skin influences,
// morph targets), placed by their composed world transforms or, when anything animates or
// skins the model, by the node hierarchy kept for the player to pose (gltf_motion.cpp), with
// their base-colour materials and textures. Every read of buffer data is bounds-checked here
// again against the bytes tinygltf actually holds, independently of the validation.
#include "compiler/import/gltf_extract.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace diorama::gltf {
namespace {

// Accessors without a bufferView are zero-filled (or sparse) and cost memory without costing
// file bytes; this caps what one such accessor may make the importer allocate.
constexpr std::uint64_t kMaxSynthesizedElements = std::uint64_t{1} << 24;
// What one model may expand to. A small file can name one large accessor from many
// primitives and place one large mesh from many nodes; these stop it multiplying.
constexpr std::uint64_t kMaxVertices = std::uint64_t{1} << 24;  // 512 MiB of pack::Vertex
constexpr std::uint64_t kMaxIndices = std::uint64_t{1} << 26;   // 256 MiB
constexpr std::size_t kMaxParts = std::size_t{1} << 20;
// Accessor data decoded in all (each accessor once): overlapping accessors over one view
// could otherwise make a small file decode without end.
constexpr std::uint64_t kMaxDecodedBytes = std::uint64_t{1} << 30;

double read_component(const std::uint8_t* p, int type) {
  switch (type) {
    case kByte: return static_cast<std::int8_t>(p[0]);
    case kUnsignedByte: return p[0];
    case kShort: return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | p[1] << 8));
    case kUnsignedShort: return static_cast<std::uint16_t>(p[0] | p[1] << 8);
    case kUnsignedInt:
      return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
             std::uint32_t(p[3]) << 24;
    case kFloat:
      return std::bit_cast<float>(std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 |
                                  std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24);
    default: return 0.0;
  }
}

// glTF's normalized-integer decoding.
double normalize(double v, int type) {
  switch (type) {
    case kByte: return std::max(v / 127.0, -1.0);
    case kUnsignedByte: return v / 255.0;
    case kShort: return std::max(v / 32767.0, -1.0);
    case kUnsignedShort: return v / 65535.0;
    default: return v;
  }
}

pack::Wrap wrap_mode(int gl) {
  switch (gl) {
    case 33071: return pack::Wrap::ClampToEdge;
    case 33648: return pack::Wrap::MirroredRepeat;
    default: return pack::Wrap::Repeat;
  }
}

// The pack's filters choose within a level; the mip blending is always linear.
pack::Filter filter_mode(int gl) {
  switch (gl) {
    case 9728:
    case 9984:
    case 9986: return pack::Filter::Nearest;
    default: return pack::Filter::Linear;
  }
}

std::string_view mode_name(int mode) {
  static constexpr std::string_view kNames[] = {
      "POINTS", "LINES", "LINE_LOOP", "LINE_STRIP", "TRIANGLES", "TRIANGLE_STRIP", "TRIANGLE_FAN"};
  return mode >= 0 && mode <= 6 ? kNames[mode] : "unknown";
}

}  // namespace

bool Extractor::view_bytes(int view, const std::string& place, std::span<const std::uint8_t>& out) {
  if (view < 0 || static_cast<std::size_t>(view) >= m_.bufferViews.size()) {
    r_.error(Code::ModelRange, place, "refers to a missing bufferView");
    return false;
  }
  const tinygltf::BufferView& bv = m_.bufferViews[static_cast<std::size_t>(view)];
  if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m_.buffers.size()) {
    r_.error(Code::ModelRange, place, "its bufferView refers to a missing buffer");
    return false;
  }
  const auto buffer = static_cast<std::size_t>(bv.buffer);
  if (v_.buffers[buffer].source == BufferSource::Placeholder) {
    r_.error(Code::ModelRange, place,
             "its data lies in buffers[" + std::to_string(buffer) +
                 "], which has no uri and so no data");
    return false;
  }
  const std::vector<unsigned char>& data = m_.buffers[buffer].data;
  if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset) {
    r_.error(Code::ModelRange, place,
             "bufferViews[" + std::to_string(view) + "] exceeds the " +
                 std::to_string(data.size()) + " bytes of buffers[" + std::to_string(buffer) + "]");
    return false;
  }
  out = std::span<const std::uint8_t>(data.data() + bv.byteOffset, bv.byteLength);
  return true;
}

// Reads every component of an accessor (raw values, not normalized).
template <class T>
bool Extractor::read(std::size_t index, std::vector<T>& out) {
  const std::string place = item("accessors", index);
  const AccessorInfo& info = v_.accessors[index];
  const tinygltf::Accessor& a = m_.accessors[index];
  if (!info.usable) {
    r_.error(Code::ModelMalformed, place, "is not usable");
    return false;
  }
  const auto components = static_cast<std::uint64_t>(info.components);
  const int size = component_size(info.component_type);
  if (a.bufferView < 0 && info.count > kMaxSynthesizedElements) {
    r_.error(Code::ModelRange, place,
             "count " + std::to_string(info.count) +
                 " without a bufferView exceeds the importer's limit of " +
                 std::to_string(kMaxSynthesizedElements));
    return false;
  }
  decoded_ += info.count * components * sizeof(T);
  if (decoded_ > kMaxDecodedBytes) {
    r_.error(Code::FileTooLarge, place,
             "decoding it takes the model past the importer's limit of " +
                 std::to_string(kMaxDecodedBytes) + " bytes of accessor data");
    return false;
  }
  out.assign(static_cast<std::size_t>(info.count * components), T{});
  if (a.bufferView >= 0) {
    std::span<const std::uint8_t> bytes;
    if (!view_bytes(a.bufferView, place, bytes)) return false;
    const std::uint64_t stride_given =
        m_.bufferViews[static_cast<std::size_t>(a.bufferView)].byteStride;
    const std::uint64_t stride = stride_given != 0 ? stride_given : info.element_size;
    // Counts are below 2^31 and strides below 2^8, so this cannot wrap.
    const std::uint64_t end = a.byteOffset + stride * (info.count - 1) + info.element_size;
    if (a.byteOffset > bytes.size() || end > bytes.size()) {
      r_.error(Code::ModelRange, place,
               "byteOffset " + std::to_string(a.byteOffset) + " + " + std::to_string(info.count) +
                   " elements exceed bufferView " + std::to_string(a.bufferView) + " (" +
                   std::to_string(bytes.size()) + " bytes)");
      return false;
    }
    const int rows = info.components / info.columns;
    const std::uint64_t column_bytes = info.element_size / static_cast<std::uint64_t>(info.columns);
    for (std::uint64_t e = 0; e < info.count; ++e) {
      const std::uint8_t* element = bytes.data() + a.byteOffset + e * stride;
      for (int c = 0; c < info.columns; ++c) {
        for (int k = 0; k < rows; ++k) {
          const std::uint8_t* p = element + static_cast<std::uint64_t>(c) * column_bytes +
                                  static_cast<std::uint64_t>(k * size);
          out[static_cast<std::size_t>(e * components) + static_cast<std::size_t>(c * rows + k)] =
              static_cast<T>(read_component(p, info.component_type));
        }
      }
    }
  }
  return !info.sparse || apply_sparse(index, out);
}

template <class T>
bool Extractor::apply_sparse(std::size_t index, std::vector<T>& out) {
  const std::string place = member(item("accessors", index), "sparse");
  const AccessorInfo& info = v_.accessors[index];
  const auto& s = m_.accessors[index].sparse;
  if (!s.isSparse || s.count <= 0 || s.indices.byteOffset < 0 || s.values.byteOffset < 0) {
    r_.error(Code::ModelMalformed, place, "is not a usable sparse accessor");
    return false;
  }
  const auto count = static_cast<std::uint64_t>(s.count);
  const int index_size = component_size(s.indices.componentType);
  std::span<const std::uint8_t> ib, vb;
  if (index_size == 0 || !view_bytes(s.indices.bufferView, member(place, "indices"), ib) ||
      !view_bytes(s.values.bufferView, member(place, "values"), vb)) {
    return false;
  }
  const auto ioff = static_cast<std::uint64_t>(s.indices.byteOffset);
  const auto voff = static_cast<std::uint64_t>(s.values.byteOffset);
  if (ioff > ib.size() || count > (ib.size() - ioff) / static_cast<std::uint64_t>(index_size) ||
      voff > vb.size() || count > (vb.size() - voff) / info.element_size) {
    r_.error(Code::ModelRange, place, std::to_string(count) + " elements exceed their bufferViews");
    return false;
  }
  if (info.columns != 1) {
    r_.error(Code::ModelUnsupported, place, "sparse matrix accessors are not supported");
    return false;
  }
  const int size = component_size(info.component_type);
  const auto components = static_cast<std::uint64_t>(info.components);
  std::optional<std::uint64_t> previous;
  for (std::uint64_t k = 0; k < count; ++k) {
    const auto target = static_cast<std::uint64_t>(read_component(
        ib.data() + ioff + k * static_cast<std::uint64_t>(index_size), s.indices.componentType));
    if (target >= info.count || (previous && target <= *previous)) {
      r_.error(Code::ModelRange, member(place, "indices"),
               "element " + std::to_string(k) + " is " + std::to_string(target) +
                   (target >= info.count ? ", not below the count " + std::to_string(info.count)
                                         : ", not above the one before"));
      return false;
    }
    previous = target;
    for (std::uint64_t c = 0; c < components; ++c) {
      out[static_cast<std::size_t>(target * components + c)] = static_cast<T>(read_component(
          vb.data() + voff + k * info.element_size + c * static_cast<std::uint64_t>(size),
          info.component_type));
    }
  }
  return true;
}

const std::vector<float>* Extractor::decoded(int accessor, Code code, const std::string& place) {
  if (const auto it = attributes_.find(accessor); it != attributes_.end()) return &it->second;
  const auto index = static_cast<std::size_t>(accessor);
  if (accessor < 0 || index >= v_.accessors.size() || index >= m_.accessors.size()) {
    r_.error(Code::ModelRange, place, "refers to a missing accessor");
    return nullptr;
  }
  std::vector<float> values;
  if (!read(index, values)) return nullptr;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) {
      if (place.empty()) {
        r_.error(code, item("accessors", index),
                 "component " + std::to_string(k) + " is not a finite float");
      } else {
        r_.error(code, place,
                 "accessors[" + std::to_string(index) + "] component " + std::to_string(k) +
                     " is not a finite float");
      }
      return nullptr;
    }
  }
  if (v_.accessors[index].normalized) {
    for (float& x : values)
      x = static_cast<float>(normalize(x, v_.accessors[index].component_type));
  }
  return &(attributes_[accessor] = std::move(values));
}

bool Extractor::triangles(int indices, int mode, const std::string& place, std::size_t vertices,
                          std::vector<std::uint32_t>& out) {
  std::vector<std::uint32_t> list;
  if (indices >= 0) {
    const auto index = static_cast<std::size_t>(indices);
    if (!read(index, list)) return false;
    const std::uint32_t restart = v_.accessors[index].component_type == kUnsignedByte ? 0xFFu
                                  : v_.accessors[index].component_type == kUnsignedShort
                                      ? 0xFFFFu
                                      : 0xFFFFFFFFu;
    for (std::size_t k = 0; k < list.size(); ++k) {
      if (list[k] >= vertices || list[k] == restart) {
        r_.error(Code::ModelRange, member(place, "indices"),
                 "accessors[" + std::to_string(index) + "] element " + std::to_string(k) + " is " +
                     std::to_string(list[k]) +
                     (list[k] >= vertices
                          ? ", but there are only " + std::to_string(vertices) + " vertices"
                          : ", the primitive restart value"));
        return false;
      }
    }
  } else {
    list.resize(vertices);
    for (std::size_t k = 0; k < vertices; ++k) list[k] = static_cast<std::uint32_t>(k);
  }
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (list.size() % 3 != 0) {
      r_.warning(place, "the last " + std::to_string(list.size() % 3) +
                            " indices do not make a triangle and are dropped");
    }
    list.resize(list.size() / 3 * 3);
    out = std::move(list);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    out.clear();
    for (std::size_t k = 0; k + 2 < list.size(); ++k) {
      if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        out.insert(out.end(), {list[k + 1], list[k + 2], list[0]});
      } else if (k % 2 == 0) {  // every other strip triangle is flipped to keep the winding
        out.insert(out.end(), {list[k], list[k + 1], list[k + 2]});
      } else {
        out.insert(out.end(), {list[k + 1], list[k], list[k + 2]});
      }
    }
  } else {
    r_.error(Code::ModelUnsupported, member(place, "mode"),
             std::string(mode_name(mode)) + " (" + std::to_string(mode) +
                 ") primitives are not supported; only triangles are imported");
    return false;
  }
  return true;
}

std::optional<std::uint32_t> Extractor::mesh_for(const tinygltf::Primitive& p, const MeshKey& key,
                                                 const std::string& place, int indices) {
  auto named = [&](const std::string& name) {
    const auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
  };
  // Nodes that share a primitive share one MeshData, and a failure is reported once.
  if (const auto it = meshes_.find(key); it != meshes_.end()) return it->second;
  std::optional<std::uint32_t>& result = meshes_[key];
  const int position = named("POSITION"), normal = named("NORMAL"),
            uv = named("TEXCOORD_" + std::to_string(key.uv_set)), color = named("COLOR_0"),
            tangent = named("TANGENT");
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (position < 0) {
    r_.error(Code::ModelUnsupported, member(place, "attributes"),
             "a primitive without POSITION is not supported");
    return result;
  }
  const std::vector<float>* positions = attribute(position);
  const std::vector<float>* normals = normal >= 0 ? attribute(normal) : nullptr;
  const std::vector<float>* uvs = uv >= 0 ? attribute(uv) : nullptr;
  const std::vector<float>* colors = color >= 0 ? attribute(color) : nullptr;
  const std::vector<float>* tangents = tangent >= 0 ? attribute(tangent) : nullptr;
  if (!positions || (normal >= 0 && !normals) || (uv >= 0 && !uvs) || (color >= 0 && !colors) ||
      (tangent >= 0 && !tangents)) {
    return result;
  }
  const std::size_t count = positions->size() / 3;
  // Validation made every attribute of a primitive the same count; the data must agree.
  const int color_size = colors ? v_.accessors[static_cast<std::size_t>(color)].components : 4;
  if ((normals && normals->size() != 3 * count) || (uvs && uvs->size() != 2 * count) ||
      (colors && colors->size() != static_cast<std::size_t>(color_size) * count) ||
      (tangents && tangents->size() != 4 * count)) {
    r_.error(Code::ModelMalformed, member(place, "attributes"),
             "the attribute accessors hold different numbers of vertices");
    return result;
  }
  MeshData mesh;
  mesh.has_uvs = uvs != nullptr;
  if (!triangles(indices, mode, place, count, mesh.indices)) return result;
  if (mesh.indices.empty()) {
    r_.warning(place, "has no triangles and is skipped");
    return result;
  }
  // Primitives often share one large vertex accessor and each index a part of it: keep
  // only the vertices this one uses, in their original order. A table the size of the
  // accessor (slot of each vertex, kNoSlot when unused) is linear, but only cheap when the
  // primitive indexes most of the accessor; otherwise the used vertices are sorted, so that
  // many small primitives of one large accessor do not each pay for the whole accessor.
  // Both give the same ascending `used` and the same remapped indices.
  constexpr std::uint32_t kNoSlot = 0xFFFFFFFFu;
  std::vector<std::uint32_t> used;
  std::vector<std::uint32_t> slot_of;
  if (count <= 2 * mesh.indices.size()) {
    slot_of.assign(count, kNoSlot);
    for (const std::uint32_t i : mesh.indices) slot_of[i] = 0;
    for (std::size_t k = 0; k < count; ++k) {
      if (slot_of[k] == kNoSlot) continue;
      slot_of[k] = static_cast<std::uint32_t>(used.size());
      used.push_back(static_cast<std::uint32_t>(k));
    }
  } else {
    used = mesh.indices;
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
  }
  vertices_ += used.size();
  indices_ += mesh.indices.size();
  if (vertices_ > kMaxVertices || indices_ > kMaxIndices) {
    r_.error(Code::FileTooLarge, place,
             "the model's meshes exceed the importer's limit of " + std::to_string(kMaxVertices) +
                 " vertices and " + std::to_string(kMaxIndices) + " indices");
    return result;
  }
  mesh.vertices.resize(used.size());
  if (colors) mesh.colors.resize(used.size());
  if (tangents) mesh.tangents.resize(used.size());
  for (std::size_t slot = 0; slot < used.size(); ++slot) {
    const std::size_t k = used[slot];
    pack::Vertex& vertex = mesh.vertices[slot];
    const float* xyz = positions->data() + 3 * k;
    vertex.position = {xyz[0], xyz[1], xyz[2]};
    vertex.normal = {0.0f, 1.0f, 0.0f};
    if (normals) {
      glm::vec3 n(normals->at(3 * k), normals->at(3 * k + 1), normals->at(3 * k + 2));
      const float length = glm::length(n);
      // Exporters write normals to a few digits; a zero one has no direction to keep.
      n = length > 0.0f && std::isfinite(length) ? n / length : glm::vec3(0.0f, 1.0f, 0.0f);
      vertex.normal = {n.x, n.y, n.z};
    }
    vertex.uv = {0.0f, 0.0f};
    if (uvs) vertex.uv = {uvs->at(2 * k), uvs->at(2 * k + 1)};
    if (colors) {
      // glTF colours are linear; RGB without alpha is opaque.
      const float* c = colors->data() + static_cast<std::size_t>(color_size) * k;
      mesh.colors[slot] = {c[0], c[1], c[2], color_size == 4 ? c[3] : 1.0f};
    }
    if (tangents) {
      const float* t = tangents->data() + 4 * k;
      glm::vec3 xyz_t(t[0], t[1], t[2]);
      const float length = glm::length(xyz_t);
      xyz_t = length > 0.0f && std::isfinite(length) ? xyz_t / length : glm::vec3(1.0f, 0.0f, 0.0f);
      mesh.tangents[slot] = {xyz_t.x, xyz_t.y, xyz_t.z, t[3] < 0.0f ? -1.0f : 1.0f};
    }
  }
  if (key.skinned && !skin_streams(p, place, used, mesh)) return result;
  if (!morph_targets(p, key.mesh, place, used, mesh)) return result;
  if (!slot_of.empty()) {
    for (std::uint32_t& i : mesh.indices) i = slot_of[i];
  } else {
    for (std::uint32_t& i : mesh.indices) {
      i = static_cast<std::uint32_t>(std::lower_bound(used.begin(), used.end(), i) - used.begin());
    }
  }
  if (!normals) compute_normals(mesh);
  int max_joint = -1;
  for (const auto& j : mesh.joints) {
    for (std::uint16_t x : j) max_joint = std::max(max_joint, int{x});
  }
  result = static_cast<std::uint32_t>(out_.meshes.size());
  out_.meshes.push_back(std::move(mesh));
  max_joint_.push_back(max_joint);
  return result;
}

int Extractor::image_for(int texture, const std::string& place) {
  if (texture < 0 || static_cast<std::size_t>(texture) >= m_.textures.size()) return -1;
  const tinygltf::Texture& t = m_.textures[static_cast<std::size_t>(texture)];
  const auto key = std::pair{t.source, t.sampler};
  if (const auto it = textures_.find(key); it != textures_.end()) return it->second;
  int& result = textures_[key];
  result = -1;
  if (t.source < 0 || static_cast<std::size_t>(t.source) >= images_.size()) {
    material_warning("source" + std::to_string(texture), place, "textures[" + std::to_string(texture) +
                                          "] has no PNG or JPEG source (an extension's image format?); ignored");
    return result;
  }
  const auto source = static_cast<std::size_t>(t.source);
  if (!images_[source]) {
    r_.error(Code::ImageFormat, place,
             "images[" + std::to_string(source) + "] (" + v_.images[source].name +
                 ") is neither PNG nor JPEG, the only formats imported");
    return result;
  }
  const std::uint64_t pixels = std::uint64_t{images_[source]->width} * images_[source]->height;
  if (pixels > pixels_left_) {
    r_.error(Code::ImageLimit, place,
             "the textures imported from the file together exceed the pixel limit");
    return result;
  }
  pixels_left_ -= pixels;
  ImportedImage image;
  image.name = v_.images[source].name;
  image.image = *images_[source];
  if (t.sampler >= 0 && static_cast<std::size_t>(t.sampler) < m_.samplers.size()) {
    const tinygltf::Sampler& s = m_.samplers[static_cast<std::size_t>(t.sampler)];
    image.wrap_s = wrap_mode(s.wrapS);
    image.wrap_t = wrap_mode(s.wrapT);
    image.min_filter = filter_mode(s.minFilter);
    image.mag_filter = filter_mode(s.magFilter);
  }
  result = static_cast<int>(out_.images.size());
  out_.images.push_back(std::move(image));
  return result;
}

// KHR_texture_transform of a textureInfo object as the pack's 2x3 uv transform: glTF's
// T * R * S, R = [cos sin; -sin cos] (the rotation turns the image counter-clockwise as seen).
// A malformed extension is warned about and ignored rather than refusing the model.
std::array<float, 6> Extractor::texture_transform(const Json* info, const std::string& place, int& texcoord) {
  std::array<float, 6> out = pack::kIdentityUvTransform;
  if (info == nullptr || !info->is_object()) return out;
  const auto ext = info->find("extensions");
  if (ext == info->end() || !ext->is_object()) return out;
  const auto t = ext->find("KHR_texture_transform");
  if (t == ext->end()) return out;
  double offset[2] = {0.0, 0.0}, scale[2] = {1.0, 1.0}, rotation = 0.0;
  bool ok = t->is_object();
  const auto pair = [&](const char* key, double (&v)[2]) {
    const auto it = t->find(key);
    if (it == t->end()) return;
    if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number()) {
      ok = false;
      return;
    }
    v[0] = (*it)[0].get<double>();
    v[1] = (*it)[1].get<double>();
    ok = ok && std::isfinite(v[0]) && std::isfinite(v[1]);
  };
  if (ok) {
    pair("offset", offset);
    pair("scale", scale);
    if (const auto r = t->find("rotation"); r != t->end()) {
      ok = ok && r->is_number() && std::isfinite(r->get<double>());
      if (ok) rotation = r->get<double>();
    }
    if (const auto c = t->find("texCoord"); c != t->end()) {
      ok = ok && c->is_number_unsigned();
      if (ok) texcoord = static_cast<int>(std::min<std::uint64_t>(c->get<std::uint64_t>(), 1u << 20));
    }
  }
  if (!ok) {
    material_warning("transform", member(place, "extensions.KHR_texture_transform"),
                     "offset, scale, rotation or texCoord is malformed; the transform is ignored");
    return out;
  }
  const double c = std::cos(rotation), s = std::sin(rotation);
  out = {static_cast<float>(c * scale[0]), static_cast<float>(s * scale[1]), static_cast<float>(offset[0]),
         static_cast<float>(-s * scale[0]), static_cast<float>(c * scale[1]), static_cast<float>(offset[1])};
  return out;
}

int Extractor::uv_set_of(int index) const {
  if (index < 0 || static_cast<std::size_t>(index) >= m_.materials.size()) return 0;
  const tinygltf::TextureInfo& base = m_.materials[static_cast<std::size_t>(index)].pbrMetallicRoughness.baseColorTexture;
  if (base.index < 0) return 0;
  int set = std::max(0, base.texCoord);
  const Json& mat = root_.at("materials").at(static_cast<std::size_t>(index));
  const auto pbr = mat.find("pbrMetallicRoughness");
  if (pbr != mat.end() && pbr->is_object()) {
    const auto info = pbr->find("baseColorTexture");
    if (info != pbr->end() && info->is_object()) {
      if (const auto ext = info->find("extensions"); ext != info->end() && ext->is_object()) {
        if (const auto t = ext->find("KHR_texture_transform"); t != ext->end() && t->is_object()) {
          if (const auto c = t->find("texCoord"); c != t->end() && c->is_number_unsigned()) {
            set = static_cast<int>(std::min<std::uint64_t>(c->get<std::uint64_t>(), 1u << 20));
          }
        }
      }
    }
  }
  return set;
}

int Extractor::material_for(int index) {
  if (index < 0 || static_cast<std::size_t>(index) >= m_.materials.size()) return -1;
  if (const auto it = materials_.find(index); it != materials_.end()) return it->second;
  const tinygltf::Material& mat = m_.materials[static_cast<std::size_t>(index)];
  const Json& json = root_.at("materials").at(static_cast<std::size_t>(index));
  const std::string place = item("materials", static_cast<std::size_t>(index));
  ImportedMaterial out;
  out.name = mat.name.empty() ? place : mat.name;
  ImportedMaterial::Pbr pbr;
  const auto& factor = mat.pbrMetallicRoughness.baseColorFactor;
  if (factor.size() >= 3) {
    out.base_color = {static_cast<float>(factor[0]), static_cast<float>(factor[1]),
                      static_cast<float>(factor[2])};
  }
  if (factor.size() >= 4) pbr.opacity = static_cast<float>(factor[3]);
  pbr.metallic = static_cast<float>(std::clamp(mat.pbrMetallicRoughness.metallicFactor, 0.0, 1.0));
  pbr.roughness = static_cast<float>(std::clamp(mat.pbrMetallicRoughness.roughnessFactor, 0.0, 1.0));
  if (mat.emissiveFactor.size() >= 3) {
    out.emissive = {static_cast<float>(std::max(0.0, mat.emissiveFactor[0])),
                    static_cast<float>(std::max(0.0, mat.emissiveFactor[1])),
                    static_cast<float>(std::max(0.0, mat.emissiveFactor[2]))};
  }
  const auto object = [](const Json& o, const char* key) -> const Json* {
    if (!o.is_object()) return nullptr;
    const auto it = o.find(key);
    return it != o.end() ? &*it : nullptr;
  };
  const Json* pbr_json = object(json, "pbrMetallicRoughness");
  // The mesh carries one uv set, the base colour texture's (uv_set_of): a texture reading
  // another is read with that one, and said so.
  const int mesh_set = uv_set_of(index);
  const auto texture = [&](int tex, int texcoord, const Json* info, const std::string& where) {
    ImportedMaterial::TextureRef ref;
    if (tex < 0) return ref;
    int set = std::max(0, texcoord);
    ref.uv_transform = texture_transform(info, where, set);
    ref.image = image_for(tex, where);
    if (ref.image >= 0 && set != mesh_set) {
      material_warning("texcoord" + where, where,
                       "reads TEXCOORD_" + std::to_string(set) + ", but the mesh carries only TEXCOORD_" +
                           std::to_string(mesh_set) + " (the base colour texture's); it is read with that set");
    }
    return ref;
  };
  const std::string pbr_place = member(place, "pbrMetallicRoughness");
  const tinygltf::TextureInfo& base = mat.pbrMetallicRoughness.baseColorTexture;
  const ImportedMaterial::TextureRef base_ref =
      texture(base.index, base.texCoord, pbr_json ? object(*pbr_json, "baseColorTexture") : nullptr,
              member(pbr_place, "baseColorTexture"));
  out.texture = base_ref.image;
  out.uv_transform = base_ref.uv_transform;
  const tinygltf::TextureInfo& mr = mat.pbrMetallicRoughness.metallicRoughnessTexture;
  pbr.metallic_roughness = texture(mr.index, mr.texCoord, pbr_json ? object(*pbr_json, "metallicRoughnessTexture") : nullptr,
                                   member(pbr_place, "metallicRoughnessTexture"));
  pbr.normal = texture(mat.normalTexture.index, mat.normalTexture.texCoord, object(json, "normalTexture"),
                       member(place, "normalTexture"));
  pbr.normal_scale = static_cast<float>(std::clamp(mat.normalTexture.scale, 0.0, 10.0));
  pbr.occlusion = texture(mat.occlusionTexture.index, mat.occlusionTexture.texCoord, object(json, "occlusionTexture"),
                          member(place, "occlusionTexture"));
  pbr.occlusion_strength = static_cast<float>(std::clamp(mat.occlusionTexture.strength, 0.0, 1.0));
  pbr.emissive = texture(mat.emissiveTexture.index, mat.emissiveTexture.texCoord, object(json, "emissiveTexture"),
                         member(place, "emissiveTexture"));
  if (mat.alphaMode == "MASK") {
    out.alpha_mode = pack::AlphaMode::Mask;
    out.alpha_cutoff = static_cast<float>(std::max(0.0, mat.alphaCutoff));
  } else if (mat.alphaMode == "BLEND") {
    out.alpha_mode = pack::AlphaMode::Blend;
  }
  out.double_sided = mat.doubleSided;
  // KHR_materials_unlit: the base colour as it is, no lights (the unlit model).
  const Json* ext = object(json, "extensions");
  out.unlit = ext != nullptr && ext->is_object() && ext->contains("KHR_materials_unlit");
  if (ext != nullptr && ext->is_object()) {
    for (const auto& [name, value] : ext->items()) {
      if (name == "KHR_materials_unlit") continue;
      material_warning("extension " + name, member(place, "extensions"),
                       "material extension '" + name + "' is ignored; the metallic-roughness values are used");
    }
  }
  out.pbr = pbr;
  const int result = static_cast<int>(out_.materials.size());
  out_.materials.push_back(std::move(out));
  materials_[index] = result;
  return result;
}

glm::mat4 local_transform(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::dmat4 m;
    for (int c = 0; c < 4; ++c) {
      for (int k = 0; k < 4; ++k) m[c][k] = n.matrix[static_cast<std::size_t>(c * 4 + k)];
    }
    return glm::mat4(m);
  }
  glm::dvec3 t(0.0), s(1.0);
  glm::dquat q(1.0, 0.0, 0.0, 0.0);
  if (n.translation.size() == 3) t = {n.translation[0], n.translation[1], n.translation[2]};
  if (n.scale.size() == 3) s = {n.scale[0], n.scale[1], n.scale[2]};
  if (n.rotation.size() == 4) {
    q = glm::normalize(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
  }
  glm::dmat4 m = glm::mat4_cast(q);
  m[0] *= s.x;
  m[1] *= s.y;
  m[2] *= s.z;
  m[3] = glm::dvec4(t, 1.0);
  return glm::mat4(m);
}

bool Extractor::place_node(std::size_t root, const glm::mat4& parent) {
  // Iterative: validation guarantees a forest, but a chain may be long. Children are pushed
  // in reverse, so nodes are visited depth first in file order: a parent before its children,
  // which is the order the kept hierarchy needs.
  struct Visit {
    std::size_t node;
    glm::mat4 above;
    int parent;  // index into out_.nodes
  };
  std::vector<Visit> stack = {{root, parent, -1}};
  while (!stack.empty()) {
    const Visit visit = stack.back();
    stack.pop_back();
    const std::size_t index = visit.node;
    const tinygltf::Node& node = m_.nodes[index];
    const std::string place = item("nodes", index);
    const glm::mat4 world = visit.above * local_transform(node);
    const float* w = glm::value_ptr(world);
    if (!std::all_of(w, w + 16, [](float x) { return std::isfinite(x); })) {
      r_.error(Code::ModelMalformed, place, "its world transform overflows a float");
      return false;
    }
    int kept = -1;
    if (keep_nodes_) {
      if (out_.nodes.size() == kMaxParts) {
        r_.error(Code::FileTooLarge, place,
                 "the scene holds more than " + std::to_string(kMaxParts) + " nodes");
        return false;
      }
      kept = static_cast<int>(out_.nodes.size());
      node_index_[index] = kept;
      out_.nodes.push_back(node_record(index, visit.parent));
    }
    if (node_json(index).contains("camera")) add_camera(index, world);
    const auto skin = as_uint(node_json(index).value("skin", Json()));
    if (node.mesh >= 0 && static_cast<std::size_t>(node.mesh) < m_.meshes.size()) {
      const auto mesh_index = static_cast<std::size_t>(node.mesh);
      const tinygltf::Mesh& mesh = m_.meshes[mesh_index];
      for (std::size_t k = 0; k < mesh.primitives.size(); ++k) {
        const tinygltf::Primitive& p = mesh.primitives[k];
        const std::string prim = item(member(item("meshes", mesh_index), "primitives"), k);
        int uv_set = 0;
        if (p.material >= 0 && static_cast<std::size_t>(p.material) < m_.materials.size()) {
          uv_set = uv_set_of(p.material);
          if (uv_set != 0) {
            material_warning("texcoord", prim,
                             "the base colour texture reads TEXCOORD_" + std::to_string(uv_set) +
                                 "; it becomes the vertices' only uv set");
          }
        }
        int indices = p.indices;
        if (const auto it = v_.viewless_indices.find({mesh_index, k});
            it != v_.viewless_indices.end()) {
          indices = static_cast<int>(it->second);
        }
        const std::size_t errors = r_.errors();
        // A skin is honoured only with the hierarchy that poses it.
        const bool skinned = skin.has_value() && keep_nodes_;
        const auto mesh_data = mesh_for(p, {mesh_index, k, uv_set, skinned}, prim, indices);
        if (r_.errors() != errors) return false;
        if (!mesh_data) continue;
        if (out_.parts.size() == kMaxParts) {
          r_.error(Code::FileTooLarge, place,
                   "the scene places more than " + std::to_string(kMaxParts) + " mesh primitives");
          return false;
        }
        ImportedPart part{*mesh_data, material_for(p.material), keep_nodes_ ? glm::mat4(1.0f) : world};
        part.node = kept;
        if (skinned) {
          skinned_parts_.push_back({out_.parts.size(), static_cast<std::size_t>(*skin), index});
        }
        out_.parts.push_back(part);
      }
    }
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
      if (*it >= 0 && static_cast<std::size_t>(*it) < m_.nodes.size()) {
        stack.push_back({static_cast<std::size_t>(*it), world, kept});
      }
    }
  }
  return true;
}

std::optional<ImportedModel> Extractor::run() {
  std::vector<std::size_t> roots;
  if (!m_.scenes.empty()) {
    const std::size_t scene =
        m_.defaultScene >= 0 && static_cast<std::size_t>(m_.defaultScene) < m_.scenes.size()
            ? static_cast<std::size_t>(m_.defaultScene)
            : 0;
    for (int n : m_.scenes[scene].nodes) {
      if (n >= 0 && static_cast<std::size_t>(n) < m_.nodes.size())
        roots.push_back(static_cast<std::size_t>(n));
    }
  } else if (!m_.nodes.empty()) {
    std::vector<bool> child(m_.nodes.size(), false);
    for (const tinygltf::Node& n : m_.nodes) {
      for (int c : n.children) {
        if (c >= 0 && static_cast<std::size_t>(c) < child.size())
          child[static_cast<std::size_t>(c)] = true;
      }
    }
    for (std::size_t i = 0; i < child.size(); ++i) {
      if (!child[i]) roots.push_back(i);
    }
    r_.warning("scenes", "the file defines no scene; every root node is imported");
  }
  keep_nodes_ = wants_nodes();
  node_index_.assign(m_.nodes.size(), -1);
  for (std::size_t root : roots) {
    if (!place_node(root, glm::mat4(1.0f))) return std::nullopt;
  }
  if (r_.errors() != 0) return std::nullopt;
  if (out_.parts.empty()) {
    r_.error(Code::ModelEmpty, "",
             m_.meshes.empty() ? "has no meshes, so no triangles"
                               : "no node of the default scene places a mesh with triangles");
    return std::nullopt;
  }
  if (keep_nodes_ && (!build_skins() || !build_clips())) return std::nullopt;
  if (r_.errors() != 0) return std::nullopt;
  return std::move(out_);
}

std::optional<ImportedModel> extract_model(const tinygltf::Model& model, const Json& root,
                                           const Validated& v,
                                           const std::vector<std::optional<Image>>& images,
                                           std::uint64_t max_image_pixels, Reporter& r) {
  return Extractor(model, root, v, images, max_image_pixels, r).run();
}

}  // namespace diorama::gltf
