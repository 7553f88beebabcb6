// SIGINT, SIGTERM and SIGHUP, for real: first the registry of common/interrupt.h in forked
// processes, then the real diorama-play and diorama-compile killed at several moments of a
// long run. Every wait is bounded, so a program that hangs fails the test instead of hanging it.
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/atomic_write.h"
#include "common/interrupt.h"
#include "diff/png_io.h"
#include "player_test_util.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using diorama::testing::TempDir;

const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP"; }

// Polls `done` every 10 ms for at most `limit`.
bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds limit) {
  const auto end = Clock::now() + limit;
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

// Waits at most `limit` for `pid`; a process still running then is killed and reported as hung
// (-1). Else its wait status.
int wait_bounded(pid_t pid, std::chrono::milliseconds limit) {
  int status = 0;
  const bool exited = wait_until([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, limit);
  if (exited) return status;
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

std::string describe(int status) {
  if (status == -1) return "hung (killed by the test)";
  if (WIFEXITED(status)) return "exited " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by ") + strsignal(WTERMSIG(status));
  return "stopped";
}

// The state letter and parent of a process from /proc, or 0 when it does not exist.
char process_state(pid_t pid, pid_t* parent = nullptr) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos || close + 4 >= text.size()) return 0;
  std::istringstream rest(text.substr(close + 2));
  char state = 0;
  pid_t ppid = 0;
  rest >> state >> ppid;
  if (parent) *parent = ppid;
  return state;
}

bool alive(pid_t pid) {
  const char s = process_state(pid);
  return s != 0 && s != 'Z' && s != 'X';
}

std::string comm_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/comm");
  std::string name;
  std::getline(in, name);
  return name;
}

std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  DIR* d = ::opendir("/proc");
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atol(e->d_name));
    if (pid <= 0) continue;
    pid_t ppid = 0;
    if (process_state(pid, &ppid) != 0 && ppid == parent) out.push_back(pid);
  }
  ::closedir(d);
  return out;
}

std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.starts_with(".") && n.find(".tmp-") != std::string::npos) out.push_back(n);
  }
  return out;
}

// Starts `exe` with `args` in a new process, stdout and stderr into `log`, no stdin. The
// child gets the player's pinned environment on top of this one's.
pid_t start(const std::string& exe, const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int in = ::open("/dev/null", O_RDONLY);
  if (out < 0 || in < 0) ::_exit(127);
  ::dup2(in, 0);
  ::dup2(out, 1);
  ::dup2(out, 2);
  ::setenv("LP_NUM_THREADS", "2", 1);
  ::setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
  std::vector<std::string> all = {exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(exe.c_str(), argv.data());
  ::_exit(127);
}

std::string read_text(const fs::path& p) {
  const auto b = diorama::testing::read_bytes(p);
  return std::string(b.begin(), b.end());
}

// --- the registry, in forked processes -------------------------------------------------------

// Runs `body` in a forked child (which should die of a signal) and returns its wait status.
int in_child(const std::function<void()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  return wait_bounded(pid, std::chrono::seconds(10));
}

TEST(InterruptRegistry, RemovesRegisteredTemporariesAndDiesOfTheSignal) {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    SCOPED_TRACE(signal_name(sig));
    TempDir tmp;
    tmp.write("keep.png", "finished output");
    const int status = in_child([&] {
      diorama::interrupt::install();
      const int dir = ::open(tmp.path().c_str(), O_PATH | O_DIRECTORY);
      diorama::interrupt::TemporaryFile guard(dir, ".keep.png.tmp-1");
      if (!guard.registered()) ::_exit(3);
      if (::close(::openat(dir, ".keep.png.tmp-1", O_WRONLY | O_CREAT, 0644)) != 0) ::_exit(4);
      ::kill(::getpid(), sig);
      ::_exit(5);  // not reached
    });
    ASSERT_TRUE(status != -1 && WIFSIGNALED(status)) << describe(status);
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(temporaries_in(tmp.path()), std::vector<std::string>{});
    EXPECT_EQ(read_text(tmp / "keep.png"), "finished output");
  }
}

