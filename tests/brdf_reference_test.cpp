// The CPU reference BRDFs of shading/brdf_reference.h held to the mathematics rather than to
// themselves: the microfacet distributions are normalised, Cook-Torrance passes a white
// furnace, every BRDF is reciprocal, the anisotropic models turn with their tangent, and each
// model's diffuse part is the seed's Lambert (no 1/pi in the radiance). The GPU shaders are
// checked against these functions in brdf_render_test.cpp, so a mistake here would pass there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "shading/brdf_reference.h"

namespace diorama::shading::reference {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

glm::dvec3 spherical(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

const char* name(Distribution d) { return d == Distribution::Beckmann ? "Beckmann" : "GGX"; }

// Integral of D(h) (N.h) over the hemisphere of h, by composite Simpson in theta (D depends on
// theta alone): 2 pi * int_0^{pi/2} D(theta) cos(theta) sin(theta) d theta. Fine enough for the
// narrowest lobe tested (alpha 0.01 spans some 1,300 steps).
double projected_area(Distribution d, double a) {
  constexpr int kSteps = 200000;  // even
  const double step = (kPi / 2.0) / kSteps;
  double sum = 0.0;
  for (int i = 0; i <= kSteps; ++i) {
    const double theta = i * step;
    const double w = (i == 0 || i == kSteps) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    sum += w * distribution(d, a, std::cos(theta)) * std::cos(theta) * std::sin(theta);
  }
  return kTwoPi * sum * step / 3.0;
}

TEST(BrdfReference, MicrofacetDistributionsHaveUnitProjectedArea) {
  for (const Distribution d : {Distribution::Beckmann, Distribution::Ggx}) {
    for (const double a : {0.01, 0.05, 0.2, 0.5, 0.8, 1.0}) {
      EXPECT_NEAR(projected_area(d, a), 1.0, 1e-4) << name(d) << ", alpha " << a;
    }
  }
}

// The directional albedo of the Cook-Torrance specular lobe with F = 1, for a view at
// theta_o from the normal: int f(wi, wo) (N.wi) d wi. The integral runs over microfacet normals
// h (wi the mirror of wo about h, d wi = 4 (wo.h) d h) on a midpoint grid whose theta rows follow
// a GGX lobe of the same alpha (tan^2 theta_h = alpha^2 u / (1 - u)), so even alpha = 0.0004 is
// resolved; the grid's density is divided out, so any density would give the same integral and
// the code's own D, G and denominator are what is integrated.
double specular_albedo(Distribution d, double roughness, double theta_o) {
  const CookTorrance m{Rgb(0.0), d, roughness, Rgb(1.0), 0};
  const double a = alpha(m);
  const Frame f;
  const glm::dvec3 wo = spherical(theta_o, 0.0);
  const Rgb one(1.0);
  constexpr int kU = 1024;
  constexpr int kPhi = 256;
  double sum = 0.0;
  for (int i = 0; i < kU; ++i) {
    const double u = (i + 0.5) / kU;
    const double theta_h = std::atan(a * std::sqrt(u / (1.0 - u)));
    const double c = std::cos(theta_h);
    // The density of this grid per unit solid angle of h: the GGX D(h) (N.h).
    const double k = c * c * (a * a - 1.0) + 1.0;
    const double pdf_h = a * a / (kPi * k * k) * c;
    for (int j = 0; j < kPhi; ++j) {
      const glm::dvec3 h = spherical(theta_h, kTwoPi * (j + 0.5) / kPhi);
      const double wo_h = glm::dot(wo, h);
      if (wo_h <= 0.0) continue;
      const glm::dvec3 wi = 2.0 * wo_h * h - wo;
      if (wi.z <= 0.0) continue;
      const double pdf_wi = pdf_h / (4.0 * wo_h);
      sum += cook_torrance_specular(m, f, wi, wo, &one).x * wi.z / pdf_wi;
    }
  }
  return sum / (double(kU) * kPhi);
}

// The white furnace: with F = 1 no light is made, and with the uncorrelated Smith term little is
// lost where the surface is smooth. What is lost at high roughness is the light that leaves
// after more than one bounce between microfacets, which a single-scattering model drops by
// construction (at roughness 1 and 80 degrees GGX keeps some 0.55 of it, Beckmann 0.6).
TEST(BrdfReference, CookTorranceWhiteFurnace) {
  for (const Distribution d : {Distribution::Beckmann, Distribution::Ggx}) {
    for (const double roughness : {0.02, 0.1, 0.3, 0.5, 0.8, 1.0}) {
      for (const double degrees : {0.0, 30.0, 60.0, 80.0}) {
        const double albedo = specular_albedo(d, roughness, degrees * kPi / 180.0);
        const std::string where = std::string(name(d)) + ", roughness " + std::to_string(roughness) + ", " +
                                  std::to_string(degrees) + " degrees: albedo " + std::to_string(albedo);
        // Never more than what arrives (the quadrature's own error is far below 1e-3).
        EXPECT_LE(albedo, 1.0 + 1e-3) << where;
        EXPECT_GT(albedo, 0.25) << where;
        // Smooth: within 2% of 1 up to 60 degrees (the masking of the view itself costs the
        // rest; the tolerance is what the uncorrelated term leaves at roughness 0.3).
        if (roughness <= 0.3 && degrees <= 60.0) {
          EXPECT_GE(albedo, 0.97) << where;
        }
      }
    }
  }
}

// Smith's G1 from the distribution it belongs to, and the exact Beckmann one against the
// approximation renderers publish.
TEST(BrdfReference, SmithMaskingTermsMaskGrazingDirectionsOnly) {
  // G1 of a grazing direction masks most of it; of the normal, nothing.
  for (const Distribution d : {Distribution::Beckmann, Distribution::Ggx}) {
    EXPECT_DOUBLE_EQ(smith_g1(d, 0.5, 1.0), 1.0) << name(d);
    EXPECT_LT(smith_g1(d, 0.5, 0.05), 0.3) << name(d);
    EXPECT_GT(smith_g1(d, 0.01, 0.5), 0.999) << name(d);
  }
  // Beckmann's G1 against Walter et al.'s rational approximation (good to 0.35%), at a < 1.6.
  for (const double a_param : {0.3, 0.8, 1.2, 1.5}) {
    const double alpha_b = 0.5;
    const double cos_v = a_param * alpha_b / std::sqrt(1.0 + a_param * a_param * alpha_b * alpha_b);
    const double walter = (3.535 * a_param + 2.181 * a_param * a_param) /
                          (1.0 + 2.276 * a_param + 2.577 * a_param * a_param);
    EXPECT_NEAR(smith_g1(Distribution::Beckmann, alpha_b, cos_v), walter, 0.005) << "a " << a_param;
  }
}

// A deterministic set of direction pairs above the surface of a tilted frame.
struct Pair {
  glm::dvec3 wi, wo;
};

Frame tilted_frame() {
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 0.8, 0.5));
  const glm::dvec3 t = glm::normalize(glm::cross(glm::dvec3(0.2, 0.1, 1.0), n));
  return {n, t, glm::cross(n, t)};
}

