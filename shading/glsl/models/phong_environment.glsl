// NOTES.md 4: model 3 plus the environment seen in the mirror direction of the view,
// Lenv(reflect(-wo, N)) * rho_r.
vec3 shade(Surface s) {
  vec3 L = phong_hemisphere(s);
  vec3 Rv = reflect(-s.view, s.normal);
  L += texture(u_environment, Rv).rgb * u_reflectivity;
  return L;
}
