// What every fragment program shares, ahead of the model's shading function: the Surface a
// model shades, the material's record uniforms, and the scene's lights, ambient and
// environment. The constants (MAX_LIGHTS, LIGHT_*, ...) come from shading/catalogue.cpp.
//
// Everything is linear RGB; the framebuffer is sRGB, so the hardware encodes on write.
// Vectors are in world space.

in vec3 v_world_position;
in vec3 v_world_normal;
in vec4 v_world_tangent;  // xyz: the tangent, w: the bitangent's handedness; 0 without tangents
in vec2 v_uv;             // texture coordinates set 0 after the material's uv transform
in vec2 v_texcoord;       // texture coordinates set 0 as the mesh (or texgen) gives them
in vec4 v_color;          // the mesh's vertex colour (glTF COLOR_0), linear RGBA
in vec3 v_texgen_position;  // TEXGEN_TRIPLANAR: the texgen-space position q
in vec3 v_texgen_normal;    // TEXGEN_TRIPLANAR: the normal in texgen space

uniform vec3 u_eye;  // world position of the camera

uniform int u_light_count;
uniform int u_light_kind[MAX_LIGHTS];
uniform vec3 u_light_radiance[MAX_LIGHTS];     // Llight = colour * intensity
uniform vec3 u_light_position[MAX_LIGHTS];     // point and spot lights
uniform vec3 u_light_direction[MAX_LIGHTS];    // directional and spot: unit vector the light travels along
uniform vec3 u_light_attenuation[MAX_LIGHTS];  // point and spot: constant, linear, quadratic
uniform vec2 u_light_spot_cos[MAX_LIGHTS];     // spot: cos(inner), cos(outer) half-angles

uniform vec3 u_ambient_top;     // Ltop
uniform vec3 u_ambient_bottom;  // Lbottom

// The record parameters (pack::MaterialRecord), shared by most models.
uniform vec3 u_diffuse;          // rho_d, or the factor the texture is multiplied by
// Whether the mesh has vertex colours, which multiply rho_d as glTF's COLOR_0 does. A mesh
// without them skips the multiplication rather than multiplying by an interpolated 1, which
// perspective-correct interpolation need not give back exactly.
uniform bool u_vertex_color;
uniform bool u_has_diffuse_texture;
uniform sampler2D u_diffuse_texture;  // sRGB texture: sampled values are already linear
uniform vec3 u_specular;         // rho_s
uniform float u_shininess;       // s
uniform float u_reflectivity;    // rho_r
uniform vec3 u_emissive;         // linear radiance the surface gives off, >= 0
uniform float u_alpha_cutoff;    // ALPHA_MASK: fragments below it are discarded
uniform bool u_double_sided;     // back faces are lit as the other side of the surface

uniform bool u_has_environment;
uniform samplerCube u_environment;   // the environment sky, full mip chain
uniform bool u_has_ibl;
uniform samplerCube u_ibl_specular;  // level k: prefiltered for roughness k / (levels - 1)
uniform float u_ibl_levels;          // its mip count
uniform vec3 u_irradiance_sh[9];     // order-2 SH of the cosine-weighted environment radiance

// What a shading model shades: one point of a surface, seen from the eye.
struct Surface {
  vec3 position;    // world space
  vec3 normal;      // unit; the normal map applied; flipped on the back of a double-sided material
  vec3 tangent;     // unit, orthogonal to normal: the mesh's (or generated) tangent frame
  vec3 bitangent;   // unit, cross(normal, tangent) times the handedness
  vec3 view;        // wo: unit, from the point towards the eye
  vec2 uv;          // texture coordinates for diffuse_texture (the material's uv transform applied)
  vec2 texcoord;    // texture coordinates set 0 as the mesh (or texgen) gives them
  vec4 color;       // the vertex colour, (1, 1, 1, 1) without
  vec3 base_color;  // rho_d: u_diffuse times diffuse_texture times the vertex colour
  float alpha;      // opacity times the diffuse texture's and the vertex colour's alpha
};

int light_count() { return u_light_count; }

// Shadow maps (docs/rendering.md "Shadows"), one per shadowed light, from the renderer.
uniform bool u_receive_shadows;                     // this draw's: material flag and entity opt-out
uniform int u_light_shadow[MAX_LIGHTS];             // the light's map, or -1
uniform sampler2DShadow u_shadow_map[MAX_SHADOW_MAPS];
uniform mat4 u_shadow_matrix[MAX_SHADOW_MAPS];      // map texture coordinates and depth from world
uniform float u_shadow_texel[MAX_SHADOW_MAPS];      // a texel's world size (spot: per unit of distance)
uniform float u_shadow_bias[MAX_SHADOW_MAPS];       // normal offset, texels
uniform float u_shadow_softness[MAX_SHADOW_MAPS];   // filter radius, texels
uniform float u_shadow_inverse_size[MAX_SHADOW_MAPS];

