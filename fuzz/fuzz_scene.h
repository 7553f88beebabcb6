// The scene loader's whole front (compiler/scene/scene_stages.h load_and_validate: read, nesting
// check, YAML or strict JSON parse, schema, parse, semantic checks), fed a file in the
// process's scratch folder. The extension picks the parser, as it does for diorama-compile.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "compiler/scene/scene_stages.h"
#include "fuzz/fuzz_util.h"

namespace diorama::fuzz {

inline void load_scene_bytes(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::filesystem::path file = scratch().write(name, data, size);
  if (file.empty()) return;
  Diagnostics diags;
  (void)load_and_validate(file, SceneLimits{}, diags);
}

}  // namespace diorama::fuzz
