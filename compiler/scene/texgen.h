// Texture-coordinate generation, the compiler's half: a material's `texgen:` option as the
// scene gives it, and the pack's form of it (pack::MaterialRecord's texgen, texgen_space and
// texgen_matrix, and the uv transforms its scale and offset are folded into). The player's
// half is in shading/glsl/ (mesh.vert computes q, surface.glsl maps it); docs/rendering.md
// ("Texture-coordinate generation") gives the formulas both halves follow.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "compiler/base/diagnostics.h"
#include "pack/pack_format.h"

namespace diorama {

struct TexGenDesc {
  pack::TexGen mode = pack::TexGen::None;
  pack::TexGenSpace space = pack::TexGenSpace::Object;
  SourceLoc loc;
  // Planar: the direction the plane faces (the texture is seen upright from there); Cylindrical
  // and Spherical: the pole axis. 0, 1, 2 = x, y, z.
  int axis = 1;
  glm::vec3 center{0.0f};      // where the plane, cylinder, sphere or triplanar box is centred
  glm::vec2 scale{1.0f};       // texture repeats per unit (per turn for the angle of cylindrical/spherical)
  glm::vec2 offset{0.0f};      // added to (u, v) after scale
  // Projector: a camera-like slide projector, the image filling a square of `fov` degrees
  // (the vertical one; horizontally fov times aspect).
  glm::vec3 position{0.0f, 0.0f, 5.0f};
  glm::vec3 look_at{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fov_degrees = 45.0f;
  float aspect = 1.0f;  // the image's width over its height
};

// q = M * (p, 1), M row-major 3x4 as pack::MaterialRecord::texgen_matrix stores it, for the
// position p in `desc.space`. The matrix holds the frame only (axis, centre, projector); the
// scale and offset are folded into the uv transforms instead (fold_texgen_scale), because the
// angle of cylindrical and spherical cannot be scaled through q. Deterministic, finite for
// any desc that parse and check accept (a projector with position != look_at, up not along the
// view, 0 < fov < 180, aspect > 0).
std::array<float, 12> texgen_matrix(const TexGenDesc& desc);

// uv_transform (pack's 2x3 rows, uv' = T * (u, v, 1)) applied after texgen's (u, v) * scale +
// offset, i.e. T * S: what the material's own `uv:` transform becomes, and each parameter
// texture's. The identity for TexGen::None.
std::array<float, 6> fold_texgen_scale(const TexGenDesc& desc, const std::array<float, 6>& uv_transform);

// The (u, v) the player generates at the point p (in desc.space) with unit normal n, as the
// GLSL computes it, before the scale and offset: the CPU reference tests render against.
// Triplanar gives each of the three planar lookups and their weights instead (TriplanarUv).
glm::dvec2 texgen_uv(const std::array<float, 12>& matrix, pack::TexGen mode, const glm::dvec3& p);

struct TriplanarUv {
  std::array<glm::dvec2, 3> uv;   // the lookups of the faces across x, y and z
  std::array<double, 3> weight;   // sum to 1
};
TriplanarUv triplanar_uv(const std::array<float, 12>& matrix, const glm::dvec3& p, const glm::dvec3& n);

}  // namespace diorama
