// Procedural primitives. Every shape is centred on the origin, right-handed with y up, with
// counter-clockwise front faces, unit normals and uv (0, 0) at the top-left of the texture
// (as in glTF). Output depends only on the parameters, so packs stay reproducible.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "compiler/import/import.h"

namespace diorama {
namespace {

constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;
constexpr float kPi = std::numbers::pi_v<float>;

void add_vertex(MeshData& m, const glm::vec3& p, const glm::vec3& n, const glm::vec2& uv) {
  m.vertices.push_back(pack::Vertex{{p.x, p.y, p.z}, {n.x, n.y, n.z}, {uv.x, uv.y}});
}

void add_triangle(MeshData& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  m.indices.insert(m.indices.end(), {a, b, c});
}

// The schema bounds these; clamping again keeps a direct caller from building a mesh with
// degenerate or absurd tessellation.
int clamp_count(int value, int lo, int hi) { return std::clamp(value, lo, hi); }

// cos/sin of the j-th of `n` steps around a circle. The last step reuses the first angle so
// the seam's duplicated vertices are bit-identical to the ones they duplicate.
glm::vec2 circle(int j, int n) {
  if (j == n) j = 0;
  const float a = kTwoPi * static_cast<float>(j) / static_cast<float>(n);
  return {std::cos(a), std::sin(a)};
}

// The direction at angle index j around y. Increasing j turns counter-clockwise seen from +y
// (x towards -z), the orientation every shape below builds its winding on.
glm::vec3 around_y(int j, int n) {
  const glm::vec2 cs = circle(j, n);
  return {cs.x, 0.0f, -cs.y};
}

MeshData cube(float size) {
  MeshData m;
  const float h = 0.5f * size;
  // Each face: outward normal and the face's right and up directions seen from outside,
  // with right x up == normal so the corners below run counter-clockwise.
  struct Face {
    glm::vec3 n, right, up;
  };
  static constexpr Face kFaces[6] = {
      {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}}, {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
      {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}, {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},
  };
  static constexpr glm::vec2 kCorners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (const Face& f : kFaces) {
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    for (const glm::vec2& c : kCorners) {
      const glm::vec3 p = h * (f.n + c.x * f.right + c.y * f.up);
      add_vertex(m, p, f.n, {0.5f * (c.x + 1.0f), 0.5f * (1.0f - c.y)});
    }
    add_triangle(m, base, base + 1, base + 2);
    add_triangle(m, base, base + 2, base + 3);
  }
  return m;
}

MeshData plane(float size) {
  MeshData m;
  const float h = 0.5f * size;
  const glm::vec3 up{0, 1, 0};
  // Seen from above with -z at the top of the image: top-left, bottom-left, bottom-right,
  // top-right, which runs counter-clockwise around +y.
  add_vertex(m, {-h, 0, -h}, up, {0, 0});
  add_vertex(m, {-h, 0, h}, up, {0, 1});
  add_vertex(m, {h, 0, h}, up, {1, 1});
  add_vertex(m, {h, 0, -h}, up, {1, 0});
  add_triangle(m, 0, 1, 2);
  add_triangle(m, 0, 2, 3);
  return m;
}

MeshData sphere(float radius, int segments, int rings) {
  MeshData m;
  const int s = clamp_count(segments, 3, 1024);
  const int r = clamp_count(rings, 2, 1024);
  const auto row = static_cast<std::uint32_t>(s + 1);
  // Rows run from the north pole (v = 0, the top of the texture) to the south pole. The
  // column j == s repeats column 0 with u = 1 so the texture does not wrap back across a
  // triangle. Pole rows hold s + 1 coincident vertices, each with the u of the middle of its
  // triangle, so the texture does not twist at the poles.
  for (int i = 0; i <= r; ++i) {
    const float theta = kPi * static_cast<float>(i) / static_cast<float>(r);
    const float y = (i == 0) ? 1.0f : (i == r) ? -1.0f : std::cos(theta);
    const float ring = (i == 0 || i == r) ? 0.0f : std::sin(theta);
    for (int j = 0; j <= s; ++j) {
      const glm::vec3 n = ring * around_y(j, s) + glm::vec3(0, y, 0);
      float u = static_cast<float>(j) / static_cast<float>(s);
      if ((i == 0 || i == r) && j < s) u += 0.5f / static_cast<float>(s);
      add_vertex(m, radius * n, n, {u, static_cast<float>(i) / static_cast<float>(r)});
    }
  }
  // Each quad: a = (i, j), b = (i + 1, j), c = (i + 1, j + 1), d = (i, j + 1).
  // Going down then east keeps the outside on the left, i.e. counter-clockwise from outside.
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < s; ++j) {
      const std::uint32_t a = static_cast<std::uint32_t>(i) * row + static_cast<std::uint32_t>(j);
      const std::uint32_t b = a + row, c = b + 1, d = a + 1;
      if (i != r - 1) add_triangle(m, a, b, c);  // at the south pole b and c coincide
      // At the north pole a and d coincide. At the south pole the triangle takes b, the pole
      // vertex of column j, whose u is this column's middle (c's is the next column's).
      if (i != 0) add_triangle(m, a, i == r - 1 ? b : c, d);
    }
  }
  return m;
}

