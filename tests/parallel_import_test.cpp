// Models import in parallel (compiler/compile.cpp import_models): the pack's bytes and the
// diagnostics must not depend on how many threads did the work, and progress is reported
// from the compiling thread only.
#include <gtest/gtest.h>

#include <thread>

#include "compiler/compile.h"
#include "test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string messages(const Diagnostics& d) {
  std::string s;
  for (const auto& item : d.items()) s += format(item) + "\n";
  return s;
}

struct Compiled {
  std::optional<std::vector<std::uint8_t>> bytes;
  std::string diagnostics;
};

Compiled compile_with(const fs::path& scene, const fs::path& out, unsigned threads,
                      std::function<void(const CompileProgress&)> progress = {}) {
  CompileOptions o;
  o.input = scene;
  o.output = out;
  o.threads = threads;
  o.use_cache = false;
  o.progress = std::move(progress);
  Diagnostics diags;
  Compiled c;
  c.bytes = compile(o, diags);
  c.diagnostics = messages(diags);
  return c;
}

// Three model formats and a glTF with buffers and images: each a different importer.
TEST(ParallelImport, PackBytesDoNotDependOnTheThreadCount) {
  TempDir tmp;
  const fs::path scene = testing::source_dir() / "scenes" / "characters.yaml";
  const Compiled one = compile_with(scene, tmp / "one.pack", 1);
  ASSERT_TRUE(one.bytes) << one.diagnostics;
  for (const unsigned threads : {2u, 4u, 0u}) {
    const Compiled many = compile_with(scene, tmp / "many.pack", threads);
    ASSERT_TRUE(many.bytes) << many.diagnostics;
    EXPECT_EQ(*many.bytes, *one.bytes) << threads << " threads";
    EXPECT_EQ(many.diagnostics, one.diagnostics) << threads << " threads";
  }
}

// Every model broken in its own way: the errors come in the scene's model order, whichever
// thread finished first.
TEST(ParallelImport, DiagnosticsComeInModelOrder) {
  TempDir tmp;
  tmp.write("a.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
  tmp.write("b.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  tmp.write("c.stl", "solid x\nfacet normal 0 0 1\n");
  tmp.write("d.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [{}]}");
  std::string models, entities;
  for (const char* name : {"a.obj", "b.off", "c.stl", "d.gltf"}) {
    const std::string id(1, name[0]);
    models += "  " + id + ":\n    file: " + name + "\n";
    entities += "  e" + id + ":\n    model: " + id + "\n";
  }
  const fs::path scene = tmp.write("scene.yaml", "models:\n" + models + "entities:\n" + entities);
  const Compiled one = compile_with(scene, tmp / "out.pack", 1);
  ASSERT_FALSE(one.bytes);
  // Each file is named, in order.
  std::size_t at = 0;
  for (const char* name : {"a.obj", "b.off", "c.stl", "d.gltf"}) {
    const std::size_t found = one.diagnostics.find(name, at);
    ASSERT_NE(found, std::string::npos) << name << " after byte " << at << " in\n" << one.diagnostics;
    at = found;
  }
  for (int run = 0; run < 5; ++run) {
    const Compiled many = compile_with(scene, tmp / "out.pack", 4);
    EXPECT_FALSE(many.bytes);
    EXPECT_EQ(many.diagnostics, one.diagnostics);
  }
  EXPECT_FALSE(fs::exists(tmp / "out.pack"));
}

TEST(ParallelImport, ProgressComesFromTheCompilingThreadAndCountsUp) {
  TempDir tmp;
  const std::thread::id me = std::this_thread::get_id();
  std::vector<CompileProgress> seen;
  bool other_thread = false;
  const Compiled c = compile_with(testing::source_dir() / "scenes" / "characters.yaml", tmp / "out.pack", 4,
                                  [&](const CompileProgress& p) {
                                    other_thread |= std::this_thread::get_id() != me;
                                    seen.push_back(p);
                                  });
  ASSERT_TRUE(c.bytes) << c.diagnostics;
  EXPECT_FALSE(other_thread);
  std::vector<std::string> stages;
  std::size_t last_done = 0, total = 0;
  for (const CompileProgress& p : seen) {
    if (stages.empty() || stages.back() != p.stage) stages.emplace_back(p.stage);
    if (p.stage == "import") {
      EXPECT_GE(p.done, last_done);
      last_done = p.done;
      total = p.total;
    }
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"load", "import", "bake", "write"}));
  EXPECT_GE(total, 3u);
  EXPECT_EQ(last_done, total);  // the last import report says every model is done
}

}  // namespace
}  // namespace diorama
