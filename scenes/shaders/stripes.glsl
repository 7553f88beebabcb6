// Stripes: bands across the surface's first texture coordinate, alternating the material's
// base colour and the scene's `tint`, lit like Lambert with the hemisphere ambient.
// Its uniforms, declared on the material in the scene (docs/custom-shaders.md):
//   width: {type: float, value: 0.2}   the width of one pair of bands, in texture coordinates
//   tint:  {type: color, value: [...]} the colour of every other band
vec3 shade(Surface s) {
  float band = step(0.5, fract(s.texcoord.x / u_width));
  vec3 albedo = mix(s.base_color, u_tint, band);
  vec3 L = albedo * hemisphere_ambient(s.normal);
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 radiance;
    light_at(i, s.position, wi, radiance);
    L += albedo * radiance * max(dot(s.normal, wi), 0.0);
  }
  return L;
}
