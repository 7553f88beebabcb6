#include "compiler/cache/cache_entry.h"

#include <xxhash.h>

#include <algorithm>
#include <cstring>
#include <type_traits>

#ifndef DIORAMA_PROJECT_VERSION
#error "compiler/cache/CMakeLists.txt defines DIORAMA_PROJECT_VERSION"
#endif

namespace diorama::cache {
namespace {

constexpr std::array<char, 8> kMagic = {'D', 'I', 'O', 'R', 'C', 'A', 'C', 'H'};
constexpr std::size_t kMaxVersionBytes = 256;

// Little-endian, unpadded, trivially copyable values copied as they are in memory: the cache
// is private to one machine's compiler build (its version is in every key), so the host's own
// layout is the format.
class Writer {
 public:
  template <class T> void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
  }
  void u8(std::uint8_t v) { put(v); }
  void u32(std::uint32_t v) { put(v); }
  void u64(std::uint64_t v) { put(v); }
  void str(std::string_view s) {
    u64(s.size());
    out.insert(out.end(), s.begin(), s.end());
  }
  template <class T> void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    u64(v.size());
    const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
    out.insert(out.end(), p, p + v.size() * sizeof(T));
  }
  std::vector<std::uint8_t> out;
};

// Every read checks what remains; the first failure sticks and names what was being read.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  bool at_end() const { return pos_ == in_.size(); }
  void fail(std::string why) {
    if (error_.empty()) error_ = std::move(why) + " (at payload byte " + std::to_string(pos_) + ")";
  }

  template <class T> bool get(T& v, const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!ok()) return false;
    if (in_.size() - pos_ < sizeof(T)) {
      fail(std::string("truncated in ") + what);
      return false;
    }
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  template <class T> T value(const char* what) {
    T v{};
    get(v, what);
    return v;
  }
  bool boolean(bool& b, const char* what) {
    std::uint8_t v = 0;
    if (!get(v, what)) return false;
    if (v > 1) {
      fail(std::string("not a boolean in ") + what);
      return false;
    }
    b = v != 0;
    return true;
  }
  // A count of elements of at least `min_bytes` each that must fit in what remains.
  bool count(std::uint64_t& n, std::size_t min_bytes, const char* what) {
    if (!get(n, what)) return false;
    if (n > (in_.size() - pos_) / std::max<std::size_t>(min_bytes, 1)) {
      fail(std::string("a count larger than the entry in ") + what);
      return false;
    }
    return true;
  }
  bool str(std::string& s, const char* what) {
    std::uint64_t n = 0;
    if (!count(n, 1, what)) return false;
    s.assign(reinterpret_cast<const char*>(in_.data() + pos_), static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return true;
  }
  template <class T> bool vec(std::vector<T>& v, const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::uint64_t n = 0;
    if (!count(n, sizeof(T), what)) return false;
    v.resize(static_cast<std::size_t>(n));
    if (n) std::memcpy(v.data(), in_.data() + pos_, static_cast<std::size_t>(n) * sizeof(T));
    pos_ += static_cast<std::size_t>(n) * sizeof(T);
    return true;
  }
  // Lists of structures: the count is bounded by the bytes left (each element reads some).
  template <class T, class F> bool list(std::vector<T>& v, const char* what, F&& each) {
    std::uint64_t n = 0;
    if (!count(n, 1, what)) return false;
    v.clear();
    for (std::uint64_t i = 0; i < n && ok(); ++i) {
      v.emplace_back();
      each(v.back());
    }
    return ok();
  }
  template <class E> bool enumeration(E& e, std::uint32_t values, const char* what) {
    std::uint32_t v = 0;
    if (!get(v, what)) return false;
    if (v >= values) {
      fail(std::string("an enumeration value out of range in ") + what);
      return false;
    }
    e = static_cast<E>(v);
    return true;
  }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  std::string error_;
};

Key hash128(std::span<const std::uint8_t> bytes) {
  const XXH128_hash_t h = XXH3_128bits(bytes.data(), bytes.size());
  XXH128_canonical_t c;
  XXH128_canonicalFromHash(&c, h);
  Key k;
  std::memcpy(k.data(), c.digest, k.size());
  return k;
}

