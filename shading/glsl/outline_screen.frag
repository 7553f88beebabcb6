// The screen-space outline (docs/rendering.md, "Outlines"): a pixel of an outlined part takes
// the part's outline colour when, within its width in pixels, a neighbour is
//  - much farther away or empty (a silhouette, or the part in front of another): the distance
//    relative to this pixel's, so the test is the same near and far; only the nearer side
//    draws, so the line is the width, inside the silhouette;
//  - at about the same distance with a normal differing by more than about 37 degrees (a
//    crease, or two parts meeting): one side of each pair draws (an order on the normals), so
//    the line is again the width and not twice it.
// Every other pixel is discarded, leaving the colour pass's image as it was. Eight directions
// per distance step: a near-circular kernel at 8 fetches per pixel of width.

uniform sampler2D u_edge_geometry;  // outline_edges.frag's o_geometry
uniform sampler2D u_edge_outline;   // outline_edges.frag's o_outline

out vec4 o_color;

const float kDepthStep = 0.05;     // relative distance change per pixel that is an edge
const float kCreaseCos = 0.8;      // normals closer than this (cosine) are one surface

float order(vec3 n) { return dot(n, vec3(1.0, 2.0, 4.0)); }

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 g = texelFetch(u_edge_geometry, p, 0);
  vec4 o = texelFetch(u_edge_outline, p, 0);
  float width = o.a;
  if (g.w <= 0.0 || width <= 0.0) discard;
  ivec2 size = textureSize(u_edge_geometry, 0);
  const vec2 dirs[8] = vec2[8](vec2(1, 0), vec2(-1, 0), vec2(0, 1), vec2(0, -1), vec2(0.7071, 0.7071),
                               vec2(-0.7071, 0.7071), vec2(0.7071, -0.7071), vec2(-0.7071, -0.7071));
  int steps = int(ceil(width));
  bool edge = false;
  for (int d = 1; d <= steps && !edge; ++d) {
    float reach = min(float(d), width);
    for (int k = 0; k < 8 && !edge; ++k) {
      ivec2 at = p + ivec2(round(dirs[k] * reach));
      if (any(lessThan(at, ivec2(0))) || any(greaterThanEqual(at, size))) continue;
      vec4 q = texelFetch(u_edge_geometry, at, 0);
      float dist = length(vec2(at - p));
      if (dist > width + 0.5) continue;
      if (q.w <= 0.0 || q.w > g.w * (1.0 + kDepthStep * dist)) {
        edge = true;  // a silhouette: the neighbour is empty or well behind
      } else if (q.w >= g.w * (1.0 - kDepthStep * dist) && dot(g.xyz, q.xyz) < kCreaseCos &&
                 order(g.xyz) > order(q.xyz)) {
        edge = true;  // a crease on about the same surface
      }
    }
  }
  if (!edge) discard;
  o_color = vec4(o.rgb, 1.0);
}
