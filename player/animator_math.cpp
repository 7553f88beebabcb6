// The math of the version 3 animators; contracts and formulas in animator_math.h.
#include "player/animator_math.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>

#include "pack/expression.h"

namespace diorama::play {
namespace {

using pack::KeyframeRecord;
using pack::PathInterpolation;

// A bounce shorter than this ends the bouncing (AnimatorRecord: "less than 1 ms").
constexpr double kShortestBounce = 1e-3;

glm::dvec3 dvec3(const std::array<float, 3>& v) { return {v[0], v[1], v[2]}; }
glm::dvec3 key_point(const KeyframeRecord& k) { return {k.value[0], k.value[1], k.value[2]}; }

// Time after the first impact, relative to the start, for a height z0 >= 0 above the ground,
// vertical speed u and vertical acceleration g; none when it never comes down. Written so that
// no root is the difference of two close numbers: 2 z0 / (sqrt(d) - u) is the smaller root
// when u < 0 (for any g), (u + sqrt(d)) / -g the positive one when u >= 0 and g < 0.
std::optional<double> first_impact(double z0, double u, double g) {
  const double d = u * u - 2.0 * g * z0;
  if (u < 0.0) {
    if (d < 0.0) return std::nullopt;  // pushed back up (g > 0) before it reaches the ground
    return 2.0 * z0 / (std::sqrt(d) - u);
  }
  if (g < 0.0) return (u + std::sqrt(d)) / -g;
  return std::nullopt;
}

}  // namespace

glm::dvec3 ballistic_translation(const pack::AnimatorRecord& a, const glm::dvec3& translate0, double t) {
  const glm::dvec3 v = dvec3(a.velocity);
  const glm::dvec3 acc = dvec3(a.acceleration);
  const double e = t - double(a.start) > 0.0 ? t - double(a.start) : 0.0;  // also 0 for a NaN t
  glm::dvec3 x0 = translate0;
  const auto flight = [&](double s) { return x0 + v * s + acc * (s * s * 0.5); };
  if (a.ground == 0) return flight(e);

  const double h = a.ground_height;
  if (x0.y < h) x0.y = h;
  const double r = std::clamp(std::isnan(a.restitution) ? 0.0 : double(a.restitution), 0.0, 1.0);
  const double g = acc.y;
  const auto impact = first_impact(x0.y - h, v.y, g);
  if (!impact || e < *impact) {
    glm::dvec3 p = flight(e);
    p.y = std::max(p.y, h);  // rounding just before the impact never sinks it
    return p;
  }
  const double t0 = *impact;
  const auto rest = [&](double at) {
    glm::dvec3 p = flight(at);
    p.y = h;
    return p;
  };
  // Bounce k leaves at T_k with speed s_k = r^k s0 and, when g < 0, lasts D_k = 2 s_k / -g,
  // so D_k = D1 r^(k-1) and T_(k+1) = t0 + S(k) with S(k) = D1 (1 - r^k) / (1 - r).
  const double s0 = std::sqrt(std::max(v.y * v.y - 2.0 * g * (x0.y - h), 0.0));
  const double s1 = r * s0;
  if (a.max_bounces == 0 || !(s1 > 0.0)) return rest(t0);
  if (g >= 0.0) {  // nothing brings it back: the one bounce lasts forever
    const double w = e - t0;
    glm::dvec3 p = flight(e);
    p.y = h + s1 * w + g * w * w * 0.5;
    return p;
  }
  const double d1 = 2.0 * s1 / -g;
  if (d1 < kShortestBounce) return rest(t0);
  const double log_r = std::log(r);  // 0 for r = 1, -inf for r = 0 (excluded above: s1 > 0)
  const auto duration = [&](double k) { return d1 * std::exp(k * log_r); };  // D_(k+1)
  const auto elapsed = [&](double k) {                                        // S(k)
    return r == 1.0 ? d1 * k : d1 * -std::expm1(k * log_r) / (1.0 - r);
  };
  // N, the number of bounces: at most max_bounces, and only those lasting 1 ms or more. The
  // logarithm gives it to within rounding; the two loops settle it (a step or two each).
  double n = a.max_bounces;
  if (r < 1.0) {
    double last = std::floor(std::log(kShortestBounce / d1) / log_r);  // index k of the last D_(k+1) >= 1 ms
    last = std::clamp(last, 0.0, n);
    while (last > 0.0 && duration(last) < kShortestBounce) last -= 1.0;
    while (last + 1.0 < n && duration(last + 1.0) >= kShortestBounce) last += 1.0;
    n = std::min(n, last + 1.0);
  }
  const double w = e - t0;
  if (w >= elapsed(n)) return rest(t0 + elapsed(n));
  // The bounce under way: the largest k < N with S(k) <= w, from S's inverse, then settled.
  double k = r == 1.0 ? std::floor(w / d1) : std::floor(std::log1p(-w * (1.0 - r) / d1) / log_r);
  k = std::clamp(std::isnan(k) ? 0.0 : k, 0.0, n - 1.0);
  while (k > 0.0 && elapsed(k) > w) k -= 1.0;
  while (k + 1.0 < n && elapsed(k + 1.0) <= w) k += 1.0;
  const double since = std::max(w - elapsed(k), 0.0);
  const double speed = s1 * std::exp(k * log_r);
  glm::dvec3 p = flight(e);
  p.y = std::max(h + speed * since + g * since * since * 0.5, h);  // rounding never sinks it
  return p;
}

double ease(pack::Easing easing, double u) {
  switch (easing) {
    case pack::Easing::Linear: return u;
    case pack::Easing::EaseIn: return u * u;
    case pack::Easing::EaseOut: return 1.0 - (1.0 - u) * (1.0 - u);
    case pack::Easing::EaseInOut: return u * u * (3.0 - 2.0 * u);
  }
  return u;
}

TrackTime track_time(pack::PathMode mode, double t0, double tn, double t) {
  const double span = tn - t0;
  if (!(span > 0.0) || !std::isfinite(t) || t < t0) return {t0, 1.0};
  switch (mode) {
    case pack::PathMode::Once: return {std::min(t, tn), 1.0};
    case pack::PathMode::Loop: return {t0 + std::fmod(t - t0, span), 1.0};
    case pack::PathMode::PingPong: {
      const double phase = std::fmod(t - t0, 2.0 * span);
      return {t0 + span - std::abs(phase - span), phase < span ? 1.0 : -1.0};
    }
  }
  return {t0, 1.0};
}

namespace {

// The segment [i, i + 1] of a track of two keys or more that holds u, and the eased fraction
// along it: the first segment below the first key, the last one at and above the last key.
struct Segment {
  std::size_t i = 0;
  double s = 0.0;
};

Segment find_segment(std::span<const KeyframeRecord> keys, double u) {
  const auto next = std::upper_bound(keys.begin() + 1, keys.end() - 1, u,
                                     [](double time, const KeyframeRecord& k) { return time < double(k.time); });
  Segment seg;
  seg.i = static_cast<std::size_t>(next - keys.begin()) - 1;
  const KeyframeRecord& a = keys[seg.i];
  const KeyframeRecord& b = keys[seg.i + 1];
  const double f = std::clamp((u - double(a.time)) / (double(b.time) - double(a.time)), 0.0, 1.0);
  seg.s = ease(static_cast<pack::Easing>(a.easing), std::isnan(f) ? 0.0 : f);
  return seg;
}

// Catmull-Rom control points of segment i: the keys around it, end keys repeated.
struct Hermite {
  glm::dvec3 p1, p2, m1, m2;
};
Hermite catmull_rom(std::span<const KeyframeRecord> keys, std::size_t i) {
  const glm::dvec3 p0 = key_point(keys[i == 0 ? 0 : i - 1]);
  const glm::dvec3 p1 = key_point(keys[i]);
  const glm::dvec3 p2 = key_point(keys[i + 1]);
  const glm::dvec3 p3 = key_point(keys[std::min(i + 2, keys.size() - 1)]);
  return {p1, p2, (p2 - p0) * 0.5, (p3 - p1) * 0.5};
}

struct Bezier {
  glm::dvec3 c0, c1, c2, c3;
};
Bezier bezier(std::span<const KeyframeRecord> keys, std::size_t i) {
  const glm::dvec3 c0 = key_point(keys[i]);
  const glm::dvec3 c3 = key_point(keys[i + 1]);
  return {c0, c0 + dvec3(keys[i].handle_out), c3 + dvec3(keys[i + 1].handle_in), c3};
}

// The curve's derivative along segment i at fraction s (before easing).
glm::dvec3 tangent(std::span<const KeyframeRecord> keys, PathInterpolation interpolation, std::size_t i, double s) {
  switch (interpolation) {
    case PathInterpolation::Step: return glm::dvec3(0.0);
    case PathInterpolation::CatmullRom: {
      const Hermite c = catmull_rom(keys, i);
      return c.p1 * (6 * s * s - 6 * s) + c.m1 * (3 * s * s - 4 * s + 1) + c.p2 * (-6 * s * s + 6 * s) +
             c.m2 * (3 * s * s - 2 * s);
    }
    case PathInterpolation::Bezier: {
      const Bezier c = bezier(keys, i);
      const double q = 1.0 - s;
      return (c.c1 - c.c0) * (3 * q * q) + (c.c2 - c.c1) * (6 * q * s) + (c.c3 - c.c2) * (3 * s * s);
    }
    case PathInterpolation::Linear: break;
  }
  return key_point(keys[i + 1]) - key_point(keys[i]);
}

double horizontal(const glm::dvec3& d) { return std::hypot(d.x, d.z); }
bool is_vertical(const glm::dvec3& d) { return !(horizontal(d) > 1e-9 * glm::length(d)); }

// The chord of the segment nearest to `from` (itself first, then those before it nearest
// first, then those after it) that `accept` takes; none when no chord does.
template <class Accept>
std::optional<glm::dvec3> nearest_chord(std::span<const KeyframeRecord> keys, std::size_t from, Accept accept) {
  const auto chord = [&](std::size_t i) { return key_point(keys[i + 1]) - key_point(keys[i]); };
  for (std::size_t i = from + 1; i-- > 0;) {
    if (const glm::dvec3 c = chord(i); accept(c)) return c;
  }
  for (std::size_t i = from + 1; i + 1 < keys.size(); ++i) {
    if (const glm::dvec3 c = chord(i); accept(c)) return c;
  }
  return std::nullopt;
}

}  // namespace

glm::dvec3 path_translation(std::span<const KeyframeRecord> keys, PathInterpolation interpolation, double u) {
  if (keys.empty()) return glm::dvec3(0.0);
  if (keys.size() == 1 || !(u > double(keys.front().time))) return key_point(keys.front());
  if (u >= double(keys.back().time)) return key_point(keys.back());
  const Segment seg = find_segment(keys, u);
  if (u == double(keys[seg.i].time)) return key_point(keys[seg.i]);
  const double s = seg.s;
  switch (interpolation) {
    case PathInterpolation::Step: return key_point(keys[seg.i]);
    case PathInterpolation::CatmullRom: {
      const Hermite c = catmull_rom(keys, seg.i);
      const double s2 = s * s, s3 = s2 * s;
      return c.p1 * (2 * s3 - 3 * s2 + 1) + c.m1 * (s3 - 2 * s2 + s) + c.p2 * (-2 * s3 + 3 * s2) + c.m2 * (s3 - s2);
    }
    case PathInterpolation::Bezier: {
      const Bezier c = bezier(keys, seg.i);
      const double q = 1.0 - s;
      return c.c0 * (q * q * q) + c.c1 * (3 * q * q * s) + c.c2 * (3 * q * s * s) + c.c3 * (s * s * s);
    }
    case PathInterpolation::Linear: break;
  }
  const glm::dvec3 a = key_point(keys[seg.i]);
  const glm::dvec3 b = key_point(keys[seg.i + 1]);
  return {std::lerp(a.x, b.x, s), std::lerp(a.y, b.y, s), std::lerp(a.z, b.z, s)};
}

std::optional<glm::dquat> path_orientation(std::span<const KeyframeRecord> keys, PathInterpolation interpolation,
                                           double u, double direction) {
  if (keys.size() < 2) return std::nullopt;
  const double sign = direction < 0.0 ? -1.0 : 1.0;
  const Segment seg = find_segment(keys, std::isnan(u) ? double(keys.front().time) : u);
  glm::dvec3 d = tangent(keys, interpolation, seg.i, seg.s);
  if (!(glm::length(d) > 0.0)) {
    const auto chord = nearest_chord(keys, seg.i, [](const glm::dvec3& c) { return glm::length(c) > 0.0; });
    if (!chord) return std::nullopt;
    d = *chord;
  }
  d *= sign;
  if (!std::isfinite(glm::length(d))) return std::nullopt;
  double yaw = 0.0, pitch = 0.0;
  if (is_vertical(d)) {
    pitch = d.y > 0.0 ? -std::numbers::pi / 2 : std::numbers::pi / 2;
    if (const auto chord = nearest_chord(keys, seg.i, [](const glm::dvec3& c) { return !is_vertical(c); })) {
      const glm::dvec3 c = *chord * sign;
      yaw = std::atan2(c.x, c.z);
    }
  } else {
    // Rx(pitch) turns +z towards -y for a positive angle, so climbing is a negative pitch.
    yaw = std::atan2(d.x, d.z);
    pitch = -std::atan2(d.y, horizontal(d));
  }
  return glm::angleAxis(yaw, glm::dvec3(0, 1, 0)) * glm::angleAxis(pitch, glm::dvec3(1, 0, 0));
}

std::optional<double> expression_value(const pack::AnimatorRecord& a, std::span<const std::uint8_t> expression_data,
                                       double t) {
  const std::uint64_t offset = a.expression_offset;
  const std::uint64_t size = a.expression_size;
  if (offset > expression_data.size() || size > expression_data.size() - offset) return std::nullopt;
  const double v = pack::evaluate_expression(expression_data.subspan(offset, size), t);
  if (!std::isfinite(v) || std::abs(v) > double(FLT_MAX)) return std::nullopt;
  return v;
}

}  // namespace diorama::play
