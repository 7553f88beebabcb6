#include "common/interrupt.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace diorama::interrupt {
namespace {

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

// Slot states. A slot is claimed (Filling) while its fields are written, then Armed; the
// handler only reads Armed slots. Registration and the handler both run on the main thread
// (see the header), so the states only have to be atomic with respect to a signal.
enum : int { kFree = 0, kFilling = 1, kArmed = 2 };

struct TemporarySlot {
  std::atomic<int> state{kFree};
  int dirfd = -1;
  char name[TemporaryFile::kMaxNameBytes] = {};
};

struct ChildSlot {
  std::atomic<int> state{kFree};
  pid_t pid = -1;
};

static_assert(std::atomic<int>::is_always_lock_free, "the handler needs lock-free atomics");

// The registry: the documented exception to "no mutable globals" (a handler reaches nothing
// else). Zero-initialised, so it is usable before install() and by programs that never call it.
TemporarySlot g_temporaries[TemporaryFile::kMaxTemporaries];
ChildSlot g_children[ChildProcess::kMaxChildren];
std::atomic<int> g_received{0};

void add_interrupt_signals(sigset_t& set) {
  sigemptyset(&set);
  for (int s : kSignals) sigaddset(&set, s);
}

extern "C" void on_interrupt(int sig) {
  const int saved_errno = errno;
  const pid_t self = ::getpid();
  if (static_cast<pid_t>(::syscall(SYS_gettid)) != self) {
    // Not the main thread: hand the signal to it, where the registry is consistent.
    ::syscall(SYS_tgkill, self, self, sig);
    errno = saved_errno;
    return;
  }
  int expected = 0;
  if (g_received.compare_exchange_strong(expected, sig)) {
    // Children first: a live ffmpeg could otherwise create or keep writing its output after
    // the name is removed.
    for (ChildSlot& c : g_children) {
      if (c.state.load() != kArmed) continue;
      ::kill(c.pid, SIGKILL);
      while (::waitpid(c.pid, nullptr, 0) < 0 && errno == EINTR) {
      }
    }
    for (TemporarySlot& t : g_temporaries) {
      if (t.state.load() == kArmed) ::unlinkat(t.dirfd, t.name, 0);
    }
  }
  // Die of the signal itself: the default action, delivered as soon as it is unblocked.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
  sigset_t only;
  sigemptyset(&only);
  sigaddset(&only, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &only, nullptr);
  errno = saved_errno;  // not reached for a fatal signal
}

template <class Slot, std::size_t N>
int claim(Slot (&slots)[N]) {
  for (std::size_t i = 0; i < N; ++i) {
    int expected = kFree;
    if (slots[i].state.compare_exchange_strong(expected, kFilling)) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

void install() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  add_interrupt_signals(action.sa_mask);
  // Restarting keeps a signal forwarded from another thread from surfacing there as EINTR.
  action.sa_flags = SA_RESTART;
  for (int s : kSignals) {
    struct sigaction old {};
    if (::sigaction(s, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(s, &action, nullptr);
  }
}

int received() { return g_received.load(); }

TemporaryFile::TemporaryFile(int dirfd, const char* name) {
  const std::size_t length = std::strlen(name);
  if (length >= kMaxNameBytes) return;
  const int i = claim(g_temporaries);
  if (i < 0) return;
  g_temporaries[i].dirfd = dirfd;
  std::memcpy(g_temporaries[i].name, name, length + 1);
  g_temporaries[i].state.store(kArmed);
  slot_ = i;
}

TemporaryFile& TemporaryFile::operator=(TemporaryFile&& other) noexcept {
  if (this != &other) {
    release();
    slot_ = other.slot_;
    other.slot_ = -1;
  }
  return *this;
}

void TemporaryFile::release() {
  if (slot_ >= 0) g_temporaries[slot_].state.store(kFree);
  slot_ = -1;
}

ChildProcess::ChildProcess(pid_t pid) {
  const int i = claim(g_children);
  if (i < 0) return;
  g_children[i].pid = pid;
  g_children[i].state.store(kArmed);
  slot_ = i;
}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    release();
    slot_ = other.slot_;
    other.slot_ = -1;
  }
  return *this;
}

void ChildProcess::release() {
  if (slot_ >= 0) g_children[slot_].state.store(kFree);
  slot_ = -1;
}

BlockInterrupts::BlockInterrupts() {
  sigset_t set;
  add_interrupt_signals(set);
  ::pthread_sigmask(SIG_BLOCK, &set, &old_mask_);
}

BlockInterrupts::~BlockInterrupts() { ::pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr); }

}  // namespace diorama::interrupt
