// The summary `diorama-compile` prints after a compile and for `--info PACK`: sections,
// record counts, sizes and what deduplication saved.
#pragma once

#include <cstdint>
#include <string>

#include "pack/pack_contents.h"

namespace diorama {

struct PackSummary {
  std::uint64_t bytes = 0;  // the whole file
  std::uint64_t meshes = 0, textures = 0, materials = 0, entities = 0, models = 0, parts = 0;
  std::uint64_t cameras = 0, lights = 0, animators = 0, keyframes = 0;
  std::uint64_t triangles = 0, vertices = 0;
  std::uint64_t vertex_bytes = 0, index_bytes = 0, texel_bytes = 0;
  // Bytes that storing every reference to a mesh (by a part) or to a texture (by a material
  // or the sky) separately would have added: what sharing saved.
  std::uint64_t dedup_saved_bytes = 0;
  std::uint64_t shared_meshes = 0;    // meshes referenced more than once
  std::uint64_t shared_textures = 0;  // textures referenced more than once
  // What pack format 2.0 added: Unlit materials, materials with any emissive component above
  // zero, and entities without a model (pivots and groups).
  std::uint64_t unlit_materials = 0, emissive_materials = 0, entities_without_model = 0;
  // What pack format 3.0 added: vertex streams, and the records posing reads.
  std::uint64_t streams = 0, morph_targets = 0, vertex_frames = 0, nodes = 0, skins = 0, clips = 0, tags = 0;
  // Vertex cache order (compiler/import/mesh_optimize.h, a FIFO of kVertexCacheSize vertices):
  // vertices the cache transforms drawing every mesh's stored indices; / triangles = ACMR.
  std::uint64_t cache_misses = 0;
  // The same for the order the importers gave, before the compiler optimised it. The pack
  // does not keep that order, so only the compile that made the pack knows it (it sets this
  // from its CompileReport); -1: unknown, as for --info PACK. Counts every imported mesh, so
  // a mesh the pack stores once for two models counts twice here, as it does not above.
  std::int64_t imported_cache_misses = -1;
  std::uint64_t imported_triangles = 0;
};

PackSummary summarize(const pack::PackView& view);

// Human-readable, several lines, ending in a newline.
std::string summary_text(const pack::PackView& view, const PackSummary& summary);
// One JSON object with at least the keys meshes, textures, materials, entities and bytes.
std::string summary_json(const pack::PackView& view, const PackSummary& summary);

}  // namespace diorama
