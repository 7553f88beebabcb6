// cook_torrance (docs/rendering.md, "Shading catalogue"): Lambert plus the microfacet lobe
//   pi f_s = pi D(h) F(wo.h) G1(wi) G1(wo) / (4 (N.wi)(N.wo)),   alpha = roughness^2,
// D and G1 Beckmann's or GGX's (u_distribution: 0 ggx, 1 beckmann), Schlick's F on the
// microfacet's angle wo.h with F0 = f0, or ((ior - 1) / (ior + 1))^2 when ior > 0:
//   L = rho_d E(N) + sum over lights of Llight (rho_d + pi f_s) max(0, N.wi)
// with E(N) the ambient (irradiance(): the environment's, else the hemisphere).

float ct_distribution(float a2, float c) {
  float c2 = c * c;
  if (u_distribution == 1) {
    // Beckmann: exp(-tan^2 / alpha^2) / (pi alpha^2 cos^4).
    return exp((c2 - 1.0) / (c2 * a2)) / (BRDF_PI * a2 * c2 * c2);
  }
  float k = c2 * (a2 - 1.0) + 1.0;
  return a2 / (BRDF_PI * k * k);
}

// Smith's masking of one direction at cosine c > 0 with the distribution's own Lambda.
float ct_g1(float a2, float c) {
  float c2 = c * c;
  if (u_distribution == 1) {
    float s2 = 1.0 - c2;
    if (s2 <= 0.0) return 1.0;
    float x = c / (sqrt(a2) * sqrt(s2));
    // Lambda = ((erf(x) - 1) + exp(-x^2) / (x sqrt(pi))) / 2, with erfc's factor taken out.
    float lambda = 0.5 * exp(-x * x) * (1.0 / (x * 1.7724538509055159) - brdf_erfc_factor(x));
    return 1.0 / (1.0 + lambda);
  }
  return 2.0 * c / (c + sqrt(a2 + (1.0 - a2) * c2));
}

vec3 shade(Surface s) {
  vec3 n = s.normal;
  vec3 wo = brdf_view_above(n, s.view);
  float r = clamp(u_roughness, 0.02, 1.0);
  float a2 = r * r * r * r;  // alpha^2, alpha = r^2
  vec3 f0 = u_f0;
  if (u_ior > 0.0) {
    float q = (u_ior - 1.0) / (u_ior + 1.0);
    f0 = vec3(q * q);
  }
  float n_wo = dot(n, wo);
  float g_wo = ct_g1(a2, n_wo);
  vec3 L = s.base_color * irradiance(n);
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, s.position, wi, Llight);
    float n_wi = dot(n, wi);
    if (n_wi <= 0.0) continue;
    vec3 h = normalize(wi + wo);
    float D = ct_distribution(a2, max(dot(n, h), 0.0));
    float G = ct_g1(a2, n_wi) * g_wo;
    vec3 F = brdf_schlick(f0, dot(wo, h));
    vec3 specular = F * (BRDF_PI * D * G / (4.0 * n_wi * n_wo));
    L += Llight * (s.base_color + specular) * n_wi;
  }
  return L;
}
