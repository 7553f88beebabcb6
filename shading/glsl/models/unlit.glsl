// The diffuse colour as it is: no lights, no ambient (main adds the emission).
vec3 shade(Surface s) { return s.base_color; }
