// Transforms a pack vertex to clip space and hands the fragment shader world-space position,
// normal, tangent, texture coordinates and vertex colour: all shading in Diorama happens in
// world space. Every pass uses it (PASS_COLOR, PASS_SHADOW_DEPTH, PASS_OUTLINE_HULL).
//
// Two ways in, chosen by the player's defines:
//  - VERTEX_INSTANCED: a rigid mesh drawn once per instance, each instance's world-from-model
//    matrix and normal matrix read from per-instance attributes (divisor 1). The matrices are
//    the ones the uniform path would get, computed on the CPU the same way, and the arithmetic
//    below is the same, so an instanced draw lights exactly as one draw per entity did.
//  - otherwise: one entity per draw, its matrices in uniforms, and the mesh optionally posed
//    in model space first, in this order: vertex frames blended (MD2, MD3), morph targets
//    added (glTF), then linear-blend skinning (glTF). With every pose uniform at its default
//    (0 / false) this is exactly the rigid transform.
//
// The material's uv transform is applied here, per vertex: it is affine, and interpolation
// (perspective-correct or not) is a weighted mean with weights summing to one, so transforming
// before or after interpolating is the same, and the identity leaves every coordinate as it was.

// Attribute locations: keep in step with player/gpu_scene.h (attribute namespace).
layout(location = 15) in vec4 a_tangent;  // xyz, w handedness; (0, 0, 0, 0) when the mesh has none
layout(location = 0) in vec3 a_position;  // a vertex-animated mesh: frame a's
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_color;     // the constant (1, 1, 1, 1) when the mesh has no colours

#ifdef VERTEX_INSTANCED
layout(location = 8) in mat4 i_model;          // locations 8..11
layout(location = 12) in mat3 i_normal_matrix;  // locations 12..14
#else
layout(location = 4) in uvec4 a_joints;   // indices into the draw's joint matrices
layout(location = 5) in vec4 a_weights;   // sum to 1
layout(location = 6) in vec3 a_position_b;  // frame b's, for frame blending
layout(location = 7) in vec3 a_normal_b;

uniform mat4 u_model;            // world-from-model
uniform mat3 u_normal_matrix;    // inverse transpose of u_model's upper 3x3

// Frame blending: position = mix(frame a, frame b, u_frame_blend), the normal renormalised.
uniform bool u_frames;
uniform float u_frame_blend;

// Morph targets: target i's position deltas are texels u_morph_offset[i] + vertex of
// u_morph_deltas, its normal deltas u_morph_vertex_count texels further on.
uniform int u_morph_count;  // 0..MAX_MORPHS
uniform int u_morph_offset[MAX_MORPHS];
uniform float u_morph_weight[MAX_MORPHS];
uniform int u_morph_vertex_count;
uniform samplerBuffer u_morph_deltas;  // RGBA32F, w unused

// Skinning: joint j's model-from-bind matrix is the four texels (columns) at
// 4 * (u_joint_base + j) of u_joint_matrices.
uniform bool u_skinned;
uniform int u_joint_base;
uniform samplerBuffer u_joint_matrices;  // RGBA32F

mat4 joint_matrix(uint j) {
  int at = 4 * (u_joint_base + int(j));
  return mat4(texelFetch(u_joint_matrices, at), texelFetch(u_joint_matrices, at + 1),
              texelFetch(u_joint_matrices, at + 2), texelFetch(u_joint_matrices, at + 3));
}
#endif

uniform mat4 u_view_projection;  // clip-from-world
// pack::MaterialRecord::uv_transform's two rows: uv' = (dot(row0, (u, v, 1)), dot(row1, (u, v, 1)))
uniform vec3 u_uv_row0;
uniform vec3 u_uv_row1;
// Texture-coordinate generation (TEXGEN != TEXGEN_NONE): q = M * (p, 1), M's rows here, p the
// posed model-space position or (u_texgen_space == TEXGEN_WORLD) the world position. The
// fragment stage maps q to (u, v): the angle of cylindrical and spherical and the projector's
// division are not linear, so interpolating them from the vertices would smear the seam and
// bend a projected image (docs/rendering.md).
uniform vec4 u_texgen_rows[3];
uniform int u_texgen_space;

#ifdef PASS_OUTLINE_HULL
uniform float u_outline_width;  // pixels
uniform vec2 u_viewport;        // pixels

