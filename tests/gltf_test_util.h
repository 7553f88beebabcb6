// Helpers shared by the glTF import tests (gltf_import_test.cpp, gltf_corpus_test.cpp):
// importing one file under a scene folder and reading what the import reported.
#pragma once

#include <algorithm>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "compiler/import.h"

namespace diorama::gltf_test_util {

namespace fs = std::filesystem;

// Third-party models: the glTF-Validator corpus and the Khronos samples.
inline const fs::path kAssets = DIORAMA_SHARED_ASSETS;

struct Result {
  std::optional<ImportedModel> model;
  Diagnostics diags;

  std::string text() const {
    std::string out;
    for (const Diagnostic& d : diags.items()) out += "  " + format(d) + "\n";
    return out.empty() ? "  (no diagnostics)\n" : out;
  }
  bool only_errors_in(std::initializer_list<Code> codes) const {
    for (const Diagnostic& d : diags.items()) {
      if (d.severity != Severity::Error) continue;
      if (std::find(codes.begin(), codes.end(), d.code) == codes.end()) return false;
    }
    return true;
  }
  bool message_contains(std::string_view s) const {
    return std::any_of(diags.items().begin(), diags.items().end(),
                       [&](const Diagnostic& d) { return d.message.find(s) != std::string::npos; });
  }
};

inline Result import_at(const fs::path& file, const fs::path& root, std::size_t depth = 64) {
  Result r;
  const PathPolicy policy{fs::canonical(root)};
  const ResolvedFile resolved{fs::canonical(file), fs::file_size(file)};
  ImportContext ctx{policy, ImageLimits{}, depth, SourceLoc{"scene.yaml", 3, 5}, r.diags};
  r.model = import_gltf(resolved, ctx);
  return r;
}

inline Result import_file(const fs::path& file) { return import_at(file, file.parent_path()); }

}  // namespace diorama::gltf_test_util
