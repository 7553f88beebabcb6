// pbr (docs/rendering.md, "Shading catalogue"): glTF 2.0's metallic-roughness BRDF (the
// specification's Appendix B) in the catalogue's units, pi * f like cook_torrance:
//   base = rho_d (baseColorFactor * baseColorTexture * COLOR_0),
//   r = roughness * texture.g, m = metallic * texture.b, alpha = r^2,
//   F0 = mix(0.04, base, m), F = Schlick on wo.h,
//   pi f = (1 - F) (1 - m) base + pi F D V,
// D GGX and V Smith-GGX height-correlated (V = G / (4 (N.wi)(N.wo)), so the 4 is inside).
// Image-based light from the environment, both terms times the occlusion:
//   (1 - m) base E(N) + environment_filtered(R, r) (F0 A + B),  (A, B) = env_brdf_approx(N.wo, r).
// The occlusion texture darkens only the image-based (ambient) light, as glTF says.

// Below this roughness GGX's peak outgrows a float and a point light's highlight vanishes
// between pixels; shading/brdf_reference's cook_torrance clamps the same way.
const float PBR_MIN_ROUGHNESS = 0.02;

float pbr_d_ggx(float a2, float n_h) {
  float k = n_h * n_h * (a2 - 1.0) + 1.0;
  return a2 / (BRDF_PI * k * k);
}

// Smith's height-correlated masking-shadowing over 4 (N.wi)(N.wo), both cosines > 0.
float pbr_v_smith(float a2, float n_wi, float n_wo) {
  float gv = n_wi * sqrt(n_wo * n_wo * (1.0 - a2) + a2);
  float gl = n_wo * sqrt(n_wi * n_wi * (1.0 - a2) + a2);
  return 0.5 / (gv + gl);
}

vec3 shade(Surface s) {
  vec3 n = s.normal;
  vec3 wo = brdf_view_above(n, s.view);
  vec4 mr = sample_metallic_roughness_texture(s);
  float r = clamp(u_roughness * mr.g, PBR_MIN_ROUGHNESS, 1.0);
  float metal = clamp(u_metallic * mr.b, 0.0, 1.0);
  float a2 = r * r * r * r;  // alpha^2, alpha = r^2
  vec3 base = s.base_color;
  vec3 f0 = mix(vec3(0.04), base, metal);
  vec3 diffuse = (1.0 - metal) * base;
  float n_wo = dot(n, wo);

  vec3 L = vec3(0.0);
  for (int i = 0; i < light_count(); ++i) {
    vec3 wi;
    vec3 Llight;
    light_at(i, s.position, wi, Llight);
    float n_wi = dot(n, wi);
    if (n_wi <= 0.0) continue;
    vec3 h = normalize(wi + wo);
    vec3 F = brdf_schlick(f0, dot(wo, h));
    float D = pbr_d_ggx(a2, max(dot(n, h), 0.0));
    float V = pbr_v_smith(a2, n_wi, n_wo);
    L += Llight * ((vec3(1.0) - F) * diffuse + F * (BRDF_PI * D * V)) * n_wi;
  }

  // glTF's occlusion: 1 + strength * (texture.r - 1).
  float occlusion = 1.0 + u_occlusion_strength * (sample_occlusion_texture(s).r - 1.0);
  vec2 ab = env_brdf_approx(n_wo, r);
  vec3 R = reflect(-wo, n);
  L += (diffuse * irradiance(n) + environment_filtered(R, r) * (f0 * ab.x + ab.y)) * occlusion;
  return L;
}

// main.frag adds this in place of the record's plain emissive colour.
#define MODEL_EMISSION
vec3 emission(Surface s) { return u_emissive * sample_emissive_texture(s).rgb; }