std::vector<Pair> pairs_above(const Frame& f, int count) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto draw = [&]() {
    for (;;) {
      const glm::dvec3 v(u(rng), u(rng), u(rng));
      const double l = glm::length(v);
      if (l < 0.1 || l > 1.0) continue;
      const glm::dvec3 d = v / l;
      if (glm::dot(d, f.n) > 0.02) return d;
    }
  };
  std::vector<Pair> out;
  for (int i = 0; i < count; ++i) out.push_back({draw(), draw()});
  return out;
}

template <class Model>
void expect_reciprocal(const Model& m, const char* what) {
  const Frame f = tilted_frame();
  int nonzero = 0;
  for (const Pair& p : pairs_above(f, 2000)) {
    const Rgb a = brdf(m, f, p.wi, p.wo);
    const Rgb b = brdf(m, f, p.wo, p.wi);
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(a[c])) << what;
      ASSERT_NEAR(a[c], b[c], 1e-12 * std::max(1.0, std::abs(a[c]))) << what << ", channel " << c;
    }
    if (a.x > 1e-6) ++nonzero;
  }
  EXPECT_GT(nonzero, 300) << what << ": too few pairs where the BRDF is not zero";
}

// Coloured, so a channel mix-up shows; no diffuse, so the specular lobes alone are compared.
TEST(BrdfReference, EveryModelIsReciprocal) {
  expect_reciprocal(BlinnPhong{Rgb(0.0), {0.9, 0.6, 0.3}, 20}, "blinn_phong");
  for (const Distribution d : {Distribution::Beckmann, Distribution::Ggx}) {
    expect_reciprocal(CookTorrance{Rgb(0.0), d, 0.4, {0.9, 0.5, 0.1}, 0}, name(d));
    expect_reciprocal(CookTorrance{Rgb(0.2), d, 0.7, Rgb(0.0), 1.5}, name(d));
  }
  expect_reciprocal(Ward{Rgb(0.0), {0.5, 0.4, 0.3}, 0.15, 0.45}, "ward");
  expect_reciprocal(AshikhminShirley{{0.4, 0.3, 0.2}, {0.3, 0.2, 0.05}, 10, 300}, "ashikhmin_shirley");
}

