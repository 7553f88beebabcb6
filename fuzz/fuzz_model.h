// The model importers through their dispatcher (compiler/import/import.h import_model), fed a file in
// the process's scratch folder, as a scene in that folder naming it would. The dispatcher picks
// the importer from the extension and content: glTF (.gltf/.glb) or the OpenMesh pre-pass and
// OpenMesh itself (.obj/.off/.ply/.stl). An OBJ's mtllib names files that are not there (or
// scratch files of other targets), which the importer must refuse like any missing file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "compiler/import/import.h"
#include "fuzz/fuzz_util.h"

namespace diorama::fuzz {

inline void import_model_bytes(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::filesystem::path file = scratch().write(name, data, size);
  if (file.empty()) return;
  SceneDesc scene;
  scene.file = scratch().path() / "scene.yaml";
  scene.root = scratch().path();
  ModelDesc model;
  model.name = "m";
  model.file = name;
  model.file_loc = {"scene.yaml", 1, 1};
  Diagnostics diags;
  PathPolicy policy = policy_for_scene(scene.file);
  policy.max_file_bytes = 16u << 20;
  // Small image limits: a mutated header asking for 64 Mpx would only measure the allocator.
  ImportContext ctx{policy, ImageLimits{1u << 20, 4096}, 64, model.file_loc, diags};
  (void)import_model(model, scene, ctx);
}

}  // namespace diorama::fuzz