template <class E> std::uint32_t u(E e) { return static_cast<std::uint32_t>(e); }

// ---- models ----

void write_image(Writer& w, const Image& img) {
  w.u32(img.width);
  w.u32(img.height);
  w.vec(img.rgba);
}

bool read_image(Reader& r, Image& img) {
  r.get(img.width, "image width");
  r.get(img.height, "image height");
  r.vec(img.rgba, "image pixels");
  if (!r.ok()) return false;
  if (static_cast<std::uint64_t>(img.width) * img.height * 4 != img.rgba.size()) {
    r.fail("an image whose pixel count is not width x height");
    return false;
  }
  return true;
}

void write_mesh(Writer& w, const MeshData& m) {
  w.vec(m.vertices);
  w.vec(m.indices);
  w.u8(m.has_uvs);
  w.vec(m.colors);
  w.vec(m.tangents);
  w.vec(m.uv1);
  w.vec(m.joints);
  w.vec(m.weights);
  w.u64(m.morphs.size());
  for (const auto& t : m.morphs) {
    w.str(t.name);
    w.vec(t.positions);
    w.vec(t.normals);
    w.vec(t.tangents);
    w.put(t.default_weight);
  }
  w.u64(m.frames.size());
  for (const auto& f : m.frames) {
    w.str(f.name);
    w.vec(f.positions);
    w.vec(f.normals);
  }
  w.u64(m.imported_cache_misses);
}

void read_mesh(Reader& r, MeshData& m) {
  r.vec(m.vertices, "mesh vertices");
  r.vec(m.indices, "mesh indices");
  r.boolean(m.has_uvs, "mesh has_uvs");
  r.vec(m.colors, "mesh colours");
  r.vec(m.tangents, "mesh tangents");
  r.vec(m.uv1, "mesh uv1");
  r.vec(m.joints, "mesh joints");
  r.vec(m.weights, "mesh weights");
  r.list(m.morphs, "morph targets", [&](MeshData::MorphTarget& t) {
    r.str(t.name, "morph name");
    r.vec(t.positions, "morph positions");
    r.vec(t.normals, "morph normals");
    r.vec(t.tangents, "morph tangents");
    r.get(t.default_weight, "morph weight");
  });
  r.list(m.frames, "vertex frames", [&](MeshData::Frame& f) {
    r.str(f.name, "frame name");
    r.vec(f.positions, "frame positions");
    r.vec(f.normals, "frame normals");
  });
  r.get(m.imported_cache_misses, "mesh cache figure");
}

void write_texture_ref(Writer& w, const ImportedMaterial::TextureRef& t) {
  w.put(t.image);
  w.put(t.uv_transform);
}
void read_texture_ref(Reader& r, ImportedMaterial::TextureRef& t) {
  r.get(t.image, "texture image");
  r.get(t.uv_transform, "texture uv transform");
}

void write_material(Writer& w, const ImportedMaterial& m) {
  w.str(m.name);
  w.put(m.base_color);
  w.put(m.texture);
  w.u8(m.specular.has_value());
  if (m.specular) w.put(*m.specular);
  w.put(m.shininess);
  w.put(m.emissive);
  w.u8(m.unlit);
  w.put(m.uv_transform);
  w.u8(m.pbr.has_value());
  if (m.pbr) {
    const auto& p = *m.pbr;
    w.put(p.metallic);
    w.put(p.roughness);
    w.put(p.opacity);
    write_texture_ref(w, p.metallic_roughness);
    write_texture_ref(w, p.normal);
    w.put(p.normal_scale);
    write_texture_ref(w, p.occlusion);
    w.put(p.occlusion_strength);
    write_texture_ref(w, p.emissive);
  }
  w.u32(u(m.alpha_mode));
  w.put(m.alpha_cutoff);
  w.u8(m.double_sided);
}

