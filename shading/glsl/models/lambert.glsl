// NOTES.md 1, Lambertian: L = Llight * rho_d * max(0, N.wi), no ambient.
vec3 shade(Surface s) {
  vec3 L = vec3(0.0);
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, s.position, wi, Llight);
    L += Llight * s.base_color * max(0.0, dot(s.normal, wi));
  }
  return L;
}
