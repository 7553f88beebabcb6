#include "compiler/compile.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <system_error>
#include <thread>

#include "common/extension.h"
#include "common/read_file.h"
#include "compiler/cache/cache.h"
#include "compiler/import/tangents.h"
#include "compiler/outputs/depfile.h"
#include "pack/pack_reader.h"
#include "pack/pack_writer.h"

namespace diorama {

bool is_scene_file(const std::filesystem::path& path) {
  const std::string ext = lowercase_extension(path);
  return ext == ".yaml" || ext == ".yml" || ext == ".json";
}

namespace {

// Wall time of each stage, for --report only: it never reaches the pack.
class StageClock {
 public:
  StageClock(CompileReport* report, const CompileOptions& options) : report_(report), options_(options) {}
  ~StageClock() { stop(); }
  void start(std::string_view name, std::size_t total = 0) {
    stop();
    name_ = name;
    begin_ = std::chrono::steady_clock::now();
    if (options_.progress) options_.progress(CompileProgress{name_, 0, total});
  }
  void stop() {
    if (name_.empty()) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
    if (report_) report_->stages.push_back({std::string(name_), s});
    name_ = {};
  }

 private:
  CompileReport* report_;
  const CompileOptions& options_;
  std::string_view name_;
  std::chrono::steady_clock::time_point begin_;
};

unsigned import_threads(const CompileOptions& options, std::size_t models) {
  unsigned n = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  return static_cast<unsigned>(std::min<std::size_t>(n, std::max<std::size_t>(models, 1)));
}

// Imports every model, in parallel when there are several. Each model reports into its own
// list and the lists are joined in model order, so diagnostics and the models vector (and
// thus the pack) are the same for any thread count.
std::vector<ImportedModel> import_models(const SceneDesc& scene, const PathPolicy& policy,
                                         const CompileOptions& options, Diagnostics& diags, ImportCache* cache) {
  const std::size_t n = scene.models.size();
  std::vector<ImportedModel> models(n);
  std::vector<Diagnostics> model_diags(n);
  std::atomic<std::size_t> next{0};
  // Models finished, guarded by `mutex` so the progress display can wait for the next one.
  std::mutex mutex;
  std::condition_variable finished;
  std::size_t done = 0;
  const auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      const ModelDesc& m = scene.models[i];
      ImportContext ctx{policy, options.image_limits, options.max_json_depth, m.primitive ? m.loc : m.file_loc,
                        model_diags[i]};
      // Through the import cache when there is one: same model, diagnostics and inputs.
      auto imported = cache ? cache->import_model(m, scene, ctx) : import_model(m, scene, ctx);
      if (imported) models[i] = std::move(*imported);
      {
        const std::lock_guard lock(mutex);
        ++done;
      }
      finished.notify_one();
    }
  };
  const unsigned threads = import_threads(options, n);
  if (threads <= 1) {
    work();
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(threads - 1);
    try {
      for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    } catch (const std::system_error&) {
      // No more threads to be had: the ones started (and this one) do the work.
    }
    if (options.progress && !pool.empty()) {
      // The progress callback runs on this thread only; it waits for each model the workers
      // finish (never a fixed sleep, which would put a floor under every compile's time).
      std::size_t shown = 0;
      while (shown < n) {
        {
          std::unique_lock lock(mutex);
          finished.wait(lock, [&] { return done != shown; });
          shown = done;
        }
        options.progress(CompileProgress{"import", shown, n});
      }
    }
    work();
  }  // the pool joins here
  for (const Diagnostics& d : model_diags) diags.append(d);
  return models;
}

}  // namespace

