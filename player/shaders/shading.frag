// The four seed shading models of ../shared/seed/NOTES.md and an unlit one, one program per
// model: the player prepends `#define SHADING n` (0 Lambert, 1 Phong, 2 Phong with hemisphere
// ambient and a diffuse texture, 3 the same plus an environment reflection, 4 unlit: the diffuse
// colour as it is, no lights, no ambient), matching pack::Shading. Every model then adds the
// material's emissive radiance.
//
// Everything is linear RGB; the framebuffer is sRGB, so the hardware encodes on write, after
// the emission is added.
// Vectors: N the unit normal, wi towards the light, wo towards the eye, all in world space.

#define MAX_LIGHTS 16
#define LIGHT_POINT 0
#define LIGHT_DIRECTIONAL 1

in vec3 v_world_position;
in vec3 v_world_normal;
in vec2 v_uv;
in vec4 v_color;  // the mesh's vertex colour (glTF COLOR_0), linear RGBA

uniform vec3 u_eye;  // world position of the camera

uniform int u_light_count;
uniform int u_light_kind[MAX_LIGHTS];
uniform vec3 u_light_radiance[MAX_LIGHTS];     // Llight = colour * intensity
uniform vec3 u_light_position[MAX_LIGHTS];     // point lights
uniform vec3 u_light_direction[MAX_LIGHTS];    // directional: unit vector the light travels along
uniform vec3 u_light_attenuation[MAX_LIGHTS];  // point: constant, linear, quadratic

uniform vec3 u_ambient_top;     // Ltop
uniform vec3 u_ambient_bottom;  // Lbottom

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
uniform samplerCube u_environment;
uniform vec3 u_emissive;         // linear radiance the surface gives off, >= 0

out vec4 o_color;

// Direction to light i and the radiance arriving from it at point p.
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
  }
}

// max(0, x)^s with 0^0 = 1, which GLSL's pow leaves undefined.
float specular_power(float x, float s) {
  if (s == 0.0) return 1.0;
  return x > 0.0 ? pow(x, s) : 0.0;
}

void main() {
  vec3 N = normalize(v_world_normal);
  vec3 wo = normalize(u_eye - v_world_position);
  vec3 rho_d = u_diffuse;
  if (u_has_diffuse_texture) rho_d *= texture(u_diffuse_texture, v_uv).rgb;
  if (u_vertex_color) rho_d *= v_color.rgb;

#if SHADING == 4
  vec3 L = rho_d;
#else
  vec3 L = vec3(0.0);
#if SHADING == 1
  L += rho_d * 0.5 * (u_ambient_top + u_ambient_bottom);  // the hemisphere's average
#elif SHADING >= 2
  L += rho_d * mix(u_ambient_bottom, u_ambient_top, (N.y + 1.0) * 0.5);  // NOTES.md's weight
#endif

  for (int i = 0; i < u_light_count; ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, v_world_position, wi, Llight);
    float n_dot_wi = dot(N, wi);
    L += Llight * rho_d * max(0.0, n_dot_wi);
#if SHADING >= 1
    // R mirrors the light direction about N (GLSL reflect(-wi, N)); no highlight on the
    // unlit side.
    if (n_dot_wi > 0.0) {
      vec3 R = reflect(-wi, N);
      L += Llight * u_specular * specular_power(dot(R, wo), u_shininess);
    }
#endif
  }

#if SHADING == 3
  // The environment seen in the mirror direction of the view (GLSL reflect(-wo, N)).
  vec3 Rv = reflect(-wo, N);
  L += texture(u_environment, Rv).rgb * u_reflectivity;
#endif
#endif  // SHADING == 4

  L += u_emissive;
  o_color = vec4(L, 1.0);
}
