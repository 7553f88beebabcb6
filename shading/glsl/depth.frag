// The shadow pass's fragment entry: depth only. An alpha-masked material discards what the
// colour pass discards, so its holes let light through; blended materials cast no shadow.

uniform float u_opacity;
uniform vec3 u_diffuse;
uniform bool u_has_diffuse_texture;
uniform sampler2D u_diffuse_texture;
uniform float u_alpha_cutoff;
in vec2 v_uv;

void main() {
#if ALPHA_MODE == ALPHA_MASK
  float alpha = u_opacity;
  if (u_has_diffuse_texture) alpha *= texture(u_diffuse_texture, v_uv).a;
  if (alpha < u_alpha_cutoff) discard;
#endif
}
