// ward (docs/rendering.md, "Shading catalogue"): Ward's normalised anisotropic Gaussian lobe,
// alpha_x = roughness_x along the tangent, alpha_y = roughness_y along the bitangent:
//   pi f_s = rho_s exp(-((h.T / ax)^2 + (h.B / ay)^2) / (h.N)^2) / (4 ax ay sqrt((N.wi)(N.wo)))
//   L = rho_d E(N) + sum over lights of Llight (rho_d + pi f_s) max(0, N.wi)
// with E(N) the ambient (irradiance()).
vec3 shade(Surface s) {
  vec3 n = s.normal;
  vec3 wo = brdf_view_above(n, s.view);
  float ax = max(u_roughness_x, 0.01);
  float ay = max(u_roughness_y, 0.01);
  float n_wo = dot(n, wo);
  vec3 L = s.base_color * irradiance(n);
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, s.position, wi, Llight);
    float n_wi = dot(n, wi);
    if (n_wi <= 0.0) continue;
    vec3 h = normalize(wi + wo);
    float hn = dot(h, n);
    float hx = dot(h, s.tangent) / ax;
    float hy = dot(h, s.bitangent) / ay;
    float lobe = exp(-(hx * hx + hy * hy) / (hn * hn)) / (4.0 * ax * ay * sqrt(n_wi * n_wo));
    L += Llight * (s.base_color + u_specular * lobe) * n_wi;
  }
  return L;
}
