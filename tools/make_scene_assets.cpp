// make_scene_assets: writes the project's own scene textures (see scenes/assets/README.md) into
// a folder. Everything is procedural and seeded by constants, so a run reproduces the committed
// PNGs; colours are worked out in linear light and stored sRGB-encoded.
//
//   make_scene_assets <output-folder>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <system_error>
#include <vector>

#include "compiler/image/image.h"

namespace {

using diorama::linear_to_srgb;
using diorama::srgb_to_linear;

struct Rgb {
  double r, g, b;
};

Rgb operator*(Rgb c, double k) { return {c.r * k, c.g * k, c.b * k}; }
Rgb operator+(Rgb a, Rgb b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }
Rgb mix(Rgb a, Rgb b, double t) { return a * (1 - t) + b * t; }

// A colour picked in sRGB 0..255 (as a designer would), held in linear light.
Rgb srgb(int r, int g, int b) {
  return {srgb_to_linear(float(r) / 255.0f), srgb_to_linear(float(g) / 255.0f),
          srgb_to_linear(float(b) / 255.0f)};
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Integer hashing gives the same "random" lattice on every platform, unlike <random>'s
// distributions.
std::uint32_t hash(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t seed) {
  std::uint32_t h = seed * 0x9E3779B9u ^ x * 0x85EBCA6Bu ^ y * 0xC2B2AE35u ^ z * 0x27D4EB2Fu;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

double unit(std::uint32_t h) { return double(h >> 8) / double(1u << 24); }

std::uint32_t wrap(long long i, long long period) {
  return std::uint32_t(((i % period) + period) % period);
}

// 2D value noise in [0, 1] with lattice period (px, py) cells, so textures tile.
double noise2(double x, double y, long long px, long long py, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const long long ix = (long long)fx, iy = (long long)fy;
  const double tx = smoothstep(0, 1, x - fx), ty = smoothstep(0, 1, y - fy);
  const auto v = [&](long long i, long long j) {
    return unit(hash(wrap(i, px), wrap(j, py), 0, seed));
  };
  return mix(Rgb{v(ix, iy), 0, 0}, Rgb{v(ix + 1, iy), 0, 0}, tx).r * (1 - ty) +
         mix(Rgb{v(ix, iy + 1), 0, 0}, Rgb{v(ix + 1, iy + 1), 0, 0}, tx).r * ty;
}

// 3D value noise in [0, 1], sampled on directions so the sky is seamless on every face.
double noise3(double x, double y, double z, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const auto ix = std::uint32_t((long long)fx), iy = std::uint32_t((long long)fy),
             iz = std::uint32_t((long long)fz);
  const double tx = smoothstep(0, 1, x - fx), ty = smoothstep(0, 1, y - fy),
               tz = smoothstep(0, 1, z - fz);
  double acc = 0;
  for (std::uint32_t c = 0; c < 8; ++c) {
    const std::uint32_t dx = c & 1, dy = (c >> 1) & 1, dz = c >> 2;
    const double w = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) * (dz ? tz : 1 - tz);
    acc += w * unit(hash(ix + dx, iy + dy, iz + dz, seed));
  }
  return acc;
}

double fbm3(double x, double y, double z, std::uint32_t seed) {
  double sum = 0, amp = 0.5, norm = 0;
  for (int o = 0; o < 5; ++o) {
    sum += amp * noise3(x, y, z, seed + std::uint32_t(o));
    norm += amp;
    amp *= 0.5;
    x *= 2.03;
    y *= 2.03;
    z *= 2.03;
  }
  return sum / norm;
}

struct Picture {
  int width, height;
  std::vector<std::uint8_t> rgb;
};

std::uint8_t encode(double linear) {
  const double s = linear_to_srgb(float(std::clamp(linear, 0.0, 1.0)));
  return std::uint8_t(s * 255.0 + 0.5);
}

template <class F>
Picture paint(int w, int h, F colour_at) {
  Picture p{w, h, {}};
  p.rgb.reserve(std::size_t(w) * std::size_t(h) * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Rgb c = colour_at(x, y);
      p.rgb.insert(p.rgb.end(), {encode(c.r), encode(c.g), encode(c.b)});
    }
  return p;
}

// --- Textures -----------------------------------------------------------------------------------

// Cream and slate tiles of 32 texels with a bevelled edge, a dark joint and a soft mottle.
Rgb checker(int x, int y) {
  const int cell = 32;
  const int cx = x / cell, cy = y / cell, lx = x % cell, ly = y % cell;
  const bool light = (cx + cy) % 2 == 0;
  Rgb c = light ? srgb(230, 218, 192) : srgb(62, 98, 114);
  // Mottle: two octaves of noise tiling over the 256-texel image.
  const double n = 0.65 * noise2(x / 16.0, y / 16.0, 16, 16, light ? 11 : 12) +
                   0.35 * noise2(x / 6.0, y / 6.0, 256 / 6 + 1, 256 / 6 + 1, 13);
  c = c * (0.86 + 0.28 * n);
  // Bevel: light along the top and left inner edge, shade along the bottom and right.
  if (lx <= 2 || ly <= 2) c = c * 1.12;
  if (lx >= cell - 3 || ly >= cell - 3) c = c * 0.8;
  if (lx == 0 || ly == 0) c = c * 0.45;  // the joint between tiles
  return c;
}

// Four planks of 64 texels with growth rings, fine grain, seams and one butt joint per plank.
Rgb wood(int x, int y) {
  const int plank = y / 64, v = y % 64;
  const std::uint32_t seed = 100 + std::uint32_t(plank);
  const double phase = unit(hash(std::uint32_t(plank), 0, 0, 7));
  const int joint = int(unit(hash(std::uint32_t(plank), 1, 0, 7)) * 256);
  // Ring coordinate: mostly along y, wobbling with a slow noise along the board.
  const double wobble = noise2(x / 32.0, v / 32.0 + plank * 3, 8, 1000, seed) - 0.5;
  const double ring = (v + 18.0 * wobble) / 11.0 + phase * 5.0;
  const double r = ring - std::floor(ring);
  // Each ring darkens gradually from early wood to late wood, then resets sharply.
  const double late = std::pow(r, 2.2) * smoothstep(1.0, 0.93, r) + 0.3 * smoothstep(0.93, 1.0, r);
  Rgb c = mix(srgb(204, 150, 96), srgb(128, 76, 40), std::clamp(0.8 * late, 0.0, 1.0));
  // Grain streaks: stretched noise, long along the board.
  const double streak = noise2(x / 24.0, y / 1.6, 256 / 24 + 1, 1000, seed + 50);
  c = c * (0.9 + 0.18 * streak);
  if (v == 0 || v == 63) c = c * 0.5;              // seam between planks
  if (wrap(x - joint, 256) == 0) c = c * 0.45;     // end of the board
  return c;
}

// --- Sky ----------------------------------------------------------------------------------------

struct Dir {
  double x, y, z;
};

Dir normalise(Dir d) {
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return {d.x / len, d.y / len, d.z / len};
}

// Up and to the right of the default view down -z, high enough to light the scene.
const Dir kSun = normalise({0.45, 0.42, -0.79});

Rgb sky(Dir d) {
  const Rgb zenith = srgb(38, 92, 178), horizon = srgb(214, 228, 240);
  const Rgb haze = srgb(226, 232, 236);
  if (d.y >= 0) {
    Rgb c = mix(horizon, zenith, std::pow(d.y, 0.55));
    // A few soft clouds, thinning towards the horizon.
    const double cloud = fbm3(d.x * 2.6, d.y * 2.6 + 7.0, d.z * 2.6, 21);
    const double cover = smoothstep(0.52, 0.72, cloud) * smoothstep(0.03, 0.25, d.y);
    c = mix(c, srgb(246, 247, 250), 0.85 * cover);
    // The sun: a bright disc of about 3 degrees with a soft rim and a wide glow.
    const double cosang = d.x * kSun.x + d.y * kSun.y + d.z * kSun.z;
    const double angle = std::acos(std::clamp(cosang, -1.0, 1.0)) * 180.0 / std::numbers::pi;
    const double glow = 0.35 * std::exp(-angle / 9.0);
    c = c + srgb(255, 236, 200) * glow;
    const double disc = 1.0 - smoothstep(2.6, 3.4, angle);
    return mix(c, Rgb{1.0, 0.97, 0.88}, disc);
  }
  // Ground: fields of two greens and earth, darker towards the nadir, hazy near the horizon.
  const double field = fbm3(d.x * 3.0, d.y * 3.0, d.z * 3.0, 31);
  Rgb g = mix(srgb(92, 112, 62), srgb(118, 114, 76), smoothstep(0.35, 0.65, field));
  g = g * (0.7 + 0.3 * std::exp(d.y * 3.0));
  return mix(haze, g, smoothstep(0.0, 0.06, -d.y));
}

// The OpenGL cube map table: the direction through (s, t) in [-1, 1] of each face, t down.
Dir face_direction(int face, double s, double t) {
  switch (face) {
    case 0: return {1, -t, -s};
    case 1: return {-1, -t, s};
    case 2: return {s, 1, t};
    case 3: return {s, -1, -t};
    case 4: return {s, -t, 1};
    default: return {-s, -t, -1};
  }
}

// Each texel averages a 3x3 grid of directions inside it, so the sun's rim does not alias.
Picture sky_face(int face, int size) {
  return paint(size, size, [&](int x, int y) {
    Rgb acc{0, 0, 0};
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const double s = (2.0 * (x + (i + 0.5) / 3.0)) / size - 1.0;
        const double t = (2.0 * (y + (j + 0.5) / 3.0)) / size - 1.0;
        acc = acc + sky(normalise(face_direction(face, s, t)));
      }
    return acc * (1.0 / 9.0);
  });
}

// The centre column looks down -z, the left and right edges meet behind (+z), the top row
// is straight up: the layout equirect_to_cube expects.
Picture sky_panorama(int w, int h) {
  const double pi = std::numbers::pi;
  return paint(w, h, [&](int x, int y) {
    Rgb acc{0, 0, 0};
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const double lon = ((x + (i + 0.5) / 3.0) / w - 0.5) * 2 * pi;
        const double lat = (0.5 - (y + (j + 0.5) / 3.0) / h) * pi;
        acc = acc + sky({std::cos(lat) * std::sin(lon), std::sin(lat),
                         -std::cos(lat) * std::cos(lon)});
      }
    return acc * (1.0 / 9.0);
  });
}

