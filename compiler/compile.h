// The compiler pipeline: load → validate → import → bake → write. Each stage is a free
// function over plain structs; compile() runs them in order and is all main() calls.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "compiler/base/diagnostics.h"
#include "compiler/image/image.h"
#include "compiler/bake/bake.h"
#include "compiler/import/import.h"
#include "compiler/scene/scene.h"
#include "compiler/scene/scene_stages.h"
#include "pack/pack_contents.h"

namespace diorama {

struct CompileOptions {
  std::filesystem::path input;   // a scene file (.yaml, .yml, .json) or a model file
  std::filesystem::path output;  // the pack to write
  SceneLimits scene_limits;
  ImageLimits image_limits;
  std::uint64_t max_file_bytes = 256ull << 20;  // any one referenced file
  std::size_t max_json_depth = 64;              // glTF JSON nesting
  // --werror: a compile that reports any warning (one the scene does not ignore) fails and
  // writes nothing, so CI can insist on a clean scene.
  bool warnings_are_errors = false;
  // --frame-margin, --view-direction: how the automatic camera (a model file's, or a scene's
  // without cameras) frames the scene; cameras the scene defines are not affected.
  CameraFraming framing;
};

// True when `path` names a scene file (.yaml, .yml, .json). Anything else is taken for a
// model, so an unsupported model format is reported as one (E0300) rather than as a
// scene that fails to parse.
bool is_scene_file(const std::filesystem::path& path);

// compiler/bake/bake.cpp: turns the validated scene and its imported models (one per
// scene.models entry, same order) into pack records. Stores identical meshes and identical
// textures (same baked bytes and sampler settings) once. Reads and decodes the scene's
// textures and sky images. Returns nullopt when an error was reported.
std::optional<pack::PackContents> bake(const SceneDesc& scene, const std::vector<ImportedModel>& models,
                                       const PathPolicy& policy, const ImageLimits& limits,
                                       Diagnostics& diags);

// Runs the whole pipeline and writes the pack atomically. Returns the written pack's bytes
// (for the caller's summary) or nullopt when an error was reported; the previous file at
// options.output is untouched on failure.
std::optional<std::vector<std::uint8_t>> compile(const CompileOptions& options, Diagnostics& diags);

}  // namespace diorama
