// The screen-space outline's input (docs/rendering.md, "Outlines"): for every opaque part, the
// surface's world normal and its distance from the eye, and the part's outline colour and
// width (0: the part hides what is behind it but draws no line). outline_screen.frag then
// compares neighbours. The distance, not window depth: window depth is not linear, and a
// relative test on it would depend on near and far.

uniform vec3 u_eye;
uniform vec3 u_outline_color;  // linear RGB
uniform float u_outline_width;  // pixels; 0 when the part's outline is not screen-space

in vec3 v_world_position;
in vec3 v_world_normal;

layout(location = 0) out vec4 o_geometry;  // normal xyz, distance (0 where nothing was drawn)
layout(location = 1) out vec4 o_outline;   // colour rgb, width

void main() {
  vec3 to_eye = u_eye - v_world_position;
  vec3 n = normalize(v_world_normal);
  // Culling is off: a back face seen through an open mesh is shaded as its other side, so a
  // crease does not appear where a surface merely turns away.
  if (dot(n, to_eye) < 0.0) n = -n;
  o_geometry = vec4(n, max(length(to_eye), 1e-6));
  o_outline = vec4(u_outline_color, u_outline_width);
}
