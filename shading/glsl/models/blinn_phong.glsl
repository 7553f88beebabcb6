// blinn_phong (docs/rendering.md, "Shading catalogue"): the seed Phong's highlight with N.h
// for R.wo and, like every catalogue model, times N.wi:
//   L = rho_d (Ltop + Lbottom) / 2
//       + sum over lights of Llight (rho_d + rho_s max(0, N.h)^s) max(0, N.wi),
//   h = normalize(wi + wo); nothing from a light where N.wi <= 0.
vec3 shade(Surface s) {
  vec3 n = s.normal;
  vec3 wo = brdf_view_above(n, s.view);
  vec3 L = s.base_color * ambient_average();
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, s.position, wi, Llight);
    float n_wi = dot(n, wi);
    if (n_wi <= 0.0) continue;
    vec3 h = normalize(wi + wo);
    L += Llight * (s.base_color + u_specular * specular_power(dot(n, h), u_shininess)) * n_wi;
  }
  return L;
}
