#include "compiler/cache/cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#define XXH_STATIC_LINKING_ONLY  // XXH3_state_t on the stack
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <type_traits>

#include "common/atomic_write.h"
#include "common/extension.h"
#include "common/read_file.h"

namespace diorama {
namespace fs = std::filesystem;
using cache::EntryKind;
using cache::Key;

namespace {

constexpr std::string_view kLayout = "v1";
// A temporary older than this belongs to a compile that was killed (a live one renames its
// temporary within the seconds a write takes).
constexpr auto kStaleTemporary = std::chrono::hours(1);
// The folder of the scene, in stored messages and places: replayed with the current one, so a
// scene that moved (or a copy of it) hits and prints its own paths.
constexpr std::string_view kRootMark = "\x01root\x01";

std::string_view extension_of(EntryKind kind) { return kind == EntryKind::Model ? ".model" : ".images"; }

bool is_temporary(const std::string& name) { return name.starts_with(".") && name.find(".tmp-") != std::string::npos; }
bool is_entry(const std::string& name) { return name.ends_with(".model") || name.ends_with(".images"); }

// The streaming hash of a key's parts; each part is length-prefixed, so no two different part
// lists give the same byte stream.
class KeyHasher {
 public:
  KeyHasher() { XXH3_128bits_reset(&state_); }
  void bytes(std::span<const std::uint8_t> b) {
    u64(b.size());
    XXH3_128bits_update(&state_, b.data(), b.size());
  }
  void text(std::string_view s) { bytes({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}); }
  template <class T> void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    XXH3_128bits_update(&state_, &v, sizeof(T));
  }
  void u64(std::uint64_t v) { value(v); }
  Key key() const {
    XXH128_canonical_t c;
    XXH128_canonicalFromHash(&c, XXH3_128bits_digest(&state_));
    Key k;
    std::memcpy(k.data(), c.digest, k.size());
    return k;
  }

 private:
  XXH3_state_t state_;
};

template <class T> void optional_value(KeyHasher& h, const std::optional<T>& v) {
  h.value<std::uint8_t>(v.has_value());
  if (v) h.value(*v);
}

bool is_under(const fs::path& path, const fs::path& root) {
  auto p = path.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++p) {
    if (r->empty()) continue;
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

void replace_all(std::string& s, std::string_view from, std::string_view to) {
  if (from.empty()) return;
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
}

std::string root_text(const fs::path& root) { return root.string(); }

// Same rule as import_model's: see compiler/import/import.cpp.
bool materials_unused(const ModelDesc& model, const SceneDesc& scene) {
  const auto uses = [&](const EntityDesc& e) { return e.model == model.name; };
  return std::any_of(scene.entities.begin(), scene.entities.end(), uses) &&
         std::none_of(scene.entities.begin(), scene.entities.end(),
                      [&](const EntityDesc& e) { return uses(e) && e.material.empty(); });
}

// The size and XXH3-128 (as content_hash_hex writes it) of a regular file, read in 1 MiB
// pieces: a warm compile of a large model never allocates or faults in the whole file just to
// learn that it has not changed. Nullopt when it cannot be read or is over `max_bytes`.
struct FileHash {
  std::uint64_t size = 0;
  std::string hex;
};
std::optional<FileHash> hash_file(const fs::path& path, std::uint64_t max_bytes) {
  // O_NONBLOCK: a FIFO swapped in for the file must not block the open (fstat refuses it).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  std::optional<FileHash> out;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && static_cast<std::uint64_t>(st.st_size) <= max_bytes) {
    XXH3_state_t state;
    XXH3_128bits_reset(&state);
    std::vector<std::uint8_t> buffer(std::size_t{1} << 20);
    std::uint64_t total = 0;
    bool ok = true;
    for (;;) {
      const ssize_t n = ::read(fd, buffer.data(), buffer.size());
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) ok = false;
      if (n <= 0) break;
      total += static_cast<std::uint64_t>(n);
      if (total > max_bytes) {
        ok = false;
        break;
      }
      XXH3_128bits_update(&state, buffer.data(), static_cast<std::size_t>(n));
    }
    if (ok) {
      const XXH128_hash_t h = XXH3_128bits_digest(&state);
      char text[33];
      std::snprintf(text, sizeof text, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                    static_cast<unsigned long long>(h.low64));
      out = FileHash{total, text};
    }
  }
  ::close(fd);
  return out;
}

