#include "player/run.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "player/camera.h"
#include "player/offscreen.h"
#include "player/pack_file.h"
#include "player/pose.h"
#include "player/renderer.h"
#include "player/video.h"

namespace diorama::play {

namespace {

// Wall time is measured only to report it (--verbose) and to pace a window to the scene's
// frame rate; what is drawn depends on the frame number alone.
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::string ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f ms", v);
  return buf;
}

// Frames in one run through the scene: frame n is at n / frame_rate, for n < this.
std::int64_t frames_in_scene(const pack::SceneRecord& s) {
  return std::max<std::int64_t>(1, std::llround(double(s.duration) * double(s.frame_rate)));
}

struct Session {
  std::unique_ptr<LoadedPack> pack;
  std::unique_ptr<GlContext> context;
  std::unique_ptr<Renderer> renderer;
  std::uint32_t camera = 0;
  Clock::time_point start;
};

Result<std::uint32_t> pick_camera(const PlayOptions& o, const pack::PackView& pack) {
  if (!o.camera) return pack.scene.default_camera;
  if (auto i = find_camera(pack, *o.camera)) return *i;
  std::string names;
  for (const pack::CameraRecord& c : pack.cameras) names += (names.empty() ? "" : ", ") + std::string(pack.str(c.name));
  return PlayError{PlayCode::UnknownCamera, "--camera",
                   "the pack has no camera '" + *o.camera + "'; its cameras are: " + names};
}

Result<std::unique_ptr<GlContext>> open_for(const PlayOptions& o) {
  ContextOptions c;
  c.width = o.width;
  c.height = o.height;
  c.fullscreen = o.fullscreen;
  c.vsync = o.vsync;
  if (o.mode == Mode::Window) {
    if (o.backend && *o.backend != Backend::Glfw) {
      return PlayError{PlayCode::Usage, "--backend",
                       std::string(backend_name(*o.backend)) + " is headless; a window needs glfw (or add -o/--video)"};
    }
    return open_context(Backend::Glfw, c);
  }
  if (o.backend) return open_context(*o.backend, c);
  return open_headless_context(c);
}

Result<Session> start(const PlayOptions& o, std::ostream& log) {
  Session s;
  s.start = Clock::now();
  auto pack = LoadedPack::open(o.pack_path);
  if (!pack) return pack.error();
  s.pack = std::move(*pack);
  const double load_ms = ms_since(s.start);
  const pack::PackView& view = s.pack->view();

  auto camera = pick_camera(o, view);
  if (!camera) return camera.error();
  s.camera = *camera;

  const auto context_start = Clock::now();
  auto context = open_for(o);
  if (!context) return context.error();
  s.context = std::move(*context);
  const double context_ms = ms_since(context_start);
  const GladGLContext& gl = s.context->gl();
  log << "diorama-play: backend " << backend_name(s.context->backend()) << "\n";

  auto renderer = Renderer::create(gl, view);
  if (!renderer) return renderer.error();
  s.renderer = std::move(*renderer);
  if (o.verbose) {
    const auto text = [&gl](GLenum name) {
      const GLubyte* t = gl.GetString(name);
      return t ? std::string(reinterpret_cast<const char*>(t)) : std::string("?");
    };
    log << "diorama-play: GL renderer " << text(GL_RENDERER) << ", version " << text(GL_VERSION) << "\n"
        << "diorama-play: loaded " << s.pack->file_size() << " bytes in " << ms(load_ms) << ", context in "
        << ms(context_ms) << ", uploaded " << s.renderer->uploaded_bytes() << " bytes in "
        << ms(s.renderer->upload_seconds() * 1000.0) << ", shaders built in "
        << ms(s.renderer->shader_seconds() * 1000.0) << "\n";
  }
  return s;
}

// Steady-state timing for --verbose: the first frame apart, since it pays for lazy driver work.
struct FrameTimes {
  double first_ms = 0.0;     // from start to the first frame's pixels
  double render_ms = 0.0;    // draw and read back (or present), frames after the first
  double output_ms = 0.0;    // encode and write, all frames
  std::int64_t count = 0;

