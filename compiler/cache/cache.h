// The import cache: imported models and decoded, mipmapped images kept across compiles in a
// folder (CompileOptions::cache_dir), keyed by content only, never by path or time.
//
// A model's key is the XXH3-128 of its file's bytes, the import options and everything else
// that changes what import_model returns (the model's name and extension, whether its
// materials are used, image and file limits, the scene's silenced warnings) and the compiler
// version. The files the import pulls in (glTF buffers and images, OBJ .mtl files and
// textures, MD2/MD3 skins and animation.cfg) are known only after importing, so, as ccache's
// direct mode does, the entry records them (relative to the model's folder, with their
// hashes) together with the names the import looked for and did not find; a lookup re-reads
// and re-hashes each and is a miss when any differs or a missing one appeared. Warnings the
// import reported are stored and replayed on a hit. An image entry is keyed by the image
// file's bytes, the decode limits and what is made of it (a mip chain in one colour space,
// or a sky panorama's six cube faces).
//
// Entries are written atomically (common/atomic_write.h) and checked on every read
// (compiler/cache/cache_entry.h): a bad one is a miss with warning W0520 and is rewritten. A
// folder that cannot be used (a file, unreadable, read-only, full) turns caching off with one
// W0521 and the compile goes on. Hits touch the entry's modification time; after a compile
// that wrote entries, the least recently used ones past the size cap are removed, and so are
// temporaries older than an hour (SIGKILL can leave one; a temporary is never read).
//
// One ImportCache is shared by a compile's import threads: every member is safe to call
// from several threads at once. Several processes may share one folder.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "compiler/base/diagnostics.h"
#include "compiler/base/paths.h"
#include "compiler/cache/cache_entry.h"
#include "compiler/image/image.h"
#include "compiler/import/import.h"
#include "compiler/scene/scene.h"

namespace diorama {

class ImportCache {
 public:
  // Opens `dir` (created if missing). When it cannot be used, reports W0521 at it into `diags`
  // and every lookup is then a plain import.
  ImportCache(std::filesystem::path dir, std::uint64_t max_bytes, Diagnostics& diags);

  bool enabled() const { return enabled_.load(); }
  const std::filesystem::path& dir() const { return dir_; }

  // import_model (compiler/import/import.h), served from the cache when an entry for the same
  // content exists, else imported and stored. Same result, same diagnostics in ctx.diags,
  // and the same files recorded into ctx.policy.inputs either way.
  std::optional<ImportedModel> import_model(const ModelDesc& model, const SceneDesc& scene, ImportContext& ctx);

  // The image file `file` (relative to policy.root) read, decoded with `limits` and turned
  // into mip chains by `make`, or the stored result for the same bytes and `recipe` (which
  // must name everything `make` does, e.g. "mip srgb"; `make` returns `chains` chains).
  // Errors as bake's own image loading.
  std::optional<cache::ImageChains> load_images(const PathPolicy& policy, const std::string& file, const SourceLoc& at,
                                                const std::string& what, const ImageLimits& limits,
                                                std::string_view recipe, std::size_t chains,
                                                const std::function<cache::ImageChains(const Image&)>& make,
                                                Diagnostics& diags);

  // W0521s raised since the last call (a store that found the disk full), for the compiling
  // thread to report once; caching is off after the first.
  void take_warnings(Diagnostics& diags);
  // Call once the compile's writes are done: LRU eviction past the cap, stale temporaries.
  void finish();

  std::uint64_t hits() const { return hits_.load(); }
  std::uint64_t misses() const { return misses_.load(); }
  std::vector<std::string> warnings() const;  // every W0520/W0521 message so far

 private:
  std::filesystem::path entry_path(cache::EntryKind kind, const cache::Key& key) const;
  // Reads the entry into `entry` and points `payload` into it; false for a miss (W0520 into
  // `diags` when an entry was there but bad).
  bool load(cache::EntryKind kind, const cache::Key& key, std::vector<std::uint8_t>& entry,
            std::span<const std::uint8_t>& payload, Diagnostics& diags);
  // W0520 for an entry whose payload does not parse; the entry is removed.
  void reject(cache::EntryKind kind, const cache::Key& key, const std::string& why, Diagnostics& diags);
  void touch(cache::EntryKind kind, const cache::Key& key) const;
  void store(cache::EntryKind kind, const cache::Key& key, std::span<const std::uint8_t> payload);
  void disable(const std::string& why);
  void note_warning(const std::string& message);

  std::filesystem::path dir_;
  std::uint64_t max_bytes_;
  std::atomic<bool> enabled_{false};
  std::atomic<bool> disabled_warned_{false};
  std::atomic<std::uint64_t> hits_{0}, misses_{0}, writes_{0};
  mutable std::mutex mutex_;
  std::vector<std::string> pending_;   // W0521 messages not yet reported
  std::vector<std::string> warnings_;  // every cache warning, for CompileReport
};

// image loading with or without a cache: `cache` may be null (then read, decode, make).
std::optional<cache::ImageChains> load_image_chains(ImportCache* cache, const PathPolicy& policy,
                                                    const std::string& file, const SourceLoc& at,
                                                    const std::string& what, const ImageLimits& limits,
                                                    std::string_view recipe, std::size_t chains,
                                                    const std::function<cache::ImageChains(const Image&)>& make,
                                                    Diagnostics& diags);

// --cache-info and --cache-clear.
struct CacheInfo {
  std::filesystem::path dir;
  std::uint64_t entries = 0;
  std::uint64_t bytes = 0;
  std::uint64_t max_bytes = 0;
  std::uint64_t temporaries = 0;  // leftover temporary files (a killed compile's)
};
// What the folder holds; a folder that does not exist holds nothing. A sentence on failure.
std::variant<CacheInfo, std::string> cache_info(const std::filesystem::path& dir, std::uint64_t max_bytes);
// "cache: DIR\nentries: N\nsize: B bytes\nlimit: B bytes\n"
std::string format_cache_info(const CacheInfo& info);
// Removes every entry and temporary (the folder itself stays); returns what it held.
std::variant<CacheInfo, std::string> cache_clear(const std::filesystem::path& dir);

}  // namespace diorama
