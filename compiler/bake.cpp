// The content half of baking: meshes, textures, materials and models, each distinct piece
// of content stored once, however many models, materials or entities use it.
#include <bit>
#include <cstring>
#include <map>
#include <new>
#include <optional>
#include <span>
#include <tuple>

#include <glm/gtc/type_ptr.hpp>
#include <xxhash.h>

#include "compiler/bake_internal.h"
#include "compiler/compile.h"

namespace diorama {
namespace {

using bake_detail::Bounds;
using bake_detail::ContentStore;

// The vertex, index and texel blobs are copied as host bytes; the pack is little-endian.
static_assert(std::endian::native == std::endian::little, "the pack writer assumes a little-endian host");

std::array<float, 3> arr(const glm::vec3& v) { return {v.x, v.y, v.z}; }

void align_blob(std::vector<std::uint8_t>& blob) {
  blob.resize((blob.size() + pack::kSectionAlignment - 1) / pack::kSectionAlignment * pack::kSectionAlignment, 0);
}

std::optional<Image> load_image(const PathPolicy& policy, const std::string& file, const SourceLoc& at,
                                const std::string& what, const ImageLimits& limits, Diagnostics& diags) {
  const auto resolved = resolve_file(policy, policy.root, file, at, what, diags);
  if (!resolved) return std::nullopt;
  const auto bytes = read_resolved(policy, *resolved, at, diags);
  if (!bytes) return std::nullopt;
  return decode_image(*bytes, limits, at, what + " (" + file + ")", diags);
}

// The sky's environment as one cube texture, from six faces or one panorama.
std::optional<std::uint32_t> bake_environment(const SkyDesc& sky, const PathPolicy& policy, const ImageLimits& limits,
                                              ContentStore& store, Diagnostics& diags) {
  std::array<Image, 6> faces;
  if (sky.kind == SkyDesc::Kind::CubeFaces) {
    static constexpr const char* kFaceNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    bool ok = true;
    for (int i = 0; i < 6; ++i) {
      auto img = load_image(policy, sky.faces[i], sky.face_locs[i], std::string("sky face ") + kFaceNames[i], limits,
                            diags);
      if (!img) {
        ok = false;
        continue;
      }
      faces[i] = std::move(*img);
    }
    if (!ok) return std::nullopt;
    for (int i = 0; i < 6; ++i) {
      if (faces[i].width != faces[i].height || faces[i].width != faces[0].width) {
        diags.error(Code::CubeMapShape, sky.face_locs[i],
                    std::string("sky face ") + kFaceNames[i] + " is " + std::to_string(faces[i].width) + "x" +
                        std::to_string(faces[i].height) + "; every face must be square and the size of face px (" +
                        std::to_string(faces[0].width) + "x" + std::to_string(faces[0].height) + ")");
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
  } else {
    auto pano = load_image(policy, sky.equirect, sky.equirect_loc, "sky panorama", limits, diags);
    if (!pano) return std::nullopt;
    // A face a quarter of the panorama's width keeps about the panorama's angular resolution.
    const std::uint32_t face = std::max<std::uint32_t>(1, std::bit_floor(std::max<std::uint32_t>(1, pano->width / 4)));
    faces = equirect_to_cube(*pano, face, true);
  }
  std::vector<std::vector<Image>> chains;
  for (const Image& f : faces) chains.push_back(build_mip_chain(f, true));
  return store.add_texture("sky", pack::TextureKind::Cube, chains, pack::ColorSpace::Srgb, pack::Wrap::ClampToEdge,
                           pack::Wrap::ClampToEdge, pack::Filter::Linear, pack::Filter::Linear);
}

pack::MaterialRecord material_record(const MaterialDesc& m, std::uint32_t texture, pack::StringTable& strings) {
  pack::MaterialRecord r{};
  r.name = strings.add(m.name);
  r.shading = static_cast<std::uint32_t>(m.shading);
  r.diffuse_texture = texture;
  r.diffuse = arr(m.diffuse);
  r.specular = arr(m.specular);
  r.shininess = m.shininess;
  r.reflectivity = m.reflectivity;
  r.emissive = arr(m.emissive);
  r.uv_transform = m.uv_transform;
  return r;
}

// A texture on a mesh without texture coordinates shows one texel (every uv is (0, 0)), which
// is never what was meant: until the compiler can generate coordinates, it is refused.
void check_uvs(const SceneDesc& scene, const std::vector<ImportedModel>& models, Diagnostics& diags) {
  std::map<std::string, std::size_t> model_index;
  for (std::size_t i = 0; i < scene.models.size(); ++i) model_index.emplace(scene.models[i].name, i);
  std::map<std::string, const MaterialDesc*> materials;
  for (const MaterialDesc& m : scene.materials) materials.emplace(m.name, &m);
  auto without_uvs = [](const ImportedModel& model, auto&& counts) -> std::optional<std::size_t> {
    for (const ImportedPart& part : model.parts)
      if (counts(part) && part.mesh < model.meshes.size() && !model.meshes[part.mesh].has_uvs) return part.mesh;
    return std::nullopt;
  };
  std::vector<bool> own_drawn(scene.models.size(), false);
  for (const EntityDesc& e : scene.entities) {
    if (e.model.empty()) continue;
    const std::size_t mi = model_index.at(e.model);
    if (e.material.empty()) {
      own_drawn[mi] = true;
      continue;
    }
    const MaterialDesc& m = *materials.at(e.material);
    if (m.diffuse_texture.empty()) continue;
    if (const auto mesh = without_uvs(models[mi], [](const ImportedPart&) { return true; })) {
      diags.error(Code::MissingUvs, e.material_loc,
                  "entity '" + e.name + "': material '" + m.name + "' has diffuse_texture '" + m.diffuse_texture +
                      "', but model '" + e.model + "' has no texture coordinates (mesh " + std::to_string(*mesh) +
                      "), so the texture cannot be laid on it; use a material without a texture, or give the model "
                      "texture coordinates (glTF TEXCOORD_0, OBJ vt)");
    }
  }
  for (std::size_t mi = 0; mi < scene.models.size(); ++mi) {
    if (!own_drawn[mi]) continue;
    const ImportedModel& model = models[mi];
    int textured = -1;
    const auto mesh = without_uvs(model, [&](const ImportedPart& part) {
      const bool t = part.material >= 0 && static_cast<std::size_t>(part.material) < model.materials.size() &&
                     model.materials[static_cast<std::size_t>(part.material)].texture >= 0;
      if (t) textured = part.material;
      return t;
    });
    if (!mesh) continue;
    const ModelDesc& desc = scene.models[mi];
    diags.error(Code::MissingUvs, desc.file_loc,
                "model '" + desc.name + "': its material '" +
                    model.materials[static_cast<std::size_t>(textured)].name + "' has a texture, but mesh " +
                    std::to_string(*mesh) + " that uses it has no texture coordinates; give the file texture "
                    "coordinates, or override the material on every entity that uses the model");
  }
}

}  // namespace

namespace bake_detail {

Hash128 xxh3_128(std::span<const std::span<const std::uint8_t>> parts) {
  XXH3_state_t* state = XXH3_createState();
  if (state == nullptr) throw std::bad_alloc();
  XXH3_128bits_reset(state);
  for (const auto part : parts) XXH3_128bits_update(state, part.data(), part.size());
  const XXH128_hash_t h = XXH3_128bits_digest(state);
  XXH3_freeState(state);
  return {h.high64, h.low64};
}

namespace {

template <class T>
std::span<const std::uint8_t> bytes_of(const std::vector<T>& v) {
  return {reinterpret_cast<const std::uint8_t*>(v.data()), v.size() * sizeof(T)};
}

// memcmp of two byte runs of the same length; empty runs are equal (memcmp must not see a null
// pointer, which an empty vector may hand out).
bool same_bytes(const std::uint8_t* a, std::span<const std::uint8_t> b) {
  return b.empty() || std::memcmp(a, b.data(), b.size()) == 0;
}

}  // namespace

std::uint32_t ContentStore::add_mesh(const MeshData& mesh) {
  const auto vbytes = bytes_of(mesh.vertices);
  const auto ibytes = bytes_of(mesh.indices);
  const std::span<const std::uint8_t> parts[] = {vbytes, ibytes};
  const Hash128 key = hash_(std::span(parts));
  // The hash only narrows the search: a candidate is reused when its bytes are the same.
  for (auto [it, end] = meshes_.equal_range(key); it != end; ++it) {
    const pack::MeshRecord& r = out_.meshes[it->second];
    if (r.vertex_count == mesh.vertices.size() && r.index_count == mesh.indices.size() &&
        same_bytes(out_.vertex_data.data() + r.vertex_offset, vbytes) &&
        same_bytes(out_.index_data.data() + r.index_offset, ibytes)) {
      return it->second;
    }
  }
  pack::MeshRecord r{};
  align_blob(out_.vertex_data);
  align_blob(out_.index_data);
  r.vertex_offset = out_.vertex_data.size();
  r.index_offset = out_.index_data.size();
  r.vertex_count = static_cast<std::uint32_t>(mesh.vertices.size());
  r.index_count = static_cast<std::uint32_t>(mesh.indices.size());
  out_.vertex_data.insert(out_.vertex_data.end(), vbytes.begin(), vbytes.end());
  out_.index_data.insert(out_.index_data.end(), ibytes.begin(), ibytes.end());
  glm::vec3 lo, hi;
  mesh_bounds(mesh, lo, hi);
  r.bounds_min = arr(lo);
  r.bounds_max = arr(hi);
  const auto index = static_cast<std::uint32_t>(out_.meshes.size());
  out_.meshes.push_back(r);
  meshes_.emplace(key, index);
  return index;
}

std::uint32_t ContentStore::add_texture(std::string_view name, pack::TextureKind kind,
                                        const std::vector<std::vector<Image>>& faces, pack::ColorSpace space,
                                        pack::Wrap wrap_s, pack::Wrap wrap_t, pack::Filter min_filter,
                                        pack::Filter mag_filter) {
  std::vector<std::uint8_t> texels;
  for (const auto& chain : faces)
    for (const Image& level : chain) texels.insert(texels.end(), level.rgba.begin(), level.rgba.end());
  const std::span<const std::uint8_t> parts[] = {texels};
  const Hash128 h = hash_(std::span(parts));
  pack::TextureRecord r{};
  r.kind = static_cast<std::uint32_t>(kind);
  r.width = faces[0][0].width;
  r.height = faces[0][0].height;
  r.faces = static_cast<std::uint32_t>(faces.size());
  r.mip_count = static_cast<std::uint32_t>(faces[0].size());
  r.color_space = static_cast<std::uint32_t>(space);
  r.wrap_s = static_cast<std::uint32_t>(wrap_s);
  r.wrap_t = static_cast<std::uint32_t>(wrap_t);
  r.min_filter = static_cast<std::uint32_t>(min_filter);
  r.mag_filter = static_cast<std::uint32_t>(mag_filter);
  r.data_size = texels.size();
  const auto key = std::make_tuple(h, r.kind, r.width, r.height, r.faces, r.mip_count, r.color_space, r.wrap_s,
                                   r.wrap_t, r.min_filter, r.mag_filter);
  for (auto [it, end] = textures_.equal_range(key); it != end; ++it) {
    const pack::TextureRecord& old = out_.textures[it->second];
    if (old.data_size == texels.size() && same_bytes(out_.texel_data.data() + old.data_offset, texels)) {
      return it->second;
    }
  }
  align_blob(out_.texel_data);
  r.data_offset = out_.texel_data.size();
  out_.texel_data.insert(out_.texel_data.end(), texels.begin(), texels.end());
  r.name = strings_.add(name);
  const auto index = static_cast<std::uint32_t>(out_.textures.size());
  out_.textures.push_back(r);
  textures_.emplace(key, index);
  return index;
}

}  // namespace bake_detail

std::optional<pack::PackContents> bake(const SceneDesc& scene, const std::vector<ImportedModel>& models,
                                       const PathPolicy& policy, const ImageLimits& limits, Diagnostics& diags) {
  try {
    pack::PackContents out;
    ContentStore store(out);
    const std::size_t errors_before = diags.error_count();
    check_uvs(scene, models, diags);
    if (diags.error_count() != errors_before) return std::nullopt;

    // Scene textures, in file order.
    std::map<std::string, std::uint32_t> texture_index;
    for (const TextureDesc& t : scene.textures) {
      auto img = load_image(policy, t.file, t.file_loc, "texture '" + t.name + "'", limits, diags);
      if (!img) continue;
      const bool srgb = t.color_space == pack::ColorSpace::Srgb;
      texture_index[t.name] = store.add_texture(t.name, pack::TextureKind::Texture2D, {build_mip_chain(*img, srgb)},
                                                t.color_space, t.wrap_s, t.wrap_t, t.min_filter, t.mag_filter);
    }

    out.scene.environment = pack::kNone;
    if (scene.sky.kind == SkyDesc::Kind::CubeFaces || scene.sky.kind == SkyDesc::Kind::Equirect) {
      if (auto env = bake_environment(scene.sky, policy, limits, store, diags)) out.scene.environment = *env;
    }
    if (diags.error_count() != errors_before) return std::nullopt;

    std::map<std::string, std::uint32_t> material_index;
    for (const MaterialDesc& m : scene.materials) {
      const auto tex = m.diffuse_texture.empty() ? pack::kNone : texture_index.at(m.diffuse_texture);
      material_index[m.name] = static_cast<std::uint32_t>(out.materials.size());
      out.materials.push_back(material_record(m, tex, store.strings()));
    }

    // Models: their meshes, their own materials and images, and the parts tying them together.
    std::vector<Bounds> bounds(scene.models.size());
    for (std::size_t mi = 0; mi < scene.models.size(); ++mi) {
      const ModelDesc& desc = scene.models[mi];
      const ImportedModel& model = models[mi];
      std::vector<std::uint32_t> image_index;
      for (const ImportedImage& img : model.images) {
        image_index.push_back(store.add_texture(desc.name + "/" + img.name, pack::TextureKind::Texture2D,
                                                {build_mip_chain(img.image, true)}, pack::ColorSpace::Srgb,
                                                img.wrap_s, img.wrap_t, img.min_filter, img.mag_filter));
      }
      // A model's own materials keep the look the file gives them under the seed shading
      // models: textured ones take the textured Phong model, the rest plain Phong, without a
      // highlight where the format has no Phong specular to map (glTF's metallic-roughness),
      // with the file's where it has one (OBJ's Ks and Ns); a constant colour is unlit.
      std::vector<std::uint32_t> own_material;
      for (const ImportedMaterial& m : model.materials) {
        MaterialDesc d;
        d.name = desc.name + "/" + m.name;
        d.diffuse = m.base_color;
        d.specular = m.specular.value_or(glm::vec3(0.0f));
        d.shininess = m.specular ? m.shininess : d.shininess;
        d.emissive = m.emissive;
        d.uv_transform = m.uv_transform;
        d.shading = m.unlit            ? pack::Shading::Unlit
                    : m.texture >= 0   ? pack::Shading::PhongHemisphereTexture
                                       : pack::Shading::Phong;
        const std::uint32_t tex = m.texture >= 0 ? image_index.at(static_cast<std::size_t>(m.texture)) : pack::kNone;
        own_material.push_back(static_cast<std::uint32_t>(out.materials.size()));
        out.materials.push_back(material_record(d, tex, store.strings()));
      }
      std::vector<std::uint32_t> mesh_index;
      for (const MeshData& mesh : model.meshes) mesh_index.push_back(store.add_mesh(mesh));

      pack::ModelRecord mr{};
      mr.name = store.strings().add(desc.name);
      mr.first_part = static_cast<std::uint32_t>(out.parts.size());
      mr.part_count = static_cast<std::uint32_t>(model.parts.size());
      Bounds& b = bounds[mi];
      for (const ImportedPart& part : model.parts) {
        pack::PartRecord pr{};
        pr.mesh = mesh_index.at(part.mesh);
        pr.material = part.material >= 0 ? own_material.at(static_cast<std::size_t>(part.material)) : pack::kNone;
        std::memcpy(pr.transform.data(), glm::value_ptr(part.transform), sizeof pr.transform);
        out.parts.push_back(pr);
        const pack::MeshRecord& mesh = out.meshes[pr.mesh];
        b.add_transformed(part.transform, glm::vec3(mesh.bounds_min[0], mesh.bounds_min[1], mesh.bounds_min[2]),
                          glm::vec3(mesh.bounds_max[0], mesh.bounds_max[1], mesh.bounds_max[2]));
      }
      mr.bounds_min = arr(b.min);
      mr.bounds_max = arr(b.max);
      out.models.push_back(mr);
    }

    bake_detail::bake_scene_records(scene, material_index, bounds, out, store.strings(), diags);
    if (diags.error_count() != errors_before) return std::nullopt;
    return out;
  } catch (const std::bad_alloc&) {
    diags.error(Code::Internal, {scene.file.string(), 0, 0}, "out of memory while baking the pack");
  } catch (const std::out_of_range& e) {
    // Validation guarantees every name resolves; reaching this is a compiler bug.
    diags.error(Code::Internal, {scene.file.string(), 0, 0}, std::string("unresolved reference while baking: ") + e.what());
  }
  return std::nullopt;
}

}  // namespace diorama
