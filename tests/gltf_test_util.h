// Helpers shared by the glTF import tests (gltf_import_test.cpp, gltf_corpus_test.cpp):
// importing one file under a scene folder and reading what the import reported.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "compiler/import/import.h"
#include "tests/test_util.h"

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

// Hand-built documents (gltf_import_test.cpp, gltf_motion_test.cpp).
using Json = nlohmann::json;

inline void write_text(const fs::path& p, std::string_view text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

// A test's folder with a scene/ folder inside, so files beside scene/ are "outside".
class TempDir {
 public:
  TempDir() { fs::create_directories(scene()); }
  const fs::path& root() const { return dir_.path(); }
  fs::path scene() const { return dir_.path() / "scene"; }

 private:
  testing::TempDir dir_;
};

inline std::string base64(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i], b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0,
                        b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = b0 << 16 | b1 << 8 | b2;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

// Builds small glTF documents whose single buffer is a base64 data URI.
class Builder {
 public:
  Builder() { doc_ = {{"asset", {{"version", "2.0"}}}}; }
  Json& doc() { return doc_; }

  template <class T>
  int accessor(const std::vector<T>& values, int component_type, std::string type, int count,
               Json extra = Json::object()) {
    while (bin_.size() % 4) bin_.push_back(0);
    const std::size_t offset = bin_.size();
    const auto* p = reinterpret_cast<const std::uint8_t*>(values.data());
    bin_.insert(bin_.end(), p, p + values.size() * sizeof(T));
    doc_["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
    Json a = {{"bufferView", doc_["bufferViews"].size() - 1},
              {"componentType", component_type},
              {"type", type},
              {"count", count}};
    a.update(extra);
    doc_["accessors"].push_back(a);
    return static_cast<int>(doc_["accessors"].size() - 1);
  }
  int positions(const std::vector<float>& xyz) {
    std::vector<float> lo(3, INFINITY), hi(3, -INFINITY);
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], xyz[i]);
      hi[i % 3] = std::max(hi[i % 3], xyz[i]);
    }
    return accessor(xyz, 5126, "VEC3", static_cast<int>(xyz.size() / 3),
                    {{"min", lo}, {"max", hi}});
  }
  // A mesh of one primitive; returns the mesh index.
  int mesh(Json attributes, std::optional<int> indices = {}, std::optional<int> mode = {}) {
    Json p = {{"attributes", attributes}};
    if (indices) p["indices"] = *indices;
    if (mode) p["mode"] = *mode;
    doc_["meshes"].push_back({{"primitives", Json::array({p})}});
    return static_cast<int>(doc_["meshes"].size() - 1);
  }
  int node(Json n) {
    doc_["nodes"].push_back(n);
    return static_cast<int>(doc_["nodes"].size() - 1);
  }
  void scene(std::vector<int> roots) {
    doc_["scenes"] = Json::array({{{"nodes", roots}}});
    doc_["scene"] = 0;
  }
  const std::vector<std::uint8_t>& bin() const { return bin_; }
  std::string text_with_buffer_uri(const std::string& uri) const {
    Json d = doc_;
    d["buffers"] = Json::array({{{"byteLength", bin_.size()}, {"uri", uri}}});
    return d.dump();
  }
  std::string text() const {
    Json d = doc_;
    if (!bin_.empty()) {
      d["buffers"] =
          Json::array({{{"byteLength", bin_.size()},
                        {"uri", "data:application/octet-stream;base64," + base64(bin_)}}});
    }
    return d.dump();
  }

 private:
  Json doc_;
  std::vector<std::uint8_t> bin_;
};

// One triangle placed by one node: the smallest document that imports.
inline Builder triangle() {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int mesh = b.mesh({{"POSITION", pos}});
  b.scene({b.node({{"mesh", mesh}})});
  return b;
}

inline Result import_text(const std::string& text, std::size_t depth = 64) {
  TempDir dir;
  write_text(dir.scene() / "model.gltf", text);
  return import_at(dir.scene() / "model.gltf", dir.scene(), depth);
}


}  // namespace diorama::gltf_test_util