bool write(const std::filesystem::path& folder, const char* name, const Picture& p) {
  const std::string path = (folder / name).string();
  if (!stbi_write_png(path.c_str(), p.width, p.height, 3, p.rgb.data(), p.width * 3)) {
    std::fprintf(stderr, "make_scene_assets: cannot write %s\n", path.c_str());
    return false;
  }
  std::printf("wrote %s (%dx%d)\n", path.c_str(), p.width, p.height);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_scene_assets <output-folder>\n");
    return 2;
  }
  const std::filesystem::path folder = argv[1];
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) {
    std::fprintf(stderr, "make_scene_assets: cannot create %s: %s\n", argv[1],
                 ec.message().c_str());
    return 1;
  }
  bool ok = write(folder, "checker.png", paint(256, 256, checker));
  ok = write(folder, "wood.png", paint(256, 256, wood)) && ok;
  static constexpr std::array<const char*, 6> kFaces = {"sky_px.png", "sky_nx.png", "sky_py.png",
                                                        "sky_ny.png", "sky_pz.png", "sky_nz.png"};
  for (int f = 0; f < 6; ++f) ok = write(folder, kFaces[std::size_t(f)], sky_face(f, 128)) && ok;
  ok = write(folder, "sky_equirect.png", sky_panorama(256, 128)) && ok;
  return ok ? 0 : 1;
}