  void report(std::ostream& log, const char* what) const {
    log << "diorama-play: first frame after " << ms(first_ms) << "; " << count << " " << what;
    if (count > 1) log << ", " << ms(render_ms / double(count - 1)) << " per frame to render";
    if (output_ms > 0.0) log << ", " << ms(output_ms / double(count)) << " per frame to write";
    log << "\n";
  }
};

// Draws the frames of a headless mode and hands each to `sink`.
template <class Sink>
Status render_headless(const PlayOptions& o, Session& s, const std::vector<std::int64_t>& frames,
                       const std::vector<double>& times, Sink&& sink, std::ostream& log) {
  const GladGLContext& gl = s.context->gl();
  auto target = OffscreenTarget::create(gl, o.width, o.height, o.msaa);
  if (!target) return target.error();
  FrameTimes ft;
  Frame frame;  // one buffer for every frame: a 1280x720 frame is 3.7 MB to allocate and clear
  for (std::size_t i = 0; i < times.size(); ++i) {
    const auto t0 = Clock::now();
    s.renderer->draw(target->draw_framebuffer(), FrameRequest{s.camera, times[i], o.width, o.height});
    target->read_back(frame);
    if (i == 0) ft.first_ms = ms_since(s.start);
    else ft.render_ms += ms_since(t0);
    const auto t1 = Clock::now();
    if (Status st = sink(frames[i], frame); !st) return st;
    ft.output_ms += ms_since(t1);
    ++ft.count;
  }
  if (o.verbose) ft.report(log, "frames");
  return Ok{};
}

Status run_window(const PlayOptions& o, Session& s, std::ostream& log) {
  const GladGLContext& gl = s.context->gl();
  const double fps = s.pack->view().scene.frame_rate;
  const std::int64_t loop = frames_in_scene(s.pack->view().scene);
  std::optional<OffscreenTarget> msaa_target;
  const auto wall_start = Clock::now();
  FrameTimes ft;
  // The window plays the scene in a loop; frame n shows scene time (n mod loop) / fps.
  for (std::int64_t n = 0;; ++n) {
    const double scene_elapsed = frame_time(n, fps);
    if (o.quit_after && scene_elapsed >= *o.quit_after) break;
    // Pace to the scene's frame rate: frame n is drawn no earlier than n / fps after start.
    std::this_thread::sleep_until(wall_start + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(scene_elapsed)));
    if (!s.context->poll_events()) break;
    int w = 0, h = 0;
    s.context->framebuffer_size(w, h);
    if (w <= 0 || h <= 0) continue;  // minimised: the clock goes on, nothing is drawn
    const auto t0 = Clock::now();
    const FrameRequest request{s.camera, frame_time(n % loop, fps), w, h};
    if (o.msaa > 0) {
      if (!msaa_target || msaa_target->width() != w || msaa_target->height() != h) {
        msaa_target.reset();
        auto t = OffscreenTarget::create(gl, w, h, o.msaa);
        if (!t) return t.error();
        msaa_target.emplace(std::move(*t));
      }
      s.renderer->draw(msaa_target->draw_framebuffer(), request);
      msaa_target->blit_to(0);
    } else {
      s.renderer->draw(0, request);
    }
    s.context->present();
    if (n == 0) ft.first_ms = ms_since(s.start);
    else ft.render_ms += ms_since(t0);
    ++ft.count;
  }
  if (o.verbose) ft.report(log, "frames shown");
  return Ok{};
}

}  // namespace

Status run_player(const PlayOptions& o, std::ostream& log) {
  auto session = start(o, log);
  if (!session) return session.error();
  Session& s = *session;
  const pack::SceneRecord& scene = s.pack->view().scene;

  switch (o.mode) {
    case Mode::Window:
      return run_window(o, s, log);
    case Mode::StillFrame: {
      return render_headless(o, s, {0}, {o.time}, [&](std::int64_t, const Frame& f) { return write_png(o.output, f); }, log);
    }
    case Mode::Sequence:
    case Mode::Video: {
      FrameRange range{0, frames_in_scene(scene) - 1, 1};
      if (o.frames) range = *o.frames;
      std::vector<std::int64_t> frames;
      std::vector<double> times;
      for (std::int64_t n = range.first; n <= range.last; n += range.step) {
        frames.push_back(n);
        times.push_back(frame_time(n, scene.frame_rate));
      }
      if (o.mode == Mode::Sequence) {
        return render_headless(o, s, frames, times,
                               [&](std::int64_t n, const Frame& f) { return write_png(sequence_path(o.output, n), f); }, log);
      }
      // A video plays at the scene's rate divided by the step, so it lasts as long as the scene.
      auto video = VideoWriter::open(o.video, o.width, o.height, double(scene.frame_rate) / double(range.step));
      if (!video) return video.error();
      Status st = render_headless(o, s, frames, times, [&](std::int64_t, const Frame& f) { return (*video)->write(f); }, log);
      if (!st) return st;
      return (*video)->finish();
    }
    case Mode::Help:
    case Mode::Version:
      break;
  }
  return Ok{};
}

}  // namespace diorama::play
