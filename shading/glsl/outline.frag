// The inverted hull's fragment entry: the outline's flat colour.

uniform vec3 u_outline_color;  // linear RGB
out vec4 o_color;

void main() { o_color = vec4(u_outline_color, 1.0); }
