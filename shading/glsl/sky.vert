// A triangle covering the screen at the far plane; the fragment shader turns each pixel into
// the world direction it looks along.

uniform mat4 u_inverse_view_projection;  // world-from-clip, translation removed from the view

out vec3 v_direction;

void main() {
  // Vertices (-1,-1), (3,-1), (-1,3): one triangle covers the whole viewport.
  vec2 ndc = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  vec4 far_point = u_inverse_view_projection * vec4(ndc, 1.0, 1.0);
  v_direction = far_point.xyz / far_point.w;
  gl_Position = vec4(ndc, 1.0, 1.0);
}
