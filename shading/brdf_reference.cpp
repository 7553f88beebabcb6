// The formulas of brdf_reference.h, evaluated as written; see the header for each one.
#include "shading/brdf_reference.h"

#include <cmath>

namespace diorama::shading::reference {
namespace {

// Both directions above the surface, or the BRDF is zero.
bool above(const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
  return glm::dot(f.n, wi) > 0.0 && glm::dot(f.n, wo) > 0.0;
}

// wi + wo normalised; both are above the surface here, so the sum is never zero.
glm::dvec3 half_vector(const glm::dvec3& wi, const glm::dvec3& wo) { return glm::normalize(wi + wo); }

// max(0, x)^s with 0^0 = 1, as the GLSL defines it.
double power(double x, double s) {
  if (s == 0.0) return 1.0;
  return x > 0.0 ? std::pow(x, s) : 0.0;
}

}  // namespace

glm::dvec3 bend_view(const glm::dvec3& n, const glm::dvec3& wo) {
  const double c = glm::dot(n, wo);
  if (c >= kMinCosView) return wo;
  // Keep the view's azimuth about N and raise it to N.wo = kMinCosView exactly.
  const glm::dvec3 across = wo - c * n;
  const double l = glm::length(across);
  if (l < 1e-12) return n;  // looking straight up the normal's back: no azimuth to keep
  return kMinCosView * n + std::sqrt(1.0 - kMinCosView * kMinCosView) * (across / l);
}

Rgb brdf(const BlinnPhong& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
  if (!above(f, wi, wo)) return Rgb(0.0);
  const glm::dvec3 h = half_vector(wi, wo);
  return (m.diffuse + m.specular * power(glm::dot(f.n, h), m.shininess)) / kPi;
}

double alpha(const CookTorrance& m) {
  const double r = std::clamp(m.roughness, kMinRoughness, 1.0);
  return r * r;
}

Rgb fresnel_f0(const CookTorrance& m) {
  if (m.ior > 0.0) {
    const double r = (m.ior - 1.0) / (m.ior + 1.0);
    return Rgb(r * r);
  }
  return m.f0;
}

double distribution(Distribution d, double a, double cos_h) {
  if (cos_h <= 0.0) return 0.0;
  const double a2 = a * a;
  const double c2 = cos_h * cos_h;
  if (d == Distribution::Beckmann) {
    const double tan2 = (1.0 - c2) / c2;
    return std::exp(-tan2 / a2) / (kPi * a2 * c2 * c2);
  }
  const double k = c2 * (a2 - 1.0) + 1.0;
  return a2 / (kPi * k * k);
}

double smith_g1(Distribution d, double a, double cos_v) {
  if (cos_v <= 0.0) return 0.0;
  const double c2 = cos_v * cos_v;
  if (d == Distribution::Beckmann) {
    const double sin_v = std::sqrt(std::max(0.0, 1.0 - c2));
    if (sin_v == 0.0) return 1.0;  // tan = 0: a is infinite, Lambda 0
    const double x = cos_v / (a * sin_v);
    // (erf(x) - 1) / 2 written with erfc, which keeps its digits where erf(x) is near 1.
    const double lambda = 0.5 * (std::exp(-x * x) / (x * std::sqrt(kPi)) - std::erfc(x));
    return 1.0 / (1.0 + lambda);
  }
  const double a2 = a * a;
  return 2.0 * cos_v / (cos_v + std::sqrt(a2 + (1.0 - a2) * c2));
}

Rgb schlick(const Rgb& f0, double cos_theta) {
  const double m = 1.0 - std::clamp(cos_theta, 0.0, 1.0);
  const double m5 = m * m * m * m * m;
  return f0 + (Rgb(1.0) - f0) * m5;
}

Rgb cook_torrance_specular(const CookTorrance& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo,
                           const Rgb* fresnel_override) {
  if (!above(f, wi, wo)) return Rgb(0.0);
  const double a = alpha(m);
  const glm::dvec3 h = half_vector(wi, wo);
  const double n_wi = glm::dot(f.n, wi);
  const double n_wo = glm::dot(f.n, wo);
  const double D = distribution(m.distribution, a, glm::dot(f.n, h));
  const double G = smith_g1(m.distribution, a, n_wi) * smith_g1(m.distribution, a, n_wo);
  const Rgb F = fresnel_override ? *fresnel_override : schlick(fresnel_f0(m), glm::dot(wo, h));
  return F * (D * G / (4.0 * n_wi * n_wo));
}

Rgb brdf(const CookTorrance& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
  if (!above(f, wi, wo)) return Rgb(0.0);
  return m.diffuse / kPi + cook_torrance_specular(m, f, wi, wo);
}

Rgb brdf(const Ward& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
  if (!above(f, wi, wo)) return Rgb(0.0);
  const double ax = std::max(m.roughness_x, kMinWardRoughness);
  const double ay = std::max(m.roughness_y, kMinWardRoughness);
  const glm::dvec3 h = half_vector(wi, wo);
  const double hn = glm::dot(h, f.n);
  const double hx = glm::dot(h, f.t) / ax;
  const double hy = glm::dot(h, f.b) / ay;
  const double lobe = std::exp(-(hx * hx + hy * hy) / (hn * hn)) /
                      (4.0 * kPi * ax * ay * std::sqrt(glm::dot(f.n, wi) * glm::dot(f.n, wo)));
  return m.diffuse / kPi + m.specular * lobe;
}

Rgb brdf(const AshikhminShirley& m, const Frame& f, const glm::dvec3& wi, const glm::dvec3& wo) {
  if (!above(f, wi, wo)) return Rgb(0.0);
  const double nu = std::max(m.exponent_u, 1.0);
  const double nv = std::max(m.exponent_v, 1.0);
  const glm::dvec3 h = half_vector(wi, wo);
  const double n_wi = glm::dot(f.n, wi);
  const double n_wo = glm::dot(f.n, wo);
  const double hn = std::max(0.0, glm::dot(h, f.n));
  const double ht = glm::dot(h, f.t);
  const double hb = glm::dot(h, f.b);
  const double sin2 = ht * ht + hb * hb;
  // At h = N the exponent's limit depends on the direction of approach, but hn^e is 1 for any e.
  const double exponent = sin2 > 0.0 ? (nu * ht * ht + nv * hb * hb) / sin2 : 0.5 * (nu + nv);
  const double hk = glm::dot(h, wi);
  const Rgb F = schlick(m.specular, hk);
  const Rgb specular = F * (std::sqrt((nu + 1.0) * (nv + 1.0)) / (8.0 * kPi) * std::pow(hn, exponent) /
                            (hk * std::max(n_wi, n_wo)));
  const auto fifth = [](double x) { return x * x * x * x * x; };
  const Rgb diffuse = m.diffuse * (Rgb(1.0) - m.specular) *
                      (28.0 / (23.0 * kPi) * (1.0 - fifth(1.0 - 0.5 * n_wi)) * (1.0 - fifth(1.0 - 0.5 * n_wo)));
  return diffuse + specular;
}

double toon_tone(int bands, double n_dot_wi) {
  const int n = std::max(bands, 1);
  const double t = std::clamp(n_dot_wi, 0.0, 1.0);
  return std::ceil(t * n) / n;
}

Rgb toon_radiance(const Toon& m, const Frame& f, const glm::dvec3& wo, const Rgb& ambient,
                  std::span<const Light> lights, const std::function<Rgb(double)>& ramp) {
  const glm::dvec3 v = bend_view(f.n, wo);
  Rgb L = m.diffuse * ambient;
  for (const Light& l : lights) {
    const double n_wi = glm::dot(f.n, l.wi);
    const double t = std::max(0.0, n_wi);
    L += l.radiance * m.diffuse * (ramp ? ramp(t) : Rgb(toon_tone(m.bands, t)));
    if (n_wi <= 0.0) continue;
    const double spec = power(glm::dot(f.n, half_vector(l.wi, v)), m.shininess);
    if (spec >= m.specular_threshold) L += l.radiance * m.specular;
  }
  return L;
}

}  // namespace diorama::shading::reference