TEST(InterruptRegistry, ReleasedNamesAreLeftAlone) {
  TempDir tmp;
  const int status = in_child([&] {
    diorama::interrupt::install();
    const int dir = ::open(tmp.path().c_str(), O_PATH | O_DIRECTORY);
    {
      diorama::interrupt::TemporaryFile guard(dir, "renamed.png");
      ::close(::openat(dir, "renamed.png", O_WRONLY | O_CREAT, 0644));
      guard.release();  // as after the rename: the name is a finished output now
    }
    ::kill(::getpid(), SIGTERM);
  });
  ASSERT_TRUE(status != -1 && WIFSIGNALED(status)) << describe(status);
  EXPECT_TRUE(fs::exists(tmp / "renamed.png"));
}

TEST(InterruptRegistry, KillsAndReapsARegisteredChild) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    diorama::interrupt::install();
    pid_t child = -1;
    diorama::interrupt::ChildProcess guard;
    {
      diorama::interrupt::BlockInterrupts block;
      child = ::fork();
      if (child == 0) {
        ::execlp("sleep", "sleep", "30", static_cast<char*>(nullptr));
        ::_exit(127);
      }
      guard = diorama::interrupt::ChildProcess(child);
    }
    if (::write(fds[1], &child, sizeof child) != sizeof child) ::_exit(3);
    for (;;) ::pause();
  }
  pid_t grandchild = -1;
  ASSERT_EQ(::read(fds[0], &grandchild, sizeof grandchild), static_cast<ssize_t>(sizeof grandchild));
  ::close(fds[0]);
  ::close(fds[1]);
  ASSERT_TRUE(wait_until([&] { return comm_of(grandchild) == "sleep"; }, std::chrono::seconds(5)));
  ::kill(pid, SIGTERM);
  const int status = wait_bounded(pid, std::chrono::seconds(10));
  ASSERT_TRUE(status != -1 && WIFSIGNALED(status)) << describe(status);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  // Reaped by the handler, so gone at once rather than an orphan left to run.
  EXPECT_FALSE(alive(grandchild)) << "the child's child " << grandchild << " still runs";
  if (alive(grandchild)) ::kill(grandchild, SIGKILL);
}

TEST(InterruptRegistry, ASignalToAnotherThreadIsHandledOnTheMainThread) {
  TempDir tmp;
  const int status = in_child([&] {
    diorama::interrupt::install();
    const int dir = ::open(tmp.path().c_str(), O_PATH | O_DIRECTORY);
    diorama::interrupt::TemporaryFile guard(dir, ".x.tmp-2");
    ::close(::openat(dir, ".x.tmp-2", O_WRONLY | O_CREAT, 0644));
    std::thread other([] {
      ::syscall(SYS_tgkill, ::getpid(), static_cast<pid_t>(::syscall(SYS_gettid)), SIGTERM);
      std::this_thread::sleep_for(std::chrono::seconds(30));
    });
    other.join();
  });
  ASSERT_TRUE(status != -1 && WIFSIGNALED(status)) << describe(status);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_EQ(temporaries_in(tmp.path()), std::vector<std::string>{});
}

TEST(InterruptRegistry, AnIgnoredSignalStaysIgnored) {
  const int status = in_child([] {
    ::signal(SIGHUP, SIG_IGN);  // as under nohup
    diorama::interrupt::install();
    ::kill(::getpid(), SIGHUP);
    ::_exit(7);
  });
  ASSERT_TRUE(status != -1 && WIFEXITED(status)) << describe(status);
  EXPECT_EQ(WEXITSTATUS(status), 7);
}

