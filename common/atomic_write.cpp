#include "common/atomic_write.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

namespace diorama {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int e) { return std::strerror(e); }

// Room for ".", ".tmp-" and ten digits within NAME_MAX (255): a long target name is shortened
// in its temporary's name rather than making the open fail with ENAMETOOLONG.
constexpr std::size_t kMaxNameInTemp = 200;

// The temporary name only needs to be unlikely to collide; its randomness never reaches the
// output bytes, so determinism is unaffected.
std::string temporary_name(const fs::path& target) {
  std::string base = target.filename().string();
  if (base.size() > kMaxNameInTemp) base.resize(kMaxNameInTemp);
  std::random_device rd;
  return "." + base + ".tmp-" + std::to_string(rd());
}

// Errors that mean "this kernel or file system has no O_TMPFILE", as opposed to a folder we
// cannot write: EISDIR from kernels before 3.11, which read the flag as O_DIRECTORY.
bool tmpfile_unsupported(int e) { return e == EOPNOTSUPP || e == ENOTSUP || e == EISDIR || e == EINVAL; }

std::string proc_fd_path(int fd) { return "/proc/self/fd/" + std::to_string(fd); }

}  // namespace

int FileSystemCalls::open_at(int dirfd, const char* path, int flags, mode_t mode) {
  return ::openat(dirfd, path, flags, mode);
}
ssize_t FileSystemCalls::write(int fd, const void* data, std::size_t size) { return ::write(fd, data, size); }
int FileSystemCalls::fsync(int fd) { return ::fsync(fd); }
int FileSystemCalls::close(int fd) { return ::close(fd); }
int FileSystemCalls::link_at(int from_dirfd, const char* from, int to_dirfd, const char* to, int flags) {
  return ::linkat(from_dirfd, from, to_dirfd, to, flags);
}
int FileSystemCalls::rename_at(int from_dirfd, const char* from, int to_dirfd, const char* to) {
  return ::renameat(from_dirfd, from, to_dirfd, to);
}
int FileSystemCalls::unlink_at(int dirfd, const char* path, int flags) { return ::unlinkat(dirfd, path, flags); }

PendingFile::CreateResult PendingFile::create(const fs::path& target, FileSystemCalls& calls) {
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::unique_ptr<PendingFile> p(new PendingFile);
  p->calls_ = &calls;
  p->target_ = target;
  const std::string cannot_create = "cannot create a temporary file in " + dir.string() + ": ";
  if (target.filename().empty()) return cannot_create + errno_text(EISDIR);
  p->dirfd_ = ::open(dir.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC);
  if (p->dirfd_ < 0) return cannot_create + errno_text(errno);

  const int fd = calls.open_at(p->dirfd_, ".", O_TMPFILE | O_RDWR | O_CLOEXEC, 0644);
  if (fd >= 0) {
    // The unnamed file is linked (and reopened by a child) through /proc; without /proc the
    // named fallback is the one that works.
    if (::access(proc_fd_path(fd).c_str(), F_OK) == 0) {
      p->fd_ = fd;
      p->unnamed_ = true;
      return CreateResult(std::move(p));
    }
    calls.close(fd);
  } else if (!tmpfile_unsupported(errno)) {
    return cannot_create + errno_text(errno);
  }

  int err = 0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    p->temp_name_ = temporary_name(target);
    // Registered before it exists, so a signal at any moment after the open removes it.
    p->guard_ = interrupt::TemporaryFile(p->dirfd_, p->temp_name_.c_str());
    p->fd_ = calls.open_at(p->dirfd_, p->temp_name_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (p->fd_ >= 0) {
      p->temp_exists_ = true;
      return CreateResult(std::move(p));
    }
    err = errno;
    p->guard_.release();  // the name is someone else's or nobody's
    if (err != EEXIST) break;
  }
  return cannot_create + errno_text(err);
}

PendingFile::~PendingFile() { discard(); }

void PendingFile::discard() {
  if (fd_ >= 0) calls_->close(fd_);
  fd_ = -1;
  if (temp_exists_) calls_->unlink_at(dirfd_, temp_name_.c_str(), 0);
  temp_exists_ = false;
  guard_.release();
  if (dirfd_ >= 0) ::close(dirfd_);
  dirfd_ = -1;
}

std::string PendingFile::path_for_child(int child_fd) const {
  if (unnamed_) return proc_fd_path(child_fd);
  return (target_.parent_path().empty() ? fs::path(".") : target_.parent_path()) / temp_name_;
}

WriteResult PendingFile::write(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) return std::string("cannot write: the file is already closed");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = calls_->write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return "cannot write: " + (n < 0 ? errno_text(errno) : std::string("the write made no progress"));
    done += static_cast<std::size_t>(n);
  }
  return Ok{};
}

WriteResult PendingFile::commit() {
  if (fd_ < 0) return std::string("cannot commit: the file is already closed");
  auto fail = [this](std::string why) {
    discard();
    return WriteResult(std::move(why));
  };
  if (calls_->fsync(fd_) != 0) return fail("cannot flush to disk: " + errno_text(errno));
  if (unnamed_) {
    int err = 0;
    for (int attempt = 0; attempt < 8 && !temp_exists_; ++attempt) {
      temp_name_ = temporary_name(target_);
      guard_ = interrupt::TemporaryFile(dirfd_, temp_name_.c_str());
      if (calls_->link_at(AT_FDCWD, proc_fd_path(fd_).c_str(), dirfd_, temp_name_.c_str(), AT_SYMLINK_FOLLOW) == 0 ||
          // Without /proc (checked at create, but it can be unmounted since), a privileged
          // process can still link the descriptor itself.
          (errno == ENOENT && calls_->link_at(fd_, "", dirfd_, temp_name_.c_str(), AT_EMPTY_PATH) == 0)) {
        temp_exists_ = true;
        break;
      }
      err = errno;
      guard_.release();
      if (err != EEXIST) break;
    }
    if (!temp_exists_) return fail("cannot give the temporary file a name: " + errno_text(err));
  }
  const int fd = fd_;
  fd_ = -1;
  if (calls_->close(fd) != 0) return fail("cannot close: " + errno_text(errno));
  if (calls_->rename_at(dirfd_, temp_name_.c_str(), dirfd_, target_.filename().c_str()) != 0) {
    return fail("cannot rename the temporary file into place: " + errno_text(errno));
  }
  temp_exists_ = false;  // it is the target now
  discard();
  return Ok{};
}

WriteResult write_file_atomically(const fs::path& target, std::span<const std::uint8_t> bytes, FileSystemCalls& calls) {
  auto created = PendingFile::create(target, calls);
  if (!created) return created.error();
  PendingFile& file = **created;
  if (auto written = file.write(bytes); !written) return written;
  return file.commit();
}

WriteResult write_file_atomically(const fs::path& target, std::span<const std::uint8_t> bytes) {
  FileSystemCalls calls;
  return write_file_atomically(target, bytes, calls);
}

}  // namespace diorama