// Fresnel on N.wo rather than on the microfacet's angle h.wo is the classic mistake, and it
// breaks reciprocity: the test above would catch it. Shown here on the formula itself.
TEST(BrdfReference, FresnelOnTheViewAngleWouldNotBeReciprocal) {
  const Frame f = tilted_frame();
  const CookTorrance m{Rgb(0.0), Distribution::Ggx, 0.4, Rgb(0.04), 0};
  double worst = 0.0;
  for (const Pair& p : pairs_above(f, 500)) {
    const Rgb with_n_wo = schlick(m.f0, glm::dot(f.n, p.wo));
    const Rgb with_n_wi = schlick(m.f0, glm::dot(f.n, p.wi));
    const Rgb a = cook_torrance_specular(m, f, p.wi, p.wo, &with_n_wo);
    const Rgb b = cook_torrance_specular(m, f, p.wo, p.wi, &with_n_wi);
    worst = std::max(worst, std::abs(a.x - b.x) / std::max(a.x, 1e-9));
  }
  EXPECT_GT(worst, 0.1);
}

// Swapping the two roughness values is the same surface turned by 90 degrees about N.
template <class Model>
void expect_turns_with_tangent(const Model& m, const Model& swapped, const char* what) {
  const Frame f = tilted_frame();
  const Frame turned{f.n, f.b, -f.t};
  double differs = 0.0;
  for (const Pair& p : pairs_above(f, 2000)) {
    const Rgb a = brdf(m, turned, p.wi, p.wo);
    const Rgb b = brdf(swapped, f, p.wi, p.wo);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(a[c], b[c], 1e-12 * std::max(1.0, std::abs(a[c]))) << what;
    differs = std::max(differs, std::abs(brdf(m, f, p.wi, p.wo).x - b.x) / std::max(b.x, 1e-9));
  }
  // And the anisotropy is real: the unturned surface differs from the swapped one.
  EXPECT_GT(differs, 0.5) << what << " is not anisotropic";
}

