// Per-vertex tangent frames for normal maps and anisotropic shading, generated the way
// MikkTSpace (Morten Mikkelsen's method, which Blender, glTF's sample models and most bakers
// use) generates them, so a normal map baked against MikkTSpace tangents looks right here.
// Debian packages no MikkTSpace library, hence this implementation.
#pragma once

#include <string>

#include "common/result.h"
#include "compiler/base/diagnostics.h"
#include "compiler/import/import.h"

namespace diorama {

// Why no tangents could be made. `code` is the diagnostic the caller reports (at the place
// that asked for tangents, which this stage does not know); `message` is one sentence.
struct TangentError {
  Code code = Code::MissingUvs;
  std::string message;
};

// Replaces mesh.tangents with one tangent per vertex: xyz a unit vector perpendicular to the
// vertex normal, pointing along dP/du; w = +1 or -1 so that cross(normal, xyz) * w points
// along dP/dv' where v' = 1 - v is the texture's upward direction (glTF's TANGENT convention,
// in which v grows downwards: an unmirrored mapping has w = +1).
//
// The method, as MikkTSpace's: each triangle's tangent and bitangent come from its uv
// derivatives; at each corner they are projected into the plane of the vertex normal,
// normalised and weighted by the corner's angle (measured in that plane); corners of vertices
// with the same position, normal and uv (bit for bit) are accumulated together. A triangle
// whose uvs have zero signed area, or whose corner has a zero-length edge, contributes nothing.
// A vertex left with no usable corner (or whose contributions cancel) gets a tangent
// perpendicular to its normal built from the coordinate axis least aligned with it, w = +1.
//
// Every value written is finite, for any finite or non-finite input; the result depends only
// on the mesh's contents (no hashing by address, no threads). Fails, leaving the mesh
// untouched, only when !mesh.has_uvs.
Result<Ok, TangentError> generate_tangents(MeshData& mesh);

// Whether a scene material shades with a tangent frame from the mesh: its model needs one
// (shading/catalogue.h kNeedsTangents) or it sets normal_texture, and it does not generate
// its texture coordinates (with texgen the fragment stage derives the frame from the
// generated coordinates instead, docs/rendering.md).
bool needs_mesh_tangents(const MaterialDesc& material);

// The compile stage between import and bake (compiler/bake/bake_tangents.cpp): every mesh an
// entity draws with a material that needs_mesh_tangents() gets generate_tangents() where it
// has texture coordinates and no tangents of its own; one without either is E0312 at the
// entity's material, naming entity, material, model and mesh. Meshes the file gave tangents
// keep them. Returns false when it reported an error.
bool generate_needed_tangents(const SceneDesc& scene, std::vector<ImportedModel>& models, Diagnostics& diags);

}  // namespace diorama
