// The machine-readable shapes of a diagnostics list, beside the text of diagnostics.h's
// format(): GCC's -fdiagnostics-format=json and SARIF 2.1.0. Pure functions of the list; only
// main() prints them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "compiler/base/diagnostics.h"

namespace diorama {

enum class DiagnosticsFormat { Text, Json, Sarif };

// "text", "json", "sarif" (what --diagnostics-format takes); nullopt for anything else.
std::optional<DiagnosticsFormat> parse_diagnostics_format(std::string_view name);

// GCC's JSON shape: one array holding an object per diagnostic,
//   {"kind": "error"|"warning"|"note", "message": "...", "code": "E0104",
//    "locations": [{"caret": {"file": "scene.yaml", "line": 3, "column": 5}}],
//    "children": [...notes...], "column-origin": 1}
// A note explains the diagnostic before it, so it becomes one of its "children", as GCC
// nests its notes; a note with nothing before it stands alone. "line" and "column" are left
// out when unknown (0), and "locations" is empty when the diagnostic has no file. Columns
// count bytes from 1. "code" takes the place of GCC's "option": the stable code of
// docs/diagnostics.md. Text that is not UTF-8 has each bad byte replaced by U+FFFD.
std::string format_json(const std::vector<Diagnostic>& items);

struct SarifTool {
  std::string_view name;     // "diorama-compile"
  std::string_view version;  // the project's version
  // The folder relative paths are relative to (the working directory the compile ran in);
  // it becomes run.originalUriBaseIds["SRCROOT"]. Empty: relative URIs without a base.
  std::filesystem::path base_dir;
};

// A SARIF 2.1.0 log with one run: the tool with a rule (id, shortDescription from the
// code's summary, defaultConfiguration.level) for each code the list uses, and a result per
// error or warning (ruleId, ruleIndex, level, message.text, locations[].physicalLocation with
// artifactLocation.uri and region.startLine/startColumn when known). Notes become the
// relatedLocations of the result before them. An absolute path is a file:// URI, a relative
// one a relative reference with uriBaseId "SRCROOT"; both percent-encoded (RFC 3986).
std::string format_sarif(const std::vector<Diagnostic>& items, const SarifTool& tool);

// `path` as a URI reference: its bytes percent-encoded but for RFC 3986's unreserved
// characters and '/', with "file://" in front when it is absolute.
std::string path_uri(const std::filesystem::path& path);

}  // namespace diorama
