#include "player/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "common/atomic_write.h"
#include "common/extension.h"
#include "common/interrupt.h"

namespace diorama::play {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxSize = 16384;
constexpr double kMaxFps = 1000.0;
// The descriptor ffmpeg has its output file open as.
constexpr int kChildOutputFd = 3;

struct Container {
  std::string_view extension;  // lower case, with the dot
  std::string_view muxer;      // ffmpeg's -f name: the temporary file's name hides the extension
  std::vector<std::string_view> codec_args;
};

const std::vector<Container>& containers() {
  static const std::vector<Container> kContainers = {
      {".mp4", "mp4", {"-c:v", "libx264", "-preset", "medium", "-crf", "18"}},
      {".mkv", "matroska", {"-c:v", "libx264", "-preset", "medium", "-crf", "18"}},
      // -b:v 0 makes -crf a constant quality target instead of a bitrate cap.
      {".webm", "webm", {"-c:v", "libvpx-vp9", "-crf", "31", "-b:v", "0"}},
  };
  return kContainers;
}

const Container* container_for(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  for (const auto& c : containers()) {
    if (c.extension == ext) return &c;
  }
  return nullptr;
}

std::string errno_text(int e) { return std::strerror(e); }

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

std::string format_fps(double fps) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, fps);
  return std::string(buf, r.ptr);
}

// Blocks SIGPIPE on this thread while alive, so a write to a pipe whose reader has gone fails
// with EPIPE instead of killing the process; no process-wide disposition is touched. A
// SIGPIPE that the write raised is consumed before the mask is restored, unless one was
// already pending before (that one belongs to someone else and is left for them).
class SigpipeGuard {
 public:
  SigpipeGuard() {
    sigemptyset(&pipe_set_);
    sigaddset(&pipe_set_, SIGPIPE);
    sigset_t pending;
    sigemptyset(&pending);
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_set_, &old_mask_);
  }
  ~SigpipeGuard() {
    if (raised_ && !was_pending_) {
      const timespec zero{0, 0};
      while (sigtimedwait(&pipe_set_, nullptr, &zero) < 0 && errno == EINTR) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
  }
  SigpipeGuard(const SigpipeGuard&) = delete;
  SigpipeGuard& operator=(const SigpipeGuard&) = delete;
  void note_epipe() { raised_ = true; }

 private:
  sigset_t pipe_set_;
  sigset_t old_mask_;
  bool was_pending_ = false;
  bool raised_ = false;
};

// The last few non-empty lines ffmpeg wrote to stderr, joined into one line.
std::string stderr_tail(int fd) {
  struct stat st {};
  if (fd < 0 || ::fstat(fd, &st) != 0 || st.st_size <= 0) return "ffmpeg printed nothing";
  const off_t keep = std::min<off_t>(st.st_size, 8192);
  std::string text(static_cast<std::size_t>(keep), '\0');
  const ssize_t n = ::pread(fd, text.data(), text.size(), st.st_size - keep);
  if (n <= 0) return "ffmpeg printed nothing";
  text.resize(static_cast<std::size_t>(n));
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (!line.empty()) lines.push_back(std::move(line));
    start = end + 1;
  }
  if (lines.empty()) return "ffmpeg printed nothing";
  constexpr std::size_t kLines = 4;
  std::string out = "ffmpeg said: ";
  for (std::size_t i = lines.size() > kLines ? lines.size() - kLines : 0; i < lines.size(); ++i) {
    if (out.back() != ' ') out += " | ";
    out += lines[i];
  }
  return out;
}

std::string describe_exit(int status) {
  if (WIFEXITED(status)) return "ffmpeg exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    return "ffmpeg was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) +
           ")";
  }
  return "ffmpeg stopped";
}