Key model_key(const ModelDesc& model, const SceneDesc& scene, const ImportContext& ctx, const FileHash& file) {
  KeyHasher h;
  h.text("diorama import cache: model");
  h.text(cache::compiler_version());
  h.text(model.name);  // messages name the model
  h.text(lowercase_extension(model.file));  // the extension picks the importer
  const ImportOptions& o = model.options;
  h.value(o.scale);
  h.value(static_cast<std::uint32_t>(o.up));
  h.value<std::uint8_t>(o.recompute_normals);
  h.value(o.frame_rate);
  optional_value(h, o.crease_angle_degrees);
  optional_value(h, o.weld_tolerance);
  optional_value(h, o.simplify_triangles);
  optional_value(h, o.simplify_ratio);
  h.value<std::uint8_t>(materials_unused(model, scene));
  h.u64(ctx.image_limits.max_pixels);
  h.u64(ctx.image_limits.max_edge);
  h.u64(ctx.max_json_depth);
  h.u64(ctx.policy.max_file_bytes);
  std::vector<std::uint16_t> ignored;
  for (const Code c : scene.ignored_warnings) ignored.push_back(static_cast<std::uint16_t>(c));
  std::sort(ignored.begin(), ignored.end());
  ignored.erase(std::unique(ignored.begin(), ignored.end()), ignored.end());
  h.u64(ignored.size());
  for (const std::uint16_t c : ignored) h.value(c);
  h.u64(file.size);
  h.text(file.hex);
  return h.key();
}

Key images_key(std::string_view recipe, const ImageLimits& limits, std::span<const std::uint8_t> bytes) {
  KeyHasher h;
  h.text("diorama import cache: images");
  h.text(cache::compiler_version());
  h.text(recipe);
  h.u64(limits.max_pixels);
  h.u64(limits.max_edge);
  h.bytes(bytes);
  return h.key();
}

// Reads a file the cache itself names (an entry): regular files only, no size cap beyond what
// fits; a missing file is simply a miss.
enum class EntryRead { Ok, Missing, Failed };
EntryRead read_entry_file(const fs::path& path, std::vector<std::uint8_t>& out, std::string& why) {
  auto result = read_whole_file(path, std::uint64_t{1} << 40);
  if (result) {
    out = std::move(*result);
    return EntryRead::Ok;
  }
  const ReadFileFailure& f = result.error();
  if (f.kind == ReadFileFailure::Kind::NotFound) return EntryRead::Missing;
  why = describe(f, std::uint64_t{1} << 40);
  return EntryRead::Failed;
}

}  // namespace

ImportCache::ImportCache(fs::path dir, std::uint64_t max_bytes, Diagnostics& diags)
    : dir_(std::move(dir)), max_bytes_(max_bytes) {
  std::error_code ec;
  const fs::path layout = dir_ / kLayout;
  std::string why;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec)) {
    why = "it is not a folder";
  } else if (fs::create_directories(layout, ec); ec) {
    why = "it cannot be created (" + ec.message() + ")";
  } else if (::access(layout.c_str(), R_OK | W_OK | X_OK) != 0) {
    why = std::string("it is not readable and writable (") + std::strerror(errno) + ")";
  }
  if (!why.empty()) {
    const std::string message = "the import cache " + why + "; compiling without it";
    diags.warning(Code::CacheUnusable, {dir_.string(), 0, 0}, message);
    disabled_warned_ = true;
    note_warning(dir_.string() + ": " + message);
    return;
  }
  enabled_ = true;
}