TEST(BrdfReference, AnisotropicModelsTurnWithTheirTangent) {
  expect_turns_with_tangent(Ward{Rgb(0.1), {0.5, 0.4, 0.3}, 0.1, 0.4}, Ward{Rgb(0.1), {0.5, 0.4, 0.3}, 0.4, 0.1},
                            "ward");
  expect_turns_with_tangent(AshikhminShirley{{0.4, 0.3, 0.2}, {0.3, 0.2, 0.05}, 20, 400},
                            AshikhminShirley{{0.4, 0.3, 0.2}, {0.3, 0.2, 0.05}, 400, 20}, "ashikhmin_shirley");
}

// The first roughness (or exponent) belongs to the tangent: with a rougher tangent the lobe
// reaches further along it. A half-vector tilted by the same angle towards t and towards b.
TEST(BrdfReference, FirstRoughnessRunsAlongTheTangent) {
  const Frame f;  // n = z, t = x, b = y
  const glm::dvec3 wo(0, 0, 1);
  const double tilt = 0.15;
  const auto mirror = [&](const glm::dvec3& h) { return 2.0 * glm::dot(wo, h) * h - wo; };
  const glm::dvec3 along_t = mirror(glm::dvec3(std::sin(tilt), 0, std::cos(tilt)));
  const glm::dvec3 along_b = mirror(glm::dvec3(0, std::sin(tilt), std::cos(tilt)));
  const Ward ward{Rgb(0.0), Rgb(1.0), 0.3, 0.05};
  EXPECT_GT(brdf(ward, f, along_t, wo).x, 100.0 * brdf(ward, f, along_b, wo).x);
  const AshikhminShirley as{Rgb(0.0), Rgb(1.0), 20, 1000};  // small exponent: a wide lobe
  EXPECT_GT(brdf(as, f, along_t, wo).x, 100.0 * brdf(as, f, along_b, wo).x);
}

// The specular albedo at normal incidence, by a fine midpoint grid over the hemisphere of wi.
template <class Model>
double albedo_at_normal(const Model& m) {
  const Frame f;
  const glm::dvec3 wo(0, 0, 1);
  constexpr int kTheta = 4000;
  constexpr int kPhi = 64;
  double sum = 0.0;
  for (int i = 0; i < kTheta; ++i) {
    const double theta = (kPi / 2.0) * (i + 0.5) / kTheta;
    for (int j = 0; j < kPhi; ++j) {
      const glm::dvec3 wi = spherical(theta, kTwoPi * (j + 0.5) / kPhi);
      sum += brdf(m, f, wi, wo).x * wi.z * std::sin(theta);
    }
  }
  return sum * (kPi / 2.0 / kTheta) * (kTwoPi / kPhi);
}

// Ward's 1 / (4 pi ax ay) and Ashikhmin-Shirley's sqrt((nu + 1)(nv + 1)) / (8 pi) normalise
// their lobes: a white lobe reflects about all the light at normal incidence, a factor of pi
// (or 4) too many or too few would not.
TEST(BrdfReference, AnisotropicLobesAreNormalised) {
  EXPECT_NEAR(albedo_at_normal(Ward{Rgb(0.0), Rgb(1.0), 0.05, 0.1}), 1.0, 0.03);
  EXPECT_NEAR(albedo_at_normal(AshikhminShirley{Rgb(0.0), Rgb(1.0), 100, 400}), 1.0, 0.05);
  // The coupled diffuse of a white Rd with Rs = 0 reflects at most what arrives.
  const double diffuse = albedo_at_normal(AshikhminShirley{Rgb(1.0), Rgb(0.0), 100, 100});
  EXPECT_LE(diffuse, 1.0);
  EXPECT_GT(diffuse, 0.9);
}