// What a complete file of each container starts with and holds, checked after ffmpeg exits 0:
// an exit status alone has been seen to be 0 with a truncated MP4 on a full file system.
// Returns what is wrong, or an empty string.
std::string check_container(int fd, std::string_view muxer) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return "cannot read the video back: " + errno_text(errno);
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size == 0) return "the video is empty";
  auto read_at = [fd](std::uint64_t at, std::uint8_t* out, std::size_t n) {
    return ::pread(fd, out, n, static_cast<off_t>(at)) == static_cast<ssize_t>(n);
  };
  if (muxer == "mp4") {
    // ISO BMFF: a sequence of boxes (32-bit size, type; size 1: a 64-bit size follows; size 0:
    // to the end of the file) that must end exactly at the end of the file and hold a moov.
    bool moov = false;
    std::uint64_t at = 0;
    while (at < size) {
      std::uint8_t h[16];
      if (size - at < 8 || !read_at(at, h, 8)) return "the video ends inside a box header at byte " + std::to_string(at);
      std::uint64_t box = (std::uint64_t{h[0]} << 24) | (std::uint64_t{h[1]} << 16) | (std::uint64_t{h[2]} << 8) | h[3];
      const std::string type(reinterpret_cast<const char*>(h + 4), 4);
      if (box == 1) {
        if (size - at < 16 || !read_at(at + 8, h + 8, 8)) return "the video ends inside a box header";
        box = 0;
        for (int i = 8; i < 16; ++i) box = (box << 8) | h[i];
      } else if (box == 0) {
        box = size - at;
      }
      if (box < 8 || box > size - at) return "the video is truncated in its '" + type + "' box";
      if (type == "moov") moov = true;
      at += box;
    }
    if (!moov) return "the video has no index ('moov' box): it is incomplete";
    return {};
  }
  // Matroska and WebM start with an EBML header.
  std::uint8_t magic[4];
  if (size < 4 || !read_at(0, magic, 4) || magic[0] != 0x1A || magic[1] != 0x45 || magic[2] != 0xDF || magic[3] != 0xA3) {
    return "the video does not start with a Matroska header";
  }
  return {};
}

}  // namespace

struct VideoWriter::State {
  std::string path;
  std::string_view muxer;
  FileSystemCalls calls;
  std::unique_ptr<PendingFile> output;  // the video until finish() names it; dropped on failure
  int width = 0;
  int height = 0;
  pid_t pid = -1;   // until reaped
  interrupt::ChildProcess child_guard;  // a signal kills and reaps ffmpeg while it lives
  int pipe_fd = -1;  // ffmpeg's stdin
  int err_fd = -1;   // ffmpeg's stderr, an anonymous in-memory file
  int output_copy_fd = -1;  // the output's descriptor for the spawn, closed once ffmpeg has it
  std::int64_t frames_written = 0;
  bool done = false;  // finish() ran
  std::optional<PlayError> failure;

  // Waits for ffmpeg (after its stdin was closed or it died) and returns its wait status. The
  // child stays a zombie until its guard is released, so a signal in between can never kill a
  // process that reused its pid. A wait that fails is reported as a failed ffmpeg, never as
  // success.
  int reap() {
    siginfo_t info{};
    while (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT) < 0 && errno == EINTR) {
    }
    child_guard.release();
    int status = 0;
    int rc = 0;
    while ((rc = ::waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
    }
    pid = -1;
    if (rc < 0) return W_EXITCODE(255, 0);
    return status;
  }

  // Records a failure: stops ffmpeg if still running and drops the unfinished video.
  PlayError fail(PlayError e) {
    close_fd(pipe_fd);
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      reap();
    }
    close_fd(output_copy_fd);
    output.reset();
    failure = e;
    return e;
  }
};

Status check_video_path(const std::string& path) {
  if (container_for(path)) return Ok{};
  std::string list;
  for (const auto& c : containers()) list += (list.empty() ? "" : ", ") + std::string(c.extension);
  const std::string ext = fs::path(path).extension().string();
  return PlayError{PlayCode::Usage, path,
                   "expected a video file ending in " + list + ", got " +
                       (ext.empty() ? std::string("no extension") : "'" + ext + "'")};
}

