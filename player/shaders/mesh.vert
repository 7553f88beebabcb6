// Transforms a pack vertex to clip space and hands the fragment shader world-space position,
// normal and texture coordinates: all shading in Diorama happens in world space.

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;

uniform mat4 u_model;            // world-from-model
uniform mat3 u_normal_matrix;    // inverse transpose of u_model's upper 3x3
uniform mat4 u_view_projection;  // clip-from-world

out vec3 v_world_position;
out vec3 v_world_normal;
out vec2 v_uv;

void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  v_world_position = world.xyz;
  v_world_normal = u_normal_matrix * a_normal;
  v_uv = a_uv;
  gl_Position = u_view_projection * world;
}
