// CPU reference implementations of the analytic shading models of the shading catalogue:
// blinn_phong, cook_torrance (Beckmann and GGX), ward, ashikhmin_shirley and toon's lighting
// bands. They are the formulas of docs/rendering.md ("Shading catalogue") written once in double
// precision, for the tests: the GLSL in shading/glsl/models/ is checked pixel by pixel against
// them, and they are checked here against the mathematics (white furnace, the normalisation of
// D, reciprocity, anisotropy) so a formula copied wrongly into both places still fails.
//
// Conventions (the seed's, ../shared/seed/NOTES.md):
// - every vector is unit length and in world space; `wi` points from the surface to the light,
//   `wo` from the surface to the eye; colours are linear RGB, products per channel;
// - the seed's Lambert is L = Llight * rho_d * max(0, N.wi), without the physical 1/pi. That is
//   a physical Lambertian BRDF rho_d / pi lit by an irradiance of pi * Llight from a surface
//   facing the light. Every model here keeps that reading: its BRDF f(wi, wo) is the physical
//   one (in 1/sr, so the furnace and reciprocity tests mean what they say) and its radiance is
//       L = rho_a * Lambient + sum over lights of Llight * pi * f(wi, wo) * max(0, N.wi),
//   so a Lambertian f = rho_d / pi gives back the seed's formula exactly, and the microfacet
//   specular D F G / (4 (N.wi)(N.wo)) is scaled by the same pi. rho_a is the model's diffuse
//   colour; Lambient is the ambient radiance at the point, computed by the caller.
//
// Every function is pure and total: vectors below the surface (N.wi <= 0 or N.wo <= 0) give a
// BRDF of zero, never a NaN; parameters are taken as given (the catalogue's ranges keep them
// valid, see each struct for what a value outside them does).
#pragma once

#include <algorithm>
#include <functional>
#include <span>

#include <glm/glm.hpp>

