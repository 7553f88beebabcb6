// NOTES.md 3: Phong with the hemisphere ambient and rho_d from the diffuse texture (main.frag
// has multiplied it into base_color); lib/phong.glsl.
vec3 shade(Surface s) { return phong_hemisphere(s); }