MeshData cylinder(float radius, float height, int segments) {
  MeshData m;
  const int s = clamp_count(segments, 3, 1024);
  const float h = 0.5f * height;
  // Side: a top and a bottom vertex per column, the seam column duplicated for u = 1.
  for (int j = 0; j <= s; ++j) {
    const glm::vec3 n = around_y(j, s);
    const float u = static_cast<float>(j) / static_cast<float>(s);
    add_vertex(m, radius * n + glm::vec3(0, h, 0), n, {u, 0});
    add_vertex(m, radius * n - glm::vec3(0, h, 0), n, {u, 1});
  }
  for (int j = 0; j < s; ++j) {
    const auto a = static_cast<std::uint32_t>(2 * j);  // top of column j
    add_triangle(m, a, a + 1, a + 3);
    add_triangle(m, a, a + 3, a + 2);
  }
  // Caps: a centre and a ring each, mapped as a disc seen from outside the cap.
  for (const float side : {1.0f, -1.0f}) {
    const glm::vec3 n{0, side, 0};
    const auto centre = static_cast<std::uint32_t>(m.vertices.size());
    add_vertex(m, {0, side * h, 0}, n, {0.5f, 0.5f});
    for (int j = 0; j < s; ++j) {
      const glm::vec3 d = around_y(j, s);
      add_vertex(m, radius * d + glm::vec3(0, side * h, 0), n, {0.5f + 0.5f * d.x, 0.5f + 0.5f * side * d.z});
    }
    for (int j = 0; j < s; ++j) {
      const std::uint32_t p = centre + 1 + static_cast<std::uint32_t>(j);
      const std::uint32_t q = centre + 1 + static_cast<std::uint32_t>((j + 1) % s);
      if (side > 0)
        add_triangle(m, centre, p, q);  // counter-clockwise seen from +y
      else
        add_triangle(m, centre, q, p);  // and from -y
    }
  }
  return m;
}

MeshData torus(float major, float minor, int segments, int rings) {
  MeshData m;
  const int s = clamp_count(segments, 3, 1024);
  const int r = clamp_count(rings, 3, 1024);
  const auto row = static_cast<std::uint32_t>(r + 1);
  // Column j goes around y, row i around the tube starting at its outer equator; both seams
  // are duplicated for the texture.
  for (int j = 0; j <= s; ++j) {
    const glm::vec3 d = around_y(j, s);
    for (int i = 0; i <= r; ++i) {
      const glm::vec2 cs = circle(i, r);
      const glm::vec3 n = cs.x * d + glm::vec3(0, cs.y, 0);
      add_vertex(m, major * d + minor * n, n,
                 {static_cast<float>(j) / static_cast<float>(s), static_cast<float>(i) / static_cast<float>(r)});
    }
  }
  // Around y then around the tube keeps the outside on the left.
  for (int j = 0; j < s; ++j) {
    for (int i = 0; i < r; ++i) {
      const std::uint32_t a = static_cast<std::uint32_t>(j) * row + static_cast<std::uint32_t>(i);
      const std::uint32_t b = a + row, c = b + 1, d = a + 1;
      add_triangle(m, a, b, c);
      add_triangle(m, a, c, d);
    }
  }
  return m;
}

}  // namespace

MeshData make_primitive(const PrimitiveDesc& desc) {
  MeshData m;
  switch (desc.kind) {
    case PrimitiveDesc::Kind::Cube: m = cube(desc.size); break;
    case PrimitiveDesc::Kind::Plane: m = plane(desc.size); break;
    case PrimitiveDesc::Kind::Sphere: m = sphere(desc.radius, desc.segments, desc.rings); break;
    case PrimitiveDesc::Kind::Cylinder: m = cylinder(desc.radius, desc.height, desc.segments); break;
    case PrimitiveDesc::Kind::Torus: m = torus(desc.major_radius, desc.minor_radius, desc.segments, desc.rings); break;
  }
  m.has_uvs = true;  // every primitive lays out its own texture coordinates
  return m;
}

}  // namespace diorama
