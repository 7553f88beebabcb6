// The math of the version 3 animators, as pure functions of a verified pack's records and
// the scene time: ballistic flight with bounces, path translation interpolation with easing
// and orientation along the path, and the expression animator's value. No GL, no state:
// the same arguments give bit-identical results, live and headless (player/pose.cpp calls
// these). Time is in double, as in pose.h. The formulas are in docs/scene-format.md
// ("Animators").
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "pack/pack_format.h"

namespace diorama::play {

// ---------------------------------------------------------------------------------------------
// Ballistic

// The translation of a ballistic animator `a` at scene time t, `translate0` being the
// translation the animators before it left (x0). With e = max(t - a.start, 0):
//   - no ground (a.ground == 0): x0 + v e + acc e^2 / 2 on every axis, forever;
//   - with a ground at y = h = a.ground_height: x and z follow that formula while the entity
//     flies and bounces (no friction); y follows it until the first impact, then each bounce
//     k = 1, 2, ... leaves the ground at time T_k with vertical speed s_k = r^k * s_0 (s_0 the
//     speed at the first impact, r = a.restitution clamped to [0, 1]) and follows
//     y = h + s_k (e - T_k) + acc.y (e - T_k)^2 / 2 until it lands again. Impact times come from
//     solving the quadratic, never from stepping, so late times are as exact as early ones.
//     The entity rests, standing still at y = h where it landed (x and z stop too), from the
//     impact that would start bounce k when k > a.max_bounces, or s_k = 0, or that bounce
//     would last less than 1 ms. Finding the bounce at time e is O(1) (geometric sums), so
//     any max_bounces costs the same.
//   - an entity that starts below the ground starts on it (y0 = h).
//   - acc.y >= 0 (nothing pulls it down): a bounce, if it is allowed, lasts forever.
// The result is finite whenever the record's floats, translate0 and the free flight
// x0 + v e + acc e^2 / 2 are (it never is larger than that flight's reach).
glm::dvec3 ballistic_translation(const pack::AnimatorRecord& a, const glm::dvec3& translate0, double t);

// ---------------------------------------------------------------------------------------------
// Paths

// Easing of a segment fraction u in [0, 1] (pack::Easing): Linear u, EaseIn u^2, EaseOut
// 1 - (1 - u)^2, EaseInOut 3u^2 - 2u^3. Each maps 0 to 0 and 1 to 1 and never decreases. An
// unknown value eases linearly.
double ease(pack::Easing easing, double u);

// Where a track with key times t0 < tn is at scene time t, as pose.cpp's path animator maps
// it (docs/scene-format.md, "path"): `u` is the local time in [t0, tn]; `direction` is +1
// while the local time runs forwards (also before t0 and after the end of a Once track, where
// it stands still) and -1 on the way back of a PingPong (phase (t - t0) mod 2D in [D, 2D)).
struct TrackTime {
  double u = 0.0;
  double direction = 1.0;
};
TrackTime track_time(pack::PathMode mode, double t0, double tn, double t);

// The translation of a path's translate track `keys` (times strictly increasing, at least one
// key) at local time u (from track_time; below the first key gives the first key, above the
// last gives the last). For the segment from key a to key b, with s = ease(a.easing,
// (u - a.time) / (b.time - a.time)):
//   Linear      a + (b - a) s
//   Step        a (the key at or before u)
//   CatmullRom  uniform Catmull-Rom through the keys (tangent (b - previous) / 2 at a), the
//               end keys duplicated, so the curve passes through every key
//   Bezier      the cubic with control points a, a + a.handle_out, b + b.handle_in, b
// A u exactly on a key gives that key's value. An unknown interpolation is Linear.
glm::dvec3 path_translation(std::span<const pack::KeyframeRecord> keys, pack::PathInterpolation interpolation,
                            double u);

// The rotation of `orient: along_path` at local time u travelling in `direction` (+1 or -1, from
// track_time): the entity's +z -- the front of a model, as glTF defines it and as the MD2/MD3
// importers turn Quake's forward -- turned towards the direction of travel d, with no roll (its
// x axis stays horizontal), so R = Ry(yaw) * Rx(pitch) with yaw = atan2(d.x, d.z) and pitch =
// -atan2(d.y, |(d.x, d.z)|). d is direction times the curve's tangent at u, easing left out
// (it changes the speed, not the way), taken from the segment that holds u (the last one at
// and after the final key). Where that tangent is zero (a Step track, coinciding Bezier
// handles, a zero-length segment), d is the segment's chord (b - a) times direction; where
// that is zero too, the nearest segment before it with a non-zero chord, else the nearest
// after it. When d is vertical (its horizontal part below 1e-9 |d|), yaw is that of the chord
// found the same way among chords with a horizontal part, else 0 (facing +z). Returns
// nullopt when every key is at the same place: the rotation is then left as it was.
std::optional<glm::dquat> path_orientation(std::span<const pack::KeyframeRecord> keys,
                                           pack::PathInterpolation interpolation, double u, double direction);

// ---------------------------------------------------------------------------------------------
// Expressions

// The value an expression animator `a` gives its component at scene time t, its code being
// expression_data[a.expression_offset, + a.expression_size) (the pack's Expressions blob),
// or nullopt when the value is NaN, infinite or beyond the float range (|v| > FLT_MAX), or the
// code lies outside expression_data: the non-finite rule, under which the component (and, for
// a Rotate target, the whole rotation) is left as the animators before it left it. Live and
// headless both go through this. Does not re-verify the code (the pack reader did); unverified
// code still never reads outside the blob.
std::optional<double> expression_value(const pack::AnimatorRecord& a, std::span<const std::uint8_t> expression_data,
                                       double t);

}  // namespace diorama::play