void read_material(Reader& r, ImportedMaterial& m) {
  r.str(m.name, "material name");
  r.get(m.base_color, "material base colour");
  r.get(m.texture, "material texture");
  bool has = false;
  if (r.boolean(has, "material specular") && has) m.specular = r.value<glm::vec3>("material specular");
  r.get(m.shininess, "material shininess");
  r.get(m.emissive, "material emissive");
  r.boolean(m.unlit, "material unlit");
  r.get(m.uv_transform, "material uv transform");
  if (r.boolean(has, "material pbr") && has) {
    ImportedMaterial::Pbr p;
    r.get(p.metallic, "pbr metallic");
    r.get(p.roughness, "pbr roughness");
    r.get(p.opacity, "pbr opacity");
    read_texture_ref(r, p.metallic_roughness);
    read_texture_ref(r, p.normal);
    r.get(p.normal_scale, "pbr normal scale");
    read_texture_ref(r, p.occlusion);
    r.get(p.occlusion_strength, "pbr occlusion strength");
    read_texture_ref(r, p.emissive);
    m.pbr = p;
  }
  r.enumeration(m.alpha_mode, pack::kAlphaModeCount, "material alpha mode");
  r.get(m.alpha_cutoff, "material alpha cutoff");
  r.boolean(m.double_sided, "material double_sided");
}

void write_model(Writer& w, const ImportedModel& m) {
  w.u64(m.meshes.size());
  for (const auto& mesh : m.meshes) write_mesh(w, mesh);
  w.u64(m.materials.size());
  for (const auto& mat : m.materials) write_material(w, mat);
  w.u64(m.images.size());
  for (const auto& img : m.images) {
    w.str(img.name);
    write_image(w, img.image);
    w.u32(u(img.wrap_s));
    w.u32(u(img.wrap_t));
    w.u32(u(img.min_filter));
    w.u32(u(img.mag_filter));
  }
  w.u64(m.parts.size());
  for (const auto& p : m.parts) {
    w.u32(p.mesh);
    w.put(p.material);
    w.put(p.transform);
    w.put(p.node);
    w.put(p.skin);
  }
  w.u64(m.nodes.size());
  for (const auto& n : m.nodes) {
    w.str(n.name);
    w.put(n.parent);
    w.put(n.translate);
    w.put(n.rotation);
    w.put(n.scale);
    w.vec(n.weights);
  }
  w.u64(m.skins.size());
  for (const auto& s : m.skins) {
    w.str(s.name);
    w.vec(s.joints);
    w.vec(s.inverse_bind);
    w.put(s.skeleton);
  }
  w.u64(m.clips.size());
  for (const auto& c : m.clips) {
    w.str(c.name);
    w.u64(c.channels.size());
    for (const auto& ch : c.channels) {
      w.put(ch.node);
      w.u32(u(ch.path));
      w.u32(u(ch.sampler.interpolation));
      w.vec(ch.sampler.times);
      w.vec(ch.sampler.values);
      w.put(ch.sampler.components);
    }
    w.put(c.frame_rate);
  }
  w.u64(m.tags.size());
  for (const auto& t : m.tags) {
    w.str(t.name);
    w.vec(t.frames);
  }
  w.u64(m.cameras.size());
  for (const auto& c : m.cameras) {
    w.str(c.name);
    w.put(c.position);
    w.put(c.rotation);
    w.put(c.yfov_degrees);
    w.put(c.near_plane);
    w.put(c.far_plane);
  }
  w.u64(m.material_warnings.size());
  for (const auto& [key, message] : m.material_warnings) {
    w.str(key);
    w.str(message);
  }
}