Result<std::unique_ptr<VideoWriter>> VideoWriter::open(const std::string& path, int width, int height, double fps,
                                                       const std::string& ffmpeg) {
  auto video_error = [&](std::string message) { return PlayError{PlayCode::Video, path, std::move(message)}; };
  if (auto s = check_video_path(path); !s) return video_error(s.error().message);
  if (width < 1 || width > kMaxSize || height < 1 || height > kMaxSize) {
    return video_error("cannot encode frames of " + std::to_string(width) + "x" + std::to_string(height) +
                       " (expected 1 to " + std::to_string(kMaxSize) + " each)");
  }
  if (!std::isfinite(fps) || fps <= 0.0 || fps > kMaxFps) {
    return video_error("cannot encode at " + format_fps(fps) + " frames per second (expected more than 0, up to " +
                       format_fps(kMaxFps) + ")");
  }
  const Container& container = *container_for(path);

  auto w = std::unique_ptr<VideoWriter>(new VideoWriter());
  w->state_ = std::make_unique<State>();
  State& s = *w->state_;
  s.path = path;
  s.width = width;
  s.height = height;
  s.muxer = container.muxer;
  auto created = PendingFile::create(path, s.calls);
  if (!created) return PlayError{PlayCode::Output, path, created.error()};
  s.output = std::move(*created);
  // ffmpeg writes the file through its own descriptor kChildOutputFd, opened again by name
  // (the MP4 muxer seeks back to finish its header). The copy is made above the descriptors
  // that the spawn rearranges, so none of them can be its source and target at once.
  s.output_copy_fd = ::fcntl(s.output->fd(), F_DUPFD_CLOEXEC, kChildOutputFd + 1);
  if (s.output_copy_fd < 0) return s.fail(video_error("cannot pass the output to ffmpeg: " + errno_text(errno)));
  const int output_fd = s.output_copy_fd;

  s.err_fd = ::memfd_create("ffmpeg-stderr", MFD_CLOEXEC);
  int pipe_fds[2] = {-1, -1};
  if (s.err_fd < 0 || ::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    return s.fail(video_error("cannot set up the pipe to ffmpeg: " + errno_text(errno)));
  }
  int read_end = pipe_fds[0];
  s.pipe_fd = pipe_fds[1];

  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  const std::string rate = format_fps(fps);
  // "file:" keeps a name with ':' or a leading '-' from being read as a protocol or an option.
  const std::string target = "file:" + s.output->path_for_child(kChildOutputFd);
  std::vector<std::string> args = {
      ffmpeg, "-hide_banner", "-nostats", "-loglevel", "error", "-y",
      // One thread everywhere: x264's output depends on its thread count, so a fixed count
      // is what makes the bytes the same on every machine.
      "-threads", "1", "-filter_threads", "1",
      "-f", "rawvideo", "-pix_fmt", "rgba", "-s", size, "-framerate", rate, "-i", "-",
      // GL rows come bottom-up; yuv420p needs even sizes; BT.709 is what players assume for
      // video, so the conversion uses it and the stream says so.
      "-vf", "vflip,pad=ceil(iw/2)*2:ceil(ih/2)*2,scale=out_color_matrix=bt709:out_range=tv,format=yuv420p",
      "-colorspace", "bt709", "-color_primaries", "bt709", "-color_trc", "iec61966-2-1", "-color_range", "tv"};
  for (auto a : container.codec_args) args.emplace_back(a);
  for (const char* a : {"-threads", "1", "-fflags", "+bitexact", "-flags", "+bitexact", "-f"}) args.emplace_back(a);
  args.emplace_back(container.muxer);
  args.push_back(target);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, read_end, STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, s.err_fd, STDERR_FILENO);
  posix_spawn_file_actions_adddup2(&actions, output_fd, kChildOutputFd);
  // Descriptors the rest of the process opened without O_CLOEXEC stay out of ffmpeg, in
  // particular any other pipe end it could keep open.
  posix_spawn_file_actions_addclosefrom_np(&actions, kChildOutputFd + 1);
  // ffmpeg starts with an empty signal mask and default SIGPIPE handling whatever this
  // process (or the thread calling open) has set.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  int rc = 0;
  {
    // A signal between the spawn and the registration would leave ffmpeg running; blocked,
    // it is taken as soon as ffmpeg is registered, and then kills it.
    interrupt::BlockInterrupts block;
    rc = ::posix_spawnp(&pid, ffmpeg.c_str(), &actions, &attr, argv.data(), environ);
    if (rc == 0) {
      s.pid = pid;
      s.child_guard = interrupt::ChildProcess(pid);
    }
  }
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  close_fd(read_end);
  close_fd(s.output_copy_fd);
  if (rc != 0) {
    if (rc == ENOENT) {
      return s.fail(video_error(ffmpeg + " is not installed (needed for --video); install the Debian package ffmpeg"));
    }
    return s.fail(video_error("cannot start " + ffmpeg + ": " + errno_text(rc)));
  }
  return w;
}