void ImportCache::note_warning(const std::string& message) {
  const std::lock_guard lock(mutex_);
  warnings_.push_back(message);
}

std::vector<std::string> ImportCache::warnings() const {
  const std::lock_guard lock(mutex_);
  return warnings_;
}

void ImportCache::disable(const std::string& why) {
  enabled_ = false;
  if (disabled_warned_.exchange(true)) return;
  const std::lock_guard lock(mutex_);
  pending_.push_back(why);
  warnings_.push_back(dir_.string() + ": " + why);
}

void ImportCache::take_warnings(Diagnostics& diags) {
  std::vector<std::string> pending;
  {
    const std::lock_guard lock(mutex_);
    pending.swap(pending_);
  }
  for (const std::string& why : pending) diags.warning(Code::CacheUnusable, {dir_.string(), 0, 0}, why);
}

fs::path ImportCache::entry_path(EntryKind kind, const Key& key) const {
  const std::string hex = cache::key_hex(key);
  return dir_ / kLayout / hex.substr(0, 2) / (hex + std::string(extension_of(kind)));
}

bool ImportCache::load(EntryKind kind, const Key& key, std::vector<std::uint8_t>& entry,
                       std::span<const std::uint8_t>& payload, Diagnostics& diags) {
  if (!enabled()) return false;
  const fs::path path = entry_path(kind, key);
  std::string why;
  switch (read_entry_file(path, entry, why)) {
    case EntryRead::Missing: return false;
    case EntryRead::Failed: break;
    case EntryRead::Ok: {
      auto opened = cache::open_entry(entry, kind, key);
      if (auto* p = std::get_if<std::span<const std::uint8_t>>(&opened)) {
        payload = *p;
        return true;
      }
      why = std::get<std::string>(opened);
      break;
    }
  }
  reject(kind, key, why, diags);
  return false;
}

void ImportCache::reject(EntryKind kind, const Key& key, const std::string& why, Diagnostics& diags) {
  const fs::path path = entry_path(kind, key);
  const std::string message = "ignoring a cache entry: " + why + "; it is made again";
  diags.warning(Code::CacheEntryInvalid, {path.string(), 0, 0}, message);
  note_warning(path.string() + ": " + message);
  std::error_code ec;
  fs::remove(path, ec);  // the store that follows replaces it anyway; this covers a failed one
}

void ImportCache::touch(EntryKind kind, const Key& key) const {
  // Least recently used means least recently read: a hit renews the entry. Failing to (a
  // read-only cache) only makes eviction less exact.
  ::utimensat(AT_FDCWD, entry_path(kind, key).c_str(), nullptr, 0);
}

void ImportCache::store(EntryKind kind, const Key& key, std::span<const std::uint8_t> payload) {
  if (!enabled()) return;
  const fs::path path = entry_path(kind, key);
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) {
    disable("the import cache cannot be written (" + ec.message() + "); compiling without it");
    return;
  }
  const std::vector<std::uint8_t> sealed = cache::seal_entry(kind, key, payload);
  if (auto written = write_file_atomically(path, sealed); !written) {
    disable("the import cache cannot be written (" + path.string() + ": " + written.error() + "); compiling without it");
    return;
  }
  ++writes_;
}

