// Mesh topology work on imported meshes, done with OpenMesh's halfedge structure: normals with
// a crease angle, welding of duplicate vertices, and simplification with OpenMesh's decimater.
// These are a model's `import:` options (ImportOptions in compiler/scene/scene.h); import_model
// applies them after the file is read and before the vertex order is optimised.
// Internal to diorama_import.
#pragma once

#include <cstdint>
#include <string>

#include "compiler/import/import.h"

namespace diorama {

// Normals smooth within `crease_degrees` (0 to 180) between faces that share an edge and split
// across it: each corner gets the area-weighted normal of the faces around its vertex that it
// reaches by crossing edges whose faces meet within the angle. Vertices are split where a
// corner's normal differs; positions, uvs and the other streams are kept. Corners at one
// position are one vertex to the topology even when the file split them (a uv seam), so a seam
// does not crease. 180 gives fully smooth normals, 0 faceted ones (except for coplanar faces).
void crease_normals(MeshData& mesh, float crease_degrees);

// Merges vertices whose positions lie within `tolerance` (model units, >= 0; 0: equal
// positions) and whose texture coordinates lie within it too; the first vertex in index
// order keeps its place and attributes. Triangles left with fewer than three distinct corners
// are dropped. Normals are recomputed afterwards by the caller (a weld changes them).
void weld_vertices(MeshData& mesh, float tolerance);

// OpenMesh's decimater with the quadric error module down to at most `target` triangles (or
// as few as it can get without breaking the mesh's topology). Deterministic: the result
// depends only on the mesh. Normals are recomputed by the caller.
void simplify_mesh(MeshData& mesh, std::uint32_t target);

// Applies options.weld_tolerance, simplify_triangles/simplify_ratio and crease_angle_degrees
// (in that order) to every mesh of the model. `what` names the model in messages ("model
// 'terrain'"), `at` is where the scene declares it. Refuses (errors, false) a mesh with
// skins, morph targets or vertex frames (their per-vertex data would not follow), a triangle
// target larger than the model has or that leaves no triangle, and options the schema
// should already have refused (a ratio outside (0, 1], a crease angle outside [0, 180], a
// negative tolerance, both targets). Without any of these options, does nothing.
bool apply_topology(ImportedModel& model, const ImportOptions& options, const std::string& what, const SourceLoc& at,
                    Diagnostics& diags);

}  // namespace diorama
