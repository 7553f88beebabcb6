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

// What the content store saw: meshes and textures added (a model's meshes, the scene's
// textures, glTF images in each colour space they are read in, the sky and its lighting) and
// how many records the pack keeps of them.
struct BakeStats {
  std::size_t meshes_in = 0, meshes_stored = 0;
  std::size_t textures_in = 0, textures_stored = 0;
};
// bake() as above, also filling `stats` (as far as baking got). With `cache`
// (compiler/cache/cache.h), the scene's textures and sky images are decoded and mipmapped
// through it.
std::optional<pack::PackContents> bake(const SceneDesc& scene, const std::vector<ImportedModel>& models,
                                       const PathPolicy& policy, const ImageLimits& limits,
                                       Diagnostics& diags, BakeStats& stats, class ImportCache* cache = nullptr);

}  // namespace diorama
