// Image-based lighting from the scene's environment cube: a prefiltered specular cube (the
// split-sum approximation's first factor) and order-2 spherical-harmonic irradiance, both
// computed by the compiler so the player only samples and evaluates them.
//
// Conventions (docs/rendering.md, "Image-based lighting", is the authority; the GLSL helpers
// environment_filtered() and irradiance() read exactly what these functions write):
//
// - Roughness is the perceptual roughness r in [0, 1] of glTF; the GGX width is alpha = r^2.
// - Specular cube level k holds the environment convolved with the GGX lobe of roughness
//   r_k = k / (levels - 1), with N = V = R (Karis 2013), weighted by N.L; level 0 is the mirror
//   image, which is the source's own mip of that size, byte for byte. The player reads
//   textureLod(cube, R, r * (levels - 1)).
// - Irradiance: 9 RGB coefficients c_k (27 floats, c[3k + channel], linear light) such that
//       E(n) = c0 + c1 y + c2 z + c3 x + c4 xy + c5 yz + c6 (3z^2 - 1) + c7 xz + c8 (x^2 - y^2)
//   for a unit n = (x, y, z) is the cosine-weighted AVERAGE radiance of the environment over
//   the hemisphere around n, (1/pi) * integral of L(w) max(0, n.w) dw. A uniform environment
//   of radiance 1 gives E = 1, so the diffuse term rho_d * E(n) matches the seed's Lambert
//   convention (no 1/pi anywhere). Order 2 rings for very bright small sources: E can dip
//   below zero, and the player clamps it at 0.
// - The environment BRDF (split sum's second factor) is Karis's analytic fit (env_brdf_approx),
//   not a lookup table: it needs no pack record and no texture unit, its error (a few percent)
//   is below what an 8-bit prefiltered cube already loses, and it is the same expression in
//   C++ and GLSL, so CPU reference values follow the shader exactly.
//
// Everything is deterministic: a fixed Hammersley sample set and a fixed summation order per
// texel; the prefiltered faces are computed on threads of their own, each by the same code, so
// the same input gives the same bytes on every run and any number of cores.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/result.h"
#include "compiler/image/image.h"

namespace diorama {

// Level 0 of the prefiltered cube is at most this many texels on a side: rough reflections
// need little resolution, and this keeps a compile's IBL work to a fraction of a second
// whatever the sky's size (a larger sky contributes its mip of this size).
inline constexpr std::uint32_t kIblMaxFaceSize = 128;
// GGX samples per prefiltered texel. The samples read the source mip whose texel matches the
// sample's solid angle (Karis's filtered importance sampling), so 128 give no fireflies.
inline constexpr std::uint32_t kIblSampleCount = 128;
// Irradiance is projected from the source's mip of at most this size: order-2 SH holds
// nothing finer, and 6 x 64 x 64 texels bound the cost.
inline constexpr std::uint32_t kIblShFaceSize = 64;

inline constexpr std::size_t kIrradianceShFloats = 27;
using IrradianceSh = std::array<float, kIrradianceShFloats>;

struct Ibl {
  // Six faces (+x, -x, +y, -y, +z, -z), each a full mip chain down to 1x1, RGBA8 sRGB-encoded,
  // the layout of a Cube TextureRecord. Alpha is filtered like colour (in linear).
  std::vector<std::vector<Image>> specular;
  IrradianceSh irradiance_sh{};
};

enum class IblError {
  MalformedCube,  // not six chains of square, equal-sized faces with full, well-formed mip chains
  OutOfMemory,
};

// `cube` is an environment as bake_environment stores it: six faces in the order above, each a
// full mip chain (build_mip_chain(face, true)) of sRGB-encoded RGBA8 texels. Without
// `prefilter_specular`, only the irradiance is computed and `specular` stays empty: the
// prefilter is most of the cost, and only materials that read environment_filtered() need it.
Result<Ibl, IblError> compute_ibl(std::span<const std::vector<Image>> cube, bool prefilter_specular = true);

// E(n) of the convention above, unclamped, for a unit n.
std::array<float, 3> evaluate_irradiance(const IrradianceSh& sh, const std::array<float, 3>& n);

// Karis's fit of the split-sum environment BRDF: the specular IBL term is
// environment_filtered(R, r) * (F0 * scale + bias), returned as {scale, bias}.
std::array<float, 2> env_brdf_approx(float n_dot_v, float roughness);

}  // namespace diorama
