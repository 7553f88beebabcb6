// PLACEHOLDER until the model's own GLSL lands (issue 9): Lambertian, so the program links.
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
