#include "compiler/outputs/report.h"

#include <nlohmann/json.hpp>

#include "common/atomic_write.h"
#include "compiler/base/paths.h"

namespace diorama {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string_view severity_name(Severity s) {
  switch (s) {
    case Severity::Error: return "error";
    case Severity::Warning: return "warning";
    case Severity::Note: return "note";
  }
  return "error";
}

json path_or_null(const fs::path& p) { return p.empty() ? json(nullptr) : json(p.string()); }

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec1, ec2;
  if (fs::equivalent(a, b, ec1)) return true;
  return fs::weakly_canonical(a, ec1) == fs::weakly_canonical(b, ec2) && !ec1 && !ec2;
}

}  // namespace

std::string report_json(const CompileOptions& options, const CompileReport& report, const Diagnostics& diags,
                        const ReportRun& run) {
  json inputs = json::array();
  for (const CompileReport::Input& in : report.inputs) {
    inputs.push_back({{"path", in.path.string()}, {"size", in.size},
                      {"xxh3_128", in.xxh3_128.empty() ? json(nullptr) : json(in.xxh3_128)}});
  }
  const bool written = !run.pack.empty();
  json pack = {{"path", options.output.string()}, {"written", written}};
  if (written) {
    pack["size"] = run.pack.size();
    pack["xxh3_128"] = content_hash_hex(run.pack);
  }
  json outputs = {{"pack", pack},
                  {"depfile", written ? path_or_null(options.depfile) : json(nullptr)}};
  json stages = json::array();
  double total = 0.0;
  for (const CompileReport::Stage& s : report.stages) {
    stages.push_back({{"name", s.name}, {"seconds", s.seconds}});
    total += s.seconds;
  }
  const bool cache_on = options.use_cache && !options.cache_dir.empty();
  json cache = {{"enabled", cache_on},
                {"dir", cache_on ? json(options.cache_dir.string()) : json(nullptr)},
                {"hits", report.cache_hits},
                {"misses", report.cache_misses},
                {"warnings", report.cache_warnings}};
  json dedup = {{"meshes_in", report.meshes_in}, {"meshes_stored", report.meshes_stored},
                {"textures_in", report.textures_in}, {"textures_stored", report.textures_stored}};
  json diagnostics = json::array();
  std::size_t warnings = 0;
  for (const Diagnostic& d : diags.items()) {
    if (d.severity == Severity::Warning) ++warnings;
    json o = {{"severity", severity_name(d.severity)}, {"file", d.loc.file}, {"line", d.loc.line},
              {"column", d.loc.column}, {"message", d.message}, {"text", format(d)}};
    // A note belongs to the diagnostic before it and has no code of its own.
    o["code"] = d.severity == Severity::Note ? json(nullptr) : json(info(d.code).id);
    diagnostics.push_back(std::move(o));
  }
  json out = {{"report_version", kReportVersion},
              {"tool", {{"name", "diorama-compile"}, {"version", run.tool_version}}},
              {"exit_status", run.exit_status},
              {"success", written && !diags.has_errors()},
              {"scene", options.input.string()},
              {"inputs", inputs},
              {"outputs", outputs},
              {"stages", stages},
              {"seconds", total},
              {"cache", cache},
              {"dedup", dedup},
              {"errors", diags.error_count()},
              {"warnings", warnings},
              {"diagnostics", diagnostics}};
  return out.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

bool write_report(const fs::path& path, std::string_view text, const CompileOptions& options,
                  const CompileReport& report, Diagnostics& diags) {
  for (const CompileReport::Input& in : report.inputs) {
    if (same_file(path, in.path)) {
      diags.error(Code::OutputIsInput, {path.string(), 0, 0},
                  "refusing to write the report over '" + in.path.string() +
                      "', which this compile reads (choose another --report path)");
      return false;
    }
  }
  for (const fs::path* other : {&options.output, &options.depfile}) {
    if (!other->empty() && same_file(path, *other)) {
      diags.error(Code::OutputIsInput, {path.string(), 0, 0},
                  "the report would replace '" + other->string() + "', another output of this compile");
      return false;
    }
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    diags.error(Code::ReportWrite, {path.string(), 0, 0}, "is a directory");
    return false;
  }
  const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  if (auto written = write_file_atomically(path, bytes); !written) {
    diags.error(Code::ReportWrite, {path.string(), 0, 0}, written.error());
    return false;
  }
  return true;
}

}  // namespace diorama
