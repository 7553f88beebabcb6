// toon's lighting bands (docs/rendering.md, "Shading catalogue"; the outlines are a pass of
// their own): flat tones replace the cosine,
//   t = max(0, N.wi), tone = ceil(t bands) / bands, or the ramp texture at (t, 0.5)
//   highlight = rho_s where N.wi > 0 and max(0, N.h)^s >= specular_threshold, else 0
//   L = rho_d (Ltop + Lbottom) / 2 + sum over lights of Llight (rho_d tone + highlight)
// The ambient is the hemisphere's average, not its gradient, so unlit parts stay one flat tone.
vec3 shade(Surface s) {
  vec3 n = s.normal;
  vec3 wo = brdf_view_above(n, s.view);
  float bands = max(floor(u_bands), 1.0);
  vec3 L = s.base_color * ambient_average();
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, s.position, wi, Llight);
    float n_wi = dot(n, wi);
    float t = clamp(n_wi, 0.0, 1.0);
    vec3 tone = u_has_ramp ? texture(u_ramp, vec2(t, 0.5)).rgb : vec3(ceil(t * bands) / bands);
    L += Llight * s.base_color * tone;
    if (n_wi <= 0.0) continue;
    vec3 h = normalize(wi + wo);
    if (specular_power(dot(n, h), u_shininess) >= u_specular_threshold) L += Llight * u_specular;
  }
  return L;
}
