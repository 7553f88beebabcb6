// Vertex cache and vertex fetch order for the GPU, with meshoptimizer: the last step of every
// model's import, so the pack stores meshes in the order a GPU draws fastest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "compiler/import/import.h"

namespace diorama {

// The simulated post-transform cache every figure here uses: a FIFO of 16 vertices, the size
// of the smallest caches of current desktop GPUs (and the one gltfpack's figures use), with
// no warp or primitive-group limits. Changing it changes only reports, never the order.
inline constexpr unsigned kVertexCacheSize = 16;

// Vertices the cache transforms drawing the triangle list in order (0 for an empty list);
// divided by the triangle count that is the average cache miss ratio (ACMR), from about 0.5
// (the best a large regular grid allows) to 3 (no reuse). Every index must be < vertex_count.
std::uint64_t vertex_cache_misses(std::span<const std::uint32_t> indices, std::size_t vertex_count);

// Reorders the triangles for the vertex cache (meshopt_optimizeVertexCache) and then the
// vertices in first-use order (meshopt_optimizeVertexFetchRemap), moving every per-vertex
// stream of `mesh` with its vertex: vertices, colors, tangents, uv1, joints, weights, each
// morph target's deltas and each frame's positions and normals. Vertices no triangle uses
// keep their relative order after the used ones, so the vertex count and the bounds do not
// change. Deterministic: the same mesh gives the same bytes on every run and thread count.
// Sets mesh.imported_cache_misses to the order's misses before the change. Streams that are neither
// empty nor one per vertex are left for the bake stage to refuse, untouched.
void optimize_mesh_order(MeshData& mesh);

}  // namespace diorama