// The inverted hull: the vertex moved u_outline_width pixels across the screen, along where its
// world normal points on screen. The offset is made in pixels and turned into clip space by
// multiplying by w, so after the perspective division it is the same number of pixels at any
// distance, and dividing by the viewport makes it so at any resolution. The screen direction
// is the derivative of the projected position along the normal, d(xy / w) ~ n.xy w - xy n.w,
// normalised in pixels (not NDC) so a wide viewport does not stretch it sideways.
vec4 outline_hull(vec4 clip, vec3 world_normal) {
  vec4 n = u_view_projection * vec4(world_normal, 0.0);
  vec2 along = (n.xy * clip.w - clip.xy * n.w) * u_viewport;
  float len = length(along);
  if (len < 1e-12 || clip.w <= 0.0) return clip;  // the normal faces the eye: no silhouette here
  vec2 ndc_offset = (along / len) * (2.0 * u_outline_width) / u_viewport;
  return vec4(clip.xy + ndc_offset * clip.w, clip.zw);
}
#endif

out vec3 v_world_position;
out vec3 v_world_normal;
out vec4 v_world_tangent;
out vec2 v_uv;
out vec2 v_texcoord;
out vec4 v_color;
out vec3 v_texgen_position;
out vec3 v_texgen_normal;

void main() {
#ifdef VERTEX_INSTANCED
  vec3 position = a_position;
  vec3 normal = a_normal;
  vec4 world = i_model * vec4(a_position, 1.0);
  v_world_normal = i_normal_matrix * a_normal;
  v_world_tangent = vec4(mat3(i_model) * a_tangent.xyz, a_tangent.w);
#else
  vec3 position = a_position;
  vec3 normal = a_normal;
  vec3 tangent = a_tangent.xyz;
  if (u_frames) {
    position = mix(a_position, a_position_b, u_frame_blend);
    normal = normalize(mix(a_normal, a_normal_b, u_frame_blend));
  }
  if (u_morph_count > 0) {
    vec3 dp = vec3(0.0);
    vec3 dn = vec3(0.0);
    for (int i = 0; i < u_morph_count; ++i) {
      int at = u_morph_offset[i] + gl_VertexID;
      dp += u_morph_weight[i] * texelFetch(u_morph_deltas, at).xyz;
      dn += u_morph_weight[i] * texelFetch(u_morph_deltas, at + u_morph_vertex_count).xyz;
    }
    position += dp;
    normal += dn;
  }
  if (u_skinned) {
    mat4 skin = a_weights.x * joint_matrix(a_joints.x) + a_weights.y * joint_matrix(a_joints.y) +
                a_weights.z * joint_matrix(a_joints.z) + a_weights.w * joint_matrix(a_joints.w);
    position = (skin * vec4(position, 1.0)).xyz;
    // Normals by the inverse transpose, so a joint that scales unevenly still gives surface
    // normals; a skin matrix that flattens the vertex to nothing keeps the normal as it was.
    mat3 linear = mat3(skin);
    if (abs(determinant(linear)) > 1e-12) normal = transpose(inverse(linear)) * normal;
    tangent = linear * tangent;  // tangents follow the surface, as positions do
  }
  vec4 world = u_model * vec4(position, 1.0);
  v_world_normal = u_normal_matrix * normal;
  v_world_tangent = vec4(mat3(u_model) * tangent, a_tangent.w);
#endif
  v_world_position = world.xyz;
  vec2 texcoord = a_uv;
  v_texgen_position = vec3(0.0);
  v_texgen_normal = vec3(0.0);
#if TEXGEN != TEXGEN_NONE
  bool in_world = u_texgen_space == TEXGEN_WORLD;
  vec4 p = in_world ? world : vec4(position, 1.0);
  vec3 n = in_world ? v_world_normal : normal;
  v_texgen_position = vec3(dot(u_texgen_rows[0], p), dot(u_texgen_rows[1], p), dot(u_texgen_rows[2], p));
  // The compiler's triplanar matrix is a rotation about a centre, so normals take its 3x3 part.
  v_texgen_normal = vec3(dot(u_texgen_rows[0].xyz, n), dot(u_texgen_rows[1].xyz, n), dot(u_texgen_rows[2].xyz, n));
#endif
  v_texcoord = texcoord;
  vec3 uv1 = vec3(texcoord, 1.0);
  v_uv = vec2(dot(u_uv_row0, uv1), dot(u_uv_row1, uv1));
  v_color = a_color;
  gl_Position = u_view_projection * world;
#ifdef PASS_OUTLINE_HULL
  gl_Position = outline_hull(gl_Position, v_world_normal);
#endif
}