void read_model(Reader& r, ImportedModel& m) {
  r.list(m.meshes, "meshes", [&](MeshData& mesh) { read_mesh(r, mesh); });
  r.list(m.materials, "materials", [&](ImportedMaterial& mat) { read_material(r, mat); });
  r.list(m.images, "images", [&](ImportedImage& img) {
    r.str(img.name, "image name");
    read_image(r, img.image);
    r.enumeration(img.wrap_s, pack::kWrapCount, "image wrap_s");
    r.enumeration(img.wrap_t, pack::kWrapCount, "image wrap_t");
    r.enumeration(img.min_filter, pack::kFilterCount, "image min_filter");
    r.enumeration(img.mag_filter, pack::kFilterCount, "image mag_filter");
  });
  r.list(m.parts, "parts", [&](ImportedPart& p) {
    r.get(p.mesh, "part mesh");
    r.get(p.material, "part material");
    r.get(p.transform, "part transform");
    r.get(p.node, "part node");
    r.get(p.skin, "part skin");
  });
  r.list(m.nodes, "nodes", [&](ImportedNode& n) {
    r.str(n.name, "node name");
    r.get(n.parent, "node parent");
    r.get(n.translate, "node translate");
    r.get(n.rotation, "node rotation");
    r.get(n.scale, "node scale");
    r.vec(n.weights, "node weights");
  });
  r.list(m.skins, "skins", [&](ImportedSkin& s) {
    r.str(s.name, "skin name");
    r.vec(s.joints, "skin joints");
    r.vec(s.inverse_bind, "skin inverse bind matrices");
    r.get(s.skeleton, "skin skeleton");
  });
  r.list(m.clips, "clips", [&](ImportedClip& c) {
    r.str(c.name, "clip name");
    r.list(c.channels, "clip channels", [&](ImportedChannel& ch) {
      r.get(ch.node, "channel node");
      r.enumeration(ch.path, pack::kChannelPathCount, "channel path");
      r.enumeration(ch.sampler.interpolation, pack::kInterpolationCount, "channel interpolation");
      r.vec(ch.sampler.times, "channel times");
      r.vec(ch.sampler.values, "channel values");
      r.get(ch.sampler.components, "channel components");
    });
    r.get(c.frame_rate, "clip frame rate");
  });
  r.list(m.tags, "tags", [&](ImportedTag& t) {
    r.str(t.name, "tag name");
    r.vec(t.frames, "tag frames");
  });
  r.list(m.cameras, "cameras", [&](ImportedCamera& c) {
    r.str(c.name, "camera name");
    r.get(c.position, "camera position");
    r.get(c.rotation, "camera rotation");
    r.get(c.yfov_degrees, "camera yfov");
    r.get(c.near_plane, "camera near");
    r.get(c.far_plane, "camera far");
  });
  r.list(m.material_warnings, "material warnings", [&](std::pair<std::string, std::string>& w) {
    r.str(w.first, "material warning key");
    r.str(w.second, "material warning message");
  });
}

bool in_range(int index, std::size_t size) { return index >= -1 && (index < 0 || static_cast<std::size_t>(index) < size); }

template <class T> bool empty_or(const std::vector<T>& v, std::size_t n) { return v.empty() || v.size() == n; }

}  // namespace

std::string compiler_version() {
  return std::string(DIORAMA_PROJECT_VERSION) + "+cache" + std::to_string(kEntryFormat) + ".import" +
         std::to_string(kImporterRevision);
}

std::string key_hex(const Key& key) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : key) {
    s += kHex[b >> 4];
    s += kHex[b & 15];
  }
  return s;
}

std::vector<std::uint8_t> seal_entry(EntryKind kind, const Key& key, std::span<const std::uint8_t> payload) {
  Writer w;
  const std::string version = compiler_version();
  w.out.reserve(payload.size() + 128);
  w.put(kMagic);
  w.u32(kEntryFormat);
  w.u32(u(kind));
  w.put(key);
  w.u64(payload.size());
  w.put(hash128(payload));
  w.str(version);
  w.out.insert(w.out.end(), payload.begin(), payload.end());
  return std::move(w.out);
}

