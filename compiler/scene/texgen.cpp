// Texture-coordinate generation: the matrix of each mode (see texgen.h and docs/rendering.md).
#include "compiler/scene/texgen.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/gtc/matrix_transform.hpp>

namespace diorama {
namespace {

using dvec3 = glm::dvec3;

struct Rows {
  dvec3 r[3];
  double t[3];
};

// A right-handed frame whose second axis is `axis`: cyclic permutations of (x, y, z), so the
// pole axis y gives the frame itself.
void frame(int axis, dvec3& e0, dvec3& e1, dvec3& e2) {
  const dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  switch (axis) {
    case 0: e0 = z, e1 = x, e2 = y; return;
    case 2: e0 = y, e1 = z, e2 = x; return;
    default: e0 = x, e1 = y, e2 = z; return;
  }
}

// Rows r with translations that make q_i = dot(r_i, p - c) + extra_i.
Rows centred(const dvec3 (&r)[3], const dvec3& c, const dvec3& extra) {
  Rows out;
  for (int i = 0; i < 3; ++i) {
    out.r[i] = r[i];
    out.t[i] = extra[i] - glm::dot(r[i], c);
  }
  return out;
}

std::array<float, 12> to_floats(const Rows& m) {
  std::array<float, 12> out{};
  for (int i = 0; i < 3; ++i) {
    out[4 * i] = static_cast<float>(m.r[i].x);
    out[4 * i + 1] = static_cast<float>(m.r[i].y);
    out[4 * i + 2] = static_cast<float>(m.r[i].z);
    out[4 * i + 3] = static_cast<float>(m.t[i]);
  }
  return out;
}

dvec3 apply(const std::array<float, 12>& m, const dvec3& p) {
  dvec3 q;
  for (int i = 0; i < 3; ++i)
    q[i] = double(m[4 * i]) * p.x + double(m[4 * i + 1]) * p.y + double(m[4 * i + 2]) * p.z + double(m[4 * i + 3]);
  return q;
}

}  // namespace

std::array<float, 12> texgen_matrix(const TexGenDesc& d) {
  const dvec3 c(d.center);
  dvec3 e0, e1, e2;
  frame(d.axis, e0, e1, e2);
  switch (d.mode) {
    case pack::TexGen::None: break;
    case pack::TexGen::Planar: {
      // Seen from +axis: right and up as the cube primitive lays its faces out, so a unit
      // square centred on `center` shows the image once, upright, as the cube's face would.
      dvec3 right, up;
      if (d.axis == 0) right = {0, 0, -1}, up = {0, 1, 0};
      else if (d.axis == 1) right = {1, 0, 0}, up = {0, 0, -1};
      else right = {1, 0, 0}, up = {0, 1, 0};
      const dvec3 n = glm::cross(right, up);
      const dvec3 r[3] = {right, -up, n};
      return to_floats(centred(r, c, {0.5, 0.5, 0.0}));
    }
    case pack::TexGen::Cylindrical: {
      // q.y grows down the image: v = 0.5 - height above the centre.
      const dvec3 r[3] = {e0, -e1, e2};
      return to_floats(centred(r, c, {0.0, 0.5, 0.0}));
    }
    case pack::TexGen::Spherical: {
      const dvec3 r[3] = {e0, -e1, e2};
      return to_floats(centred(r, c, {0.0, 0.0, 0.0}));
    }
    case pack::TexGen::Triplanar: {
      // The object's own axes about the centre: the fragment stage picks the faces.
      const dvec3 r[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      return to_floats(centred(r, c, {0.0, 0.0, 0.0}));
    }
    case pack::TexGen::Projector: {
      const glm::dmat4 view = glm::lookAt(dvec3(d.position), dvec3(d.look_at), dvec3(d.up));
      auto row = [&](int i) { return glm::dvec4(view[0][i], view[1][i], view[2][i], view[3][i]); };
      const double t = std::tan(glm::radians(double(d.fov_degrees)) * 0.5);
      // Depth in front of the projector, and the image's (u, v) times that depth, so the
      // fragment stage's q.xy / q.z is perspective-correct.
      const glm::dvec4 depth = -row(2);
      const glm::dvec4 u = (0.5 / (t * double(d.aspect))) * row(0) + 0.5 * depth;
      const glm::dvec4 v = (-0.5 / t) * row(1) + 0.5 * depth;
      Rows m;
      const glm::dvec4 rows[3] = {u, v, depth};
      for (int i = 0; i < 3; ++i) {
        m.r[i] = dvec3(rows[i]);
        m.t[i] = rows[i].w;
      }
      return to_floats(m);
    }
  }
  return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
}

std::array<float, 6> fold_texgen_scale(const TexGenDesc& d, const std::array<float, 6>& t) {
  if (d.mode == pack::TexGen::None) return t;
  const float su = d.scale.x, sv = d.scale.y, ou = d.offset.x, ov = d.offset.y;
  return {t[0] * su, t[1] * sv, t[0] * ou + t[1] * ov + t[2],
          t[3] * su, t[4] * sv, t[3] * ou + t[4] * ov + t[5]};
}

glm::dvec2 texgen_uv(const std::array<float, 12>& m, pack::TexGen mode, const glm::dvec3& p) {
  const dvec3 q = apply(m, p);
  constexpr double kPi = std::numbers::pi;
  auto around = [&] { return q.x == 0.0 && q.z == 0.0 ? 0.5 : std::atan2(q.x, q.z) / (2.0 * kPi) + 0.5; };
  switch (mode) {
    case pack::TexGen::Cylindrical: return {around(), q.y};
    case pack::TexGen::Spherical: {
      const double len = glm::length(q);
      return {around(), len > 0.0 ? std::acos(std::clamp(-q.y / len, -1.0, 1.0)) / kPi : 0.5};
    }
    case pack::TexGen::Projector: return q.z > 0.0 ? glm::dvec2(q.x / q.z, q.y / q.z) : glm::dvec2(-1.0);
    default: return {q.x, q.y};
  }
}

TriplanarUv triplanar_uv(const std::array<float, 12>& m, const glm::dvec3& p, const glm::dvec3& n) {
  const dvec3 q = apply(m, p);
  const dvec3 lin = apply(m, n) - apply(m, dvec3(0.0));
  const dvec3 nq = glm::length(lin) > 0.0 ? glm::normalize(lin) : dvec3(0.0);
  auto sign = [](double x) { return x >= 0.0 ? 1.0 : -1.0; };
  TriplanarUv out;
  out.uv[0] = {0.5 - sign(nq.x) * q.z, 0.5 - q.y};
  out.uv[1] = {0.5 + q.x, 0.5 + sign(nq.y) * q.z};
  out.uv[2] = {0.5 + sign(nq.z) * q.x, 0.5 - q.y};
  const dvec3 w4 = glm::pow(glm::abs(nq), dvec3(4.0));
  const double sum = w4.x + w4.y + w4.z;
  for (int i = 0; i < 3; ++i) out.weight[i] = sum > 0.0 ? w4[i] / sum : 1.0 / 3.0;
  return out;
}

}  // namespace diorama
