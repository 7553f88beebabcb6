// NOTES.md 2, Phong: rho_d * (Ltop + Lbottom) / 2 + sum over lights of
// Llight * (rho_d max(0, N.wi) + rho_s max(0, R.wo)^s), R = reflect(-wi, N), no highlight
// where N.wi <= 0.
vec3 shade(Surface s) {
  vec3 L = vec3(0.0);
  L += s.base_color * 0.5 * (u_ambient_top + u_ambient_bottom);  // the hemisphere's average
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, s.position, wi, Llight);
    float n_dot_wi = dot(s.normal, wi);
    L += Llight * s.base_color * max(0.0, n_dot_wi);
    if (n_dot_wi > 0.0) {
      vec3 R = reflect(-wi, s.normal);
      L += Llight * u_specular * specular_power(dot(R, s.view), u_shininess);
    }
  }
  return L;
}
