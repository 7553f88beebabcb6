// Clean stops on SIGINT, SIGTERM and SIGHUP for the compiler and the player: temporary files
// are removed, a child (ffmpeg) is killed and reaped, and the process then dies of the signal
// itself, so its parent sees the real cause (a shell prints 128 + N).
//
// Design. The handler does the cleanup itself instead of setting a flag that a loop polls:
// the compiler's pipeline has no loop to poll in, a frame can take seconds to draw, and a
// blocking write to ffmpeg or a wait for it would delay a poll indefinitely. Everything the
// handler touches is async-signal-safe: a fixed-size registry of lock-free atomics and
// character arrays, and the system calls kill, waitpid, unlinkat, sigaction, sigprocmask and
// raise. This registry is the one documented exception to "no mutable globals": a signal
// handler can reach nothing else.
//
// The cleanup always runs on the main thread. A signal that the kernel hands to another thread
// (llvmpipe's rasterisers, for instance) is passed on to the main thread with tgkill, so the
// handler never runs while the main thread is between two steps of a registration it could
// observe half-done; a region that must not be interrupted (starting a child and registering
// it) blocks the signals with BlockInterrupts and takes a pending one at its end.
//
// Registrations are made *before* the thing they guard exists (a temporary name is registered
// before the file is created, a child before it can run unguarded: see BlockInterrupts), and
// removed only after it is gone, so there is no moment at which a signal leaves it behind. A
// registered name is only ever a temporary name: a finished output is never registered and so
// never removed.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <cstddef>

namespace diorama::interrupt {

// Installs the handler for SIGINT, SIGTERM and SIGHUP. Call once, from the main thread, at the
// start of main(), before any other thread exists. A signal that was ignored when the program
// started (nohup, a background job without job control) stays ignored.
void install();

// The signal that started the cleanup, or 0. Only meaningful to code running after the
// handler, i.e. never in practice; tests read it.
int received();

// Removes `name` in the folder open as `dirfd` (an O_PATH or O_DIRECTORY descriptor that
// stays open while registered) if a signal arrives while the guard lives. The registry holds
// kMaxTemporaries names of up to kMaxNameBytes - 1 bytes; registered() is false when it is
// full or the name too long, and then the name is simply not cleaned up.
class TemporaryFile {
 public:
  static constexpr std::size_t kMaxTemporaries = 16;
  static constexpr std::size_t kMaxNameBytes = 256;

  TemporaryFile() = default;
  TemporaryFile(int dirfd, const char* name);
  ~TemporaryFile() { release(); }
  TemporaryFile(TemporaryFile&& other) noexcept : slot_(other.slot_) { other.slot_ = -1; }
  TemporaryFile& operator=(TemporaryFile&& other) noexcept;
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  bool registered() const { return slot_ >= 0; }
  // Stops guarding the name (it was renamed into place or removed).
  void release();

 private:
  int slot_ = -1;
};

// Kills (SIGKILL) and reaps `pid` if a signal arrives while the guard lives. Register it with
// the interrupt signals blocked (BlockInterrupts) from before the child is started until the
// guard exists, and release it only once the child has exited (waitid with WNOWAIT keeps the
// pid from being reused until the final waitpid).
class ChildProcess {
 public:
  static constexpr std::size_t kMaxChildren = 4;

  ChildProcess() = default;
  explicit ChildProcess(pid_t pid);
  ~ChildProcess() { release(); }
  ChildProcess(ChildProcess&& other) noexcept : slot_(other.slot_) { other.slot_ = -1; }
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool registered() const { return slot_ >= 0; }
  void release();

 private:
  int slot_ = -1;
};

// Blocks SIGINT, SIGTERM and SIGHUP on the calling thread while alive; one that arrives in
// between is delivered when the guard ends.
class BlockInterrupts {
 public:
  BlockInterrupts();
  ~BlockInterrupts();
  BlockInterrupts(const BlockInterrupts&) = delete;
  BlockInterrupts& operator=(const BlockInterrupts&) = delete;

 private:
  sigset_t old_mask_;
};

}  // namespace diorama::interrupt
