// render-bench: what drawing many entities costs the player's renderer, side by side in one
// process on one headless context (EGL, llvmpipe), at 640x360 by default.
//
// For each N (default 1,000 and 10,000) it builds, with the pack writer, three scenes of the
// same N cubes (24 vertices, 12 triangles each) on a grid, every cube spinning about its own
// axis, and one directional light:
//   animated   the N cubes as N entities sharing one mesh and material: the renderer draws
//              them instanced (one draw call), posing them every frame
//   separate   the same pack drawn with RendererOptions::instancing off: one draw call per
//              cube, as the player drew before instancing
//   static     one entity whose one mesh holds the N cubes' triangles where the animated ones
//              are at time 0: the floor, the same triangles in one plain draw
// and draws F frames of each (frame n at n / 30 s), rounds interleaved so a change of load hits
// all three, reading every frame back as diorama-play does headless. Per frame: draw + read
// back, mean over frames 2..F; each figure is the best of the rounds. Prints the table and
// the ratios animated/static and separate/animated.
//
// usage: render-bench [--cubes N[,N...]] [--frames F] [--rounds R] [--size WxH]
// Not a test: it measures, and never fails on a slow machine.
#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include "pack/pack_reader.h"
#include "pack/pack_streams.h"
#include "pack/pack_writer.h"
#include "player/gl_context.h"
#include "player/offscreen.h"
#include "player/pose.h"
#include "player/renderer.h"

namespace {

namespace pack = diorama::pack;
namespace play = diorama::play;
using Clock = std::chrono::steady_clock;

struct Args {
  std::vector<int> cubes = {1000, 10000};
  int frames = 60;
  int rounds = 3;
  int width = 640;
  int height = 360;
};

bool parse_int(std::string_view v, int& out) {
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  return !v.empty() && ec == std::errc() && end == v.data() + v.size() && out >= 1;
}

// An empty string is success; anything else is what main() prints.
std::string parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (i + 1 >= argc) return "'" + std::string(arg) + "' needs a value";
    const std::string_view v = argv[++i];
    if (arg == "--cubes") {
      a.cubes.clear();
      std::size_t at = 0;
      while (at <= v.size()) {
        const std::size_t comma = std::min(v.find(',', at), v.size());
        int n = 0;
        if (!parse_int(v.substr(at, comma - at), n)) return "--cubes: '" + std::string(v) + "' is not a list of counts";
        a.cubes.push_back(n);
        at = comma + 1;
      }
    } else if (arg == "--frames") {
      if (!parse_int(v, a.frames) || a.frames < 3) return "--frames: expected a whole number >= 3";
    } else if (arg == "--rounds") {
      if (!parse_int(v, a.rounds)) return "--rounds: expected a whole number >= 1";
    } else if (arg == "--size") {
      const std::size_t x = v.find('x');
      if (x == std::string_view::npos || !parse_int(v.substr(0, x), a.width) || !parse_int(v.substr(x + 1), a.height))
        return "--size: expected WxH";
    } else {
      return "unexpected argument '" + std::string(arg) + "'";
    }
  }
  return {};
}

template <class E> constexpr std::uint32_t u32(E e) { return static_cast<std::uint32_t>(e); }

constexpr std::array<float, 16> kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

// A cube of edge `size` centred on the origin, flat normals: 24 vertices, 36 indices.
void cube(float size, std::vector<pack::Vertex>& v, std::vector<std::uint32_t>& idx) {
  const float h = size / 2;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      glm::vec3 n(0.0f);
      n[axis] = float(sign);
      const glm::vec3 u = axis == 0 ? glm::vec3(0, 1, 0) : axis == 1 ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
      const glm::vec3 w = glm::cross(n, u);
      const auto base = static_cast<std::uint32_t>(v.size());
      for (int k = 0; k < 4; ++k) {
        const float a = (k & 1) ? 1.0f : -1.0f, b = (k & 2) ? 1.0f : -1.0f;
        const glm::vec3 p = (n + a * u + b * w) * h;
        v.push_back({{p.x, p.y, p.z}, {n.x, n.y, n.z}, {(a + 1) / 2, (b + 1) / 2}});
      }
      idx.insert(idx.end(), {base, base + 1, base + 2, base + 2, base + 1, base + 3});
    }
  }
}

