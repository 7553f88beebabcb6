#include "compiler/base/diagnostic_format.h"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace diorama {

namespace {

using nlohmann::json;

std::string_view kind_name(Severity s) {
  switch (s) {
    case Severity::Error: return "error";
    case Severity::Warning: return "warning";
    case Severity::Note: return "note";
  }
  return "error";
}

// Diagnostic text carries file names and scene text, either of which may be any bytes.
std::string dump(const json& j) { return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n"; }

json gcc_object(const Diagnostic& d) {
  json loc = json::array();
  if (!d.loc.file.empty()) {
    json caret = {{"file", d.loc.file}};
    if (d.loc.line > 0) caret["line"] = d.loc.line;
    if (d.loc.line > 0 && d.loc.column > 0) caret["column"] = d.loc.column;
    loc.push_back({{"caret", caret}});
  }
  json o = {{"kind", kind_name(d.severity)}, {"message", d.message}, {"locations", loc}, {"column-origin", 1}};
  if (d.severity != Severity::Note) {
    o["code"] = info(d.code).id;
    o["children"] = json::array();
  }
  return o;
}

json physical_location(const SourceLoc& loc) {
  json artifact = {{"uri", path_uri(loc.file)}};
  if (!std::filesystem::path(loc.file).is_absolute()) artifact["uriBaseId"] = "SRCROOT";
  json physical = {{"artifactLocation", artifact}};
  if (loc.line > 0) {
    json region = {{"startLine", loc.line}};
    if (loc.column > 0) region["startColumn"] = loc.column;
    physical["region"] = region;
  }
  return physical;
}

}  // namespace

std::optional<DiagnosticsFormat> parse_diagnostics_format(std::string_view name) {
  if (name == "text") return DiagnosticsFormat::Text;
  if (name == "json") return DiagnosticsFormat::Json;
  if (name == "sarif") return DiagnosticsFormat::Sarif;
  return std::nullopt;
}

std::string format_json(const std::vector<Diagnostic>& items) {
  json out = json::array();
  bool parent = false;  // the last element of `out` can take notes
  for (const Diagnostic& d : items) {
    if (d.severity == Severity::Note && parent) {
      out.back()["children"].push_back(gcc_object(d));
      continue;
    }
    out.push_back(gcc_object(d));
    parent = d.severity != Severity::Note;
  }
  return dump(out);
}

std::string path_uri(const std::filesystem::path& path) {
  const std::string& s = path.native();
  std::string out = path.is_absolute() ? "file://" : "";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    const bool unreserved = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                            c == '-' || c == '.' || c == '_' || c == '~' || c == '/';
    if (unreserved) {
      out += ch;
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

std::string format_sarif(const std::vector<Diagnostic>& items, const SarifTool& tool) {
  std::vector<Code> used;
  for (const Diagnostic& d : items) {
    if (d.severity != Severity::Note && std::find(used.begin(), used.end(), d.code) == used.end()) used.push_back(d.code);
  }
  json rules = json::array();
  for (const Code c : used) {
    const CodeInfo& ci = info(c);
    const bool warning = !ci.id.empty() && ci.id.front() == 'W';
    rules.push_back({{"id", ci.id},
                     {"shortDescription", {{"text", ci.summary}}},
                     {"defaultConfiguration", {{"level", warning ? "warning" : "error"}}}});
  }
  json results = json::array();
  for (const Diagnostic& d : items) {
    if (d.severity == Severity::Note) {
      if (results.empty() || d.loc.file.empty()) continue;  // a note explains a result; without one, or a place, it has nowhere to go
      json& related = results.back()["relatedLocations"];
      if (related.is_null()) related = json::array();
      related.push_back({{"id", related.size()}, {"physicalLocation", physical_location(d.loc)},
                         {"message", {{"text", d.message}}}});
      continue;
    }
    const auto index = std::find(used.begin(), used.end(), d.code) - used.begin();
    json r = {{"ruleId", info(d.code).id},
              {"ruleIndex", index},
              {"level", kind_name(d.severity)},
              {"message", {{"text", d.message}}},
              {"locations", json::array()}};
    if (!d.loc.file.empty()) r["locations"].push_back({{"physicalLocation", physical_location(d.loc)}});
    results.push_back(std::move(r));
  }
  json run = {{"tool", {{"driver", {{"name", tool.name}, {"version", tool.version}, {"rules", rules}}}}},
              {"results", results}};
  if (!tool.base_dir.empty()) {
    std::string base = path_uri(tool.base_dir);
    if (base.empty() || base.back() != '/') base += '/';  // a base URI names a folder with its slash
    run["originalUriBaseIds"] = {{"SRCROOT", {{"uri", base}}}};
  }
  json log = {{"$schema", "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json"},
              {"version", "2.1.0"},
              {"runs", json::array({run})}};
  return dump(log);
}

}  // namespace diorama
