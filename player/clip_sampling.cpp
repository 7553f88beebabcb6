// A clip's clock and its samplers (clip_sampling.h).
#include "player/clip_sampling.h"

#include <algorithm>
#include <cmath>

namespace diorama::play::clips {

double clip_time(double t, double start, double speed, pack::PathMode mode, double duration) {
  if (!(duration > 0.0) || !(t >= start)) return 0.0;
  const double u = (t - start) * speed;
  if (!std::isfinite(u)) return 0.0;
  switch (mode) {
    case pack::PathMode::Once: return std::clamp(u, 0.0, duration);
    case pack::PathMode::Loop: {
      const double c = u - duration * std::floor(u / duration);
      // Rounding can land a hair below 0 or on `duration` itself; both mean the loop's start.
      return c >= 0.0 && c < duration ? c : 0.0;
    }
    case pack::PathMode::PingPong: {
      const double period = 2.0 * duration;
      double m = u - period * std::floor(u / period);
      if (!(m >= 0.0 && m < period)) m = 0.0;
      return std::clamp(duration - std::abs(m - duration), 0.0, duration);
    }
  }
  return 0.0;
}

Spot locate(const Keys& keys, double c) {
  Spot spot;
  const std::uint32_t n = keys.count;
  if (n <= 1 || !(c > double(keys.times[0]))) return spot;  // NaN lands on the first key
  if (c >= double(keys.times[n - 1])) {
    spot.k0 = spot.k1 = n - 1;
    return spot;
  }
  // First key after c: 1 <= k1 <= n - 1 by the two tests above.
  const float* next = std::upper_bound(keys.times, keys.times + n, c,
                                       [](double time, float key) { return time < double(key); });
  spot.k1 = static_cast<std::uint32_t>(next - keys.times);
  spot.k0 = spot.k1 - 1;
  const double t0 = keys.times[spot.k0], t1 = keys.times[spot.k1];
  spot.interval = static_cast<float>(t1 - t0);
  spot.s = static_cast<float>(std::clamp((c - t0) / (t1 - t0), 0.0, 1.0));
  return spot;
}

namespace {

bool cubic(const Keys& keys) { return keys.interpolation == pack::Interpolation::CubicSpline; }

// Index of component i of key k's value, tangent `part` (0 in, 1 value, 2 out) for cubic keys.
std::size_t at(const Keys& keys, std::uint32_t k, std::uint32_t part, std::uint32_t i) {
  if (!cubic(keys)) return std::size_t(k) * keys.components + i;
  return (std::size_t(k) * 3 + part) * keys.components + i;
}

}  // namespace

float key_value(const Keys& keys, std::uint32_t k, std::uint32_t i) { return keys.values[at(keys, k, 1, i)]; }

void sample(const Keys& keys, const Spot& spot, float* out) {
  const std::uint32_t n = keys.components;
  if (spot.k0 == spot.k1 || keys.interpolation == pack::Interpolation::Step) {
    for (std::uint32_t i = 0; i < n; ++i) out[i] = key_value(keys, spot.k0, i);
    return;
  }
  const float s = spot.s;
  if (!cubic(keys)) {
    for (std::uint32_t i = 0; i < n; ++i) {
      const float a = keys.values[at(keys, spot.k0, 1, i)], b = keys.values[at(keys, spot.k1, 1, i)];
      out[i] = a + (b - a) * s;
    }
    return;
  }
  // glTF 2.0, Appendix C: p(s) = (2s^3 - 3s^2 + 1) v0 + td (s^3 - 2s^2 + s) b0
  //                              + (-2s^3 + 3s^2) v1 + td (s^3 - s^2) a1
  const float s2 = s * s, s3 = s2 * s, td = spot.interval;
  const float h00 = 2 * s3 - 3 * s2 + 1, h10 = td * (s3 - 2 * s2 + s);
  const float h01 = -2 * s3 + 3 * s2, h11 = td * (s3 - s2);
  for (std::uint32_t i = 0; i < n; ++i) {
    const float v0 = keys.values[at(keys, spot.k0, 1, i)], b0 = keys.values[at(keys, spot.k0, 2, i)];
    const float v1 = keys.values[at(keys, spot.k1, 1, i)], a1 = keys.values[at(keys, spot.k1, 0, i)];
    out[i] = h00 * v0 + h10 * b0 + h01 * v1 + h11 * a1;
  }
}

namespace {

glm::quat normalised(const glm::quat& q) {
  const float length = std::sqrt(glm::dot(q, q));
  return length > 0.0f && std::isfinite(length) ? q / length : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
}

glm::quat key_quat(const Keys& keys, std::uint32_t k) {
  return {key_value(keys, k, 3), key_value(keys, k, 0), key_value(keys, k, 1), key_value(keys, k, 2)};
}

}  // namespace

std::array<float, 3> slerp_segment(const glm::quat& a, const glm::quat& b) {
  float d = glm::dot(a, b);
  const float sign = d < 0.0f ? -1.0f : 1.0f;
  d = std::abs(d);
  // Nearly the same rotation: sin(angle) would divide by almost 0, and the lerp is exact enough.
  if (d > 0.9995f) return {sign, 0.0f, 0.0f};
  const float angle = std::acos(std::min(d, 1.0f));
  return {sign, angle, 1.0f / std::sin(angle)};
}

namespace {

glm::quat slerp_with(const glm::quat& a, const glm::quat& b, const std::array<float, 3>& seg, float f) {
  const glm::quat to = b * seg[0];
  if (seg[2] == 0.0f) return normalised(a + (to - a) * f);
  const float angle = seg[1];
  return normalised(a * (std::sin((1.0f - f) * angle) * seg[2]) + to * (std::sin(f * angle) * seg[2]));
}

}  // namespace

glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b, float f) {
  return slerp_with(a, b, slerp_segment(a, b), f);
}

glm::quat sample_rotation(const Keys& keys, const Spot& spot) {
  if (keys.components != 4) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  const auto unit_key = [&](std::uint32_t k) { return keys.unit ? key_quat(keys, k) : normalised(key_quat(keys, k)); };
  if (spot.k0 == spot.k1 || keys.interpolation == pack::Interpolation::Step) return unit_key(spot.k0);
  if (keys.interpolation == pack::Interpolation::Linear) {
    if (keys.segments) {
      const float* seg = keys.segments + std::size_t(spot.k0) * 3;
      return slerp_with(unit_key(spot.k0), unit_key(spot.k1), {seg[0], seg[1], seg[2]}, spot.s);
    }
    return slerp_shortest(unit_key(spot.k0), unit_key(spot.k1), spot.s);
  }
  float v[4];
  sample(keys, spot, v);
  return normalised(glm::quat(v[3], v[0], v[1], v[2]));
}

}  // namespace diorama::play::clips
