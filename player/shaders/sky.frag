// The sky behind everything: one colour, a vertical gradient, or the environment cube map
// (the same one phong_environment reflects). `#define SKY n` matches pack::SkyKind.

in vec3 v_direction;

uniform vec3 u_sky_color;   // SKY 0
uniform vec3 u_sky_top;     // SKY 1: straight up
uniform vec3 u_sky_bottom;  // SKY 1: straight down
uniform samplerCube u_environment;  // SKY 2

out vec4 o_color;

void main() {
  vec3 d = normalize(v_direction);
#if SKY == 0
  o_color = vec4(u_sky_color, 1.0);
#elif SKY == 1
  o_color = vec4(mix(u_sky_bottom, u_sky_top, (d.y + 1.0) * 0.5), 1.0);
#else
  o_color = vec4(texture(u_environment, d).rgb, 1.0);
#endif
}