TEST(InterruptRegistry, ANamedFallbackWriteIsRemovedWhenInterrupted) {
  // write_file_atomically on a file system without O_TMPFILE, stopped by a signal in the middle
  // of its write: the hidden name it created is removed and the old file stays.
  struct SlowCalls : diorama::FileSystemCalls {
    int open_at(int dirfd, const char* path, int flags, mode_t mode) override {
      if ((flags & O_TMPFILE) == O_TMPFILE) {
        errno = EOPNOTSUPP;
        return -1;
      }
      return FileSystemCalls::open_at(dirfd, path, flags, mode);
    }
    ssize_t write(int fd, const void* data, std::size_t size) override {
      ::kill(::getpid(), SIGTERM);
      return FileSystemCalls::write(fd, data, size);
    }
  };
  TempDir tmp;
  tmp.write("out.pack", "old pack");
  const int status = in_child([&] {
    diorama::interrupt::install();
    SlowCalls calls;
    const std::vector<std::uint8_t> bytes(1000, 'n');
    (void)diorama::write_file_atomically(tmp / "out.pack", bytes, calls);
    ::_exit(6);
  });
  ASSERT_TRUE(status != -1 && WIFSIGNALED(status)) << describe(status);
  EXPECT_EQ(temporaries_in(tmp.path()), std::vector<std::string>{});
  EXPECT_EQ(read_text(tmp / "out.pack"), "old pack");
}

// --- the real programs -----------------------------------------------------------------------

bool have_ffmpeg() { return std::system("ffmpeg -hide_banner -version >/dev/null 2>&1") == 0; }

void expect_intact_pngs(const fs::path& dir, const std::string& except, int width, int height) {
  int checked = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n == except || !n.ends_with(".png")) continue;
    auto image = diorama::diff::read_png(e.path());
    ASSERT_TRUE(image.ok()) << n << ": " << diorama::diff::format_error(image.error());
    EXPECT_EQ(image->width, width) << n;
    EXPECT_EQ(image->height, height) << n;
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

std::size_t count_frames(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().starts_with("f_");
  return n;
}

TEST(InterruptPlayer, FrameSequenceStopsCleanly) {
  TempDir tmp;
  const fs::path pack = diorama::testing::compile_scene("scenes/orbit.yaml", tmp);
  // Signals at different moments: after the first frame, and a few frames later.
  struct Moment {
    int sig;
    std::size_t frames;
  };
  for (const Moment m : {Moment{SIGTERM, 1}, Moment{SIGINT, 4}, Moment{SIGHUP, 2}, Moment{SIGTERM, 7}}) {
    SCOPED_TRACE(std::string(signal_name(m.sig)) + " after " + std::to_string(m.frames) + " frames");
    const fs::path out = tmp / ("out_" + std::to_string(m.sig) + "_" + std::to_string(m.frames));
    fs::create_directories(out);
    // A file the run would replace near its end: an earlier output that must survive.
    const fs::path prior = out / "f_1999.png";
    std::ofstream(prior) << "prior output";
    const pid_t pid = start(DIORAMA_PLAY_EXE,
                            {pack.string(), "--size", "160x90", "--frames", "0:1999", "-o", (out / "f_%04d.png").string()},
                            tmp / "play.log");
    const bool started = wait_until([&] { return count_frames(out) >= m.frames + 1; }, std::chrono::seconds(60));
    ::kill(pid, m.sig);
    const auto sent = Clock::now();
    const int status = wait_bounded(pid, std::chrono::seconds(10));
    const double seconds = std::chrono::duration<double>(Clock::now() - sent).count();
    ASSERT_TRUE(started) << read_text(tmp / "play.log");
    ASSERT_TRUE(status != -1 && WIFSIGNALED(status)) << describe(status) << ": " << read_text(tmp / "play.log");
    EXPECT_EQ(WTERMSIG(status), m.sig);
    EXPECT_LT(seconds, 3.0) << "not prompt";  // the default action would be as quick; generous for loaded CI machines
    EXPECT_EQ(temporaries_in(out), std::vector<std::string>{});
    EXPECT_EQ(read_text(prior), "prior output");
    expect_intact_pngs(out, "f_1999.png", 160, 90);
  }
}

