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
}  // namespace

std::optional<std::string> write_file_atomically(const fs::path& target, std::span<const std::uint8_t> bytes) {
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  // The temporary name only needs to be unlikely to collide; its randomness never reaches
  // the output bytes, so determinism is unaffected.
  std::random_device rd;
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp-" + std::to_string(rd()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return "cannot create a temporary file in " + dir.string() + ": " + errno_text(errno);
  std::optional<std::string> failure;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      failure = "cannot write: " + errno_text(errno);
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (!failure && ::fsync(fd) != 0) failure = "cannot flush to disk: " + errno_text(errno);
  if (::close(fd) != 0 && !failure) failure = "cannot close: " + errno_text(errno);
  if (!failure && std::rename(tmp.c_str(), target.c_str()) != 0) {
    failure = "cannot rename the temporary file into place: " + errno_text(errno);
  }
  if (failure) ::unlink(tmp.c_str());
  return failure;
}

}  // namespace diorama