std::optional<ImportedModel> ImportCache::import_model(const ModelDesc& model, const SceneDesc& scene,
                                                       ImportContext& ctx) {
  if (!enabled() || model.primitive) return diorama::import_model(model, scene, ctx);
  // The model file as the import will resolve it; anything wrong with it is the import's to
  // report, so a failure here just imports.
  Diagnostics quiet;
  PathPolicy probe = ctx.policy;
  probe.inputs = nullptr;
  const auto file = resolve_file(probe, scene.root, model.file, model.file_loc, "model", quiet);
  if (!file) return diorama::import_model(model, scene, ctx);
  const std::optional<FileHash> model_hash = hash_file(file->path, ctx.policy.max_file_bytes);
  if (!model_hash) return diorama::import_model(model, scene, ctx);
  const Key key = model_key(model, scene, ctx, *model_hash);
  const fs::path model_dir = file->path.parent_path();
  const fs::path& root = ctx.policy.root;
  const std::string root_str = root_text(root);

  // Lookup.
  {
    std::vector<std::uint8_t> raw;
    std::span<const std::uint8_t> payload;
    Diagnostics entry_diags;
    if (load(EntryKind::Model, key, raw, payload, entry_diags)) {
      auto parsed = cache::read_model_entry(payload);
      if (auto* why = std::get_if<std::string>(&parsed)) {
        reject(EntryKind::Model, key, *why, entry_diags);
      } else {
        cache::ModelEntry& e = std::get<cache::ModelEntry>(parsed);
        // Every dependency must still hold the bytes it held; read under the same rules.
        std::vector<std::pair<fs::path, FileHash>> deps;
        bool same = true;
        for (const cache::Dependency& d : e.dependencies) {
          const fs::path joined = (model_dir / fs::path(d.path)).lexically_normal();
          std::error_code ec;
          const fs::path canonical = fs::canonical(joined, ec);
          if (ec || !is_under(joined, root) || !is_under(canonical, root)) {
            same = false;
            break;
          }
          auto dep = hash_file(canonical, ctx.policy.max_file_bytes);
          if (!dep || dep->size != d.size || dep->hex != d.xxh3_128) {
            same = false;
            break;
          }
          deps.emplace_back(canonical, std::move(*dep));
        }
        for (std::size_t i = 0; same && i < e.absent.size(); ++i) {
          std::error_code ec;
          const fs::path p = (model_dir / fs::path(e.absent[i])).lexically_normal();
          if (fs::status(p, ec).type() == fs::file_type::regular) same = false;
        }
        if (same) {
          if (ctx.policy.inputs) {
            ctx.policy.inputs->record_hashed(file->path, model_hash->size, model_hash->hex);
            for (auto& [path, dep] : deps) ctx.policy.inputs->record_hashed(path, dep.size, std::move(dep.hex));
          }
          for (cache::StoredDiagnostic& d : e.diagnostics) {
            SourceLoc loc = d.at_context ? ctx.at : d.loc;
            if (!d.at_context) replace_all(loc.file, kRootMark, root_str);
            replace_all(d.message, kRootMark, root_str);
            if (d.severity == Severity::Warning) ctx.diags.warning(d.code, std::move(loc), std::move(d.message));
            else ctx.diags.note(std::move(loc), std::move(d.message));
          }
          touch(EntryKind::Model, key);
          ++hits_;
          return std::move(e.model);
        }
      }
    }
    if (!ignores_warning(scene, Code::CacheEntryInvalid)) ctx.diags.append(entry_diags);
  }

  // Miss: import with a list of its own, so the entry knows exactly the files this model read.
  ++misses_;
  InputFiles own_inputs;
  PathPolicy policy = ctx.policy;
  policy.inputs = &own_inputs;
  Diagnostics import_diags;
  ImportContext inner{policy, ctx.image_limits, ctx.max_json_depth, ctx.at, import_diags, ctx.materials_unused,
                      ctx.frame_rate};
  std::optional<ImportedModel> result = diorama::import_model(model, scene, inner);
  ctx.diags.append(import_diags);
  if (ctx.policy.inputs) ctx.policy.inputs->merge(own_inputs);
  if (!result || import_diags.has_errors()) return result;

  try {
    cache::ModelEntry e;
    for (const InputFiles::File& f : own_inputs.files()) {
      if (f.path == file->path) {
        // Changed since it was hashed for the key (an editor saving meanwhile): the model is
        // not the key's, so it is not stored under it.
        if (f.xxh3_128 != model_hash->hex) return result;
        continue;
      }
      // A file recorded without its bytes has no hash to compare later: not cacheable.
      if (f.xxh3_128.empty()) return result;
      e.dependencies.push_back({f.path.lexically_relative(model_dir).generic_string(), f.size, f.xxh3_128});
    }
    for (const fs::path& a : own_inputs.absent()) e.absent.push_back(a.lexically_relative(model_dir).generic_string());
    for (const Diagnostic& d : import_diags.items()) {
      cache::StoredDiagnostic s;
      s.severity = d.severity;
      s.code = d.code;
      s.at_context = d.loc.file == ctx.at.file && d.loc.line == ctx.at.line && d.loc.column == ctx.at.column;
      s.loc = s.at_context ? SourceLoc{} : d.loc;
      replace_all(s.loc.file, root_str, kRootMark);
      s.message = d.message;
      replace_all(s.message, root_str, kRootMark);
      e.diagnostics.push_back(std::move(s));
    }
    e.model = *result;
    const std::vector<std::uint8_t> payload = cache::write_model_entry(e);
    store(EntryKind::Model, key, payload);
  } catch (const std::bad_alloc&) {
    // Not enough memory to keep a copy: the compile goes on uncached.
  }
  return result;
}

