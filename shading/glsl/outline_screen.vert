// A triangle covering the screen, for the screen-space outline pass.

void main() {
  // Vertices (-1,-1), (3,-1), (-1,3): one triangle covers the whole viewport.
  vec2 ndc = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  gl_Position = vec4(ndc, 0.0, 1.0);
}
