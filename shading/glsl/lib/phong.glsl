// NOTES.md 3: Phong with the hemisphere ambient Lbottom + (Ltop - Lbottom) (N.y + 1) / 2;
// shared by phong_hemisphere_texture and phong_environment.
vec3 phong_hemisphere(Surface s) {
  vec3 L = vec3(0.0);
  L += s.base_color * mix(u_ambient_bottom, u_ambient_top, (s.normal.y + 1.0) * 0.5);  // NOTES.md's weight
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