// The diffuse part of every model in the radiance is the seed's Lambert,
// Llight * rho_d * max(0, N.wi): the BRDF's 1/pi is cancelled by the radiance's pi.
TEST(BrdfReference, DiffuseRadianceIsTheSeedLambert) {
  const Frame f = tilted_frame();
  const Rgb rho_d{0.7, 0.5, 0.35};
  const Rgb ambient{0.1, 0.2, 0.3};
  for (const Pair& p : pairs_above(f, 50)) {
    const Light light{p.wi, {0.9, 0.8, 0.7}};
    const Rgb seed = rho_d * ambient + light.radiance * rho_d * glm::dot(f.n, p.wi);
    const std::span<const Light> lights(&light, 1);
    const auto near = [&](const Rgb& got, const char* what) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], seed[c], 1e-12) << what;
    };
    near(radiance(BlinnPhong{rho_d, Rgb(0.0), 10}, f, p.wo, ambient, lights), "blinn_phong");
    // Schlick's F is not zero even for F0 = 0, so the lobe is taken out as the radiance adds it.
    const CookTorrance ct{rho_d, Distribution::Ggx, 0.5, Rgb(0.0), 0};
    near(radiance(ct, f, p.wo, ambient, lights) -
             light.radiance * kPi * cook_torrance_specular(ct, f, p.wi, p.wo) * glm::dot(f.n, p.wi),
         "cook_torrance");
    near(radiance(Ward{rho_d, Rgb(0.0), 0.2, 0.3}, f, p.wo, ambient, lights), "ward");
  }
}

TEST(BrdfReference, BlinnPhongPeaksAtRhoSWhereTheHalfVectorIsTheNormal) {
  const Frame f;
  const glm::dvec3 wi = glm::normalize(glm::dvec3(0.5, 0, 1));
  const glm::dvec3 wo = glm::normalize(glm::dvec3(-0.5, 0, 1));
  const BlinnPhong m{Rgb(0.0), {0.4, 0.3, 0.2}, 50};
  const Light light{wi, Rgb(1.0)};
  const Rgb L = radiance(m, f, wo, Rgb(0.0), std::span<const Light>(&light, 1));
  // Llight * rho_s * (N.h)^s * N.wi with N.h = 1.
  EXPECT_NEAR(L.x, 0.4 * wi.z, 1e-12);
  EXPECT_NEAR(L.z, 0.2 * wi.z, 1e-12);
  // Off the mirror direction the lobe is (N.h)^s, which is wider than the seed Phong's (R.wo)^s.
  const glm::dvec3 off = glm::normalize(glm::dvec3(-0.2, 0, 1));
  const Rgb L_off = radiance(m, f, off, Rgb(0.0), std::span<const Light>(&light, 1));
  const double n_h = glm::normalize(wi + off).z;
  EXPECT_NEAR(L_off.x, 0.4 * std::pow(n_h, 50.0) * wi.z, 1e-12);
  const double phong = 0.4 * std::pow(glm::dot(glm::reflect(-wi, f.n), off), 50.0);
  EXPECT_GT(L_off.x, 2.0 * phong) << "the half-vector lobe, not the mirror one";
}