VideoWriter::~VideoWriter() {
  if (!state_) return;
  State& s = *state_;
  close_fd(s.pipe_fd);
  if (s.pid > 0) {
    ::kill(s.pid, SIGKILL);
    s.reap();
  }
  s.output.reset();
  close_fd(s.err_fd);
}

Status VideoWriter::write(const Frame& frame) {
  State& s = *state_;
  if (s.failure) return *s.failure;
  if (s.done) return PlayError{PlayCode::Video, s.path, "a frame was written after the video was finished"};
  const std::size_t expected = static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height) * 4;
  if (frame.width != s.width || frame.height != s.height || frame.rgba.size() != expected) {
    return PlayError{PlayCode::Video, s.path,
                     "frame " + std::to_string(s.frames_written) + " is " + std::to_string(frame.width) + "x" +
                         std::to_string(frame.height) + " with " + std::to_string(frame.rgba.size()) +
                         " bytes, expected " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                         " RGBA (" + std::to_string(expected) + " bytes)"};
  }
  SigpipeGuard guard;
  std::size_t done = 0;
  while (done < expected) {
    const ssize_t n = ::write(s.pipe_fd, frame.rgba.data() + done, expected - done);
    if (n >= 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EPIPE) guard.note_epipe();
    // ffmpeg closed its input: it has stopped or is stopping, and its stderr says why.
    close_fd(s.pipe_fd);
    const int status = s.pid > 0 ? s.reap() : 0;
    const std::string why = err == EPIPE ? describe_exit(status) : "cannot write to ffmpeg: " + errno_text(err);
    return s.fail(PlayError{PlayCode::Video, s.path,
                            "encoding stopped at frame " + std::to_string(s.frames_written) + ": " + why + "; " +
                                stderr_tail(s.err_fd)});
  }
  ++s.frames_written;
  return Ok{};
}

Status VideoWriter::finish() {
  State& s = *state_;
  if (s.failure) return *s.failure;
  if (s.done) return PlayError{PlayCode::Video, s.path, "the video was already finished"};
  s.done = true;
  // ffmpeg would happily write a valid video without a single frame; nobody wants that file.
  if (s.frames_written == 0) return s.fail(PlayError{PlayCode::Video, s.path, "no frames were written to the video"});
  close_fd(s.pipe_fd);  // EOF: ffmpeg flushes the encoder and writes the index
  const int status = s.reap();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return s.fail(PlayError{PlayCode::Video, s.path,
                            "encoding failed after " + std::to_string(s.frames_written) + " frames: " +
                                describe_exit(status) + "; " + stderr_tail(s.err_fd)});
  }
  // ffmpeg's exit status is not the whole story: on a full file system it has been seen to
  // exit 0 after a failed write of the MP4 index. The file is checked before it gets a name.
  if (const std::string problem = check_container(s.output->fd(), s.muxer); !problem.empty()) {
    return s.fail(PlayError{PlayCode::Video, s.path,
                            "encoding failed after " + std::to_string(s.frames_written) + " frames: ffmpeg exited 0 but " +
                                problem + "; " + stderr_tail(s.err_fd)});
  }
  // The bytes reach the disk before the name does, as for every output (common/atomic_write.h).
  if (auto committed = s.output->commit(); !committed) {
    s.output.reset();
    return s.fail(PlayError{PlayCode::Output, s.path, committed.error()});
  }
  s.output.reset();
  return Ok{};
}

}  // namespace diorama::play