std::variant<std::span<const std::uint8_t>, std::string> open_entry(std::span<const std::uint8_t> entry, EntryKind kind,
                                                                    const Key& key) {
  Reader r(entry);
  std::array<char, 8> magic{};
  if (!r.get(magic, "header") || magic != kMagic) return std::string("it is not a cache entry (no DIORCACH header)");
  const auto format = r.value<std::uint32_t>("header");
  const auto stored_kind = r.value<std::uint32_t>("header");
  const Key stored_key = r.value<Key>("header");
  const auto size = r.value<std::uint64_t>("header");
  const Key stored_hash = r.value<Key>("header");
  std::uint64_t version_size = 0;
  r.get(version_size, "header");
  if (!r.ok()) return std::string("its header is truncated");
  if (format != kEntryFormat) return "it has entry format " + std::to_string(format) + ", not " + std::to_string(kEntryFormat);
  if (stored_kind != u(kind)) return std::string("it holds another kind of entry");
  if (stored_key != key) return std::string("its key is not the one its name says");
  const std::size_t fixed = 8 + 4 + 4 + 16 + 8 + 16 + 8;
  if (version_size > kMaxVersionBytes || entry.size() - fixed < version_size) return std::string("its header is truncated");
  const std::string_view version(reinterpret_cast<const char*>(entry.data() + fixed), version_size);
  if (version != compiler_version()) return "it was made by compiler version " + std::string(version) + ", not " + compiler_version();
  const std::size_t start = fixed + static_cast<std::size_t>(version_size);
  if (entry.size() - start != size) {
    return "its payload is " + std::to_string(entry.size() - start) + " bytes, not the " + std::to_string(size) +
           " its header says (truncated or extended)";
  }
  const auto payload = entry.subspan(start);
  if (hash128(payload) != stored_hash) return std::string("its payload hash does not match (corrupt)");
  return payload;
}

std::optional<std::string> check_model(const ImportedModel& m) {
  for (std::size_t i = 0; i < m.meshes.size(); ++i) {
    const MeshData& mesh = m.meshes[i];
    const std::size_t n = mesh.vertices.size();
    const std::string what = "mesh " + std::to_string(i);
    if (mesh.indices.size() % 3 != 0) return what + " has an index count that is not a multiple of 3";
    for (const std::uint32_t idx : mesh.indices) {
      if (idx >= n) return what + " has an index past its vertices";
    }
    if (!empty_or(mesh.colors, n) || !empty_or(mesh.tangents, n) || !empty_or(mesh.uv1, n) ||
        !empty_or(mesh.joints, n) || !empty_or(mesh.weights, n) || mesh.joints.size() != mesh.weights.size()) {
      return what + " has a vertex stream of the wrong length";
    }
    for (const auto& t : mesh.morphs) {
      if (!empty_or(t.positions, n) || !empty_or(t.normals, n) || !empty_or(t.tangents, n))
        return what + " has a morph target of the wrong length";
    }
    for (const auto& f : mesh.frames) {
      if (f.positions.size() != n || f.normals.size() != n) return what + " has a vertex frame of the wrong length";
    }
  }
  const auto image_ok = [&](int image) { return in_range(image, m.images.size()); };
  for (const ImportedMaterial& mat : m.materials) {
    if (!image_ok(mat.texture)) return "a material's texture is out of range";
    if (mat.pbr && (!image_ok(mat.pbr->metallic_roughness.image) || !image_ok(mat.pbr->normal.image) ||
                    !image_ok(mat.pbr->occlusion.image) || !image_ok(mat.pbr->emissive.image))) {
      return "a material's texture is out of range";
    }
  }
  for (const ImportedPart& p : m.parts) {
    if (p.mesh >= m.meshes.size() || !in_range(p.material, m.materials.size()) || !in_range(p.node, m.nodes.size()) ||
        !in_range(p.skin, m.skins.size())) {
      return std::string("a part refers past the model's arrays");
    }
  }
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (m.nodes[i].parent < -1 || m.nodes[i].parent >= static_cast<int>(i)) return std::string("a node's parent is not before it");
  }
  for (const ImportedSkin& s : m.skins) {
    if (s.inverse_bind.size() != s.joints.size() || !in_range(s.skeleton, m.nodes.size()))
      return std::string("a skin is inconsistent");
    for (const int j : s.joints) {
      if (j < 0 || static_cast<std::size_t>(j) >= m.nodes.size()) return std::string("a skin joint is out of range");
    }
  }
  for (const ImportedClip& c : m.clips) {
    for (const ImportedChannel& ch : c.channels) {
      if (!in_range(ch.node, m.nodes.size())) return std::string("a channel's node is out of range");
      const std::uint64_t per_key = static_cast<std::uint64_t>(ch.sampler.components < 0 ? 0 : ch.sampler.components) *
                                    (ch.sampler.interpolation == pack::Interpolation::CubicSpline ? 3 : 1);
      if (ch.sampler.components < 0 || ch.sampler.values.size() != ch.sampler.times.size() * per_key)
        return std::string("a channel's values do not match its keys");
    }
  }
  return std::nullopt;
}

