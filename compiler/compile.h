// The compiler pipeline: load → validate → import → bake → write. Each stage is a free
// function over plain structs; compile() runs them in order and is all main() calls.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <optional>
#include <vector>

#include "compiler/base/diagnostics.h"
#include "compiler/image/image.h"
#include "compiler/bake/bake.h"
#include "compiler/import/import.h"
#include "compiler/scene/scene.h"
#include "compiler/scene/scene_stages.h"
#include "pack/pack_contents.h"

namespace diorama {

struct CompileOptions {
  std::filesystem::path input;   // a scene file (.yaml, .yml, .json) or a model file
  std::filesystem::path output;  // the pack to write
  SceneLimits scene_limits;
  ImageLimits image_limits;
  std::uint64_t max_file_bytes = 256ull << 20;  // any one referenced file
  std::size_t max_json_depth = 64;              // glTF JSON nesting
  // --werror: a compile that reports any warning (one the scene does not ignore) fails and
  // writes nothing, so CI can insist on a clean scene.
  bool warnings_are_errors = false;
  // --frame-margin, --view-direction: how the automatic camera (a model file's, or a scene's
  // without cameras) frames the scene; cameras the scene defines are not affected.
  CameraFraming framing;

  // The import cache (compiler/cache/): imported models and decoded, mipmapped textures,
  // keyed by the content of every byte that affects them. main() resolves the folder
  // (--cache-dir, else $XDG_CACHE_HOME/diorama, else ~/.cache/diorama); empty or use_cache
  // false (--no-cache): no caching. The cache never changes the pack's bytes.
  std::filesystem::path cache_dir;
  bool use_cache = true;
  std::uint64_t cache_max_bytes = 1ull << 30;  // --cache-max-size; least recently used go first
  // -MD [-MF FILE]: a Makefile-syntax depfile (GCC's, Ninja's deps = gcc) naming the pack as
  // target and every file the compile read as prerequisites; empty: none. Written atomically,
  // only when the pack is.
  std::filesystem::path depfile;
  // --report FILE.json (compiler/outputs/report.h); empty: none. Written on success and on
  // failure (with the diagnostics), atomically.
  std::filesystem::path report;
  // -j N: threads importing models; 0 = one per hardware thread. The pack's bytes never
  // depend on it.
  unsigned threads = 0;
  // Called from the compiling thread (never from an import worker) as stages start and
  // models finish, so main() can draw a progress line; may be empty.
  std::function<void(const struct CompileProgress&)> progress;
};

// What compile() tells a progress display.
struct CompileProgress {
  std::string_view stage;     // "load", "import", "bake", "write"
  std::size_t done = 0;       // models imported so far (stage "import"), else 0
  std::size_t total = 0;      // models in the scene
};

// What a compile did, for --report, -MD and the summary. Filled as far as the compile got.
struct CompileReport {
  struct Input {
    std::filesystem::path path;  // canonical
    std::uint64_t size = 0;
    std::string xxh3_128;        // 32 lowercase hex digits of the content's XXH3-128
  };
  std::vector<Input> inputs;     // every file read, the scene first, in the order first read
  struct Stage {
    std::string name;            // "load", "import", "bake", "write"
    double seconds = 0.0;        // wall time (reports only; never affects the pack)
  };
  std::vector<Stage> stages;
  std::uint64_t cache_hits = 0;  // model and texture entries served from the cache
  std::uint64_t cache_misses = 0;
  std::vector<std::string> cache_warnings;  // why caching degraded, if it did
  // Content deduplication: what the scene and its models held, and what the pack stores.
  std::size_t meshes_in = 0, meshes_stored = 0;
  std::size_t textures_in = 0, textures_stored = 0;
  std::uint64_t pack_bytes = 0;  // 0 when nothing was written
  // The vertex cache figures of the imported meshes before the import stage optimised their
  // order (MeshData::imported_cache_misses), summed, for the summary's "as imported" ACMR.
  std::uint64_t imported_cache_misses = 0, imported_triangles = 0;
};

// True when `path` names a scene file (.yaml, .yml, .json). Anything else is taken for a
// model, so an unsupported model format is reported as one (E0300) rather than as a
// scene that fails to parse.
bool is_scene_file(const std::filesystem::path& path);

// compiler/bake/bake.cpp: turns the validated scene and its imported models (one per
// scene.models entry, same order) into pack records. Stores identical meshes and identical
// textures (same baked bytes and sampler settings) once. Reads and decodes the scene's
// textures and sky images. Returns nullopt when an error was reported.
std::optional<pack::PackContents> bake(const SceneDesc& scene, const std::vector<ImportedModel>& models,
                                       const PathPolicy& policy, const ImageLimits& limits,
                                       Diagnostics& diags);

// Runs the whole pipeline and writes the pack atomically. Returns the written pack's bytes
// (for the caller's summary) or nullopt when an error was reported; the previous file at
// options.output is untouched on failure.
// `report`, when given, is filled as far as the compile got (also on failure).
std::optional<std::vector<std::uint8_t>> compile(const CompileOptions& options, Diagnostics& diags,
                                                 CompileReport* report = nullptr);

}  // namespace diorama
