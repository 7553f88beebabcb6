// Transforms a pack vertex to clip space and hands the fragment shader world-space position,
// normal and texture coordinates: all shading in Diorama happens in world space.
//
// The material's uv transform is applied here, per vertex: it is affine, and interpolation
// (perspective-correct or not) is a weighted mean with weights summing to one, so transforming
// before or after interpolating is the same, and the identity leaves every coordinate as it was.

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;

uniform mat4 u_model;            // world-from-model
uniform mat3 u_normal_matrix;    // inverse transpose of u_model's upper 3x3
uniform mat4 u_view_projection;  // clip-from-world
// pack::MaterialRecord::uv_transform's two rows: uv' = (dot(row0, (u, v, 1)), dot(row1, (u, v, 1)))
uniform vec3 u_uv_row0;
uniform vec3 u_uv_row1;

out vec3 v_world_position;
out vec3 v_world_normal;
out vec2 v_uv;

void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  v_world_position = world.xyz;
  v_world_normal = u_normal_matrix * a_normal;
  vec3 uv1 = vec3(a_uv, 1.0);
  v_uv = vec2(dot(u_uv_row0, uv1), dot(u_uv_row1, uv1));
  gl_Position = u_view_projection * world;
}
