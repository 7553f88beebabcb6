// Shared by the MD2, MD3 and image format tests: importing a model file through the
// dispatcher as a scene in its folder would, and little-endian byte writers for crafting
// hostile files.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "compiler/import/import.h"
#include "tests/test_util.h"

namespace diorama::testing {

struct QuakeImport {
  Diagnostics diags;
  std::optional<ImportedModel> model;
  std::string messages() const {
    std::string s;
    for (const Diagnostic& d : diags.items()) s += format(d) + "\n";
    return s;
  }
  // The one error's code ("E0303"), or "" when there is not exactly one error.
  std::string error_code() const {
    std::string code;
    int errors = 0;
    for (const Diagnostic& d : diags.items())
      if (d.severity == Severity::Error) ++errors, code = std::string(info(d.code).id);
    return errors == 1 ? code : "";
  }
};

inline QuakeImport import_quake(const std::filesystem::path& dir, const std::string& file, ImportOptions options = {},
                                std::uint64_t max_pixels = 64ull << 20) {
  QuakeImport out;
  SceneDesc scene;
  scene.file = dir / "scene.yaml";
  scene.root = dir;
  ModelDesc model;
  model.name = "m";
  model.file = file;
  model.file_loc = {"scene.yaml", 3, 5};
  model.options = options;
  const PathPolicy policy = policy_for_scene(scene.file);
  ImportContext ctx{policy, ImageLimits{max_pixels, 16384}, 64, model.file_loc, out.diags};
  out.model = import_model(model, scene, ctx);
  return out;
}

// Little-endian writers.
struct Writer {
  std::vector<std::uint8_t> b;
  std::size_t size() const { return b.size(); }
  void u8(std::uint32_t v) { b.push_back(static_cast<std::uint8_t>(v)); }
  void u16(std::uint32_t v) { u8(v & 255), u8(v >> 8 & 255); }
  void u32(std::uint32_t v) { u16(v & 0xFFFF), u16(v >> 16); }
  void s32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  void text(const std::string& s, std::size_t width) {
    for (std::size_t i = 0; i < width; ++i) u8(i < s.size() ? std::uint8_t(s[i]) : 0);
  }
  void put32(std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void put16(std::size_t at, std::uint32_t v) {
    b[at] = static_cast<std::uint8_t>(v);
    b[at + 1] = static_cast<std::uint8_t>(v >> 8);
  }
  std::string str() const { return std::string(b.begin(), b.end()); }
};

}  // namespace diorama::testing