TEST(InterruptPlayer, VideoStopsCleanlyAndTakesFfmpegWithIt) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg): --video cannot run";
  TempDir tmp;
  const fs::path pack = diorama::testing::compile_scene("scenes/orbit.yaml", tmp);
  for (const int sig : {SIGTERM, SIGINT, SIGHUP}) {
    SCOPED_TRACE(signal_name(sig));
    const fs::path out = tmp / ("video_" + std::to_string(sig));
    fs::create_directories(out);
    const fs::path video = out / "v.mp4";
    std::ofstream(video) << "prior video";
    const pid_t pid = start(DIORAMA_PLAY_EXE, {pack.string(), "--size", "160x90", "--frames", "0:2000", "--video", video.string()},
                            tmp / "play.log");
    std::vector<pid_t> ffmpeg;
    const bool started = wait_until(
        [&] {
          ffmpeg.clear();
          for (pid_t c : children_of(pid)) {
            if (comm_of(c) == "ffmpeg") ffmpeg.push_back(c);
          }
          return !ffmpeg.empty();
        },
        std::chrono::seconds(60));
    // Let some frames through, so ffmpeg has written part of the file.
    std::this_thread::sleep_for(std::chrono::milliseconds(sig == SIGINT ? 700 : 200));
    ::kill(pid, sig);
    const int status = wait_bounded(pid, std::chrono::seconds(10));
    ASSERT_TRUE(started) << read_text(tmp / "play.log");
    ASSERT_TRUE(status != -1 && WIFSIGNALED(status)) << describe(status) << ": " << read_text(tmp / "play.log");
    EXPECT_EQ(WTERMSIG(status), sig);
    for (pid_t f : ffmpeg) {
      EXPECT_FALSE(alive(f) && comm_of(f) == "ffmpeg") << "ffmpeg " << f << " outlived the player";
      if (alive(f) && comm_of(f) == "ffmpeg") ::kill(f, SIGKILL);
    }
    EXPECT_EQ(temporaries_in(out), std::vector<std::string>{});
    EXPECT_EQ(read_text(video), "prior video");
  }
}

// A scene big enough that compiling it takes a while: many entities, each its own transform.
fs::path big_scene(const TempDir& tmp, int entities) {
  std::string text =
      "scene: {name: big, duration: 1, frame_rate: 30}\n"
      "cameras:\n  main: {position: [0, 5, 30], look_at: [0, 0, 0], fov: 45, near: 0.1, far: 500}\n"
      "lights:\n  sun: {type: directional, direction: [0, -1, -1], color: [1, 1, 1], intensity: 1}\n"
      "models:\n  ball: {primitive: {type: sphere, radius: 0.2, segments: 64, rings: 32}}\n"
      "entities:\n";
  for (int i = 0; i < entities; ++i) {
    text += "  e" + std::to_string(i) + ": {model: ball, translate: [" + std::to_string(i % 100) + ", " +
            std::to_string(i / 100 % 100) + ", " + std::to_string(i / 10000) + "]}\n";
  }
  return tmp.write("big.yaml", text);
}

TEST(InterruptCompiler, StopsCleanlyAndKeepsThePriorPack) {
  TempDir tmp;
  const fs::path scene = big_scene(tmp, 40000);
  const fs::path out = tmp / "out";
  fs::create_directories(out);
  const fs::path pack = out / "big.pack";
  int killed = 0;
  for (const auto& [sig, delay_ms] : {std::pair{SIGTERM, 50}, std::pair{SIGINT, 300}, std::pair{SIGHUP, 800},
                                     std::pair{SIGTERM, 1500}}) {
    SCOPED_TRACE(std::string(signal_name(sig)) + " after " + std::to_string(delay_ms) + " ms");
    std::ofstream(pack) << "prior pack";
    const pid_t pid = start(DIORAMA_COMPILE_EXE, {scene.string(), "-o", pack.string(), "-q"}, tmp / "compile.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, sig);
    const int status = wait_bounded(pid, std::chrono::seconds(10));
    ASSERT_NE(status, -1) << "the compiler hung";
    EXPECT_EQ(temporaries_in(out), std::vector<std::string>{});
    if (WIFSIGNALED(status)) {
      ++killed;
      EXPECT_EQ(WTERMSIG(status), sig);
      EXPECT_EQ(read_text(pack), "prior pack");
    } else {
      // It finished first: then the pack is the complete new one.
      EXPECT_EQ(WEXITSTATUS(status), 0) << read_text(tmp / "compile.log");
      EXPECT_NE(read_text(pack), "prior pack");
    }
  }
  EXPECT_GT(killed, 0) << "every compile finished before its signal: the scene is too small to test this";
}

}  // namespace