// One hardware-filtered (2x2 percentage-closer) lookup of map m. GLSL 3.30 indexes sampler
// arrays only with constants.
float shadow_tap(int m, vec3 c) {
  if (m == 0) return texture(u_shadow_map[0], c);
#if MAX_SHADOW_MAPS > 1
  if (m == 1) return texture(u_shadow_map[1], c);
#endif
#if MAX_SHADOW_MAPS > 2
  if (m == 2) return texture(u_shadow_map[2], c);
#endif
#if MAX_SHADOW_MAPS > 3
  if (m == 3) return texture(u_shadow_map[3], c);
#endif
  return 1.0;
}

// 1 where light i reaches p, 0 in its shadow, between at the edge of a soft shadow. The
// point is looked up a bias of texels off the surface towards the light (along the
// interpolated normal), then filtered over a (2r+1)^2 grid of lookups spread over the
// softness radius, r = ceil(softness / 2) up to 3: the same pattern at every pixel.
float shadow_factor(int i, vec3 p) {
  int m = u_light_shadow[i];
  if (!u_receive_shadows || m < 0) return 1.0;
  bool directional = u_light_kind[i] == LIGHT_DIRECTIONAL;
  vec3 to_light = directional ? -u_light_direction[i] : u_light_position[i] - p;
  to_light = dot(to_light, to_light) > 0.0 ? normalize(to_light) : vec3(0.0, 1.0, 0.0);
  vec3 n = dot(v_world_normal, v_world_normal) > 1e-20 ? normalize(v_world_normal) : to_light;
  if (dot(n, to_light) < 0.0) n = -n;
  float texel = u_shadow_texel[m];
  if (!directional) texel *= max(dot(p - u_light_position[i], u_light_direction[i]), 0.0);
  vec4 c = u_shadow_matrix[m] * vec4(p + n * (u_shadow_bias[m] * texel), 1.0);
  if (c.w <= 0.0) return 1.0;  // behind a spot light, which its cone leaves dark anyway
  c.xyz /= c.w;
  if (any(lessThan(c.xyz, vec3(0.0))) || any(greaterThan(c.xyz, vec3(1.0)))) return 1.0;
  float softness = u_shadow_softness[m];
  // Each lookup already filters 2x2 texels, so lookups up to 2 texels apart still blend
  // smoothly: softness 1.5 takes 3x3 of them, not 5x5.
  int r = int(min(ceil(softness * 0.5), 3.0));
  vec2 spacing = vec2(r > 0 ? softness / float(r) : 0.0) * u_shadow_inverse_size[m];
  if (r == 0) return shadow_tap(m, c.xyz);
  // The grid's four corners first: where they agree entirely (wholly lit or wholly in
  // shadow, most of a frame) the rest of the grid is skipped.
  float corners = shadow_tap(m, vec3(c.xy + vec2(-r, -r) * spacing, c.z)) + shadow_tap(m, vec3(c.xy + vec2(r, -r) * spacing, c.z)) +
                  shadow_tap(m, vec3(c.xy + vec2(-r, r) * spacing, c.z)) + shadow_tap(m, vec3(c.xy + vec2(r, r) * spacing, c.z));
  if (corners == 0.0 || corners == 4.0) return 0.25 * corners;
  float lit = corners;
  for (int y = -r; y <= r; ++y) {
    for (int x = -r; x <= r; ++x) {
      if (abs(x) == r && abs(y) == r) continue;  // a corner, already taken
      lit += shadow_tap(m, vec3(c.xy + vec2(x, y) * spacing, c.z));
    }
  }
  return lit / float((2 * r + 1) * (2 * r + 1));
}

// Direction wi from p towards light i and the radiance arriving from it at p: attenuated by
// distance (point, spot), by the cone (spot) and by shadow.
void light_at(int i, vec3 p, out vec3 wi, out vec3 radiance) {
  if (u_light_kind[i] == LIGHT_DIRECTIONAL) {
    wi = -u_light_direction[i];
    radiance = u_light_radiance[i];
  } else {
    vec3 to_light = u_light_position[i] - p;
    float d = length(to_light);
    wi = to_light / max(d, 1e-20);
    vec3 k = u_light_attenuation[i];
    radiance = u_light_radiance[i] / max(k.x + k.y * d + k.z * d * d, 1e-20);
    if (u_light_kind[i] == LIGHT_SPOT) {
      // Full inside the inner cone, nothing outside the outer, smoothstep in between.
      float c = dot(-wi, u_light_direction[i]);
      radiance *= smoothstep(u_light_spot_cos[i].y, u_light_spot_cos[i].x, c);
    }
  }
  radiance *= shadow_factor(i, p);
}

