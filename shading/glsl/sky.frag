// The sky behind everything: one colour, a vertical gradient, or the environment cube map
// (the same one phong_environment reflects). SKY is one of SKY_COLOR, SKY_GRADIENT,
// SKY_ENVIRONMENT (shading/catalogue.cpp).

in vec3 v_direction;

uniform vec3 u_sky_color;   // SKY_COLOR
uniform vec3 u_sky_top;     // SKY_GRADIENT: straight up
uniform vec3 u_sky_bottom;  // SKY_GRADIENT: straight down
uniform samplerCube u_environment;  // SKY_ENVIRONMENT

out vec4 o_color;

void main() {
  vec3 d = normalize(v_direction);
#if SKY == SKY_COLOR
  o_color = vec4(u_sky_color, 1.0);
#elif SKY == SKY_GRADIENT
  o_color = vec4(mix(u_sky_bottom, u_sky_top, (d.y + 1.0) * 0.5), 1.0);
#else
  o_color = vec4(texture(u_environment, d).rgb, 1.0);
#endif
}