std::vector<std::uint8_t> write_model_entry(const ModelEntry& e) {
  Writer w;
  w.u64(e.dependencies.size());
  for (const Dependency& d : e.dependencies) {
    w.str(d.path);
    w.u64(d.size);
    w.str(d.xxh3_128);
  }
  w.u64(e.absent.size());
  for (const std::string& a : e.absent) w.str(a);
  w.u64(e.diagnostics.size());
  for (const StoredDiagnostic& d : e.diagnostics) {
    w.u8(static_cast<std::uint8_t>(d.severity));
    w.put(static_cast<std::uint16_t>(d.code));
    w.u8(d.at_context);
    w.str(d.loc.file);
    w.put(d.loc.line);
    w.put(d.loc.column);
    w.str(d.message);
  }
  write_model(w, e.model);
  return std::move(w.out);
}

std::variant<ModelEntry, std::string> read_model_entry(std::span<const std::uint8_t> payload) {
  Reader r(payload);
  ModelEntry e;
  const std::size_t code_count = all_codes().size();
  r.list(e.dependencies, "dependencies", [&](Dependency& d) {
    r.str(d.path, "dependency path");
    r.get(d.size, "dependency size");
    r.str(d.xxh3_128, "dependency hash");
  });
  r.list(e.absent, "absent files", [&](std::string& a) { r.str(a, "absent file"); });
  r.list(e.diagnostics, "diagnostics", [&](StoredDiagnostic& d) {
    const auto severity = r.value<std::uint8_t>("diagnostic severity");
    const auto code = r.value<std::uint16_t>("diagnostic code");
    if (r.ok() && (severity > static_cast<std::uint8_t>(Severity::Note) || code >= code_count)) {
      r.fail("a diagnostic of no known severity or code");
    }
    d.severity = static_cast<Severity>(severity);
    d.code = static_cast<Code>(code);
    r.boolean(d.at_context, "diagnostic place");
    r.str(d.loc.file, "diagnostic file");
    r.get(d.loc.line, "diagnostic line");
    r.get(d.loc.column, "diagnostic column");
    r.str(d.message, "diagnostic message");
    if (r.ok() && d.severity == Severity::Error) r.fail("an error diagnostic (failed imports are never stored)");
  });
  read_model(r, e.model);
  if (r.ok() && !r.at_end()) r.fail("bytes after the model");
  if (!r.ok()) return r.error();
  if (auto why = check_model(e.model)) return "the model is inconsistent: " + *why;
  return e;
}

std::vector<std::uint8_t> write_images_entry(const ImageChains& chains) {
  Writer w;
  w.u64(chains.size());
  for (const auto& chain : chains) {
    w.u64(chain.size());
    for (const Image& img : chain) write_image(w, img);
  }
  return std::move(w.out);
}

std::variant<ImageChains, std::string> read_images_entry(std::span<const std::uint8_t> payload) {
  Reader r(payload);
  ImageChains chains;
  r.list(chains, "mip chains", [&](std::vector<Image>& chain) {
    r.list(chain, "mip levels", [&](Image& img) { read_image(r, img); });
    if (!r.ok()) return;
    // A chain as build_mip_chain makes it: down to 1x1, each level half the one above.
    if (chain.empty()) return r.fail("an empty mip chain");
    for (std::size_t i = 1; i < chain.size(); ++i) {
      if (chain[i].width != std::max<std::uint32_t>(1, chain[i - 1].width / 2) ||
          chain[i].height != std::max<std::uint32_t>(1, chain[i - 1].height / 2)) {
        return r.fail("a mip level that is not half the one above");
      }
    }
    if (chain.back().width != 1 || chain.back().height != 1) r.fail("a mip chain that does not end at 1x1");
  });
  if (r.ok() && !r.at_end()) r.fail("bytes after the images");
  if (!r.ok()) return r.error();
  return chains;
}

}  // namespace diorama::cache