// The hemisphere's average, (Ltop + Lbottom) / 2: NOTES.md's constant ambient.
vec3 ambient_average() { return 0.5 * (u_ambient_top + u_ambient_bottom); }

// NOTES.md's hemisphere ambient: Lbottom + (Ltop - Lbottom) (N.y + 1) / 2.
vec3 hemisphere_ambient(vec3 n) { return mix(u_ambient_bottom, u_ambient_top, (n.y + 1.0) * 0.5); }

// The environment sky's radiance seen along `direction`; black without an environment sky.
vec3 environment(vec3 direction) { return u_has_environment ? texture(u_environment, direction).rgb : vec3(0.0); }

// The environment blurred by a GGX lobe of `roughness` (0 mirror, 1 rough) about `direction`:
// the prefiltered cube where the pack has one, else the environment's own mip chain as an
// approximation; black without an environment.
vec3 environment_filtered(vec3 direction, float roughness) {
  if (u_has_ibl) return textureLod(u_ibl_specular, direction, roughness * (u_ibl_levels - 1.0)).rgb;
  if (!u_has_environment) return vec3(0.0);
  // textureQueryLevels is GLSL 4.30; the sky's chain is full, so its level count follows
  // from its size.
  float levels = floor(log2(float(textureSize(u_environment, 0).x))) + 1.0;
  return textureLod(u_environment, direction, roughness * (levels - 1.0)).rgb;
}

// Diffuse light arriving at a surface facing n, as the radiance of a uniform sky that would
// light it the same (so rho_d * irradiance(n) is a Lambertian surface's radiance, in the seed's
// convention without 1/pi): from the environment's spherical harmonics where the pack has
// them, else the hemisphere ambient.
vec3 irradiance(vec3 n) {
  if (!u_has_ibl) return hemisphere_ambient(n);
  // The compiler's polynomial (compiler/image/ibl.h, docs/rendering.md "Image-based lighting"): the
  // order-2 SH already convolved with the clamped cosine, divided by pi and multiplied by each
  // basis function's constant, so the coefficients multiply plain monomials of n.
  vec3 e = u_irradiance_sh[0] + u_irradiance_sh[1] * n.y + u_irradiance_sh[2] * n.z + u_irradiance_sh[3] * n.x;
  e += u_irradiance_sh[4] * (n.x * n.y) + u_irradiance_sh[5] * (n.y * n.z) +
       u_irradiance_sh[6] * (3.0 * n.z * n.z - 1.0) + u_irradiance_sh[7] * (n.x * n.z) +
       u_irradiance_sh[8] * (n.x * n.x - n.y * n.y);
  return max(e, vec3(0.0));
}

// The split sum's environment BRDF, Karis's analytic fit (2014): the specular IBL term is
// environment_filtered(R, roughness) * (F0 * ab.x + ab.y) with ab = env_brdf_approx(N.V, roughness).
// compiler/image/ibl.h's env_brdf_approx is the same expression, for CPU references.
vec2 env_brdf_approx(float n_dot_v, float roughness) {
  vec4 r = roughness * vec4(-1.0, -0.0275, -0.572, 0.022) + vec4(1.0, 0.0425, 1.04, -0.04);
  float a004 = min(r.x * r.x, exp2(-9.28 * n_dot_v)) * r.x + r.y;
  return vec2(-1.04, 1.04) * a004 + r.zw;
}

// max(0, x)^s with 0^0 = 1, which GLSL's pow leaves undefined.
float specular_power(float x, float s) {
  if (s == 0.0) return 1.0;
  return x > 0.0 ? pow(x, s) : 0.0;
}

#if TEXGEN != TEXGEN_NONE
// ---- Texture-coordinate generation (docs/rendering.md): q = v_texgen_position ----

// The material's uv transform (also mesh.vert's), applied here to the generated coordinates.
uniform vec3 u_uv_row0;
uniform vec3 u_uv_row1;

// u of cylindrical and spherical: the angle about the pole axis, 0.5 facing +z of q.
float texgen_angle(vec3 q) {
  return (q.x == 0.0 && q.z == 0.0) ? 0.5 : atan(q.x, q.z) * (0.5 / 3.14159265358979) + 0.5;
}

#if TEXGEN == TEXGEN_TRIPLANAR
// The three planar lookups, each seen upright and unmirrored from outside its face, and
// their weights |n|^4 normalised (n in q's axes).
void triplanar(vec3 q, vec3 n, out vec2 a, out vec2 b, out vec2 c, out vec3 w) {
  vec3 s = vec3(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0, n.z >= 0.0 ? 1.0 : -1.0);
  a = vec2(0.5 - s.x * q.z, 0.5 - q.y);
  b = vec2(0.5 + q.x, 0.5 + s.y * q.z);
  c = vec2(0.5 + s.z * q.x, 0.5 - q.y);
  vec3 m = abs(n);
  w = m * m * m * m;
  float sum = w.x + w.y + w.z;
  w = sum > 0.0 ? w / sum : vec3(1.0 / 3.0);
}
#endif