namespace diorama::shading::reference {

using Rgb = glm::dvec3;  // linear RGB

// An orthonormal shading frame: the normal and, for the anisotropic models, the tangent (the
// direction of the first roughness value) and the bitangent (the second).
struct Frame {
  glm::dvec3 n{0, 0, 1};
  glm::dvec3 t{1, 0, 0};
  glm::dvec3 b{0, 1, 0};
};

// A light as a surface point sees it: the unit direction towards it and Llight, the radiance
// arriving (colour times intensity, attenuated where the light asks for it).
struct Light {
  glm::dvec3 wi;
  Rgb radiance;
};

inline constexpr double kPi = 3.14159265358979323846;

// The smallest N.wo the radiance functions shade with. Interpolated normals can face slightly
// away from the eye at a silhouette, where every BRDF here is zero or singular; the view vector
// is then raised about N, keeping its azimuth, to N.wo = kMinCosView (the GLSL does the same),
// and a view straight along -N becomes N.
inline constexpr double kMinCosView = 1e-3;
glm::dvec3 bend_view(const glm::dvec3& n, const glm::dvec3& wo);

// ---- blinn_phong ----
// f = rho_d / pi + rho_s * max(0, N.h)^s / pi, h = normalize(wi + wo).
// The seed's Phong highlight with R.wo replaced by N.h and, like every model of the catalogue,
// multiplied by N.wi (which is what makes it reciprocal). rho_s is the highlight's peak and is
// not normalised with s, so a material moved from phong keeps its look; 0^0 is 1.
struct BlinnPhong {
  Rgb diffuse{0.8};
  Rgb specular{0.2};
  double shininess = 32;
};
Rgb brdf(const BlinnPhong& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo);

// ---- cook_torrance ----
// f = rho_d / pi + D(h) F(wo.h) G(wi, wo) / (4 (N.wi)(N.wo)), h = normalize(wi + wo),
// alpha = roughness^2 (the perceptual roughness of glTF and Disney, for both distributions):
//   Beckmann  D = exp(-tan^2(th) / alpha^2) / (pi alpha^2 cos^4(th)),   cos(th) = N.h
//   GGX       D = alpha^2 / (pi ((N.h)^2 (alpha^2 - 1) + 1)^2)
//   Schlick   F = F0 + (1 - F0) (1 - wo.h)^5       (wo.h = wi.h: the microfacet's angle)
//   Smith     G = G1(wi) G1(wo), uncorrelated, with the distribution's own G1:
//     Beckmann  G1(v) = 1 / (1 + Lambda(a)), a = 1 / (alpha tan(th_v)),
//               Lambda(a) = (erf(a) - 1) / 2 + exp(-a^2) / (2 a sqrt(pi))
//     GGX       G1(v) = 2 (N.v) / (N.v + sqrt(alpha^2 + (1 - alpha^2) (N.v)^2))
// F0 comes from `f0`, or from an index of refraction n as ((n - 1) / (n + 1))^2 when ior > 0.
// roughness is clamped to [kMinRoughness, 1]: alpha = 0 is a mirror, a delta no pixel can show.
// In the catalogue's order of the `distribution` choice.
enum class Distribution { Ggx = 0, Beckmann = 1 };
inline constexpr double kMinRoughness = 0.02;
struct CookTorrance {
  Rgb diffuse{0.0};
  Distribution distribution = Distribution::Ggx;
  double roughness = 0.5;
  Rgb f0{0.04};
  double ior = 0;  // > 0: F0 from the index of refraction instead of f0
};
double alpha(const CookTorrance& m);
Rgb fresnel_f0(const CookTorrance& m);
// The normal distribution D(h) per unit solid angle of microfacet normal, with cos_h = N.h.
double distribution(Distribution d, double alpha, double cos_h);
// The Smith masking term of one direction whose cosine with N is cos_v.
double smith_g1(Distribution d, double alpha, double cos_v);
Rgb schlick(const Rgb& f0, double cos_theta);
// The specular lobe alone, F replaced by `fresnel_override` when given (the furnace's F = 1).
Rgb cook_torrance_specular(const CookTorrance& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo,
                           const Rgb* fresnel_override = nullptr);
Rgb brdf(const CookTorrance& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo);

// ---- ward ----
// Ward's (1992) normalised anisotropic Gaussian lobe, ax (roughness_x) along the tangent, ay
// (roughness_y) along the bitangent, h = normalize(wi + wo):
//   f = rho_d / pi + rho_s / (4 pi ax ay sqrt((N.wi)(N.wo)))
//                    * exp(-((h.t / ax)^2 + (h.b / ay)^2) / (N.h)^2)
// The 1 / (4 pi ax ay) makes the lobe's albedo rho_s at normal incidence for small
// roughness. Roughness values are clamped to at least kMinWardRoughness.
inline constexpr double kMinWardRoughness = 0.01;
struct Ward {
  Rgb diffuse{0.5};
  Rgb specular{0.3};
  double roughness_x = 0.15;
  double roughness_y = 0.4;
};
Rgb brdf(const Ward& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo);

// ---- ashikhmin_shirley ----
// Ashikhmin and Shirley (2000), exponents nu (exponent_u) along the tangent and nv
// (exponent_v) along the bitangent,
// Rs the specular and Rd the diffuse reflectance, h = normalize(wi + wo), k either direction:
//   f_s = sqrt((nu + 1)(nv + 1)) / (8 pi) * (N.h)^((nu (h.t)^2 + nv (h.b)^2) / (1 - (N.h)^2))
//         / ((h.k) max(N.wi, N.wo)) * F(h.k),   F(c) = Rs + (1 - Rs)(1 - c)^5
//   f_d = 28 Rd / (23 pi) (1 - Rs) (1 - (1 - N.wi / 2)^5) (1 - (1 - N.wo / 2)^5)
// The model's own diffuse term, coupled to the specular, stands in for Lambert (it is what makes
// the pair energy conserving); the exponent's 1 - (N.h)^2 is (h.t)^2 + (h.b)^2, the form that
// stays finite at N.h = 1. Exponents are clamped to at least 1.
struct AshikhminShirley {
  Rgb diffuse{0.5};   // Rd
  Rgb specular{0.05}; // Rs
  double exponent_u = 10;
  double exponent_v = 100;
};
Rgb brdf(const AshikhminShirley& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo);

// The radiance of any BRDF model above towards wo, lit by `lights` and an ambient radiance
// `ambient` (reflected with the model's diffuse colour), as the header's comment defines it.
template <class Model>
Rgb radiance(const Model& m, const Frame& f, const glm::dvec3& wo, const Rgb& ambient, std::span<const Light> lights) {
  const glm::dvec3 v = bend_view(f.n, wo);
  Rgb L = m.diffuse * ambient;
  for (const Light& l : lights) L += l.radiance * kPi * brdf(m, f, l.wi, v) * std::max(0.0, glm::dot(f.n, l.wi));
  return L;
}

// ---- toon (lighting bands only; outlines are a separate pass) ----
// Not a BRDF: flat tones replace the cosine.
//   t = max(0, N.wi); tone = ceil(t * bands) / bands   (bands >= 1; 0 on the unlit side)
//   or, with a ramp, tone = ramp(t), the caller's lookup of the ramp texture at u = t (on the
//   unlit side too, where t = 0: a ramp may tint the shadow side);
//   highlight = rho_s where N.wi > 0 and max(0, N.h)^s >= specular_threshold, else 0
//   L = rho_d * Lambient + sum over lights of Llight * (rho_d * tone + highlight)
// so a material lit head on shows the full diffuse colour, as Lambert does, and every lit
// pixel one of `bands` tones of it. bands is clamped to at least 1 (the catalogue's parameter
// is a float; the GLSL drops its fraction).
struct Toon {
  Rgb diffuse{0.8};
  Rgb specular{0.3};
  double shininess = 32;
  int bands = 3;
  double specular_threshold = 0.5;
};
double toon_tone(int bands, double n_dot_wi);
// With `ramp` given, it replaces the bands: tone = ramp(t), per channel.
Rgb toon_radiance(const Toon& m, const Frame& f, const glm::dvec3& wo, const Rgb& ambient,
                  std::span<const Light> lights, const std::function<Rgb(double)>& ramp = {});

}  // namespace diorama::shading::reference
