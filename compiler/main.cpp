// diorama-compile: parses the command line, runs the pipeline, prints diagnostics and the
// summary, and picks the exit code. Nothing else happens here.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "common/interrupt.h"
#include "compiler/compile.h"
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

constexpr const char* kUsage =
    "usage: diorama-compile SCENE -o PACK [--json] [--quiet] [--werror] [FRAMING]\n"
    "       diorama-compile MODEL -o PACK [--json] [--quiet] [--werror] [FRAMING]\n"
    "       diorama-compile --info PACK [--json]\n"
    "       diorama-compile --help | --version\n";

constexpr const char* kHelp =
    "\n"
    "Compiles a Diorama scene file (YAML or JSON, see docs/scene-format.md) into one binary\n"
    "pack for diorama-play. A model file (.gltf .glb .obj .off .ply .stl .md2 .md3) given in\n"
    "place of a scene compiles as a one-model scene with a camera that frames it.\n"
    "\n"
    "options:\n"
    "  -o, --output PACK   the pack to write; written to a temporary file and renamed, so a\n"
    "                      failed compile leaves an existing PACK untouched. PACK may not be\n"
    "                      the scene or any file the compile reads, by any name (E0502)\n"
    "  --info PACK         verify PACK and print a summary of it instead of compiling\n"
    "  --json              print the summary as JSON (keys include meshes, textures,\n"
    "                      materials, entities, bytes)\n"
    "  -q, --quiet         print only diagnostics\n"
    "  --werror, -Werror   treat warnings as errors: a compile that warns writes nothing and\n"
    "                      exits 1 (warnings a scene ignores do not count)\n"
    "  --frame-margin M    FRAMING of the automatic camera (a model file's, or a scene's\n"
    "                      without cameras): M > 0 times the distance at which the scene's\n"
    "                      bounding sphere fills the vertical field of view (default 1.1)\n"
    "  --view-direction X,Y,Z\n"
    "                      FRAMING: the way the automatic camera looks, non-zero (default\n"
    "                      0,-0.35,-1: from the front, slightly above)\n"
    "  -h, --help          print this help\n"
    "  --version           print the version and the pack format version\n"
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
    "     be written, out of memory, a compiler bug\n";

struct Args {
  std::string input;
  std::string output;
  std::string info;
  bool json = false;
  bool quiet = false;
  bool werror = false;
  diorama::CameraFraming framing;
};

// "1.5" as a finite float, the whole text.
bool parse_float(std::string_view text, float& out) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const float v = std::strtof(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return false;
  out = v;
  return true;
}

bool parse_direction(std::string_view text, glm::vec3& out) {
  glm::vec3 v(0.0f);
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = text.find(',');
    if ((i < 2) == (comma == std::string_view::npos)) return false;
    if (!parse_float(text.substr(0, comma), v[i])) return false;
    text = i < 2 ? text.substr(comma + 1) : std::string_view();
  }
  if (v == glm::vec3(0.0f)) return false;
  out = v;
  return true;
}

int print_diagnostics_and_exit_code(const Diagnostics& diags) {
  for (const auto& d : diags.items()) std::fprintf(stderr, "%s\n", diorama::format(d).c_str());
  if (!diags.has_errors()) return kExitOk;
  if (diags.error_count() > 1) std::fprintf(stderr, "%zu errors\n", diags.error_count());
  return diags.worst_category() == Category::Input ? kExitInvalid : kExitIo;
}

int usage_error(const std::string& message) {
  std::fprintf(stderr, "diorama-compile: %s\n%s", message.c_str(), kUsage);
  return kExitUsage;
}

int run_info(const Args& args) {
  Diagnostics diags;
  // Packs can be large; they are read whole (the verifier needs every byte for the checksum).
  const auto bytes = diorama::read_input_file(args.info, 8ull << 30, Code::FileRead, diags);
  if (!bytes) return print_diagnostics_and_exit_code(diags);
  const auto result = diorama::pack::read_pack(*bytes);
  if (const auto* failure = std::get_if<diorama::pack::ReadFailure>(&result)) {
    diags.error(Code::PackInvalid, {args.info, 0, 0},
                std::string(diorama::pack::read_error_name(failure->code)) + " at byte " +
                    std::to_string(failure->offset) + ": " + failure->message);
    return print_diagnostics_and_exit_code(diags);
  }
  const auto& view = std::get<diorama::pack::PackView>(result);
  const auto summary = diorama::summarize(view);
  std::fputs((args.json ? diorama::summary_json(view, summary) : diorama::summary_text(view, summary)).c_str(), stdout);
  return kExitOk;
}

int run_compile(const Args& args) {
  diorama::CompileOptions options;
  options.input = args.input;
  options.output = args.output;
  options.warnings_are_errors = args.werror;
  options.framing = args.framing;
  Diagnostics diags;
  const auto bytes = diorama::compile(options, diags);
  const int code = print_diagnostics_and_exit_code(diags);
  if (!bytes && code == kExitOk && args.werror) {
    std::fprintf(stderr, "diorama-compile: warnings are treated as errors (--werror); %s was not written\n",
                 args.output.c_str());
    return kExitInvalid;
  }
  if (!bytes || code != kExitOk) return code == kExitOk ? kExitIo : code;
  if (args.quiet) return kExitOk;
  const auto result = diorama::pack::read_pack(*bytes);  // verified already by compile()
  const auto& view = std::get<diorama::pack::PackView>(result);
  const auto summary = diorama::summarize(view);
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
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](std::string& into) {
      if (i + 1 >= argc) return false;
      into = argv[++i];
      return true;
    };
    if (a == "-h" || a == "--help") {
      std::printf("%s%s", kUsage, kHelp);
      return kExitOk;
    } else if (a == "--version") {
      std::printf("diorama-compile 0.1.0 (pack format %u.%u)\n", diorama::pack::kVersionMajor,
                  diorama::pack::kVersionMinor);
      return kExitOk;
    } else if (a == "-o" || a == "--output") {
      if (!value(args.output)) return usage_error("-o needs a file name");
    } else if (a == "--info") {
      if (!value(args.info)) return usage_error("--info needs a pack file");
    } else if (a == "--json") {
      args.json = true;
    } else if (a == "-q" || a == "--quiet") {
      args.quiet = true;
    } else if (a == "--werror" || a == "-Werror") {
      args.werror = true;
    } else if (a == "--frame-margin") {
      std::string v;
      if (!value(v) || !parse_float(v, args.framing.margin) || !(args.framing.margin > 0.0f))
        return usage_error("--frame-margin needs a number greater than 0, such as 1.2");
    } else if (a == "--view-direction") {
      std::string v;
      if (!value(v) || !parse_direction(v, args.framing.view_direction))
        return usage_error("--view-direction needs three numbers X,Y,Z, not all 0, such as -1,-0.5,-1");
    } else if (a.size() > 1 && a[0] == '-') {
      return usage_error("unknown option '" + std::string(a) + "'");
    } else if (args.input.empty()) {
      args.input = a;
    } else {
      return usage_error("more than one input given ('" + args.input + "' and '" + std::string(a) + "')");
    }
  }
  if (!args.info.empty()) {
    if (!args.input.empty() || !args.output.empty()) return usage_error("--info takes only a pack file");
    return run_info(args);
  }
  if (args.input.empty()) return usage_error("no scene file given");
  if (args.output.empty()) return usage_error("no output given (use -o PACK)");
  return run_compile(args);
}
