// Posing entities: the scene clock, the animators and parent chains.
#include "player/pose.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>

#include <glm/gtc/matrix_transform.hpp>

#include "player/animator_math.h"
#include "player/entity_motion.h"
// extractEulerAngleZYX lives in GLM's "experimental" extensions; it has been stable for years
// and saves hand-writing a gimbal-safe decomposition.
#define GLM_ENABLE_EXPERIMENTAL
#include <glm/gtx/euler_angles.hpp>
#undef GLM_ENABLE_EXPERIMENTAL

namespace diorama::play {
namespace motion {

// glibc's fmod finds the remainder bit by bit, about as slow as a cosine; this takes the
// quotient from one division and the remainder from one fused multiply-add, which is exact
// once the quotient is right (x - n y is then representable), and corrects a quotient that the
// division rounded up onto the next integer. Zero keeps x's sign, as fmod's does.
double exact_fmod(double x, double y) {
  const double q = x / y;
  if (!(std::abs(q) < 0x1p52) || !(y > 0.0)) return std::fmod(x, y);
  double n = std::trunc(q);
  double r = std::fma(-n, y, x);
  if (x >= 0.0 ? r < 0.0 : r > 0.0) {
    n -= x >= 0.0 ? 1.0 : -1.0;
    r = std::fma(-n, y, x);
  } else if (std::abs(r) >= y) {
    n += x >= 0.0 ? 1.0 : -1.0;
    r = std::fma(-n, y, x);
  }
  return r == 0.0 ? std::copysign(0.0, x) : r;
}

// The angle is reduced first so that huge angles (a fast spin late in a long scene) keep their
// fractional degrees.
glm::dquat axis_rotation(double degrees, const glm::dvec3& axis) {
  return glm::angleAxis(glm::radians(exact_fmod(degrees, 360.0)), axis);
}

// Only the fraction of the cycle count matters to the cosine; taking it before scaling by 2*pi
// keeps late times exact.
double oscillation(const pack::AnimatorRecord& a, double t) {
  const double cycles = exact_fmod(double(a.frequency) * t, 1.0);
  return double(a.amplitude) * std::cos(2.0 * std::numbers::pi * cycles + double(a.phase_radians)) +
         double(a.offset);
}

glm::dquat spin_rotation(const pack::AnimatorRecord& a, const glm::dvec3& unit_axis, const glm::dquat& before,
                         double t) {
  return glm::normalize(axis_rotation(double(a.degrees_per_second) * t, unit_axis) * before);
}

glm::mat4 compose(const glm::vec3& translate, const glm::mat3& rotation, const glm::vec3& scale) {
  return glm::mat4(glm::vec4(rotation[0] * scale.x, 0.0f), glm::vec4(rotation[1] * scale.y, 0.0f),
                   glm::vec4(rotation[2] * scale.z, 0.0f), glm::vec4(translate, 1.0f));
}

namespace {

using pack::AnimatorKind;
using pack::AnimatorRecord;
using pack::Channel;
using pack::KeyframeRecord;
using pack::PathMode;

glm::dvec3 dvec3(const std::array<float, 3>& v) { return {v[0], v[1], v[2]}; }


// R = Rz * Ry * Rx: about x first, then y, then z, all about the parent's axes.
glm::dquat euler_rotation(const glm::dvec3& degrees) {
  return axis_rotation(degrees.z, {0, 0, 1}) * axis_rotation(degrees.y, {0, 1, 0}) *
         axis_rotation(degrees.x, {1, 0, 0});
}

// The inverse of euler_rotation, up to the choice of representative (see pose.h).
glm::dvec3 euler_degrees_of(const glm::dquat& q) {
  double z = 0.0, y = 0.0, x = 0.0;
  glm::extractEulerAngleZYX(glm::mat4_cast(q), z, y, x);  // M = Rz(z) * Ry(y) * Rx(x)
  return glm::degrees(glm::dvec3(x, y, z));
}


// Replaces component `a.component` of `a.channel` with `value` (Rotate: an Euler angle).
void set_component(const AnimatorRecord& a, double value, State& s) {
  const std::uint32_t c = a.component;
  if (c > 2) return;  // never in a verified pack
  switch (static_cast<Channel>(a.channel)) {
    case Channel::Translate: s.translate[c] = value; break;
    case Channel::Scale: s.scale[c] = value; break;
    case Channel::Rotate: {
      glm::dvec3 euler = s.euler ? *s.euler : euler_degrees_of(s.rotation);
      euler[c] = value;
      s.euler = euler;
      s.rotation = euler_rotation(euler);
      break;
    }
  }
}

void oscillate(const AnimatorRecord& a, double t, State& s) { set_component(a, oscillation(a, t), s); }

// The non-finite rule (animator_math.h): no value, no change.
void expression(const pack::PackView& pack, const AnimatorRecord& a, double t, State& s) {
  if (const std::optional<double> value = expression_value(a, pack.expression_data, t)) set_component(a, *value, s);
}

void spin(const AnimatorRecord& a, double t, State& s) {
  const glm::dvec3 axis = dvec3(a.axis);
  const double length = glm::length(axis);
  if (!(length > 0.0)) return;
  s.rotation = spin_rotation(a, axis / length, s.rotation, t);
  s.euler.reset();
}

// Local time of a track with key times t0 < tn at scene time t (docs/scene-format.md, "path").
double local_track_time(PathMode mode, double t0, double tn, double t) {
  const double span = tn - t0;
  switch (mode) {
    case PathMode::Once: return std::clamp(t, t0, tn);
    case PathMode::Loop: return t >= t0 ? t0 + exact_fmod(t - t0, span) : t0;
    case PathMode::PingPong:
      return t >= t0 ? t0 + span - std::abs(exact_fmod(t - t0, 2.0 * span) - span) : t0;
  }
  return t0;
}

glm::dvec3 key_vector(const KeyframeRecord& k) { return {k.value[0], k.value[1], k.value[2]}; }

// Where a track is at scene time t: key `a` alone, or blended towards key a + 1 by f.
struct TrackSpot {
  std::size_t a = 0;
  double f = 0.0;
  bool blend = false;
};

TrackSpot track_spot(std::span<const KeyframeRecord> keys, PathMode mode, double t) {
  if (keys.size() == 1) return {};
  const double u = local_track_time(mode, keys.front().time, keys.back().time, t);
  // First key after u; a NaN u compares false everywhere and lands on the last key.
  const auto next = std::upper_bound(keys.begin(), keys.end(), u,
                                     [](double time, const KeyframeRecord& k) { return time < double(k.time); });
  if (next == keys.begin()) return {};
  if (next == keys.end()) return {keys.size() - 1, 0.0, false};
  const KeyframeRecord& a = *(next - 1);
  const KeyframeRecord& b = *next;
  const auto index = static_cast<std::size_t>(next - keys.begin()) - 1;
  if (u == double(a.time)) return {index, 0.0, false};
  return {index, (u - double(a.time)) / (double(b.time) - double(a.time)), true};
}

// A track's value at scene time t: the key at or just before the local time, blended with
// the next one. A local time exactly on a key gives that key's value untouched.
template <class Value, class Blend>
Value track_value(std::span<const KeyframeRecord> keys, PathMode mode, double t,
                  Value (*value)(const KeyframeRecord&), Blend blend) {
  const TrackSpot spot = track_spot(keys, mode, t);
  if (!spot.blend) return value(keys[spot.a]);
  return blend(value(keys[spot.a]), value(keys[spot.a + 1]), spot.f);
}

glm::dquat key_quaternion(const KeyframeRecord& k) { return unit_quaternion(k.value); }

void path(const pack::PackView& pack, const AnimatorRecord& a, double t, State& s) {
  const auto mode = static_cast<PathMode>(a.path_mode);
  const std::span<const KeyframeRecord> all(pack.keyframes);
  auto track = [&](Channel c) -> std::span<const KeyframeRecord> {
    const auto i = static_cast<std::size_t>(c);
    const std::uint64_t first = a.track_first[i];
    const std::uint64_t count = a.track_count[i];
    if (count == 0 || first + count > all.size()) return {};  // untouched; never out of range once verified
    return all.subspan(first, count);
  };
  const auto lerp = [](const glm::dvec3& x, const glm::dvec3& y, double f) {
    return glm::dvec3(std::lerp(x.x, y.x, f), std::lerp(x.y, y.y, f), std::lerp(x.z, y.z, f));
  };
  const auto interpolation = static_cast<pack::PathInterpolation>(a.interpolation);
  const auto translate_keys = track(Channel::Translate);
  if (!translate_keys.empty()) {
    // Linear keys without easing are what version 2 packs hold: they keep the code (and the
    // bits) they always had. Everything else goes through animator_math.h.
    const bool eased = std::any_of(translate_keys.begin(), translate_keys.end(), [](const KeyframeRecord& k) {
      return static_cast<pack::Easing>(k.easing) != pack::Easing::Linear;
    });
    if (interpolation == pack::PathInterpolation::Linear && !eased) {
      s.translate = track_value(translate_keys, mode, t, key_vector, lerp);
    } else {
      const TrackTime u = track_time(mode, translate_keys.front().time, translate_keys.back().time, t);
      s.translate = path_translation(translate_keys, interpolation, u.u);
    }
  }
  if (const auto keys = track(Channel::Scale); !keys.empty()) {
    s.scale = track_value(keys, mode, t, key_vector, lerp);
  }
  if (const auto keys = track(Channel::Rotate); !keys.empty()) {
    // glm::slerp takes the shorter arc (it flips the second key when the dot product is negative).
    const auto slerp = [](const glm::dquat& x, const glm::dquat& y, double f) {
      return glm::normalize(glm::slerp(x, y, f));
    };
    s.rotation = track_value(keys, mode, t, key_quaternion, slerp);
    s.euler.reset();
  }
  if (static_cast<pack::Orient>(a.orient) == pack::Orient::AlongPath && !translate_keys.empty()) {
    const TrackTime u = track_time(mode, translate_keys.front().time, translate_keys.back().time, t);
    if (const auto q = path_orientation(translate_keys, interpolation, u.u, u.direction)) {
      s.rotation = *q;
      s.euler.reset();
    }
  }
}

const auto kLerp = [](const glm::dvec3& x, const glm::dvec3& y, double f) {
  return glm::dvec3(std::lerp(x.x, y.x, f), std::lerp(x.y, y.y, f), std::lerp(x.z, y.z, f));
};

}  // namespace

PathCache make_path_cache(const pack::PackView& pack, const AnimatorRecord& a) {
  PathCache c;
  c.animator = &a;
  const std::span<const KeyframeRecord> all(pack.keyframes);
  auto track = [&](Channel ch) -> std::span<const KeyframeRecord> {
    const auto i = static_cast<std::size_t>(ch);
    const std::uint64_t first = a.track_first[i];
    const std::uint64_t count = a.track_count[i];
    if (count == 0 || first + count > all.size()) return {};
    return all.subspan(first, count);
  };
  c.translate = track(Channel::Translate);
  c.scale = track(Channel::Scale);
  c.rotate = track(Channel::Rotate);
  const bool eased = std::any_of(c.translate.begin(), c.translate.end(), [](const KeyframeRecord& k) {
    return static_cast<pack::Easing>(k.easing) != pack::Easing::Linear;
  });
  c.legacy_translate = static_cast<pack::PathInterpolation>(a.interpolation) == pack::PathInterpolation::Linear && !eased;
  for (const KeyframeRecord& k : c.rotate) c.unit.push_back(key_quaternion(k));
  // What glm::slerp(x, y, f) works out before it looks at f.
  for (std::size_t i = 0; i + 1 < c.unit.size(); ++i) {
    PathCache::Segment g;
    const glm::dquat& x = c.unit[i];
    g.z = c.unit[i + 1];
    double cos_theta = glm::dot(x, g.z);
    if (cos_theta < 0.0) {
      g.z = -g.z;
      cos_theta = -cos_theta;
    }
    g.lerp = cos_theta > 1.0 - glm::epsilon<double>();
    if (!g.lerp) {
      g.angle = std::acos(cos_theta);
      g.sin_angle = std::sin(g.angle);
    }
    c.segments.push_back(g);
  }
  return c;
}

void path_cached(const PathCache& c, double t, State& s) {
  const AnimatorRecord& a = *c.animator;
  const auto mode = static_cast<PathMode>(a.path_mode);
  const auto interpolation = static_cast<pack::PathInterpolation>(a.interpolation);
  if (!c.translate.empty()) {
    if (c.legacy_translate) {
      s.translate = track_value(c.translate, mode, t, key_vector, kLerp);
    } else {
      const TrackTime u = track_time(mode, c.translate.front().time, c.translate.back().time, t);
      s.translate = path_translation(c.translate, interpolation, u.u);
    }
  }
  if (!c.scale.empty()) s.scale = track_value(c.scale, mode, t, key_vector, kLerp);
  if (!c.rotate.empty()) {
    const TrackSpot spot = track_spot(c.rotate, mode, t);
    if (!spot.blend) {
      s.rotation = c.unit[spot.a];
    } else {
      // glm::slerp's arithmetic on its precomputed parts, then the normalisation path() applies.
      const glm::dquat& x = c.unit[spot.a];
      const PathCache::Segment& g = c.segments[spot.a];
      const double f = spot.f;
      const glm::dquat r = g.lerp ? glm::dquat(glm::mix(x.w, g.z.w, f), glm::mix(x.x, g.z.x, f), glm::mix(x.y, g.z.y, f),
                                               glm::mix(x.z, g.z.z, f))
                                  : (std::sin((1.0 - f) * g.angle) * x + std::sin(f * g.angle) * g.z) / g.sin_angle;
      s.rotation = glm::normalize(r);
    }
    s.euler.reset();
  }
  if (static_cast<pack::Orient>(a.orient) == pack::Orient::AlongPath && !c.translate.empty()) {
    const TrackTime u = track_time(mode, c.translate.front().time, c.translate.back().time, t);
    if (const auto q = path_orientation(c.translate, interpolation, u.u, u.direction)) {
      s.rotation = *q;
      s.euler.reset();
    }
  }
}

State own_state(const pack::EntityRecord& e) {
  State s;
  s.translate = dvec3(e.translate);
  s.scale = dvec3(e.scale);
  if (static_cast<pack::RotationMode>(e.rotation_mode) == pack::RotationMode::Quaternion) {
    s.rotation = unit_quaternion(e.rotation);
  } else {
    s.euler = dvec3(e.euler_degrees);
    s.rotation = euler_rotation(*s.euler);
  }
  return s;
}

void animate(const pack::PackView& pack, std::uint64_t first, std::uint64_t count, double t, State& s) {
  const std::uint64_t end = std::min<std::uint64_t>(first + count, pack.animators.size());
  for (std::uint64_t i = first; i < end; ++i) {
    const AnimatorRecord& a = pack.animators[i];
    switch (static_cast<AnimatorKind>(a.kind)) {
      case AnimatorKind::Oscillate: oscillate(a, t, s); break;
      case AnimatorKind::Spin: spin(a, t, s); break;
      case AnimatorKind::Path: path(pack, a, t, s); break;
      case AnimatorKind::Expression: expression(pack, a, t, s); break;
      case AnimatorKind::Ballistic: s.translate = ballistic_translation(a, s.translate, t); break;
    }
  }
}

}  // namespace motion

double frame_time(std::int64_t frame, double frame_rate) { return static_cast<double>(frame) / frame_rate; }

glm::dquat unit_quaternion(const std::array<float, 4>& xyzw) {
  const glm::dquat q(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  const double length = glm::length(q);  // in double: no float component can overflow it
  return length > 0.0 ? q / length : glm::dquat(1.0, 0.0, 0.0, 0.0);
}

EntityPose local_pose(const pack::PackView& pack, std::uint32_t entity, double t) {
  if (entity >= pack.entities.size()) return {};
  const pack::EntityRecord& e = pack.entities[entity];
  motion::State s = motion::own_state(e);
  motion::animate(pack, e.first_animator, e.animator_count, t, s);
  return {glm::vec3(s.translate), glm::quat(s.rotation), glm::vec3(s.scale)};
}

// Written out rather than as translate(I, t) * mat4_cast(q) * scale(I, s): the two matrix
// products only ever add zeros to these same terms, so the values are the same (pose_test's
// rigid checks hold them to it) for a fraction of the work.
glm::mat4 pose_matrix(const EntityPose& pose) {
  return motion::compose(pose.translate, glm::mat3_cast(pose.rotation), pose.scale);
}

void pose_entities(const pack::PackView& pack, double t, std::vector<glm::mat4>& world) {
  world.resize(pack.entities.size());
  for (std::size_t i = 0; i < world.size(); ++i) {
    const glm::mat4 local = pose_matrix(local_pose(pack, static_cast<std::uint32_t>(i), t));
    const std::uint32_t parent = pack.entities[i].parent;
    world[i] = parent < i ? world[parent] * local : local;
  }
}

}  // namespace diorama::play