std::optional<cache::ImageChains> ImportCache::load_images(const PathPolicy& policy, const std::string& file,
                                                           const SourceLoc& at, const std::string& what,
                                                           const ImageLimits& limits, std::string_view recipe,
                                                           std::size_t chain_count,
                                                           const std::function<cache::ImageChains(const Image&)>& make,
                                                           Diagnostics& diags) {
  const auto resolved = resolve_file(policy, policy.root, file, at, what, diags);
  if (!resolved) return std::nullopt;
  const auto bytes = read_resolved(policy, *resolved, at, diags);
  if (!bytes) return std::nullopt;
  std::optional<Key> key;
  if (enabled()) {
    key = images_key(recipe, limits, *bytes);
    std::vector<std::uint8_t> raw;
    std::span<const std::uint8_t> payload;
    if (load(EntryKind::Images, *key, raw, payload, diags)) {
      auto parsed = cache::read_images_entry(payload);
      if (auto* chains = std::get_if<cache::ImageChains>(&parsed); chains && chains->size() != chain_count) {
        parsed = "it holds " + std::to_string(chains->size()) + " mip chains, not " + std::to_string(chain_count);
      }
      if (auto* chains = std::get_if<cache::ImageChains>(&parsed)) {
        touch(EntryKind::Images, *key);
        ++hits_;
        return std::move(*chains);
      }
      reject(EntryKind::Images, *key, std::get<std::string>(parsed), diags);
    }
    ++misses_;
  }
  auto img = decode_image(*bytes, limits, at, what + " (" + file + ")", diags);
  if (!img) return std::nullopt;
  cache::ImageChains chains = make(*img);
  if (key && enabled()) {
    try {
      store(EntryKind::Images, *key, cache::write_images_entry(chains));
    } catch (const std::bad_alloc&) {
    }
  }
  return chains;
}

std::optional<cache::ImageChains> load_image_chains(ImportCache* cache, const PathPolicy& policy,
                                                    const std::string& file, const SourceLoc& at,
                                                    const std::string& what, const ImageLimits& limits,
                                                    std::string_view recipe, std::size_t chains,
                                                    const std::function<cache::ImageChains(const Image&)>& make,
                                                    Diagnostics& diags) {
  if (cache) return cache->load_images(policy, file, at, what, limits, recipe, chains, make, diags);
  const auto resolved = resolve_file(policy, policy.root, file, at, what, diags);
  if (!resolved) return std::nullopt;
  const auto bytes = read_resolved(policy, *resolved, at, diags);
  if (!bytes) return std::nullopt;
  auto img = decode_image(*bytes, limits, at, what + " (" + file + ")", diags);
  if (!img) return std::nullopt;
  return make(*img);
}

