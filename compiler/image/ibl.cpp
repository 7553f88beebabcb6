// Prefiltered specular cube and SH irradiance (compiler/image/ibl.h has the conventions).
#include "compiler/image/ibl.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <new>
#include <numbers>
#include <system_error>
#include <thread>

#include "pack/pack_format.h"

namespace diorama {
namespace {

constexpr double kPi = std::numbers::pi;

// As image.cpp rounds: exactly 0..255, half up, NaN to 0.
std::uint8_t to_unorm8(double v) {
  if (!(v > 0.0)) return 0;
  if (v >= 1.0) return 255;
  return static_cast<std::uint8_t>(v * 255.0 + 0.5);
}

struct Vec3 {
  double x, y, z;
};
Vec3 operator*(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Vec3 normalize(const Vec3& a) { return a * (1.0 / std::sqrt(dot(a, a))); }

// Face `face`'s direction at (s, t) in [-1, 1], t growing downwards (memory row 0 is t = -1):
// the OpenGL cube map table, as equirect_to_cube (image.cpp) uses it.
Vec3 face_direction(int face, double s, double t) {
  switch (face) {
    case 0: return {1, -t, -s};
    case 1: return {-1, -t, s};
    case 2: return {s, 1, t};
    case 3: return {s, -1, -t};
    case 4: return {s, -t, 1};
    default: return {-s, -t, -1};
  }
}

// The inverse: the face a direction selects (major axis, ties to x then y) and (s, t) in [-1, 1].
int direction_face(const Vec3& d, double& s, double& t) {
  const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  if (ax >= ay && ax >= az) {
    s = (d.x > 0 ? -d.z : d.z) / ax;
    t = -d.y / ax;
    return d.x > 0 ? 0 : 1;
  }
  if (ay >= az) {
    s = d.x / ay;
    t = (d.y > 0 ? d.z : -d.z) / ay;
    return d.y > 0 ? 2 : 3;
  }
  s = (d.z > 0 ? d.x : -d.x) / az;
  t = -d.y / az;
  return d.z > 0 ? 4 : 5;
}

// Texel centre coordinate in [-1, 1]: integer numerators keep opposite texels exact negatives.
double texel_centre(std::uint32_t i, std::uint32_t size) {
  return (2.0 * double(i) + 1.0 - double(size)) / double(size);
}

// The environment in linear light, one float RGBA pyramid from the source level of face size
// `base` down: levels[l] is 6 faces of (base >> l)^2 texels, face-major.
struct LinearCube {
  std::vector<std::uint32_t> sizes;
  std::vector<std::vector<float>> levels;

  void fetch(std::uint32_t level, int face, double s, double t, double out[4]) const {
    const std::uint32_t n = sizes[level];
    const float* texels = levels[level].data() + std::size_t(face) * n * n * 4;
    // Bilinear, clamped at the face edge: at these sizes the seam is below 8-bit precision.
    const double u = std::clamp((s + 1.0) * 0.5 * n - 0.5, 0.0, double(n - 1));
    const double v = std::clamp((t + 1.0) * 0.5 * n - 0.5, 0.0, double(n - 1));
    const std::uint32_t x0 = static_cast<std::uint32_t>(u), y0 = static_cast<std::uint32_t>(v);
    const std::uint32_t x1 = std::min(x0 + 1, n - 1), y1 = std::min(y0 + 1, n - 1);
    const double fu = u - x0, fv = v - y0;
    const float* a = texels + (std::size_t(y0) * n + x0) * 4;
    const float* b = texels + (std::size_t(y0) * n + x1) * 4;
    const float* c = texels + (std::size_t(y1) * n + x0) * 4;
    const float* d = texels + (std::size_t(y1) * n + x1) * 4;
    for (int k = 0; k < 4; ++k) {
      const double top = a[k] * (1.0 - fu) + b[k] * fu;
      const double bottom = c[k] * (1.0 - fu) + d[k] * fu;
      out[k] = top * (1.0 - fv) + bottom * fv;
    }
  }

  // Trilinear at a fractional level, clamped to the pyramid.
  void sample(const Vec3& dir, double lod, double out[4]) const {
    double s = 0, t = 0;
    const int face = direction_face(dir, s, t);
    lod = std::clamp(lod, 0.0, double(sizes.size() - 1));
    const std::uint32_t l0 = static_cast<std::uint32_t>(lod);
    const std::uint32_t l1 = std::min<std::uint32_t>(l0 + 1, std::uint32_t(sizes.size() - 1));
    const double f = lod - l0;
    double a[4], b[4];
    fetch(l0, face, s, t, a);
    if (f > 0.0 && l1 != l0) {
      fetch(l1, face, s, t, b);
      for (int k = 0; k < 4; ++k) out[k] = a[k] * (1.0 - f) + b[k] * f;
    } else {
      for (int k = 0; k < 4; ++k) out[k] = a[k];
    }
  }
};

bool well_formed(std::span<const std::vector<Image>> cube) {
  if (cube.size() != 6 || cube[0].empty()) return false;
  const std::uint32_t size = cube[0][0].width;
  if (size == 0) return false;
  const std::uint32_t levels = pack::full_mip_count(size, size);
  for (const std::vector<Image>& chain : cube) {
    if (chain.size() != levels) return false;
    for (std::uint32_t l = 0; l < levels; ++l) {
      const Image& img = chain[l];
      const std::uint32_t n = std::max<std::uint32_t>(1, size >> l);
      if (img.width != n || img.height != n || img.rgba.size() != std::size_t(n) * n * 4) return false;
    }
  }
  return true;
}

// The source level whose face size is the largest not above `cap`.
std::uint32_t level_at_most(std::span<const std::vector<Image>> cube, std::uint32_t cap) {
  std::uint32_t l = 0;
  while (l + 1 < cube[0].size() && cube[0][l].width > cap) ++l;
  return l;
}

LinearCube decode_linear(std::span<const std::vector<Image>> cube, std::uint32_t first) {
  float table[256];
  for (int i = 0; i < 256; ++i) table[i] = srgb_to_linear(float(i) / 255.0f);
  LinearCube out;
  for (std::uint32_t l = first; l < cube[0].size(); ++l) {
    const std::uint32_t n = cube[0][l].width;
    std::vector<float> texels(std::size_t(6) * n * n * 4);
    for (std::size_t f = 0; f < 6; ++f) {
      const std::vector<std::uint8_t>& src = cube[f][l].rgba;
      float* dst = texels.data() + f * n * n * 4;
      for (std::size_t i = 0; i < src.size(); ++i)
        dst[i] = (i % 4 == 3) ? float(src[i]) / 255.0f : table[src[i]];
    }
    out.sizes.push_back(n);
    out.levels.push_back(std::move(texels));
  }
  return out;
}

// Van der Corput radical inverse in base 2: the second Hammersley coordinate.
double radical_inverse(std::uint32_t bits) {
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return double(bits) * 2.3283064365386963e-10;  // 2^-32
}

// One GGX sample in the frame where N = V = (0, 0, 1): the reflected direction L, its N.L
// weight and the source level whose texel solid angle matches the sample's.
struct LobeSample {
  Vec3 l;
  double weight;
  double lod;
};

std::vector<LobeSample> lobe_samples(double roughness, std::uint32_t source_size, std::uint32_t count) {
  const double alpha = roughness * roughness;
  const double a2 = alpha * alpha;
  const double texel_solid_angle = 4.0 * kPi / (6.0 * double(source_size) * source_size);
  std::vector<LobeSample> out;
  for (std::uint32_t i = 0; i < count; ++i) {
    const double phi = 2.0 * kPi * (double(i) / count);
    const double xi = radical_inverse(i);
    const double cos_h = std::sqrt((1.0 - xi) / (1.0 + (a2 - 1.0) * xi));
    const double sin_h = std::sqrt(std::max(0.0, 1.0 - cos_h * cos_h));
    const Vec3 h{sin_h * std::cos(phi), sin_h * std::sin(phi), cos_h};
    const Vec3 l = h * (2.0 * cos_h) + Vec3{0, 0, -1};  // reflect V = N about H
    const double n_dot_l = l.z;
    if (!(n_dot_l > 0.0)) continue;
    // pdf(L) = D(H) (N.H) / (4 V.H) = D / 4 with N = V.
    const double denom = cos_h * cos_h * (a2 - 1.0) + 1.0;
    const double d = a2 / (kPi * denom * denom);
    const double sample_solid_angle = 1.0 / (double(count) * d * 0.25);
    // No +1 bias (Karis adds one against aliasing): against direct integration
    // (tests/ibl_test.cpp) bias 0 was closest, 0.015 against 0.027, and 8-bit skies have no
    // fireflies to hide.
    const double lod = 0.5 * std::log2(sample_solid_angle / texel_solid_angle);
    out.push_back({l, n_dot_l, lod});
  }
  return out;
}

Image prefilter_face(const LinearCube& src, const std::vector<LobeSample>& lobe, int face, std::uint32_t size) {
  Image img;
  img.width = img.height = size;
  img.rgba.resize(std::size_t(size) * size * 4);
  for (std::uint32_t j = 0; j < size; ++j) {
    for (std::uint32_t i = 0; i < size; ++i) {
      const Vec3 n = normalize(face_direction(face, texel_centre(i, size), texel_centre(j, size)));
      const Vec3 up = std::abs(n.z) < 0.999 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
      const Vec3 tx = normalize(cross(up, n));
      const Vec3 ty = cross(n, tx);
      double sum[4] = {0, 0, 0, 0};
      double total = 0;
      for (const LobeSample& ls : lobe) {
        const Vec3 l = tx * ls.l.x + ty * ls.l.y + n * ls.l.z;
        double v[4];
        src.sample(l, ls.lod, v);
        for (int k = 0; k < 4; ++k) sum[k] += v[k] * ls.weight;
        total += ls.weight;
      }
      const std::size_t o = (std::size_t(j) * size + i) * 4;
      for (int k = 0; k < 4; ++k) {
        const double linear = total > 0 ? sum[k] / total : 0.0;
        img.rgba[o + std::size_t(k)] =
            k == 3 ? to_unorm8(linear) : to_unorm8(double(linear_to_srgb(static_cast<float>(linear))));
      }
    }
  }
  return img;
}

// Faces large enough to be worth a thread of their own; below it the thread costs more.
constexpr std::uint32_t kThreadedFaceSize = 16;

void prefilter_level(const LinearCube& src, double roughness, std::uint32_t size,
                     std::vector<std::vector<Image>>& faces) {
  const std::vector<LobeSample> lobe = lobe_samples(roughness, src.sizes[0], kIblSampleCount);
  // The six faces are independent and each is computed by the same code in the same order on
  // whichever thread runs it, so the bytes are those of one thread; only the wall time differs.
  std::array<Image, 6> images;
  std::array<std::exception_ptr, 6> errors;
  const auto run = [&](int face) {
    try {
      images[std::size_t(face)] = prefilter_face(src, lobe, face, size);
    } catch (...) {
      errors[std::size_t(face)] = std::current_exception();
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int face = 1; face < 6; ++face) {
      if (size < kThreadedFaceSize) {
        run(face);
        continue;
      }
      try {
        pool.emplace_back(run, face);
      } catch (const std::system_error&) {
        run(face);  // no thread to be had: this one does it
      }
    }
    run(0);
  }  // the pool joins here
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  for (std::size_t face = 0; face < 6; ++face) faces[face].push_back(std::move(images[face]));
}

// Solid angle of the cube-face region [-1, x] x [-1, y] seen from the centre, up to a constant
// that cancels in differences: exact texel solid angles, which sum to 4 pi, so a uniform
// environment's c0 is its radiance to rounding.
double area_element(double x, double y) { return std::atan2(x * y, std::sqrt(x * x + y * y + 1.0)); }

IrradianceSh project_irradiance(const LinearCube& src) {
  // Real SH basis Y_k = K_k * p_k(n) with p the polynomials of ibl.h's E(n).
  const double k0 = 0.5 * std::sqrt(1.0 / kPi);
  const double k1 = std::sqrt(3.0 / (4.0 * kPi));
  const double k2 = 0.5 * std::sqrt(15.0 / kPi);
  const double k20 = 0.25 * std::sqrt(5.0 / kPi);
  const double k22 = 0.25 * std::sqrt(15.0 / kPi);
  const double basis_k[9] = {k0, k1, k1, k1, k2, k2, k20, k2, k22};
  // Convolution with the clamped cosine (A_l of Ramamoorthi and Hanrahan 2001), divided by pi
  // so that E is an average radiance rather than an irradiance.
  const double band[9] = {1.0, 2.0 / 3, 2.0 / 3, 2.0 / 3, 0.25, 0.25, 0.25, 0.25, 0.25};

  const std::uint32_t n = src.sizes[0];
  double coeff[9][3] = {};
  for (int face = 0; face < 6; ++face) {
    const float* texels = src.levels[0].data() + std::size_t(face) * n * n * 4;
    for (std::uint32_t j = 0; j < n; ++j) {
      for (std::uint32_t i = 0; i < n; ++i) {
        const double s = texel_centre(i, n), t = texel_centre(j, n), h = 1.0 / n;
        const double w = area_element(s - h, t - h) - area_element(s - h, t + h) - area_element(s + h, t - h) +
                         area_element(s + h, t + h);
        const Vec3 d = normalize(face_direction(face, s, t));
        const double p[9] = {1.0, d.y, d.z, d.x, d.x * d.y, d.y * d.z, 3.0 * d.z * d.z - 1.0, d.x * d.z,
                             d.x * d.x - d.y * d.y};
        const float* texel = texels + (std::size_t(j) * n + i) * 4;
        for (int k = 0; k < 9; ++k) {
          const double y = basis_k[k] * p[k] * w;
          for (int c = 0; c < 3; ++c) coeff[k][c] += texel[c] * y;
        }
      }
    }
  }
  IrradianceSh sh{};
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c)
      sh[std::size_t(3 * k + c)] = static_cast<float>(coeff[k][c] * basis_k[k] * band[k]);
  return sh;
}

}  // namespace

Result<Ibl, IblError> compute_ibl(std::span<const std::vector<Image>> cube, bool prefilter_specular) {
  if (!well_formed(cube)) return IblError::MalformedCube;
  try {
    Ibl out;
    const std::uint32_t first = level_at_most(cube, kIblMaxFaceSize);
    const std::uint32_t sh_level = level_at_most(cube, kIblShFaceSize);
    if (!prefilter_specular) {
      out.irradiance_sh = project_irradiance(decode_linear(cube, sh_level));
      return out;
    }
    out.specular.resize(6);
    const LinearCube linear = decode_linear(cube, first);
    const std::uint32_t size = cube[0][first].width;
    const std::uint32_t levels = pack::full_mip_count(size, size);
    for (std::size_t f = 0; f < 6; ++f) out.specular[f].push_back(cube[f][first]);  // the mirror
    for (std::uint32_t k = 1; k < levels; ++k)
      prefilter_level(linear, double(k) / double(levels - 1), std::max<std::uint32_t>(1, size >> k), out.specular);

    out.irradiance_sh = project_irradiance(sh_level == first ? linear : decode_linear(cube, sh_level));
    return out;
  } catch (const std::bad_alloc&) {
    return IblError::OutOfMemory;
  }
}

std::array<float, 3> evaluate_irradiance(const IrradianceSh& sh, const std::array<float, 3>& n) {
  const float x = n[0], y = n[1], z = n[2];
  const float p[9] = {1.0f, y, z, x, x * y, y * z, 3.0f * z * z - 1.0f, x * z, x * x - y * y};
  std::array<float, 3> e{0, 0, 0};
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) e[std::size_t(c)] += sh[std::size_t(3 * k + c)] * p[k];
  return e;
}

std::array<float, 2> env_brdf_approx(float n_dot_v, float roughness) {
  // Karis, "Physically Based Shading on Mobile" (2014); the GLSL helper is the same expression.
  const float r0 = roughness * -1.0f + 1.0f, r1 = roughness * -0.0275f + 0.0425f;
  const float r2 = roughness * -0.572f + 1.04f, r3 = roughness * 0.022f - 0.04f;
  const float a004 = std::min(r0 * r0, std::exp2(-9.28f * n_dot_v)) * r0 + r1;
  return {-1.04f * a004 + r2, 1.04f * a004 + r3};
}

}  // namespace diorama
