// Shared by authoring_test.cpp and warnings_test.cpp: compile a scene written in the test and
// look at the pack and the diagnostics.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "compiler/compile.h"
#include "pack/pack_reader.h"
#include "test_util.h"

namespace diorama::authoring {

struct Compiled {
  Diagnostics diags;
  std::optional<std::vector<std::uint8_t>> bytes;
  std::string messages() const {
    std::string s;
    for (const Diagnostic& d : diags.items()) s += format(d) + "\n";
    return s;
  }
  // The diagnostics with this code, formatted ("s.yaml:3:5: warning[W0120]: ...").
  std::vector<std::string> with(Code code) const {
    std::vector<std::string> out;
    for (const Diagnostic& d : diags.items())
      if (d.code == code) out.push_back(format(d));
    return out;
  }
  std::size_t warnings() const {
    std::size_t n = 0;
    for (const Diagnostic& d : diags.items()) n += d.severity == Severity::Warning;
    return n;
  }
  pack::PackView view() const {
    const auto r = pack::read_pack(*bytes);
    EXPECT_TRUE(std::holds_alternative<pack::PackView>(r));
    return std::get<pack::PackView>(r);
  }
};

// Writes `text` as s.yaml in `dir` and compiles it (or `input` when given) to out.pack.
inline Compiled compile_scene(const testing::TempDir& dir, const std::string& text, CompileOptions options = {}) {
  Compiled c;
  if (options.input.empty()) options.input = dir.write("s.yaml", text);
  options.output = dir / "out.pack";
  c.bytes = compile(options, c.diags);
  return c;
}

inline bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// A material or entity record by name.
template <class R>
const R* named(const pack::PackView& v, const std::vector<R>& records, const std::string& name) {
  for (const R& r : records)
    if (v.str(r.name) == name) return &r;
  return nullptr;
}

}  // namespace diorama::authoring
