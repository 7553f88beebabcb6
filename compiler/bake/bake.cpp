// The content half of baking: meshes, textures, materials and models, each distinct piece
// of content stored once, however many models, materials or entities use it.
#include <bit>
#include <cstring>
#include <map>
#include <new>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>

#include <glm/gtc/type_ptr.hpp>
#include <xxhash.h>

#include "compiler/bake/bake_internal.h"
#include "compiler/bake/bake.h"
#include "compiler/cache/cache.h"
#include "compiler/glsl/custom_shader.h"
#include "compiler/image/ibl.h"
#include "pack/pack_streams.h"

namespace diorama {
namespace {

using bake_detail::Bounds;
using bake_detail::ContentStore;

// The vertex stream, index and texel blobs are copied as host bytes; the pack is little-endian.
static_assert(std::endian::native == std::endian::little, "the pack writer assumes a little-endian host");

std::array<float, 3> arr(const glm::vec3& v) { return {v.x, v.y, v.z}; }

void align_blob(std::vector<std::uint8_t>& blob) {
  blob.resize((blob.size() + pack::kSectionAlignment - 1) / pack::kSectionAlignment * pack::kSectionAlignment, 0);
}

// Whether any material may read the prefiltered specular cube (environment_filtered() in
// shading/glsl/surface.glsl): pbr does, and a custom shader may. Without one, the cube is not
// computed (most of a sky's bake time) nor stored, and the player falls back to the sky.
bool reads_prefiltered_environment(const SceneDesc& scene, const std::vector<ImportedModel>& models) {
  for (const MaterialDesc& m : scene.materials)
    if (m.shading == pack::Shading::Pbr || m.shading == pack::Shading::Custom) return true;
  for (const ImportedModel& model : models)
    for (const ImportedMaterial& m : model.materials)
      if (m.pbr && !m.unlit) return true;
  return false;
}

// The sky's environment as one cube texture, from six faces or one panorama.
// Its image-based lighting (compiler/image/ibl.h) goes into `scene`: the prefiltered cube as a second
// Cube texture (only with `prefilter_specular`) and the irradiance coefficients.
std::optional<std::uint32_t> bake_environment(const SkyDesc& sky, const PathPolicy& policy, const ImageLimits& limits,
                                              ContentStore& store, pack::SceneRecord& scene, Diagnostics& diags,
                                              ImportCache* cache, bool prefilter_specular) {
  // Each face's mip chain (or the panorama's six) comes through the import cache when there is one.
  std::vector<std::vector<Image>> chains(6);
  if (sky.kind == SkyDesc::Kind::CubeFaces) {
    static constexpr const char* kFaceNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    bool ok = true;
    for (int i = 0; i < 6; ++i) {
      auto chain = load_image_chains(cache, policy, sky.faces[i], sky.face_locs[i],
                                     std::string("sky face ") + kFaceNames[i], limits, "mip srgb", 1,
                                     [](const Image& img) { return cache::ImageChains{build_mip_chain(img, true)}; },
                                     diags);
      if (!chain) {
        ok = false;
        continue;
      }
      chains[i] = std::move(chain->front());
    }
    if (!ok) return std::nullopt;
    for (int i = 0; i < 6; ++i) {
      const Image& f = chains[i].front();
      const Image& f0 = chains[0].front();
      if (f.width != f.height || f.width != f0.width) {
        diags.error(Code::CubeMapShape, sky.face_locs[i],
                    std::string("sky face ") + kFaceNames[i] + " is " + std::to_string(f.width) + "x" +
                        std::to_string(f.height) + "; every face must be square and the size of face px (" +
                        std::to_string(f0.width) + "x" + std::to_string(f0.height) + ")");
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
  } else {
    auto six = load_image_chains(cache, policy, sky.equirect, sky.equirect_loc, "sky panorama", limits,
                                 "equirect cube faces, mip srgb", 6, [](const Image& pano) {
                                   // A face a quarter of the panorama's width keeps about the
                                   // panorama's angular resolution.
                                   const std::uint32_t face = std::max<std::uint32_t>(
                                       1, std::bit_floor(std::max<std::uint32_t>(1, pano.width / 4)));
                                   cache::ImageChains out;
                                   for (const Image& f : equirect_to_cube(pano, face, true))
                                     out.push_back(build_mip_chain(f, true));
                                   return out;
                                 }, diags);
    if (!six) return std::nullopt;
    chains = std::move(*six);
  }
  auto ibl = compute_ibl(chains, prefilter_specular);
  if (!ibl) {
    // The chains are well formed by construction, so only memory can fail here.
    const SourceLoc& at = sky.kind == SkyDesc::Kind::CubeFaces ? sky.face_locs[0] : sky.equirect_loc;
    diags.error(Code::ImageLimit, at, "the sky's image-based lighting needs more memory than is available");
    return std::nullopt;
  }
  const std::uint32_t env = store.add_texture("sky", pack::TextureKind::Cube, chains, pack::ColorSpace::Srgb,
                                              pack::Wrap::ClampToEdge, pack::Wrap::ClampToEdge, pack::Filter::Linear,
                                              pack::Filter::Linear);
  if (prefilter_specular) {
    scene.ibl_specular = store.add_texture("sky/ibl", pack::TextureKind::Cube, ibl->specular, pack::ColorSpace::Srgb,
                                           pack::Wrap::ClampToEdge, pack::Wrap::ClampToEdge, pack::Filter::Linear,
                                           pack::Filter::Linear);
  }
  scene.irradiance_sh = ibl->irradiance_sh;
  return env;
}

// The material's record, its parameter block appended to out.params. `texture` is the
// diffuse texture's index (or none); `textures` maps the names the parameters use to indices.
pack::MaterialRecord material_record(const MaterialDesc& m, std::uint32_t texture,
                                     const std::map<std::string, std::uint32_t>& textures, pack::PackContents& out,
                                     pack::StringTable& strings) {
  pack::MaterialRecord r = pack::default_material();
  r.name = strings.add(m.name);
  r.shading = static_cast<std::uint32_t>(m.shading);
  r.diffuse_texture = texture;
  r.diffuse = arr(m.diffuse);
  r.specular = arr(m.specular);
  r.shininess = m.shininess;
  r.reflectivity = m.reflectivity;
  r.emissive = arr(m.emissive);
  r.uv_transform = m.uv_transform;
  r.alpha_mode = static_cast<std::uint32_t>(m.alpha_mode);
  r.alpha_cutoff = m.alpha_cutoff;
  r.flags = (m.double_sided ? pack::kMaterialDoubleSided : 0u) | (m.cast_shadows ? pack::kMaterialCastShadows : 0u) |
            (m.receive_shadows ? pack::kMaterialReceiveShadows : 0u);
  r.texgen = static_cast<std::uint32_t>(m.texgen);
  r.texgen_space = static_cast<std::uint32_t>(m.texgen_space);
  r.texgen_matrix = m.texgen_matrix;
  r.outline_mode = static_cast<std::uint32_t>(m.outline.mode);
  r.outline_width = m.outline.mode == pack::OutlineMode::None ? 0.0f : m.outline.width;
  r.outline_color = arr(m.outline.color);
  r.first_param = static_cast<std::uint32_t>(out.params.size());
  // A custom shader's uniforms follow the catalogue's parameters in the block.
  std::vector<ParamDesc> block = m.params;
  if (m.shader) block.insert(block.end(), m.shader->uniforms.begin(), m.shader->uniforms.end());
  for (const ParamDesc& p : block) {
    pack::ParamRecord q{};
    q.name = strings.add(p.name);
    q.type = static_cast<std::uint32_t>(p.type);
    q.texture = pack::kNone;
    if (p.type == pack::ParamType::Texture) {
      const auto it = textures.find(p.texture);
      if (it == textures.end()) continue;  // a texture that failed to load, already reported
      q.texture = it->second;
      q.texcoord_set = p.texcoord_set;
      q.uv_transform = p.uv_transform;
    } else {
      q.value = p.value;
      q.uv_transform = pack::kIdentityUvTransform;
    }
    out.params.push_back(q);
  }
  r.param_count = static_cast<std::uint32_t>(out.params.size()) - r.first_param;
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
    // texgen makes the coordinates the texture is read with.
    if (m.diffuse_texture.empty() || m.texgen != pack::TexGen::None) continue;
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

// A mesh as the streams it is stored as: what add_mesh() hashes, compares and appends.
struct StreamData {
  pack::StreamSemantic semantic;
  std::uint32_t set;
  pack::ComponentType format;
  std::uint32_t components;
  std::vector<std::uint8_t> bytes;
};
struct MorphData {
  std::string name;
  float default_weight;
  std::vector<StreamData> streams;
};
struct FrameData {
  std::string name;
  std::vector<StreamData> streams;  // Position, Normal
  glm::vec3 lo{0.0f}, hi{0.0f};
};
struct EncodedMesh {
  std::vector<StreamData> streams;
  std::vector<MorphData> morphs;
  std::vector<FrameData> frames;
};

// A stream of `components` values per vertex, taken from `values` (one T per vertex) as raw
// little-endian bytes of their component type.
template <class T>
StreamData stream_of(pack::StreamSemantic semantic, std::uint32_t set, pack::ComponentType format,
                     std::uint32_t components, const std::vector<T>& values) {
  StreamData s{semantic, set, format, components, {}};
  s.bytes.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(s.bytes.data(), values.data(), s.bytes.size());
  return s;
}

template <class T> void check_count(const std::vector<T>& v, std::size_t n, const char* what) {
  if (!v.empty() && v.size() != n) {
    throw std::invalid_argument(std::string("an importer gave a mesh ") + std::to_string(v.size()) + " " + what +
                                " for " + std::to_string(n) + " vertices");
  }
}

std::vector<glm::vec4> with_w(const std::vector<glm::vec3>& v, float w) {
  std::vector<glm::vec4> out;
  out.reserve(v.size());
  for (const glm::vec3& x : v) out.emplace_back(x, w);
  return out;
}

// The mesh's streams. The base ones: Position and Normal always; TexCoord set 0 only when the
// mesh has coordinates (has_uvs, or any non-zero uv), since the player binds (0, 0) for a mesh
// without one, which is exactly what the interleaved form held; then only the optional
// streams the mesh has. Joint indices are stored as Uint8 when every one fits, else Uint16.
EncodedMesh encode(const MeshData& mesh) {
  using pack::ComponentType;
  using pack::StreamSemantic;
  const std::size_t n = mesh.vertices.size();
  check_count(mesh.colors, n, "colours");
  check_count(mesh.tangents, n, "tangents");
  check_count(mesh.uv1, n, "second texture coordinates");
  check_count(mesh.joints, n, "joint sets");
  check_count(mesh.weights, n, "weight sets");
  if (mesh.joints.empty() != mesh.weights.empty()) {
    throw std::invalid_argument("an importer gave a mesh joints without weights or weights without joints");
  }
  EncodedMesh e;
  std::vector<std::array<float, 3>> positions(n), normals(n);
  std::vector<std::array<float, 2>> uvs(n);
  bool any_uv = mesh.has_uvs;
  for (std::size_t i = 0; i < n; ++i) {
    positions[i] = mesh.vertices[i].position;
    normals[i] = mesh.vertices[i].normal;
    uvs[i] = mesh.vertices[i].uv;
    any_uv = any_uv || uvs[i][0] != 0.0f || uvs[i][1] != 0.0f;
  }
  e.streams.push_back(stream_of(StreamSemantic::Position, 0, ComponentType::Float32, 3, positions));
  e.streams.push_back(stream_of(StreamSemantic::Normal, 0, ComponentType::Float32, 3, normals));
  if (!mesh.tangents.empty()) {
    e.streams.push_back(stream_of(StreamSemantic::Tangent, 0, ComponentType::Float32, 4, mesh.tangents));
  }
  if (any_uv) e.streams.push_back(stream_of(StreamSemantic::TexCoord, 0, ComponentType::Float32, 2, uvs));
  if (!mesh.uv1.empty()) e.streams.push_back(stream_of(StreamSemantic::TexCoord, 1, ComponentType::Float32, 2, mesh.uv1));
  if (!mesh.colors.empty()) {
    e.streams.push_back(stream_of(StreamSemantic::Color, 0, ComponentType::Float32, 4, mesh.colors));
  }
  if (!mesh.joints.empty()) {
    bool small = true;
    for (const auto& j : mesh.joints)
      for (std::uint16_t k : j) small = small && k < 256;
    if (small) {
      std::vector<std::array<std::uint8_t, 4>> j8;
      j8.reserve(n);
      for (const auto& j : mesh.joints) {
        j8.push_back({std::uint8_t(j[0]), std::uint8_t(j[1]), std::uint8_t(j[2]), std::uint8_t(j[3])});
      }
      e.streams.push_back(stream_of(StreamSemantic::Joints, 0, ComponentType::Uint8, 4, j8));
    } else {
      e.streams.push_back(stream_of(StreamSemantic::Joints, 0, ComponentType::Uint16, 4, mesh.joints));
    }
    e.streams.push_back(stream_of(StreamSemantic::Weights, 0, ComponentType::Float32, 4, mesh.weights));
  }
  for (const MeshData::MorphTarget& t : mesh.morphs) {
    check_count(t.positions, n, "morph position deltas");
    check_count(t.normals, n, "morph normal deltas");
    check_count(t.tangents, n, "morph tangent deltas");
    MorphData m{t.name, t.default_weight, {}};
    if (!t.positions.empty()) m.streams.push_back(stream_of(StreamSemantic::Position, 0, ComponentType::Float32, 3, t.positions));
    if (!t.normals.empty()) m.streams.push_back(stream_of(StreamSemantic::Normal, 0, ComponentType::Float32, 3, t.normals));
    // A tangent delta moves xyz only; the handedness w never changes, so its delta is 0.
    if (!t.tangents.empty()) {
      m.streams.push_back(stream_of(StreamSemantic::Tangent, 0, ComponentType::Float32, 4, with_w(t.tangents, 0.0f)));
    }
    if (m.streams.empty()) throw std::invalid_argument("an importer gave a morph target without deltas");
    e.morphs.push_back(std::move(m));
  }
  for (const MeshData::Frame& f : mesh.frames) {
    if (f.positions.size() != n || f.normals.size() != n) {
      throw std::invalid_argument("an importer gave a vertex frame of " + std::to_string(f.positions.size()) +
                                  " positions and " + std::to_string(f.normals.size()) + " normals for " +
                                  std::to_string(n) + " vertices");
    }
    FrameData d{f.name, {}, {}, {}};
    d.streams.push_back(stream_of(StreamSemantic::Position, 0, ComponentType::Float32, 3, f.positions));
    d.streams.push_back(stream_of(StreamSemantic::Normal, 0, ComponentType::Float32, 3, f.normals));
    for (std::size_t i = 0; i < n; ++i) {
      d.lo = i == 0 ? f.positions[i] : glm::min(d.lo, f.positions[i]);
      d.hi = i == 0 ? f.positions[i] : glm::max(d.hi, f.positions[i]);
    }
    e.frames.push_back(std::move(d));
  }
  return e;
}

// What identifies the mesh besides the stream bytes: every stream's description, the morph
// targets' names and weights and the frames' names, so that the hash covers everything the
// comparison in add_mesh() compares.
std::vector<std::uint8_t> signature(const MeshData& mesh, const EncodedMesh& e) {
  std::vector<std::uint8_t> sig;
  const auto put = [&sig](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) sig.push_back(std::uint8_t(v >> (8 * i)));
  };
  const auto put_streams = [&](const std::vector<StreamData>& streams) {
    put(streams.size());
    for (const StreamData& s : streams) {
      put(static_cast<std::uint32_t>(s.semantic) | std::uint64_t(s.set) << 32);
      put(static_cast<std::uint32_t>(s.format) | std::uint64_t(s.components) << 32);
      put(s.bytes.size());
    }
  };
  const auto put_name = [&](const std::string& name) {
    put(name.size());
    sig.insert(sig.end(), name.begin(), name.end());
  };
  put(mesh.vertices.size());
  put(mesh.indices.size());
  put_streams(e.streams);
  put(e.morphs.size());
  for (const MorphData& m : e.morphs) {
    put_name(m.name);
    put(std::bit_cast<std::uint32_t>(m.default_weight));
    put_streams(m.streams);
  }
  put(e.frames.size());
  for (const FrameData& f : e.frames) {
    put_name(f.name);
    put_streams(f.streams);
  }
  return sig;
}

bool same_streams(const pack::PackContents& out, std::uint32_t first, std::uint32_t count,
                  const std::vector<StreamData>& want) {
  if (count != want.size()) return false;
  for (std::size_t k = 0; k < want.size(); ++k) {
    const pack::StreamRecord& r = out.streams[first + k];
    const StreamData& w = want[k];
    if (r.semantic != static_cast<std::uint32_t>(w.semantic) || r.set != w.set ||
        r.format != static_cast<std::uint32_t>(w.format) || r.components != w.components ||
        r.size != w.bytes.size() || !same_bytes(out.vertex_data.data() + r.offset, w.bytes)) {
      return false;
    }
  }
  return true;
}

std::string_view stored_name(const pack::PackContents& out, pack::StringRef r) {
  return std::string_view(out.strings).substr(r.offset, r.length);
}

// Whether mesh record `r` holds exactly `e` and `indices`: bytes compared, never the hash.
bool same_mesh(const pack::PackContents& out, const pack::MeshRecord& r, std::size_t vertex_count,
               std::span<const std::uint8_t> indices, const EncodedMesh& e) {
  if (r.vertex_count != vertex_count || std::uint64_t(r.index_count) * 4 != indices.size() ||
      r.morph_count != e.morphs.size() || r.frame_count != e.frames.size() ||
      !same_bytes(out.index_data.data() + r.index_offset, indices) ||
      !same_streams(out, r.first_stream, r.stream_count, e.streams)) {
    return false;
  }
  for (std::size_t k = 0; k < e.morphs.size(); ++k) {
    const pack::MorphTargetRecord& m = out.morphs[r.first_morph + k];
    if (stored_name(out, m.name) != e.morphs[k].name ||
        std::bit_cast<std::uint32_t>(m.default_weight) != std::bit_cast<std::uint32_t>(e.morphs[k].default_weight) ||
        !same_streams(out, m.first_stream, m.stream_count, e.morphs[k].streams)) {
      return false;
    }
  }
  for (std::size_t k = 0; k < e.frames.size(); ++k) {
    const pack::VertexFrameRecord& f = out.frames[r.first_frame + k];
    if (stored_name(out, f.name) != e.frames[k].name ||
        !same_streams(out, f.first_stream, f.stream_count, e.frames[k].streams)) {
      return false;
    }
  }
  return true;
}

// Appends `streams` (each 16-byte aligned) and returns the index of the first record.
std::uint32_t append_streams(pack::PackContents& out, const std::vector<StreamData>& streams) {
  const auto first = static_cast<std::uint32_t>(out.streams.size());
  for (const StreamData& s : streams) pack::append_stream(out, s.semantic, s.set, s.format, s.components, s.bytes);
  return first;
}

}  // namespace

std::uint32_t ContentStore::add_mesh(const MeshData& mesh) {
  ++meshes_added_;
  const EncodedMesh e = encode(mesh);
  const std::vector<std::uint8_t> sig = signature(mesh, e);
  const auto ibytes = bytes_of(mesh.indices);
  std::vector<std::span<const std::uint8_t>> parts = {sig};
  for (const StreamData& s : e.streams) parts.push_back(s.bytes);
  for (const MorphData& m : e.morphs)
    for (const StreamData& s : m.streams) parts.push_back(s.bytes);
  for (const FrameData& f : e.frames)
    for (const StreamData& s : f.streams) parts.push_back(s.bytes);
  parts.push_back(ibytes);
  const Hash128 key = hash_(std::span<const std::span<const std::uint8_t>>(parts));
  // The hash only narrows the search: a candidate is reused when its bytes are the same.
  for (auto [it, end] = meshes_.equal_range(key); it != end; ++it) {
    if (same_mesh(out_, out_.meshes[it->second], mesh.vertices.size(), ibytes, e)) return it->second;
  }
  pack::MeshRecord r{};
  r.vertex_count = static_cast<std::uint32_t>(mesh.vertices.size());
  r.index_count = static_cast<std::uint32_t>(mesh.indices.size());
  r.first_stream = append_streams(out_, e.streams);
  r.stream_count = static_cast<std::uint32_t>(e.streams.size());
  r.first_morph = static_cast<std::uint32_t>(out_.morphs.size());
  r.morph_count = static_cast<std::uint32_t>(e.morphs.size());
  for (const MorphData& m : e.morphs) {
    pack::MorphTargetRecord t{};
    t.name = strings_.add(m.name);
    t.default_weight = m.default_weight;
    t.first_stream = append_streams(out_, m.streams);
    t.stream_count = static_cast<std::uint32_t>(m.streams.size());
    out_.morphs.push_back(t);
  }
  glm::vec3 lo, hi;
  mesh_bounds(mesh, lo, hi);
  r.first_frame = static_cast<std::uint32_t>(out_.frames.size());
  r.frame_count = static_cast<std::uint32_t>(e.frames.size());
  for (const FrameData& f : e.frames) {
    pack::VertexFrameRecord v{};
    v.name = strings_.add(f.name);
    v.first_stream = append_streams(out_, f.streams);
    v.stream_count = static_cast<std::uint32_t>(f.streams.size());
    v.bounds_min = arr(f.lo);
    v.bounds_max = arr(f.hi);
    out_.frames.push_back(v);
    if (!mesh.vertices.empty()) {
      lo = glm::min(lo, f.lo);
      hi = glm::max(hi, f.hi);
    }
  }
  align_blob(out_.index_data);
  r.index_offset = out_.index_data.size();
  out_.index_data.insert(out_.index_data.end(), ibytes.begin(), ibytes.end());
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
  ++textures_added_;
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
  BakeStats unused;
  return bake(scene, models, policy, limits, diags, unused);
}

std::optional<pack::PackContents> bake(const SceneDesc& scene, const std::vector<ImportedModel>& models,
                                       const PathPolicy& policy, const ImageLimits& limits, Diagnostics& diags,
                                       BakeStats& stats, ImportCache* cache) {
  try {
    pack::PackContents out;
    ContentStore store(out);
    const std::size_t errors_before = diags.error_count();
    check_uvs(scene, models, diags);
    if (diags.error_count() != errors_before) return std::nullopt;

    // Scene textures, in file order.
    std::map<std::string, std::uint32_t> texture_index;
    for (const TextureDesc& t : scene.textures) {
      const bool srgb = t.color_space == pack::ColorSpace::Srgb;
      // Decoded and mipmapped through the import cache when there is one.
      auto chain = load_image_chains(cache, policy, t.file, t.file_loc, "texture '" + t.name + "'", limits,
                                     srgb ? "mip srgb" : "mip linear", 1,
                                     [&](const Image& img) { return cache::ImageChains{build_mip_chain(img, srgb)}; },
                                     diags);
      if (!chain) continue;
      texture_index[t.name] = store.add_texture(t.name, pack::TextureKind::Texture2D, *chain,
                                                t.color_space, t.wrap_s, t.wrap_t, t.min_filter, t.mag_filter);
    }

    out.scene.environment = pack::kNone;
    out.scene.ibl_specular = pack::kNone;  // image-based lighting: none until an environment gives it
    if (scene.sky.kind == SkyDesc::Kind::CubeFaces || scene.sky.kind == SkyDesc::Kind::Equirect) {
      if (auto env = bake_environment(scene.sky, policy, limits, store, out.scene, diags, cache,
                                      reads_prefiltered_environment(scene, models)))
        out.scene.environment = *env;
    }
    if (diags.error_count() != errors_before) return std::nullopt;

    std::map<std::string, std::uint32_t> material_index;
    std::optional<GlslFrontEnd> glsl;
    for (const MaterialDesc& m : scene.materials) {
      const auto tex = m.diffuse_texture.empty() ? pack::kNone : texture_index.at(m.diffuse_texture);
      material_index[m.name] = static_cast<std::uint32_t>(out.materials.size());
      out.materials.push_back(material_record(m, tex, texture_index, out, store.strings()));
      if (m.shading == pack::Shading::Custom && m.shader) {
        // glslang's process state, held only while shaders are checked.
        if (!glsl) glsl.emplace();
        if (auto source = load_custom_shader(*glsl, scene, m, policy, diags)) {
          out.materials.back().shader = static_cast<std::uint32_t>(out.shaders.size());
          out.shaders.push_back({store.strings().add(m.shader->file), store.strings().add(*source)});
        }
      }
    }
    glsl.reset();

    // Models: their meshes, their own materials and images, and the parts tying them together.
    std::vector<Bounds> bounds(scene.models.size());
    for (std::size_t mi = 0; mi < scene.models.size(); ++mi) {
      const ModelDesc& desc = scene.models[mi];
      const ImportedModel& model = models[mi];
      // Each image is stored in the colour space its users read it in: colour (base colour,
      // emissive, every non-glTF texture) as sRGB, data (metallic-roughness, normal,
      // occlusion) as linear; an image used both ways is stored twice. `image_texture` holds
      // the pack textures by the names the materials' parameters give them.
      std::vector<bool> as_color(model.images.size(), false), as_data(model.images.size(), false);
      const auto mark = [&](int image, std::vector<bool>& use) {
        if (image >= 0 && static_cast<std::size_t>(image) < use.size()) use[static_cast<std::size_t>(image)] = true;
      };
      for (const ImportedMaterial& m : model.materials) {
        mark(m.texture, as_color);
        if (!m.pbr || m.unlit) continue;
        mark(m.pbr->emissive.image, as_color);
        mark(m.pbr->metallic_roughness.image, as_data);
        mark(m.pbr->normal.image, as_data);
        mark(m.pbr->occlusion.image, as_data);
      }
      const auto texture_name = [](int image, bool srgb) {
        return std::to_string(image) + (srgb ? " srgb" : " linear");
      };
      std::map<std::string, std::uint32_t> image_texture;
      for (std::size_t k = 0; k < model.images.size(); ++k) {
        const ImportedImage& img = model.images[k];
        for (const bool srgb : {true, false}) {
          // An image no material reads keeps the colour copy it always had.
          if (srgb ? !(as_color[k] || !as_data[k]) : !as_data[k]) continue;
          image_texture[texture_name(static_cast<int>(k), srgb)] = store.add_texture(
              desc.name + "/" + img.name, pack::TextureKind::Texture2D, {build_mip_chain(img.image, srgb)},
              srgb ? pack::ColorSpace::Srgb : pack::ColorSpace::Linear, img.wrap_s, img.wrap_t, img.min_filter,
              img.mag_filter);
        }
      }
      // A model's own materials keep the look the file gives them: glTF's metallic-roughness
      // becomes the pbr model with every texture and factor (KHR_materials_unlit the unlit
      // one); the other formats take the seed models, textured ones the textured Phong model,
      // the rest plain Phong with the file's highlight where it has one (OBJ's Ks and Ns); a
      // constant colour is unlit.
      std::vector<std::uint32_t> own_material;
      for (const ImportedMaterial& m : model.materials) {
        MaterialDesc d;
        d.name = desc.name + "/" + m.name;
        d.diffuse = m.base_color;
        d.specular = m.specular.value_or(glm::vec3(0.0f));
        d.shininess = m.specular ? m.shininess : d.shininess;
        d.emissive = m.emissive;
        d.uv_transform = m.uv_transform;
        d.alpha_mode = m.alpha_mode;
        d.alpha_cutoff = m.alpha_cutoff;
        d.double_sided = m.double_sided;
        d.shading = m.unlit            ? pack::Shading::Unlit
                    : m.pbr            ? pack::Shading::Pbr
                    : m.texture >= 0   ? pack::Shading::PhongHemisphereTexture
                                       : pack::Shading::Phong;
        const auto value = [&d](const char* name, float v) {
          ParamDesc p;
          p.name = name;
          p.type = pack::ParamType::Float;
          p.value = {v, 0.0f, 0.0f, 0.0f};
          d.params.push_back(p);
        };
        const auto texture = [&](const char* name, const ImportedMaterial::TextureRef& t, bool srgb) {
          if (t.image < 0) return;
          ParamDesc p;
          p.name = name;
          p.type = pack::ParamType::Texture;
          p.texture = texture_name(t.image, srgb);
          p.uv_transform = t.uv_transform;
          d.params.push_back(p);
        };
        if (m.pbr) value("opacity", m.pbr->opacity);
        if (m.pbr && !m.unlit) {
          value("metallic", m.pbr->metallic);
          value("roughness", m.pbr->roughness);
          texture("metallic_roughness_texture", m.pbr->metallic_roughness, false);
          texture("normal_texture", m.pbr->normal, false);
          value("normal_scale", m.pbr->normal_scale);
          texture("occlusion_texture", m.pbr->occlusion, false);
          value("occlusion_strength", m.pbr->occlusion_strength);
          texture("emissive_texture", m.pbr->emissive, true);
        }
        const std::uint32_t tex = m.texture >= 0 ? image_texture.at(texture_name(m.texture, true)) : pack::kNone;
        own_material.push_back(static_cast<std::uint32_t>(out.materials.size()));
        out.materials.push_back(material_record(d, tex, image_texture, out, store.strings()));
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
        pr.node = pack::kNone;  // fixed at `transform` and unskinned unless the model's motion says otherwise
        pr.skin = pack::kNone;
        std::memcpy(pr.transform.data(), glm::value_ptr(part.transform), sizeof pr.transform);
        out.parts.push_back(pr);
        const pack::MeshRecord& mesh = out.meshes[pr.mesh];
        b.add_transformed(part.transform, glm::vec3(mesh.bounds_min[0], mesh.bounds_min[1], mesh.bounds_min[2]),
                          glm::vec3(mesh.bounds_max[0], mesh.bounds_max[1], mesh.bounds_max[2]));
      }
      bake_detail::bake_motion(model, mr, out, store.strings(), b);
      mr.bounds_min = arr(b.min);
      mr.bounds_max = arr(b.max);
      out.models.push_back(mr);
    }

    bake_detail::bake_scene_records(scene, material_index, bounds, models, out, store.strings(), diags);
    stats = {store.meshes_added(), out.meshes.size(), store.textures_added(), out.textures.size()};
    if (diags.error_count() != errors_before) return std::nullopt;
    return out;
  } catch (const std::bad_alloc&) {
    diags.error(Code::Internal, {scene.file.string(), 0, 0}, "out of memory while baking the pack");
  } catch (const std::invalid_argument& e) {
    // The importers promise consistent meshes; reaching this is a compiler bug.
    diags.error(Code::Internal, {scene.file.string(), 0, 0}, std::string("inconsistent mesh while baking: ") + e.what());
  } catch (const std::out_of_range& e) {
    // Validation guarantees every name resolves; reaching this is a compiler bug.
    diags.error(Code::Internal, {scene.file.string(), 0, 0}, std::string("unresolved reference while baking: ") + e.what());
  }
  return std::nullopt;
}

}  // namespace diorama