TEST(BrdfReference, ToonHasExactlyItsBandCountOfLitTones) {
  for (const int bands : {1, 2, 3, 5}) {
    std::set<double> tones;
    for (int i = 1; i <= 1000; ++i) tones.insert(toon_tone(bands, i / 1000.0));
    EXPECT_EQ(tones.size(), std::size_t(bands)) << bands << " bands";
    EXPECT_DOUBLE_EQ(*tones.rbegin(), 1.0) << "a surface facing the light shows its full colour";
    EXPECT_DOUBLE_EQ(toon_tone(bands, 0.0), 0.0);
    EXPECT_DOUBLE_EQ(toon_tone(bands, -0.5), 0.0);
  }
  EXPECT_DOUBLE_EQ(toon_tone(3, 0.3), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(toon_tone(3, 0.5), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(toon_tone(0, 0.5), 1.0) << "clamped to one band";
}

TEST(BrdfReference, ToonRadianceIsTheBandTimesLightPlusAFlatHighlight) {
  const Frame f;
  const Toon m{{0.6, 0.4, 0.2}, {0.3, 0.3, 0.3}, 40, 3, 0.5};
  const Rgb ambient{0.05, 0.05, 0.05};
  // 60 degrees from the normal: N.wi = 0.5, the second of three tones.
  const Light at_60{glm::dvec3(std::sqrt(0.75), 0, 0.5), Rgb(2.0)};
  const std::span<const Light> lights(&at_60, 1);
  // Viewed from the mirror direction: N.h = 1, the highlight is on.
  const Rgb lit = toon_radiance(m, f, glm::dvec3(-std::sqrt(0.75), 0, 0.5), ambient, lights);
  const Rgb want = m.diffuse * ambient + 2.0 * (m.diffuse * (2.0 / 3.0) + m.specular);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(lit[c], want[c], 1e-12);
  // Viewed from the light's side: no highlight, the band alone.
  const Rgb band = toon_radiance(m, f, glm::normalize(glm::dvec3(1, 0, 0.2)), ambient, lights);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(band[c], m.diffuse[c] * (ambient[c] + 2.0 * (2.0 / 3.0)), 1e-12);
  // A ramp replaces the bands, on the unlit side too.
  const auto ramp = [](double t) { return Rgb(0.1 + 0.5 * t, 0.2, 0.3); };
  const Light behind{glm::dvec3(0, 0, -1), Rgb(1.0)};
  const Rgb unlit = toon_radiance(m, f, glm::dvec3(0, 0, 1), Rgb(0.0), std::span<const Light>(&behind, 1), ramp);
  EXPECT_NEAR(unlit.x, 0.6 * 0.1, 1e-12);
  EXPECT_NEAR(unlit.y, 0.4 * 0.2, 1e-12);
}

TEST(BrdfReference, GrazingAndBelowTheSurfaceAreFiniteAndZero) {
  const Frame f;
  const glm::dvec3 below(0, 0.6, -0.8);
  const glm::dvec3 up(0, 0, 1);
  const glm::dvec3 grazing = glm::normalize(glm::dvec3(1, 0, 1e-9));
  const CookTorrance ct{Rgb(0.5), Distribution::Beckmann, 0.0, Rgb(0.04), 0};  // clamped roughness
  const AshikhminShirley as{Rgb(0.5), Rgb(0.1), 0, 1e6};
  const Ward ward{Rgb(0.5), Rgb(0.1), 0, 0};
  for (const auto& [wi, wo] : {std::pair{below, up}, std::pair{up, below}, std::pair{grazing, up}, std::pair{up, up}}) {
    for (const Rgb& v : {brdf(ct, f, wi, wo), brdf(as, f, wi, wo), brdf(ward, f, wi, wo)}) {
      for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(v[c]));
      if (wi.z < 0 || wo.z < 0) {
        EXPECT_EQ(v, Rgb(0.0));
      }
    }
  }
  // The view bent back above the surface at a silhouette.
  const glm::dvec3 bent = bend_view(up, below);
  EXPECT_NEAR(glm::dot(bent, up), kMinCosView, 1e-6);
  EXPECT_NEAR(glm::length(bent), 1.0, 1e-12);
}

TEST(BrdfReference, IndexOfRefractionGivesF0) {
  const CookTorrance glass{Rgb(0.0), Distribution::Ggx, 0.5, Rgb(0.9), 1.5};
  EXPECT_NEAR(fresnel_f0(glass).x, 0.04, 1e-12);
  const CookTorrance metal{Rgb(0.0), Distribution::Ggx, 0.5, {0.9, 0.6, 0.3}, 0};
  EXPECT_EQ(fresnel_f0(metal), Rgb(0.9, 0.6, 0.3));
  EXPECT_EQ(schlick(Rgb(0.04), 1.0), Rgb(0.04));
  EXPECT_EQ(schlick(Rgb(0.04), 0.0), Rgb(1.0));
}

}  // namespace
}  // namespace diorama::shading::reference
