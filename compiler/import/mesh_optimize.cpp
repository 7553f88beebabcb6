#include "compiler/import/mesh_optimize.h"

#include <meshoptimizer.h>

#include <vector>

namespace diorama {
namespace {

// Moves element v of `stream` to remap[v]; an empty stream stays empty.
template <class T> void remap_stream(std::vector<T>& stream, const std::vector<std::uint32_t>& remap) {
  if (stream.empty()) return;
  std::vector<T> out(stream.size());
  for (std::size_t v = 0; v < stream.size(); ++v) out[remap[v]] = stream[v];
  stream.swap(out);
}

template <class T> bool empty_or(const std::vector<T>& stream, std::size_t n) {
  return stream.empty() || stream.size() == n;
}

// Every stream the remap moves must be empty or one per vertex; anything else is an
// importer's bug the bake stage reports, and a remap would read past its end.
bool streams_match(const MeshData& mesh) {
  const std::size_t n = mesh.vertices.size();
  if (!empty_or(mesh.colors, n) || !empty_or(mesh.tangents, n) || !empty_or(mesh.uv1, n) ||
      !empty_or(mesh.joints, n) || !empty_or(mesh.weights, n))
    return false;
  for (const MeshData::MorphTarget& t : mesh.morphs)
    if (!empty_or(t.positions, n) || !empty_or(t.normals, n) || !empty_or(t.tangents, n)) return false;
  for (const MeshData::Frame& f : mesh.frames)
    if (!empty_or(f.positions, n) || !empty_or(f.normals, n)) return false;
  return true;
}

}  // namespace

std::uint64_t vertex_cache_misses(std::span<const std::uint32_t> indices, std::size_t vertex_count) {
  if (indices.size() < 3) return 0;
  return meshopt_analyzeVertexCache(indices.data(), indices.size(), vertex_count, kVertexCacheSize, 0, 0)
      .vertices_transformed;
}

void optimize_mesh_order(MeshData& mesh) {
  const std::size_t n = mesh.vertices.size();
  std::vector<std::uint32_t>& idx = mesh.indices;
  if (idx.size() % 3 != 0) return;  // not a triangle list: the bake stage refuses it
  for (const std::uint32_t i : idx)
    if (i >= n) return;  // likewise
  mesh.imported_cache_misses = vertex_cache_misses(idx, n);
  if (idx.size() < 3 || !streams_match(mesh)) return;

  // In place is allowed by meshoptimizer for the cache optimiser's index buffer.
  meshopt_optimizeVertexCache(idx.data(), idx.data(), idx.size(), n);

  std::vector<std::uint32_t> remap(n);
  const std::size_t used = meshopt_optimizeVertexFetchRemap(remap.data(), idx.data(), idx.size(), n);
  // Unused vertices come back as ~0u; they go after the used ones in their old order.
  std::uint32_t next = static_cast<std::uint32_t>(used);
  for (std::uint32_t& r : remap)
    if (r == ~0u) r = next++;
  for (std::uint32_t& i : idx) i = remap[i];

  remap_stream(mesh.vertices, remap);
  remap_stream(mesh.colors, remap);
  remap_stream(mesh.tangents, remap);
  remap_stream(mesh.uv1, remap);
  remap_stream(mesh.joints, remap);
  remap_stream(mesh.weights, remap);
  for (MeshData::MorphTarget& t : mesh.morphs) {
    remap_stream(t.positions, remap);
    remap_stream(t.normals, remap);
    remap_stream(t.tangents, remap);
  }
  for (MeshData::Frame& f : mesh.frames) {
    remap_stream(f.positions, remap);
    remap_stream(f.normals, remap);
  }
}

}  // namespace diorama
