// Image-based lighting (compiler/image/ibl.h): the prefiltered specular cube and SH irradiance against
// cases with known answers, the white furnace first.
#include "compiler/image/ibl.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>

#include "pack/pack_format.h"

namespace diorama {
namespace {

using Texel = std::array<std::uint8_t, 4>;

// The direction of face `face`'s texel centre (i, j), as the OpenGL cube map table has it.
std::array<double, 3> texel_direction(int face, std::uint32_t i, std::uint32_t j, std::uint32_t n) {
  const double s = (2.0 * i + 1.0) / n - 1.0, t = (2.0 * j + 1.0) / n - 1.0;
  std::array<double, 3> d{};
  switch (face) {
    case 0: d = {1, -t, -s}; break;
    case 1: d = {-1, -t, s}; break;
    case 2: d = {s, 1, t}; break;
    case 3: d = {s, -1, -t}; break;
    case 4: d = {s, -t, 1}; break;
    default: d = {-s, -t, -1}; break;
  }
  const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  return {d[0] / len, d[1] / len, d[2] / len};
}

// The inverse, from the same table: the face a direction selects and its texel there.
std::array<std::uint32_t, 3> direction_texel(const std::array<double, 3>& d, std::uint32_t n) {
  const double ax = std::abs(d[0]), ay = std::abs(d[1]), az = std::abs(d[2]);
  int face;
  double sc, tc, ma;
  if (ax >= ay && ax >= az) {
    face = d[0] > 0 ? 0 : 1, sc = d[0] > 0 ? -d[2] : d[2], tc = -d[1], ma = ax;
  } else if (ay >= az) {
    face = d[1] > 0 ? 2 : 3, sc = d[0], tc = d[1] > 0 ? d[2] : -d[2], ma = ay;
  } else {
    face = d[2] > 0 ? 4 : 5, sc = d[2] > 0 ? d[0] : -d[0], tc = -d[1], ma = az;
  }
  const auto texel = [n](double c) { return std::min(n - 1, std::uint32_t((c + 1.0) * 0.5 * n)); };
  return {std::uint32_t(face), texel(sc / ma), texel(tc / ma)};
}

// Six faces of `n` texels a side from `texel(face, i, j)`, each with its full sRGB mip chain,
// as the compiler's bake_environment stores a sky.
std::vector<std::vector<Image>> make_cube(std::uint32_t n,
                                          const std::function<Texel(int, std::uint32_t, std::uint32_t)>& texel) {
  std::vector<std::vector<Image>> cube;
  for (int face = 0; face < 6; ++face) {
    Image img;
    img.width = img.height = n;
    img.rgba.resize(std::size_t(n) * n * 4);
    for (std::uint32_t j = 0; j < n; ++j)
      for (std::uint32_t i = 0; i < n; ++i) {
        const Texel v = texel(face, i, j);
        std::copy(v.begin(), v.end(), img.rgba.begin() + std::ptrdiff_t((std::size_t(j) * n + i) * 4));
      }
    cube.push_back(build_mip_chain(img, true));
  }
  return cube;
}

std::vector<std::vector<Image>> uniform_cube(std::uint32_t n, Texel v) {
  return make_cube(n, [v](int, std::uint32_t, std::uint32_t) { return v; });
}

// White above the horizon (y > 0), black below: with an even face size no texel centre lies on
// the horizon, so the cube holds an exact hemisphere light.
std::vector<std::vector<Image>> hemisphere_cube(std::uint32_t n) {
  return make_cube(n, [n](int face, std::uint32_t i, std::uint32_t j) {
    return texel_direction(face, i, j, n)[1] > 0 ? Texel{255, 255, 255, 255} : Texel{0, 0, 0, 255};
  });
}

Ibl compute(const std::vector<std::vector<Image>>& cube) {
  auto r = compute_ibl(cube);
  EXPECT_TRUE(r.ok());
  return r.ok() ? *r : Ibl{};
}

// Variance of the red channel, in linear light, over every texel of level `level` of all faces.
double level_variance(const std::vector<std::vector<Image>>& cube, std::size_t level) {
  double sum = 0, sum2 = 0, count = 0;
  for (const auto& chain : cube) {
    const Image& img = chain.at(level);
    for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
      const double v = srgb_to_linear(float(img.rgba[i]) / 255.0f);
      sum += v;
      sum2 += v * v;
      ++count;
    }
  }
  const double mean = sum / count;
  return sum2 / count - mean * mean;
}

TEST(Ibl, UniformEnvironmentPrefiltersToItselfAtEveryLevel) {
  const Texel colour{200, 120, 40, 255};
  const Ibl ibl = compute(uniform_cube(32, colour));
  ASSERT_EQ(ibl.specular.size(), 6u);
  for (const auto& chain : ibl.specular) {
    ASSERT_EQ(chain.size(), pack::full_mip_count(32, 32));
    for (std::size_t level = 0; level < chain.size(); ++level) {
      const Image& img = chain[level];
      ASSERT_EQ(img.width, 32u >> level);
      ASSERT_EQ(img.height, 32u >> level);
      for (std::size_t i = 0; i < img.rgba.size(); i += 4)
        ASSERT_EQ((Texel{img.rgba[i], img.rgba[i + 1], img.rgba[i + 2], img.rgba[i + 3]}), colour)
            << "level " << level << " byte " << i;
    }
  }
}

TEST(Ibl, LevelZeroIsTheSourceMipOfAtMostTheCapSize) {
  const auto cube = make_cube(256, [](int face, std::uint32_t i, std::uint32_t j) {
    return Texel{std::uint8_t(i), std::uint8_t(j), std::uint8_t(40 * face), 255};
  });
  const Ibl ibl = compute(cube);
  ASSERT_EQ(ibl.specular.size(), 6u);
  for (std::size_t f = 0; f < 6; ++f) {
    ASSERT_EQ(ibl.specular[f].size(), pack::full_mip_count(kIblMaxFaceSize, kIblMaxFaceSize));
    EXPECT_EQ(ibl.specular[f][0].width, kIblMaxFaceSize);
    EXPECT_EQ(ibl.specular[f][0].rgba, cube[f][1].rgba) << "face " << f;
  }
}

TEST(Ibl, WhiteFurnaceIrradianceIsTheConstant) {
  for (const std::uint8_t code : {std::uint8_t(255), std::uint8_t(128)}) {
    const Ibl ibl = compute(uniform_cube(16, Texel{code, code, code, 255}));
    const float radiance = srgb_to_linear(float(code) / 255.0f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ibl.irradiance_sh[std::size_t(c)], radiance, 1e-6f) << "c0";
    for (std::size_t k = 3; k < kIrradianceShFloats; ++k) EXPECT_NEAR(ibl.irradiance_sh[k], 0.0f, 1e-6f) << k;
    for (const auto& n : {std::array<float, 3>{0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {0.6f, 0, -0.8f}}) {
      const auto e = evaluate_irradiance(ibl.irradiance_sh, n);
      for (float v : e) EXPECT_NEAR(v, radiance, 1e-6f);
    }
  }
}

// The cosine-weighted average radiance of a hemisphere light of radiance 1 is 1 facing it, 0
// facing away and 1/2 on the horizon; order-2 SH holds these exactly (the clamped cosine has
// no odd bands above 1, and a hemisphere no even zonal bands above 0 along its axis), so what
// remains is the cube's discretisation.
TEST(Ibl, HemisphereLightGivesItsAnalyticIrradiance) {
  const Ibl ibl = compute(hemisphere_cube(64));
  const auto up = evaluate_irradiance(ibl.irradiance_sh, {0, 1, 0});
  const auto down = evaluate_irradiance(ibl.irradiance_sh, {0, -1, 0});
  const auto side = evaluate_irradiance(ibl.irradiance_sh, {1, 0, 0});
  const auto side_z = evaluate_irradiance(ibl.irradiance_sh, {0, 0, -1});
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(up[c], down[c]);
    EXPECT_NEAR(up[c], 1.0f, 0.01f);
    EXPECT_NEAR(down[c], 0.0f, 0.01f);
    EXPECT_NEAR(side[c], 0.5f, 0.01f);
    EXPECT_NEAR(side_z[c], 0.5f, 0.01f);
  }
  // Halfway up, 45 degrees: (1 + sin 45) / 2 for a hemisphere light.
  const float h = std::sqrt(0.5f);
  const auto mid = evaluate_irradiance(ibl.irradiance_sh, {h, h, 0});
  EXPECT_NEAR(mid[0], (1.0f + h) / 2.0f, 0.01f);
}

// The prefiltered value of direction n at roughness r, by direct quadrature rather than by
// sampling: with N = V = n, the GGX estimator converges to the integral of L(l) (n.l) D(h) over
// the hemisphere around n (pdf(l) = D(h) / 4), divided by the same integral without L(l).
// `radiance` is the environment as a function of direction, so no cube or mip is involved.
template <class Radiance>
double reference_prefilter(const std::array<double, 3>& n, double roughness, const Radiance& radiance) {
  const double pi = 3.14159265358979323846;
  const double a2 = std::pow(roughness, 4.0);
  const std::array<double, 3> up = std::abs(n[2]) < 0.999 ? std::array<double, 3>{0, 0, 1} : std::array<double, 3>{1, 0, 0};
  std::array<double, 3> tx{up[1] * n[2] - up[2] * n[1], up[2] * n[0] - up[0] * n[2], up[0] * n[1] - up[1] * n[0]};
  const double tl = std::sqrt(tx[0] * tx[0] + tx[1] * tx[1] + tx[2] * tx[2]);
  for (double& v : tx) v /= tl;
  const std::array<double, 3> ty{n[1] * tx[2] - n[2] * tx[1], n[2] * tx[0] - n[0] * tx[2], n[0] * tx[1] - n[1] * tx[0]};
  constexpr int steps_theta = 256, steps_phi = 128;
  std::array<double, steps_phi> cos_phi{}, sin_phi{};
  for (int b = 0; b < steps_phi; ++b) {
    cos_phi[std::size_t(b)] = std::cos((b + 0.5) / steps_phi * 2 * pi);
    sin_phi[std::size_t(b)] = std::sin((b + 0.5) / steps_phi * 2 * pi);
  }
  double num = 0, den = 0;
  for (int a = 0; a < steps_theta; ++a) {
    const double theta = (a + 0.5) / steps_theta * (pi / 2);
    const double cos_l = std::cos(theta), sin_l = std::sin(theta);
    // The half vector of n and l is at theta / 2 from n.
    const double cos_h = std::cos(theta / 2);
    const double denom = cos_h * cos_h * (a2 - 1.0) + 1.0;
    const double w = cos_l * (a2 / (pi * denom * denom)) * sin_l;
    for (int b = 0; b < steps_phi; ++b) {
      const double cx = sin_l * cos_phi[std::size_t(b)], cy = sin_l * sin_phi[std::size_t(b)];
      const std::array<double, 3> l{tx[0] * cx + ty[0] * cy + n[0] * cos_l, tx[1] * cx + ty[1] * cy + n[1] * cos_l,
                                    tx[2] * cx + ty[2] * cy + n[2] * cos_l};
      num += w * radiance(l);
      den += w;
    }
  }
  return num / den;
}

// Every texel of every rough level of a prefiltered hemisphere light against the quadrature:
// this catches a wrong lobe width (alpha = r against r^2), a wrong level-to-roughness map, a
// missing N.L weight, and faces or texels filtered in the wrong direction.
TEST(Ibl, PrefilteredHemisphereMatchesDirectIntegration) {
  const std::uint32_t n = 16;
  const Ibl ibl = compute(hemisphere_cube(n));
  const std::size_t levels = ibl.specular[0].size();
  double worst = 0;
  for (std::size_t level = 1; level < levels; ++level) {
    const double roughness = double(level) / double(levels - 1);
    for (int face = 0; face < 6; ++face) {
      const Image& img = ibl.specular[std::size_t(face)][level];
      for (std::uint32_t j = 0; j < img.height; ++j)
        for (std::uint32_t i = 0; i < img.width; ++i) {
          const double expected = reference_prefilter(texel_direction(face, i, j, img.width), roughness,
                                                      [](const std::array<double, 3>& l) { return l[1] > 0 ? 1.0 : 0.0; });
          const double got = srgb_to_linear(float(img.rgba[(std::size_t(j) * img.width + i) * 4]) / 255.0f);
          worst = std::max(worst, std::abs(got - expected));
          EXPECT_NEAR(got, expected, 0.03) << "level " << level << " face " << face << " texel " << i << "," << j;
        }
    }
  }
  std::printf("largest difference from direct integration: %.4f\n", worst);
}

// The same against an environment with no symmetry: a checker whose squares differ per face,
// so a face or texel addressed the wrong way round, or noise from too few samples, shows.
TEST(Ibl, PrefilteredCheckerMatchesDirectIntegration) {
  const std::uint32_t n = 16;
  const auto value = [](std::uint32_t face, std::uint32_t i, std::uint32_t j) {
    return ((i / 4) * 3 + (j / 4) * 5 + face * 7) % 4 == 0 ? 1.0 : 0.0;
  };
  const Ibl ibl = compute(make_cube(n, [&](int face, std::uint32_t i, std::uint32_t j) {
    const std::uint8_t v = value(std::uint32_t(face), i, j) > 0 ? 255 : 0;
    return Texel{v, v, v, 255};
  }));
  const auto radiance = [&](const std::array<double, 3>& l) {
    const auto t = direction_texel(l, n);
    return value(t[0], t[1], t[2]);
  };
  const std::size_t levels = ibl.specular[0].size();
  double worst = 0;
  for (std::size_t level = 1; level < levels; ++level) {
    const double roughness = double(level) / double(levels - 1);
    for (int face = 0; face < 6; ++face) {
      const Image& img = ibl.specular[std::size_t(face)][level];
      for (std::uint32_t j = 0; j < img.height; ++j)
        for (std::uint32_t i = 0; i < img.width; ++i) {
          const double expected = reference_prefilter(texel_direction(face, i, j, img.width), roughness, radiance);
          const double got = srgb_to_linear(float(img.rgba[(std::size_t(j) * img.width + i) * 4]) / 255.0f);
          worst = std::max(worst, std::abs(got - expected));
          EXPECT_NEAR(got, expected, 0.03) << "level " << level << " face " << face << " texel " << i << "," << j;
        }
    }
  }
  std::printf("largest difference from direct integration: %.4f\n", worst);
}

// A checker of 8-texel squares: a box-filtered mip of 8 texels a face is still a perfect
// checker, while the GGX lobe at that level's roughness spans several squares.
TEST(Ibl, RougherLevelsAreSmoother) {
  const auto cube = make_cube(64, [](int face, std::uint32_t i, std::uint32_t j) {
    const bool white = ((i / 8) + (j / 8) + std::uint32_t(face)) % 2 == 0;
    return white ? Texel{255, 255, 255, 255} : Texel{0, 0, 0, 255};
  });
  const Ibl ibl = compute(cube);
  const std::size_t last = ibl.specular[0].size() - 1;
  const double v0 = level_variance(ibl.specular, 0);
  EXPECT_GT(v0, 0.2);
  EXPECT_LT(level_variance(ibl.specular, last), v0 * 0.01) << "roughness 1";
  // Levels 2 and 3 (16 and 8 texels a face, roughness 1/3 and 1/2); below that the box mips
  // themselves average whole squares to grey.
  for (std::size_t level = 2; level <= 3; ++level)
    EXPECT_LT(level_variance(ibl.specular, level), level_variance(cube, level) * 0.5) << "level " << level;
}

TEST(Ibl, OutputIsByteIdenticalAcrossRuns) {
  const auto cube = make_cube(32, [](int face, std::uint32_t i, std::uint32_t j) {
    return Texel{std::uint8_t(i * 7 + face), std::uint8_t(j * 5), std::uint8_t((i ^ j) * 8), 255};
  });
  const Ibl a = compute(cube), b = compute(cube);
  ASSERT_EQ(a.specular.size(), b.specular.size());
  for (std::size_t f = 0; f < a.specular.size(); ++f) {
    ASSERT_EQ(a.specular[f].size(), b.specular[f].size());
    for (std::size_t l = 0; l < a.specular[f].size(); ++l) EXPECT_EQ(a.specular[f][l].rgba, b.specular[f][l].rgba);
  }
  EXPECT_EQ(a.irradiance_sh, b.irradiance_sh);
}

TEST(Ibl, MalformedCubesAreRefused) {
  auto cube = uniform_cube(8, Texel{1, 2, 3, 4});
  auto five = cube;
  five.pop_back();
  EXPECT_FALSE(compute_ibl(five).ok());
  auto unequal = cube;
  unequal[3] = uniform_cube(4, Texel{1, 2, 3, 4})[3];
  EXPECT_FALSE(compute_ibl(unequal).ok());
  auto short_chain = cube;
  short_chain[1].pop_back();
  EXPECT_FALSE(compute_ibl(short_chain).ok());
  auto torn = cube;
  torn[0][2].rgba.pop_back();
  EXPECT_FALSE(compute_ibl(torn).ok());
  EXPECT_EQ(compute_ibl(torn).error(), IblError::MalformedCube);
  EXPECT_TRUE(compute_ibl(cube).ok());
}

// Karis's fit: a smooth mirror seen head-on reflects F0 (scale 1, bias 0); every value keeps
// F0 * scale + bias within [0, 1] for F0 in [0, 1].
TEST(Ibl, EnvironmentBrdfFit) {
  const auto mirror = env_brdf_approx(1.0f, 0.0f);
  EXPECT_NEAR(mirror[0], 1.0f, 0.01f);
  EXPECT_NEAR(mirror[1], 0.0f, 0.01f);
  // Grazing on a smooth surface, Fresnel reflects nearly everything whatever F0.
  const auto grazing = env_brdf_approx(0.0f, 0.0f);
  EXPECT_GT(grazing[0] * 0.04f + grazing[1], 0.9f);
  for (float r = 0; r <= 1.0f; r += 0.125f)
    for (float nv = 0; nv <= 1.0f; nv += 0.125f) {
      const auto ab = env_brdf_approx(nv, r);
      EXPECT_GE(ab[1], -0.05f);
      EXPECT_LE(ab[0] + ab[1], 1.01f);
    }
}

// A 6 x 256 x 256 sky (the size of a 1024-wide panorama's cube) is bounded: the figure is
// reported, and a generous limit for a loaded build machine catches an accidental blow-up.
TEST(Ibl, TimeForA256Cube) {
  const auto cube = make_cube(256, [](int face, std::uint32_t i, std::uint32_t j) {
    return Texel{std::uint8_t(i), std::uint8_t(j), std::uint8_t(40 * face), 255};
  });
  const auto start = std::chrono::steady_clock::now();
  const Ibl ibl = compute(cube);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("ibl_ms", std::to_string(ms));
  std::printf("compute_ibl, 6x256x256: %.1f ms\n", ms);
  EXPECT_EQ(ibl.specular.size(), 6u);
  EXPECT_LT(ms, 20000.0);
}

}  // namespace
}  // namespace diorama
