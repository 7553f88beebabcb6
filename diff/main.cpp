// diorama-diff: parses the command line, reads the two images, compares them, writes the heat
// map and prints the report. The work itself is in image_diff.h and png_io.h.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/cli.h"
#include "common/version.h"
#include "diff/diff_error.h"
#include "diff/image_diff.h"
#include "diff/png_io.h"

namespace {

using diorama::diff::DiffCode;
using diorama::diff::DiffError;
using diorama::diff::Result;

constexpr int kExitMatch = 0;
constexpr int kExitDiffer = 1;

constexpr const char* kUsage =
    "usage: diorama-diff EXPECTED ACTUAL [--max-channel-delta N] [--max-failing-fraction F]\n"
    "                    [--diff OUT.png] [--json]\n"
    "       diorama-diff --help | --version\n"
    "\n"
    "Compares two PNG images pixel by pixel, typically a golden image (EXPECTED) with a frame\n"
    "rendered by diorama-play (ACTUAL), and prints the largest and mean channel difference, how\n"
    "many pixels fail, and the verdict.\n"
    "\n";

constexpr const char* kNotes =
    "\n"
    "Values may also be given as --flag=VALUE.\n"
    "\n"
    "Images are compared as pictures: grey, RGB and palette files are expanded to RGBA (alpha\n"
    "255 where a file has none), so an RGB file and the same picture saved as opaque RGBA\n"
    "match; the report says when alpha differs. Images of different sizes differ, with the\n"
    "reason; that is a verdict, not an error. Errors go to stderr as  path: error[CODE]: message\n"
    "  E0800  bad command line\n"
    "  E0801  an image cannot be read or decoded (missing, not a PNG, truncated, damaged or\n"
    "         forbidden by the PNG specification, 16-bit, too large)\n"
    "  E0802  an output file cannot be written\n"
    "\n"
    "exit status:\n"
    "  0  the images match within the tolerance\n"
    "  1  the images differ\n"
    "  2  error (E0800, E0801, E0802): no verdict was reached\n";

struct Options {
  bool help = false;
  bool version = false;
  std::string expected;
  std::string actual;
  diorama::diff::Tolerance tolerance;
  std::optional<std::string> heat_map;
  bool json = false;
};

DiffError usage(std::string where, std::string message) {
  return {DiffCode::Usage, std::move(where), std::move(message)};
}

bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  if (fs::path(a).lexically_normal() == fs::path(b).lexically_normal()) return true;
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

// Every flag once: parsing and the options part of --help. --help and --version do not end
// the line here: a mistake anywhere on it is still an error.
diorama::cli::Parser make_parser(Options& o, std::vector<std::string>& positional) {
  using diorama::cli::Status;
  diorama::cli::Parser p;
  p.add({.names = {"--max-channel-delta"}, .value = "N", .expects = "N, an integer from 0 to 255",
         .help = "an integer 0..255, default 0: a pixel fails when any of its channels (alpha included) "
                 "differs by more than N",
         .handler = [&o](std::string_view v) -> Status {
           auto n = diorama::cli::parse_unsigned(v, 0, 255);
           if (!n) return "expected an integer from 0 to 255, got '" + std::string(v) + "'";
           o.tolerance.max_channel_delta = static_cast<int>(*n);
           return diorama::Ok{};
         }});
  p.add({.names = {"--max-failing-fraction"}, .value = "F", .expects = "F, a number from 0 to 1",
         .help = "a number 0..1, default 0: the images match when at most F of all pixels fail (exactly F "
                 "passes)",
         .handler = [&o](std::string_view v) -> Status {
           auto f = diorama::cli::parse_number_in(v, 0.0, 1.0);
           if (!f) return "expected a number from 0 to 1 (such as 0.001), got '" + std::string(v) + "'";
           o.tolerance.max_failing_fraction = *f;
           return diorama::Ok{};
         }});
  p.add({.names = {"--diff"}, .value = "OUT.png", .expects = "the PNG file to write the heat map to",
         .help = "write a heat map (written atomically): equal pixels as dimmed grey, differences of 1 to N "
                 "blue, failing pixels (N + 1 and more) yellow to red (255 off); not written when the images "
                 "differ in size, since they cannot be aligned",
         .handler = [&o](std::string_view v) -> Status {
           if (v.empty()) return std::string("needs a file name, got an empty one");
           o.heat_map = std::string(v);
           return diorama::Ok{};
         }});
  p.add({.names = {"--json"},
         .help = "print the report as one JSON object on stdout, errors included ({\"result\": \"error\", "
                 "\"code\": ...}, exit 2)",
         .repeatable = true, .handler = diorama::cli::set_true(o.json)});
  p.add({.names = {"-h", "--help"}, .help = "print this help", .repeatable = true,
         .handler = diorama::cli::set_true(o.help)});
  p.add({.names = {"--version"}, .help = "print the version", .repeatable = true,
         .handler = diorama::cli::set_true(o.version)});
  p.positional([&positional](std::string_view v) -> Status {
    positional.emplace_back(v);
    return diorama::Ok{};
  });
  return p;
}

std::string help_text() {
  Options o;
  std::vector<std::string> positional;
  return kUsage + make_parser(o, positional).help() + kNotes;
}

Result<Options> parse(const std::vector<std::string>& args) {
  Options o;
  std::vector<std::string> positional;
  const diorama::cli::Parser p = make_parser(o, positional);
  if (auto parsed = p.parse(args); !parsed) return usage(parsed.error().flag, parsed.error().message);
  if (o.help || o.version) return o;
  if (positional.size() != 2) {
    std::string got = std::to_string(positional.size());
    for (std::size_t k = 0; k < positional.size(); ++k) got += (k ? ", '" : ": '") + positional[k] + "'";
    return usage("", "expected two images, EXPECTED and ACTUAL; got " + got + " (see --help)");
  }
  o.expected = positional[0];
  o.actual = positional[1];
  if (o.heat_map) {
    for (const std::string* input : {&o.expected, &o.actual}) {
      if (same_file(*o.heat_map, *input))
        return usage("--diff", "the heat map would overwrite the input image '" + *input + "'");
    }
  }
  return o;
}

// --json must hold even when the command line itself is bad, so it is looked for on its own:
// the flag anywhere before a "--".
bool wants_json(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--") return false;
    if (a == "--json") return true;
  }
  return false;
}

