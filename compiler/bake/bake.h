// The bake stage: the validated scene and its imported models into the pack's records.
#pragma once

#include <optional>
#include <vector>

#include "compiler/base/diagnostics.h"
#include "compiler/base/paths.h"
#include "compiler/image/image.h"
#include "compiler/import/import.h"
#include "compiler/scene/scene.h"
#include "pack/pack_contents.h"

namespace diorama {

// Turns the validated scene and its imported models (one per scene.models entry, same order)
// into pack records. Stores identical meshes and identical textures (same baked bytes and
// sampler settings) once. Reads and decodes the scene's textures and sky images. Returns
// nullopt when an error was reported.
std::optional<pack::PackContents> bake(const SceneDesc& scene, const std::vector<ImportedModel>& models,
                                       const PathPolicy& policy, const ImageLimits& limits,
                                       Diagnostics& diags);

}  // namespace diorama