namespace {

struct Listed {
  fs::path path;
  std::uint64_t size = 0;
  fs::file_time_type mtime;
  bool temporary = false;
};

// Entries and temporaries under dir/v1/xx/; anything else in the folder is left alone.
std::vector<Listed> list_cache(const fs::path& dir, std::error_code& ec) {
  std::vector<Listed> out;
  const fs::path layout = dir / kLayout;
  if (!fs::exists(layout, ec)) return out;
  for (fs::directory_iterator sub(layout, ec), end; !ec && sub != end; sub.increment(ec)) {
    std::error_code sub_ec;
    if (!sub->is_directory(sub_ec)) continue;
    for (fs::directory_iterator it(sub->path(), sub_ec); !sub_ec && it != end; it.increment(sub_ec)) {
      std::error_code e;
      const std::string name = it->path().filename().string();
      const bool temporary = is_temporary(name);
      if (!temporary && !is_entry(name)) continue;
      if (!it->is_regular_file(e)) continue;
      const auto size = it->file_size(e);
      if (e) continue;  // removed meanwhile by another compile
      const auto mtime = it->last_write_time(e);
      if (e) continue;
      out.push_back({it->path(), static_cast<std::uint64_t>(size), mtime, temporary});
    }
  }
  return out;
}

}  // namespace

void ImportCache::finish() {
  if (!enabled() || writes_.load() == 0) return;
  std::error_code ec;
  std::vector<Listed> files = list_cache(dir_, ec);
  const auto now = fs::file_time_type::clock::now();
  std::uint64_t total = 0;
  std::vector<Listed> entries;
  for (Listed& f : files) {
    if (f.temporary) {
      if (now - f.mtime > kStaleTemporary) fs::remove(f.path, ec);
      continue;
    }
    total += f.size;
    entries.push_back(std::move(f));
  }
  if (total <= max_bytes_) return;
  // Oldest first; ties by name, so concurrent compiles agree on the order.
  std::sort(entries.begin(), entries.end(), [](const Listed& a, const Listed& b) {
    return a.mtime != b.mtime ? a.mtime < b.mtime : a.path < b.path;
  });
  for (const Listed& f : entries) {
    if (total <= max_bytes_) break;
    std::error_code e;
    fs::remove(f.path, e);
    total -= f.size;  // removed by us or by a concurrent compile: gone either way
  }
}

std::variant<CacheInfo, std::string> cache_info(const fs::path& dir, std::uint64_t max_bytes) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) return dir.string() + " is not a folder";
  CacheInfo info;
  info.dir = dir;
  info.max_bytes = max_bytes;
  const std::vector<Listed> files = list_cache(dir, ec);
  if (ec) return "cannot list " + dir.string() + ": " + ec.message();
  for (const Listed& f : files) {
    if (f.temporary) {
      ++info.temporaries;
    } else {
      ++info.entries;
      info.bytes += f.size;
    }
  }
  return info;
}

std::string format_cache_info(const CacheInfo& info) {
  std::string s = "cache: " + info.dir.string() + "\n";
  s += "entries: " + std::to_string(info.entries) + "\n";
  s += "size: " + std::to_string(info.bytes) + " bytes\n";
  s += "limit: " + std::to_string(info.max_bytes) + " bytes\n";
  if (info.temporaries) s += "leftover temporaries: " + std::to_string(info.temporaries) + "\n";
  return s;
}

std::variant<CacheInfo, std::string> cache_clear(const fs::path& dir) {
  auto listed = cache_info(dir, 0);
  if (auto* why = std::get_if<std::string>(&listed)) return *why;
  std::error_code ec;
  for (const Listed& f : list_cache(dir, ec)) {
    std::error_code e;
    if (!fs::remove(f.path, e) && e) return "cannot remove " + f.path.string() + ": " + e.message();
  }
  if (ec) return "cannot list " + dir.string() + ": " + ec.message();
  return std::get<CacheInfo>(listed);
}

}  // namespace diorama