// Prints the errors (every one to stderr, and with --json one object on stdout) and returns
// the exit status.
int fail(const std::vector<DiffError>& errors, bool json) {
  for (const DiffError& e : errors) std::fprintf(stderr, "%s\n", diorama::diff::format_error(e).c_str());
  if (json) std::fputs(diorama::diff::errors_json(errors).c_str(), stdout);
  return diorama::diff::exit_status(errors.front().code);
}

int run(const Options& o) {
  const auto expected = diorama::diff::read_png_file(o.expected);
  const auto actual = diorama::diff::read_png_file(o.actual);
  if (!expected || !actual) {
    // Both are reported, so fixing one file does not just reveal the other's problem.
    std::vector<DiffError> errors;
    if (!expected) errors.push_back(expected.error());
    if (!actual) errors.push_back(actual.error());
    return fail(errors, o.json);
  }
  const auto result = diorama::diff::compare(expected->image, actual->image, o.tolerance);
  if (o.heat_map && result.comparable) {
    const auto map = diorama::diff::heat_map(expected->image, actual->image, o.tolerance);
    if (const auto written = diorama::diff::write_png(*o.heat_map, *map); !written)
      return fail({written.error()}, o.json);
  }
  const diorama::diff::ReportPaths paths{o.expected, o.actual, o.heat_map.value_or("")};
  const diorama::diff::ReportFormats formats{expected->format, actual->format};
  const std::string report = o.json ? diorama::diff::result_json(result, paths, formats)
                                    : diorama::diff::result_text(result, paths, formats);
  std::fputs(report.c_str(), stdout);
  return result.match ? kExitMatch : kExitDiffer;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const bool json = wants_json(args);
  const auto options = parse(args);
  if (!options) return fail({options.error()}, json);
  if (options->help) {
    if (json)
      std::fputs(("{\n  \"result\": \"help\",\n  \"help\": " + diorama::diff::json_quote(help_text()) + "\n}\n").c_str(), stdout);
    else
      std::fputs(help_text().c_str(), stdout);
    return kExitMatch;
  }
  if (options->version) {
    if (json)
      std::fputs("{\n  \"result\": \"version\",\n  \"version\": \"" DIORAMA_VERSION_STRING "\"\n}\n", stdout);
    else
      std::fputs("diorama-diff " DIORAMA_VERSION_STRING "\n", stdout);
    return kExitMatch;
  }
  return run(*options);
}