// The generated (u, v) before any uv transform. Triplanar: the lookup of the face with the
// largest weight (what Surface.texcoord holds; textures blend all three).
vec2 texgen_coords() {
  vec3 q = v_texgen_position;
#if TEXGEN == TEXGEN_PLANAR
  return q.xy;
#elif TEXGEN == TEXGEN_CYLINDRICAL
  return vec2(texgen_angle(q), q.y);
#elif TEXGEN == TEXGEN_SPHERICAL
  float len = length(q);
  return vec2(texgen_angle(q), len > 0.0 ? acos(clamp(-q.y / len, -1.0, 1.0)) * (1.0 / 3.14159265358979) : 0.5);
#elif TEXGEN == TEXGEN_PROJECTOR
  return q.z > 0.0 ? q.xy / q.z : vec2(-1.0);
#else
  vec2 a, b, c;
  vec3 w;
  triplanar(q, v_texgen_normal, a, b, c, w);
  return w.x >= w.y && w.x >= w.z ? a : (w.y >= w.z ? b : c);
#endif
}

// Screen-space derivatives of texgen_coords(). The angle wraps from 1 to 0 behind the
// object; there the plain derivative is a jump of a whole texture, which would pick the
// smallest mip level along the seam, so u's derivatives come from whichever of u and
// fract(u + 0.5) is continuous at this pixel.
void texgen_gradients(vec2 uv, out vec2 dx, out vec2 dy) {
  dx = dFdx(uv);
  dy = dFdy(uv);
#if TEXGEN == TEXGEN_CYLINDRICAL || TEXGEN == TEXGEN_SPHERICAL
  float turned = fract(uv.x + 0.5);
  float tx = dFdx(turned), ty = dFdy(turned);
  if (abs(tx) + abs(ty) < abs(dx.x) + abs(dy.x)) {
    dx.x = tx;
    dy.x = ty;
  }
#endif
}

vec2 uv_through(vec3 row0, vec3 row1, vec2 uv) {
  vec3 t = vec3(uv, 1.0);
  return vec2(dot(row0, t), dot(row1, t));
}
vec2 uv_linear(vec3 row0, vec3 row1, vec2 d) { return vec2(dot(row0.xy, d), dot(row1.xy, d)); }

// Texture `t` at the generated coordinates through its uv transform (row0, row1). Behind a
// projector nothing is projected: (1, 1, 1, 1), so the texture changes nothing there.
vec4 texgen_texture(sampler2D t, vec3 row0, vec3 row1) {
#if TEXGEN == TEXGEN_TRIPLANAR
  vec2 a, b, c;
  vec3 w;
  triplanar(v_texgen_position, v_texgen_normal, a, b, c, w);
  return w.x * texture(t, uv_through(row0, row1, a)) + w.y * texture(t, uv_through(row0, row1, b)) +
         w.z * texture(t, uv_through(row0, row1, c));
#else
  vec2 uv = texgen_coords();
  vec2 dx, dy;
  texgen_gradients(uv, dx, dy);
#if TEXGEN == TEXGEN_PROJECTOR
  if (v_texgen_position.z <= 0.0) return vec4(1.0);
#endif
  return textureGrad(t, uv_through(row0, row1, uv), uv_linear(row0, row1, dx), uv_linear(row0, row1, dy));
#endif
}

// The tangent frame of the generated coordinates at this pixel, from the screen-space
// derivatives of the position and of (u, v) (Schueler's cotangent frame): dP/du for the
// tangent, and the handedness from dP/dv against cross(n, tangent), with v growing down the
// image as glTF's convention has it. False where the coordinates do not change across the
// pixel (then the caller keeps its frame).
bool texgen_frame(vec3 n, out vec3 tangent, out float handedness) {
  vec2 uv = texgen_coords();
  vec2 duv1, duv2;
  texgen_gradients(uv, duv1, duv2);
  vec3 dp1 = dFdx(v_world_position);
  vec3 dp2 = dFdy(v_world_position);
  vec3 dp2perp = cross(dp2, n);
  vec3 dp1perp = cross(n, dp1);
  vec3 t = dp2perp * duv1.x + dp1perp * duv2.x;
  vec3 b = -(dp2perp * duv1.y + dp1perp * duv2.y);  // up the image
  t -= n * dot(n, t);
  if (dot(t, t) <= 1e-20) return false;
  tangent = normalize(t);
  handedness = dot(cross(n, tangent), b) < 0.0 ? -1.0 : 1.0;
  return true;
}
#endif
