// diorama-compile: parses the command line, runs the pipeline, prints diagnostics and the
// summary, and picks the exit code. Nothing else happens here.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/cli.h"
#include "common/interrupt.h"
#include "common/progress.h"
#include "common/version.h"
#include "compiler/base/diagnostic_format.h"
#include "compiler/compile.h"
#include "compiler/outputs/report.h"
#include "compiler/cache/cache.h"
#include "compiler/pack_info/pack_diff.h"
#include "compiler/pack_info/pack_info.h"
#include "pack/pack_reader.h"

namespace {

using diorama::Category;
using diorama::Code;
using diorama::Diagnostics;

constexpr int kExitOk = 0;
constexpr int kExitInvalid = 1;
constexpr int kExitUsage = 2;
constexpr int kExitIo = 3;
// --diff answers like diff(1): 0 the same, 1 different; so an invalid pack, which is 1 for
// every other command, has a code of its own there.
constexpr int kExitDiffers = 1;
constexpr int kExitDiffInvalid = 4;

constexpr const char* kUsage =
    "usage: diorama-compile SCENE -o PACK [--json] [--quiet] [--werror] [FRAMING] [CACHE] [BUILD]\n"
    "       diorama-compile MODEL -o PACK [--json] [--quiet] [--werror] [FRAMING] [CACHE] [BUILD]\n"
    "       diorama-compile --info PACK [--json]\n"
    "       diorama-compile --diff OLD NEW [--json]\n"
    "       diorama-compile --cache-info | --cache-clear [--cache-dir DIR] [--cache-max-size SIZE]\n"
    "       diorama-compile --help | --version\n";

constexpr const char* kDescription =
    "\n"
    "Compiles a Diorama scene file (YAML or JSON, see docs/scene-format.md) into one binary\n"
    "pack for diorama-play. A model file (.gltf .glb .obj .off .ply .stl .md2 .md3) given in\n"
    "place of a scene compiles as a one-model scene with a camera that frames it.\n"
    "\n";

constexpr const char* kEpilogue =
    "\n"
    "diagnostics are printed to stderr as  path:line:col: error[CODE]: message\n"
    "(codes are listed in docs/diagnostics.md); every problem found is reported.\n"
    "\n"
    "exit status:\n"
    "  0  success\n"
    "  1  invalid input: a scene, model, image or pack that is wrong; a named file that\n"
    "     does not exist or is not a regular file; an output that is an input (E0502);\n"
    "     with --werror, a warning\n"
    "  2  usage error (bad command line)\n"
    "  3  I/O or internal error: a file that exists but cannot be read, the output cannot\n"
    "     be written, out of memory, a compiler bug\n"
    "with --diff, as diff(1): 0 the packs are the same, 1 they differ, 2 usage error,\n"
    "  3 a pack that exists cannot be read, 4 a pack that is missing or invalid\n";

// --diagnostics-format: how diagnostics are printed to stderr (compiler/base/diagnostic_format.h).
using diorama::DiagnosticsFormat;

struct Args {
  std::string input;
  std::string output;
  std::string info;
  std::string diff_old;  // --diff OLD; the positional input is NEW
  bool json = false;
  bool quiet = false;
  bool werror = false;
  bool help = false;
  bool version = false;
  diorama::CameraFraming framing;
  std::string cache_dir;  // --cache-dir; empty: the XDG default main() resolves
  bool no_cache = false;
  std::uint64_t cache_max_bytes = 1ull << 30;
  bool cache_info = false;   // --cache-info
  bool cache_clear = false;  // --cache-clear
  bool md = false;        // -MD
  std::string mf;         // -MF FILE
  std::string report;     // --report FILE.json
  DiagnosticsFormat diagnostics_format = DiagnosticsFormat::Text;
  unsigned jobs = 0;      // -j N; 0: one per hardware thread
};

using diorama::cli::Option;
using diorama::cli::Status;

// The whole command line, one entry per option: a new flag is one add() here, its field in
// Args and, if it reaches the library, one line in run_compile().
diorama::cli::Parser make_parser(Args& a) {
  // Build systems append flags (CFLAGS-style), so a repeated option is not an error: the
  // last value wins, as with GCC.
  diorama::cli::Parser p({.allow_repeats = true, .attached_values = true});
  p.add({.names = {"-o", "--output"}, .value = "PACK", .expects = "a file name",
         .help = "the pack to write; written to a temporary file and renamed, so a failed compile leaves an "
                 "existing PACK untouched. PACK may not be the scene or any file the compile reads, by any "
                 "name (E0502)",
         .handler = diorama::cli::store(a.output, "a file name")});
  p.add({.names = {"--info"}, .value = "PACK", .expects = "a pack file",
         .help = "verify PACK and print a summary of it instead of compiling",
         .handler = diorama::cli::store(a.info, "a pack file")});
  p.add({.names = {"--diff"}, .value = "OLD", .expects = "a pack file",
         .help = "with NEW as the input: verify both packs and print what changed from OLD to NEW (entities, "
                 "cameras, lights, materials, models by name; meshes and textures by content hash; sizes); "
                 "exit 0 when nothing did, 1 when something did",
         .handler = diorama::cli::store(a.diff_old, "a pack file")});
  p.add({.names = {"--json"},
         .help = "print the summary as JSON (keys include meshes, textures, materials, entities, bytes)",
         .handler = diorama::cli::set_true(a.json)});
  p.add({.names = {"-q", "--quiet"}, .help = "print only diagnostics (and no progress line)",
         .handler = diorama::cli::set_true(a.quiet)});
  p.add({.names = {"--werror", "-Werror"},
         .help = "treat warnings as errors: a compile that warns writes nothing and exits 1 (warnings a scene "
                 "ignores do not count)",
         .handler = diorama::cli::set_true(a.werror)});
  p.add({.names = {"--diagnostics-format"}, .value = "FORMAT", .expects = "text, json or sarif",
         .help = "how diagnostics are printed to stderr: text (the default), json or sarif",
         .handler = [&a](std::string_view v) -> Status {
           if (v == "text") a.diagnostics_format = DiagnosticsFormat::Text;
           else if (v == "json") a.diagnostics_format = DiagnosticsFormat::Json;
           else if (v == "sarif") a.diagnostics_format = DiagnosticsFormat::Sarif;
           else return "expected text, json or sarif, got '" + std::string(v) + "'";
           return diorama::Ok{};
         }});
  p.add({.names = {"-j", "--jobs"}, .value = "N", .expects = "a thread count",
         .help = "import models on N threads (default 0: one per hardware thread); the pack does not depend "
                 "on N",
         .handler = [&a](std::string_view v) -> Status {
           auto n = diorama::cli::parse_unsigned(v, 0, 1024);
           if (!n) return n.error();
           a.jobs = static_cast<unsigned>(*n);
           return diorama::Ok{};
         }});
  p.add({.names = {"-h", "--help"}, .help = "print this help", .stops = true,
         .handler = diorama::cli::set_true(a.help)});
  p.add({.names = {"--version"}, .help = "print the version and the pack format version", .stops = true,
         .handler = diorama::cli::set_true(a.version)});

  p.add({.names = {"--frame-margin"}, .value = "M", .expects = "a number greater than 0, such as 1.2",
         .help = "the automatic camera (a model file's, or a scene's without cameras) stands M > 0 times the "
                 "distance at which the scene's bounding sphere fills the vertical field of view (default 1.1)",
         .group = "framing",
         .handler = [&a](std::string_view v) -> Status {
           auto m = diorama::cli::parse_number_in(v, 0.0, std::numeric_limits<double>::infinity(), /*exclusive_min=*/true);
           if (!m) return m.error();
           a.framing.margin = static_cast<float>(*m);
           return diorama::Ok{};
         }});
  p.add({.names = {"--view-direction"}, .value = "X,Y,Z", .expects = "three numbers X,Y,Z, such as -1,-0.5,-1",
         .help = "the way the automatic camera looks, non-zero (default 0,-0.35,-1: from the front, slightly "
                 "above)",
         .group = "framing",
         .handler = [&a](std::string_view v) -> Status {
           auto d = diorama::cli::parse_xyz(v);
           if (!d) return d.error();
           const glm::vec3 dir(static_cast<float>((*d)[0]), static_cast<float>((*d)[1]), static_cast<float>((*d)[2]));
           if (!std::isfinite(dir.x) || !std::isfinite(dir.y) || !std::isfinite(dir.z) || dir == glm::vec3(0.0f))
             return "expected three numbers X,Y,Z, not all 0, such as -1,-0.5,-1, got '" + std::string(v) + "'";
           a.framing.view_direction = dir;
           return diorama::Ok{};
         }});

  p.add({.names = {"--cache-dir"}, .value = "DIR", .expects = "a folder",
         .help = "the import cache's folder (default $XDG_CACHE_HOME/diorama, else ~/.cache/diorama)",
         .group = "import cache", .handler = diorama::cli::store(a.cache_dir, "a folder")});
  p.add({.names = {"--no-cache"}, .help = "neither read nor write the import cache", .group = "import cache",
         .handler = diorama::cli::set_true(a.no_cache)});
  p.add({.names = {"--cache-max-size"}, .value = "SIZE", .expects = "a size such as 1G",
         .help = "the cache's size cap, least recently used entries going first (default 1G; suffixes K, M, G, "
                 "T or KiB, MiB, GiB, TiB)",
         .group = "import cache", .handler = diorama::cli::store_parsed(a.cache_max_bytes, diorama::cli::parse_size)});
  p.add({.names = {"--cache-info"}, .help = "print the import cache's folder, entry count, size and cap instead of compiling",
         .group = "import cache", .handler = diorama::cli::set_true(a.cache_info)});
  p.add({.names = {"--cache-clear"}, .help = "remove every entry of the import cache instead of compiling",
         .group = "import cache", .handler = diorama::cli::set_true(a.cache_clear)});

  p.add({.names = {"-MD"},
         .help = "also write a depfile (Makefile syntax, as GCC's -MD; Ninja's deps = gcc) naming every file "
                 "the compile read: to the -MF file, else to PACK.d",
         .group = "build systems", .handler = diorama::cli::set_true(a.md)});
  p.add({.names = {"-MF"}, .value = "FILE", .expects = "a depfile name",
         .help = "the depfile's name; implies -MD", .group = "build systems",
         .handler = diorama::cli::store(a.mf, "a depfile name")});
  p.add({.names = {"--report"}, .value = "FILE.json", .expects = "a file name",
         .help = "write a JSON report: inputs and their hashes, outputs, stage timings, cache hits and misses, "
                 "dedup figures, warnings (also when the compile fails)",
         .group = "build systems", .handler = diorama::cli::store(a.report, "a file name")});

  p.positional([&a](std::string_view v) -> Status {
    if (!a.input.empty())
      return "more than one input given ('" + a.input + "' and '" + std::string(v) + "')";
    if (v.empty()) return std::string("expected a scene or model file, got ''");
    a.input = std::string(v);
    return diorama::Ok{};
  });
  return p;
}

// The import cache's default folder, from the environment main() read: $XDG_CACHE_HOME/diorama
// when it is set to an absolute path (the XDG base directory spec ignores relative ones), else
// $HOME/.cache/diorama; empty (no caching) when neither is usable.
std::filesystem::path default_cache_dir(const char* xdg_cache_home, const char* home) {
  if (xdg_cache_home && *xdg_cache_home && std::filesystem::path(xdg_cache_home).is_absolute())
    return std::filesystem::path(xdg_cache_home) / "diorama";
  if (home && *home) return std::filesystem::path(home) / ".cache" / "diorama";
  return {};
}

int exit_code_of(const Diagnostics& diags) {
  if (!diags.has_errors()) return kExitOk;
  return diags.worst_category() == Category::Input ? kExitInvalid : kExitIo;
}

// json and sarif print one document (an empty list too, so a CI step always has one to read);
// text prints a line each and a count.
int print_diagnostics_and_exit_code(const Diagnostics& diags, DiagnosticsFormat format = DiagnosticsFormat::Text) {
  if (format == DiagnosticsFormat::Json) {
    std::fputs(diorama::format_json(diags.items()).c_str(), stderr);
  } else if (format == DiagnosticsFormat::Sarif) {
    std::error_code ec;
    const std::filesystem::path cwd = std::filesystem::current_path(ec);
    std::fputs(diorama::format_sarif(diags.items(), {"diorama-compile", diorama::kVersion, ec ? std::filesystem::path() : cwd}).c_str(),
               stderr);
  } else {
    for (const auto& d : diags.items()) std::fprintf(stderr, "%s\n", diorama::format(d).c_str());
    if (diags.error_count() > 1) std::fprintf(stderr, "%zu errors\n", diags.error_count());
  }
  return exit_code_of(diags);
}

int usage_error(const std::string& message) {
  std::fprintf(stderr, "diorama-compile: %s\n%s", message.c_str(), kUsage);
  return kExitUsage;
}

int run_info(const Args& args) {
  Diagnostics diags;
  // Packs can be large; they are read whole (the verifier needs every byte for the checksum).
  const auto bytes = diorama::read_input_file(args.info, diorama::pack::kMaxPackFileBytes, Code::FileRead, diags);
  if (!bytes) return print_diagnostics_and_exit_code(diags);
  const auto result = diorama::pack::read_pack(*bytes);
  if (const auto* failure = std::get_if<diorama::pack::ReadFailure>(&result)) {
    diags.error(Code::PackInvalid, {args.info, 0, 0}, diorama::pack::describe(*failure));
    return print_diagnostics_and_exit_code(diags);
  }
  const auto& view = std::get<diorama::pack::PackView>(result);
  const auto summary = diorama::summarize(view);
  std::fputs((args.json ? diorama::summary_json(view, summary) : diorama::summary_text(view, summary)).c_str(), stdout);
  return kExitOk;
}

// --cache-info, --cache-clear: the folder's figures (after clearing: what was removed).
int run_cache_admin(const Args& args, const std::filesystem::path& dir) {
  if (dir.empty()) {
    std::fprintf(stderr, "diorama-compile: no cache folder: give --cache-dir, or set XDG_CACHE_HOME or HOME\n");
    return kExitUsage;
  }
  const auto result = args.cache_clear ? diorama::cache_clear(dir) : diorama::cache_info(dir, args.cache_max_bytes);
  if (const auto* why = std::get_if<std::string>(&result)) {
    std::fprintf(stderr, "%s: error: %s\n", dir.string().c_str(), why->c_str());
    return kExitIo;
  }
  diorama::CacheInfo info = std::get<diorama::CacheInfo>(result);
  info.max_bytes = args.cache_max_bytes;
  if (args.cache_clear) std::printf("removed %llu entries (%llu bytes) from %s\n",
                                    static_cast<unsigned long long>(info.entries),
                                    static_cast<unsigned long long>(info.bytes), dir.string().c_str());
  else std::fputs(diorama::format_cache_info(info).c_str(), stdout);
  return kExitOk;
}

int run_diff(const Args& args) {
  // Both packs are read and verified before anything is printed; a failure names its file.
  std::vector<std::uint8_t> bytes[2];
  diorama::pack::ReadResult results[2];
  const std::string paths[2] = {args.diff_old, args.input};
  for (int i = 0; i < 2; ++i) {
    Diagnostics diags;
    auto read = diorama::read_input_file(paths[i], diorama::pack::kMaxPackFileBytes, Code::FileRead, diags);
    if (read) {
      bytes[i] = std::move(*read);
      results[i] = diorama::pack::read_pack(bytes[i]);
      if (const auto* failure = std::get_if<diorama::pack::ReadFailure>(&results[i]))
        diags.error(Code::PackInvalid, {paths[i], 0, 0}, diorama::pack::describe(*failure));
    }
    if (print_diagnostics_and_exit_code(diags) != kExitOk)
      return diags.worst_category() == Category::Input ? kExitDiffInvalid : kExitIo;
  }
  const auto diff = diorama::diff_packs(std::get<diorama::pack::PackView>(results[0]),
                                        std::get<diorama::pack::PackView>(results[1]));
  std::fputs((args.json ? diorama::diff_json(diff, paths[0], paths[1]) : diorama::diff_text(diff, paths[0], paths[1])).c_str(),
             stdout);
  return diff.differs() ? kExitDiffers : kExitOk;
}

int run_compile(const Args& args, const std::filesystem::path& cache_dir) {
  diorama::CompileOptions options;
  options.input = args.input;
  options.output = args.output;
  options.warnings_are_errors = args.werror;
  options.framing = args.framing;
  options.cache_dir = cache_dir;
  options.use_cache = !args.no_cache && !cache_dir.empty();
  options.cache_max_bytes = args.cache_max_bytes;
  // -MF names the depfile and implies -MD (this tool has no -M/-MM mode it could go with
  // instead); -MD alone writes PACK.d, the pack's whole name with ".d" appended.
  if (!args.mf.empty()) options.depfile = args.mf;
  else if (args.md) options.depfile = args.output + ".d";
  options.report = args.report;
  options.threads = args.jobs;
  // A progress line on stderr once the compile has run about a second, only on a terminal and
  // never with -q; cleared before anything else is printed.
  diorama::ProgressLine progress(
      !args.quiet && ::isatty(STDERR_FILENO) == 1, [] { return std::chrono::steady_clock::now(); },
      diorama::file_sink(stderr));
  options.progress = [&progress](const diorama::CompileProgress& p) {
    progress.update(p.stage, p.done, p.stage == "import" ? p.total : 0);
  };
  Diagnostics diags;
  diorama::CompileReport report;
  const auto bytes = diorama::compile(options, diags, &report);
  progress.clear();
  int code = exit_code_of(diags);
  const bool werror_refused = !bytes && code == kExitOk && args.werror;
  if (werror_refused) code = kExitInvalid;
  else if (!bytes && code == kExitOk) code = kExitIo;
  if (!options.report.empty()) {
    // Written whatever the outcome, with the exit status it reports; failing to write it is one
    // more error (E0504), printed with the rest, and the I/O exit status.
    const std::string text = diorama::report_json(
        options, report, diags,
        {diorama::kVersion, code, bytes ? std::span<const std::uint8_t>(*bytes) : std::span<const std::uint8_t>()});
    if (!diorama::write_report(options.report, text, options, report, diags)) code = std::max(code, exit_code_of(diags));
  }
  print_diagnostics_and_exit_code(diags, args.diagnostics_format);
  if (werror_refused) {
    std::fprintf(stderr, "diorama-compile: warnings are treated as errors (--werror); %s was not written\n",
                 args.output.c_str());
  }
  if (code != kExitOk) return code;
  if (args.quiet) return kExitOk;
  const auto result = diorama::pack::read_pack(*bytes);  // verified already by compile()
  const auto& view = std::get<diorama::pack::PackView>(result);
  auto summary = diorama::summarize(view);
  // Only the compile knows the order the importers gave; the pack keeps the optimised one.
  summary.imported_cache_misses = static_cast<std::int64_t>(report.imported_cache_misses);
  summary.imported_triangles = report.imported_triangles;
  if (args.json) {
    std::fputs(diorama::summary_json(view, summary).c_str(), stdout);
  } else {
    std::printf("wrote %s\n", args.output.c_str());
    std::fputs(diorama::summary_text(view, summary).c_str(), stdout);
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // SIGINT, SIGTERM and SIGHUP remove the pack's temporary file and end the process by the
  // signal; an existing pack is never touched (common/interrupt.h).
  diorama::interrupt::install();
  Args args;
  const diorama::cli::Parser parser = make_parser(args);
  if (auto parsed = parser.parse(argc, argv); !parsed) return usage_error(diorama::cli::describe(parsed.error()));
  if (args.help) {
    std::printf("%s%s%s%s", kUsage, kDescription, parser.help().c_str(), kEpilogue);
    return kExitOk;
  }
  if (args.version) {
    std::printf("diorama-compile %s (pack format %u.%u)\n", diorama::kVersion, diorama::pack::kVersionMajor,
                diorama::pack::kVersionMinor);
    return kExitOk;
  }
  if (!args.diff_old.empty()) {
    if (args.input.empty()) return usage_error("--diff needs two packs: --diff OLD NEW");
    if (!args.output.empty() || !args.info.empty()) return usage_error("--diff takes only two pack files (and --json)");
    return run_diff(args);
  }
  if (!args.info.empty()) {
    if (!args.input.empty() || !args.output.empty()) return usage_error("--info takes only a pack file");
    return run_info(args);
  }
  if (args.cache_info || args.cache_clear) {
    if (!args.input.empty() || !args.output.empty()) return usage_error("--cache-info and --cache-clear take no scene");
    return run_cache_admin(args, args.cache_dir.empty()
                                     ? default_cache_dir(std::getenv("XDG_CACHE_HOME"), std::getenv("HOME"))
                                     : std::filesystem::path(args.cache_dir));
  }
  if (args.input.empty()) return usage_error("no scene file given");
  if (args.output.empty()) return usage_error("no output given (use -o PACK)");
  // The environment is read here and nowhere else: the library is given the folder.
  const std::filesystem::path cache_dir =
      args.cache_dir.empty() ? default_cache_dir(std::getenv("XDG_CACHE_HOME"), std::getenv("HOME"))
                             : std::filesystem::path(args.cache_dir);
  return run_compile(args, cache_dir);
}
