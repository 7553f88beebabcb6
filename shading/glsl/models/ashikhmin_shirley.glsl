// ashikhmin_shirley (docs/rendering.md, "Shading catalogue"): Ashikhmin and Shirley's
// anisotropic Phong, nu = exponent_u along the tangent, nv = exponent_v along the bitangent,
// Rs = specular, Rd = diffuse (times its texture and vertex colour):
//   pi f_s = sqrt((nu + 1)(nv + 1)) / 8 (N.h)^((nu (h.T)^2 + nv (h.B)^2) / ((h.T)^2 + (h.B)^2))
//            / ((h.wi) max(N.wi, N.wo)) F(h.wi),   F(c) = Rs + (1 - Rs)(1 - c)^5
//   pi f_d = 28 / 23 Rd (1 - Rs) (1 - (1 - N.wi / 2)^5) (1 - (1 - N.wo / 2)^5)
//   L = Rd E(N) + sum over lights of Llight (pi f_d + pi f_s) max(0, N.wi)
// with E(N) the ambient (irradiance()).

float as_fifth(float x) {
  float x2 = x * x;
  return x2 * x2 * x;
}

vec3 shade(Surface s) {
  vec3 n = s.normal;
  vec3 wo = brdf_view_above(n, s.view);
  float nu = max(u_exponent_u, 1.0);
  float nv = max(u_exponent_v, 1.0);
  float n_wo = dot(n, wo);
  vec3 rs = u_specular;
  vec3 diffuse_part = (28.0 / 23.0) * s.base_color * (vec3(1.0) - rs) * (1.0 - as_fifth(1.0 - 0.5 * n_wo));
  float norm = sqrt((nu + 1.0) * (nv + 1.0)) / 8.0;
  vec3 L = s.base_color * irradiance(n);
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, s.position, wi, Llight);
    float n_wi = dot(n, wi);
    if (n_wi <= 0.0) continue;
    vec3 h = normalize(wi + wo);
    float hn = max(dot(h, n), 0.0);
    float ht = dot(h, s.tangent);
    float hb = dot(h, s.bitangent);
    float sin2 = ht * ht + hb * hb;
    // At h = N the exponent's limit depends on the direction of approach; hn^e is 1 for any e.
    float e = sin2 > 0.0 ? (nu * ht * ht + nv * hb * hb) / sin2 : 0.5 * (nu + nv);
    float hk = dot(h, wi);
    vec3 specular = brdf_schlick(rs, hk) * (norm * pow(hn, e) / (hk * max(n_wi, n_wo)));
    L += Llight * (diffuse_part * (1.0 - as_fifth(1.0 - 0.5 * n_wi)) + specular) * n_wi;
  }
  return L;
}