std::optional<std::vector<std::uint8_t>> compile(const CompileOptions& options, Diagnostics& diags,
                                                 CompileReport* report) {
  StageClock clock(report, options);
  // Every file read is recorded, so that the output can be refused before it replaces one:
  // `-o scene.yaml` or `-o texture.png` would otherwise destroy what the author wrote.
  InputFiles inputs;
  const auto fill_report = [&](std::uint64_t pack_bytes) {
    if (!report) return;
    clock.stop();
    report->inputs.clear();
    for (const InputFiles::File& f : inputs.files()) report->inputs.push_back({f.path, f.size, f.xxh3_128});
    report->pack_bytes = pack_bytes;
  };
  struct Filler {  // fills the report on every return
    std::function<void()> f;
    ~Filler() { f(); }
  } filler{[&] { fill_report(0); }};

  clock.start("load");
  {
    std::error_code ec;
    const std::filesystem::path scene_file = std::filesystem::weakly_canonical(options.input, ec);
    inputs.record(ec ? options.input : scene_file);
  }
  // Known before any work is done; the files the scene names are known only after baking.
  if (!check_output_is_not_input(options.output, inputs, diags)) return std::nullopt;

  // load → validate
  std::optional<SceneDesc> scene;
  if (!is_scene_file(options.input)) {
    scene = scene_for_model(options.input);
    check_scene(*scene, diags);  // the model file must exist and be readable like any other
    if (diags.has_errors()) return std::nullopt;
  } else {
    scene = load_and_validate(options.input, options.scene_limits, diags);
    if (!scene || diags.has_errors()) return std::nullopt;
  }

  scene->framing = options.framing;
  if (report && is_scene_file(options.input)) {
    // The scene loader reads the scene without recording its bytes; the report lists every
    // input with its hash, so the scene is hashed once more here (only when one is asked for).
    const ReadFileResult read = read_whole_file(scene->file, options.scene_limits.max_file_bytes);
    if (read) inputs.record(scene->file, *read);
  }

  // import: every model, reporting every failure before giving up.
  clock.start("import", scene->models.size());
  PathPolicy policy = policy_for_scene(scene->file);
  policy.max_file_bytes = options.max_file_bytes;
  policy.inputs = &inputs;
  std::optional<ImportCache> cache;
  if (options.use_cache && !options.cache_dir.empty()) cache.emplace(options.cache_dir, options.cache_max_bytes, diags);
  const auto cache_report = [&] {
    if (!cache) return;
    cache->take_warnings(diags);
    if (!report) return;
    report->cache_hits = cache->hits();
    report->cache_misses = cache->misses();
    report->cache_warnings = cache->warnings();
  };
  std::vector<ImportedModel> models = import_models(*scene, policy, options, diags, cache ? &*cache : nullptr);
  cache_report();
  if (diags.has_errors()) return std::nullopt;
  if (report) {
    for (const ImportedModel& m : models) {
      for (const MeshData& mesh : m.meshes) {
        report->imported_cache_misses += mesh.imported_cache_misses;
        report->imported_triangles += mesh.indices.size() / 3;
      }
    }
  }
  if (!generate_needed_tangents(*scene, models, diags)) return std::nullopt;

  // bake → write
  clock.start("bake");
  BakeStats bake_stats;
  auto contents = bake(*scene, models, policy, options.image_limits, diags, bake_stats, cache ? &*cache : nullptr);
  cache_report();
  if (cache) cache->finish();
  if (report) {
    report->meshes_in = bake_stats.meshes_in;
    report->meshes_stored = bake_stats.meshes_stored;
    report->textures_in = bake_stats.textures_in;
    report->textures_stored = bake_stats.textures_stored;
  }
  if (!contents) return std::nullopt;
  // The contents hold everything the models gave: freeing the models, and each blob of the
  // contents as it is written, keeps a large mesh in memory about once at the peak.
  std::vector<ImportedModel>().swap(models);
  std::vector<std::uint8_t> bytes = pack::write_pack(std::move(*contents));

  // The compiler's own output goes through the same verifier the player uses: a pack that
  // would be refused at load time is a compiler bug and must not be written.
  clock.start("write");
  const pack::ReadResult check = pack::read_pack(bytes);
  if (const auto* failure = std::get_if<pack::ReadFailure>(&check)) {
    diags.error(Code::Internal, {options.output.string(), 0, 0},
                "the baked pack fails verification (" + pack::describe(*failure) + ")");
    return std::nullopt;
  }
  if (!check_output_is_not_input(options.output, inputs, diags)) return std::nullopt;
  if (options.warnings_are_errors &&
      std::any_of(diags.items().begin(), diags.items().end(),
                  [](const Diagnostic& d) {
                    // A damaged or unusable import cache (W0520, W0521) says nothing about the
                    // scene, and the pack is the same without it: it must not fail a build.
                    return d.severity == Severity::Warning && info(d.code).category != Category::Io;
                  })) {
    return std::nullopt;  // main says why; nothing is written
  }
  // main() writes the report after the compile, whatever its outcome; refusing a report path
  // that names an input here keeps the pack unwritten too.
  if (!options.report.empty() && !check_output_is_not_input(options.report, inputs, diags)) return std::nullopt;
  // The pack and, with -MD, its depfile: both written or neither changed.
  if (!write_pack_and_depfile(options.output, bytes, options.depfile, inputs, diags)) return std::nullopt;
  filler.f = [&, size = bytes.size()] { fill_report(size); };
  return bytes;
}

}  // namespace diorama
