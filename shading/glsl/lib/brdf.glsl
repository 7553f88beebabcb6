// Helpers of the analytic models (blinn_phong, cook_torrance, ward, ashikhmin_shirley, toon),
// the GLSL twins of shading/brdf_reference.cpp; docs/rendering.md ("Shading catalogue") has
// the formulas. Every model's radiance is
//   L = rho_a * Lambient + sum over lights of Llight * pi * f(wi, wo) * max(0, N.wi)
// with f the physical BRDF, so the functions below return pi * f: the seed's Lambert
// (rho_d, no 1/pi) and the specular lobes in the same units.

const float BRDF_PI = 3.14159265358979;

// The view raised about N to N.wo = 0.001 where an interpolated normal faces away from the eye
// at a silhouette, keeping its azimuth; straight along -N it becomes N.
vec3 brdf_view_above(vec3 n, vec3 wo) {
  const float min_cos = 1e-3;
  float c = dot(n, wo);
  if (c >= min_cos) return wo;
  vec3 across = wo - c * n;
  float l = length(across);
  if (l < 1e-6) return n;
  return min_cos * n + sqrt(1.0 - min_cos * min_cos) * (across / l);
}

// Schlick's Fresnel at the angle whose cosine is `c`.
vec3 brdf_schlick(vec3 f0, float c) {
  float m = 1.0 - clamp(c, 0.0, 1.0);
  float m2 = m * m;
  return f0 + (vec3(1.0) - f0) * (m2 * m2 * m);
}

// erfc(x) for x >= 0, Abramowitz and Stegun 7.1.26 (absolute error below 1.5e-7), as the
// polynomial factor alone: erfc(x) = brdf_erfc_factor(x) * exp(-x^2).
float brdf_erfc_factor(float x) {
  float t = 1.0 / (1.0 + 0.3275911 * x);
  return t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
}
