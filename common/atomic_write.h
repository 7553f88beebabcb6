// Writing a whole output file so that readers only ever see the old file or the complete new
// one. Shared by the three programs, whose outputs (packs, frames, diff images, videos) must
// never be half-written, and must leave nothing behind when a write fails or the process is
// killed.
//
// Where the file system allows it the bytes go to an unnamed temporary file (O_TMPFILE) in
// the target's folder: a process killed at any moment, even by SIGKILL, leaves nothing, as
// the kernel frees a file that never got a name. Only when complete, flushed and closed does
// it get a hidden name (linkat), which is at once renamed over the target; that name exists
// for two system calls and is registered with common/interrupt.h, so SIGINT, SIGTERM and SIGHUP
// remove it too. File systems without O_TMPFILE get today's named hidden temporary
// (".NAME.tmp-NNNN"), registered the same way for its whole life.
//
// The order is fixed and tested: every write, then fsync, then close (a file system may report
// a write error only at close), and only then is the target's name changed, by rename. (An
// unnamed file gets its hidden name between fsync and close, because a file can only be linked
// while it is open; a failed close then removes that name again.)
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "common/interrupt.h"
#include "common/result.h"

namespace diorama {

// Success, or a sentence saying what failed (no path prefix: the caller names the target).
using WriteResult = Result<Ok, std::string>;

// The system calls an atomic write makes, as a seam: tests override one to fail it or record
// the order. Each has the POSIX call's contract (a negative result with errno set on failure).
class FileSystemCalls {
 public:
  virtual ~FileSystemCalls() = default;
  virtual int open_at(int dirfd, const char* path, int flags, mode_t mode);
  virtual ssize_t write(int fd, const void* data, std::size_t size);
  virtual int fsync(int fd);
  virtual int close(int fd);
  virtual int link_at(int from_dirfd, const char* from, int to_dirfd, const char* to, int flags);
  virtual int rename_at(int from_dirfd, const char* from, int to_dirfd, const char* to);
  virtual int unlink_at(int dirfd, const char* path, int flags);
};

// An output file being written: create(), write() or hand fd() to a child process, then
// commit(). Destroying it uncommitted discards it (nothing is left, the target is untouched).
class PendingFile {
 public:
  // Opens the temporary file in the target's folder. `calls` must outlive the PendingFile.
  // On failure, a sentence saying what failed (no path prefix: the caller names the target).
  using CreateResult = Result<std::unique_ptr<PendingFile>, std::string>;
  static CreateResult create(const std::filesystem::path& target, FileSystemCalls& calls);
  ~PendingFile();
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  // The open descriptor (read-write, close-on-exec).
  int fd() const { return fd_; }
  // True for an unnamed temporary (O_TMPFILE), false for the named fallback.
  bool unnamed() const { return unnamed_; }
  // A path by which a child process that has this file open as descriptor `child_fd` can open
  // it again by name (ffmpeg, which needs to seek): /proc/self/fd/N for an unnamed file, the
  // temporary's own path otherwise.
  std::string path_for_child(int child_fd) const;

  // Writes all of `bytes` at the current offset.
  WriteResult write(std::span<const std::uint8_t> bytes);
  // fsync, close, then give the file the target's name, replacing an existing target
  // atomically. On failure the target is untouched and nothing is left. Call at most once.
  WriteResult commit();

 private:
  PendingFile() = default;
  void discard();

  FileSystemCalls* calls_ = nullptr;
  std::filesystem::path target_;
  int dirfd_ = -1;            // the target's folder, O_PATH
  int fd_ = -1;
  bool unnamed_ = false;
  std::string temp_name_;     // in the folder; for an unnamed file only once linked
  bool temp_exists_ = false;  // temp_name_ names a file that is ours to remove
  interrupt::TemporaryFile guard_;  // temp_name_, registered before it exists
};

// On failure the target is untouched and no temporary file is left.
WriteResult write_file_atomically(const std::filesystem::path& target, std::span<const std::uint8_t> bytes);
WriteResult write_file_atomically(const std::filesystem::path& target, std::span<const std::uint8_t> bytes,
                                  FileSystemCalls& calls);

}  // namespace diorama
