// The colour pass's fragment entry: builds the Surface, calls the model's shade() (or the
// author's), adds the material's emission and applies its alpha mode.

out vec4 o_color;

void main() {
  Surface s;
  s.position = v_world_position;
  s.normal = normalize(v_world_normal);
  if (u_double_sided && !gl_FrontFacing) s.normal = -s.normal;
  s.view = normalize(u_eye - v_world_position);
  s.uv = v_uv;
  s.texcoord = v_texcoord;
  s.color = u_vertex_color ? v_color : vec4(1.0);
#if TEXGEN != TEXGEN_NONE
  s.texcoord = texgen_coords();
  s.uv = uv_through(u_uv_row0, u_uv_row1, s.texcoord);
#endif

  // The tangent frame: the mesh's tangents made orthogonal to the interpolated normal, or
  // where it has none a frame picked from the normal alone (any model that needs a true one
  // gets generated tangents from the compiler).
  vec3 t = v_world_tangent.xyz - s.normal * dot(s.normal, v_world_tangent.xyz);
  if (dot(t, t) > 1e-12) {
    s.tangent = normalize(t);
    s.bitangent = cross(s.normal, s.tangent) * (v_world_tangent.w < 0.0 ? -1.0 : 1.0);
  } else {
    vec3 a = abs(s.normal.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    s.tangent = normalize(a - s.normal * dot(s.normal, a));
    s.bitangent = cross(s.normal, s.tangent);
  }
  float handedness = v_world_tangent.w < 0.0 ? -1.0 : 1.0;
#if TEXGEN != TEXGEN_NONE
  // The mesh's tangents (if any) follow its own coordinates, not the generated ones.
  vec3 generated_tangent = s.tangent;
  if (texgen_frame(s.normal, generated_tangent, handedness)) {
    s.tangent = generated_tangent;
    s.bitangent = cross(s.normal, generated_tangent) * handedness;
  }
#endif
  if (u_has_normal_texture) {
    // glTF: the texture holds (x, y, z) * 0.5 + 0.5 in the tangent frame, x and y scaled.
    vec3 m = sample_normal_texture(s).xyz * 2.0 - 1.0;
    m.xy *= u_normal_scale;
    vec3 n = normalize(m.x * s.tangent + m.y * s.bitangent + m.z * s.normal);
    s.normal = n;
    s.tangent = normalize(s.tangent - n * dot(n, s.tangent));
    s.bitangent = cross(n, s.tangent) * handedness;
  }

  vec3 rho_d = u_diffuse;
  float alpha = u_opacity;
  if (u_has_diffuse_texture) {
#if TEXGEN == TEXGEN_NONE
    vec4 texel = texture(u_diffuse_texture, v_uv);
#else
    vec4 texel = texgen_texture(u_diffuse_texture, u_uv_row0, u_uv_row1);
#endif
    rho_d *= texel.rgb;
    alpha *= texel.a;
  }
  if (u_vertex_color) {
    rho_d *= v_color.rgb;
    alpha *= v_color.a;
  }
  s.base_color = rho_d;
  s.alpha = alpha;
#if ALPHA_MODE == ALPHA_MASK
  if (s.alpha < u_alpha_cutoff) discard;
#endif

  vec3 L = shade(s);
#ifdef MODEL_EMISSION
  L += emission(s);  // the model's own emission (e.g. pbr's emissive texture)
#else
  L += u_emissive;
#endif
#if ALPHA_MODE == ALPHA_BLEND
  o_color = vec4(L, s.alpha);
#else
  o_color = vec4(L, 1.0);
#endif
}