// Camera, light, one Lambert material; no entities yet.
pack::PackContents base_contents(int n) {
  pack::PackContents c;
  pack::StringTable names(c.strings);
  c.scene.name = names.add("render-bench");
  c.scene.duration = 10.0f;
  c.scene.frame_rate = 30.0f;
  c.scene.default_camera = 0;
  c.scene.sky_kind = u32(pack::SkyKind::Color);
  c.scene.sky_color = {0.05f, 0.06f, 0.08f};
  c.scene.environment = pack::kNone;
  c.scene.ibl_specular = pack::kNone;
  c.scene.ambient_top = {0.2f, 0.2f, 0.2f};
  c.scene.ambient_bottom = {0.05f, 0.05f, 0.05f};
  // Looking down at the grid from above and in front, the whole grid in view.
  const int side = static_cast<int>(std::ceil(std::sqrt(double(n))));
  const float extent = float(side);
  const glm::dquat look = glm::angleAxis(-std::numbers::pi / 4, glm::dvec3(1, 0, 0));
  c.cameras.push_back({names.add("overview"), {0.0f, extent * 0.75f, extent * 0.85f}, 60.0f,
                       {float(look.x), float(look.y), float(look.z), float(look.w)}, 0.1f, extent * 4, {}});
  c.lights.push_back({names.add("sun"), u32(pack::LightKind::Directional), 1.5f, {1, 1, 1}, 0, {0, 0, 0}, 0,
                      {-0.3f, -0.8f, -0.5f}, 0, {1, 0, 0}, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  pack::MaterialRecord m = pack::default_material();
  m.name = names.add("matte");
  m.diffuse = {0.7f, 0.5f, 0.3f};
  c.materials.push_back(m);
  return c;
}

pack::EntityRecord entity(pack::PackContents& c, const std::string& name, std::uint32_t model, glm::vec3 at) {
  pack::EntityRecord e{};
  e.name = pack::StringTable(c.strings).add(name);
  e.parent = pack::kNone;
  e.model = model;
  e.material = 0;
  e.rotation_mode = u32(pack::RotationMode::Quaternion);
  e.translate = {at.x, at.y, at.z};
  e.rotation = {0, 0, 0, 1};
  e.scale = {1, 1, 1};
  e.clip = pack::kNone;
  e.clip_speed = 1.0f;
  e.fade_clip = pack::kNone;
  e.attach_kind = u32(pack::AttachKind::None);
  e.attach_index = pack::kNone;
  return e;
}

std::uint32_t add_model(pack::PackContents& c, const std::vector<pack::Vertex>& v, const std::vector<std::uint32_t>& idx) {
  const std::uint32_t mesh = pack::append_vertex_mesh(c, v, idx);
  c.parts.push_back({mesh, pack::kNone, kIdentity, pack::kNone, pack::kNone});
  pack::ModelRecord m{};
  m.name = pack::StringTable(c.strings).add("model" + std::to_string(c.models.size()));
  m.first_part = static_cast<std::uint32_t>(c.parts.size() - 1);
  m.part_count = 1;
  m.bounds_min = c.meshes[mesh].bounds_min;
  m.bounds_max = c.meshes[mesh].bounds_max;
  c.models.push_back(m);
  return static_cast<std::uint32_t>(c.models.size() - 1);
}

glm::vec3 grid_position(int i, int n) {
  const int side = static_cast<int>(std::ceil(std::sqrt(double(n))));
  return {float(i % side) - side / 2.0f + 0.5f, 0.0f, float(i / side) - side / 2.0f + 0.5f};
}

// N spinning cubes sharing one mesh.
pack::PackContents animated_cubes(int n) {
  pack::PackContents c = base_contents(n);
  std::vector<pack::Vertex> v;
  std::vector<std::uint32_t> idx;
  cube(0.6f, v, idx);
  const std::uint32_t model = add_model(c, v, idx);
  for (int i = 0; i < n; ++i) {
    pack::EntityRecord e = entity(c, "cube" + std::to_string(i), model, grid_position(i, n));
    e.first_animator = static_cast<std::uint32_t>(c.animators.size());
    e.animator_count = 1;
    pack::AnimatorRecord a{};
    a.kind = u32(pack::AnimatorKind::Spin);
    const glm::vec3 axis = glm::normalize(glm::vec3(std::sin(i * 0.7f), 1.0f, std::cos(i * 1.3f)));
    a.axis = {axis.x, axis.y, axis.z};
    a.degrees_per_second = 30.0f + float(i % 90);
    c.animators.push_back(a);
    c.entities.push_back(e);
  }
  return c;
}

// One static mesh holding the triangles of animated_cubes(n) as posed at time 0.
pack::PackContents static_cubes(const pack::PackView& animated, int n) {
  pack::PackContents c = base_contents(n);
  std::vector<glm::mat4> world;
  play::pose_entities(animated, 0.0, world);
  std::vector<pack::Vertex> one;
  std::vector<std::uint32_t> one_idx;
  cube(0.6f, one, one_idx);
  std::vector<pack::Vertex> v;
  std::vector<std::uint32_t> idx;
  v.reserve(one.size() * std::size_t(n));
  idx.reserve(one_idx.size() * std::size_t(n));
  for (int i = 0; i < n; ++i) {
    const glm::mat4& m = world[std::size_t(i)];
    const glm::mat3 normal = glm::inverseTranspose(glm::mat3(m));
    const auto base = static_cast<std::uint32_t>(v.size());
    for (const pack::Vertex& p : one) {
      const glm::vec3 q = glm::vec3(m * glm::vec4(p.position[0], p.position[1], p.position[2], 1.0f));
      const glm::vec3 nn = glm::normalize(normal * glm::vec3(p.normal[0], p.normal[1], p.normal[2]));
      v.push_back({{q.x, q.y, q.z}, {nn.x, nn.y, nn.z}, p.uv});
    }
    for (std::uint32_t k : one_idx) idx.push_back(base + k);
  }
  c.entities.push_back(entity(c, "all", add_model(c, v, idx), {0, 0, 0}));
  return c;
}

struct Loaded {
  std::vector<std::uint8_t> bytes;
  pack::PackView view;
};

std::string load(const pack::PackContents& c, Loaded& out) {
  out.bytes = pack::write_pack(c);
  auto read = pack::read_pack(out.bytes);
  if (auto* f = std::get_if<pack::ReadFailure>(&read)) return "the bench's own pack does not verify: " + f->message;
  out.view = std::get<pack::PackView>(std::move(read));
  return {};
}

// Mean milliseconds per frame (draw + read back) over frames 2..F, and the draw calls of the last.
struct Timing {
  double ms = 0.0;
  std::uint32_t draw_calls = 0;
};

std::string measure(const play::GlContext& context, const Loaded& p, bool instancing, const Args& a, Timing& out) {
  const GladGLContext& gl = context.gl();
  auto renderer = play::Renderer::create(gl, p.view, play::RendererOptions{instancing});
  if (!renderer) return play::format_error(renderer.error());
  auto target = play::OffscreenTarget::create(gl, a.width, a.height, 0);
  if (!target) return play::format_error(target.error());
  play::Frame frame;
  Clock::time_point start{};
  for (int f = 0; f < a.frames; ++f) {
    if (f == 2) start = Clock::now();
    (*renderer)->draw(target->draw_framebuffer(), play::FrameRequest{0, play::frame_time(f, 30.0), a.width, a.height});
    target->read_back(frame);
  }
  out.ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count() / (a.frames - 2);
  out.draw_calls = (*renderer)->last_stats().draw_calls;
  return {};
}

int fail(const std::string& e) {
  std::fprintf(stderr, "render-bench: %s\n", e.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (std::string e = parse_args(argc, argv, args); !e.empty()) {
    std::fprintf(stderr, "usage: render-bench [--cubes N[,N...]] [--frames F] [--rounds R] [--size WxH]\n");
    return fail(e);
  }
  auto context = play::open_context(play::Backend::Egl, play::ContextOptions{});
  if (!context) return fail(play::format_error(context.error()));
  const GladGLContext& gl = (*context)->gl();
  std::printf("GL renderer: %s; %dx%d; %d frames a run, best of %d rounds\n",
              reinterpret_cast<const char*>(gl.GetString(GL_RENDERER)), args.width, args.height, args.frames,
              args.rounds);
  std::printf("%8s %22s %22s %22s %10s %10s\n", "cubes", "animated (instanced)", "separate draws", "static mesh",
              "anim/stat", "sep/anim");
  for (int n : args.cubes) {
    Loaded animated, still;
    if (std::string e = load(animated_cubes(n), animated); !e.empty()) return fail(e);
    if (std::string e = load(static_cubes(animated.view, n), still); !e.empty()) return fail(e);
    Timing best_animated{1e30, 0}, best_separate{1e30, 0}, best_static{1e30, 0};
    for (int r = 0; r < args.rounds; ++r) {
      Timing t;
      if (std::string e = measure(**context, animated, true, args, t); !e.empty()) return fail(e);
      if (t.ms < best_animated.ms) best_animated = t;
      if (std::string e = measure(**context, animated, false, args, t); !e.empty()) return fail(e);
      if (t.ms < best_separate.ms) best_separate = t;
      if (std::string e = measure(**context, still, true, args, t); !e.empty()) return fail(e);
      if (t.ms < best_static.ms) best_static = t;
    }
    const auto cell = [](const Timing& t) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.2f ms (%u draws)", t.ms, t.draw_calls);
      return std::string(buf);
    };
    std::printf("%8d %22s %22s %22s %10.2f %10.2f\n", n, cell(best_animated).c_str(), cell(best_separate).c_str(),
                cell(best_static).c_str(), best_animated.ms / best_static.ms, best_separate.ms / best_animated.ms);
  }
  return 0;
}
