#include "common/read_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

namespace diorama {

namespace {

using Kind = ReadFileFailure::Kind;

// Reads an opened regular file to its end; `expected` is its size when it was checked.
ReadFileResult read_fd(int fd, std::uint64_t expected, std::uint64_t max_bytes) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes.reserve(static_cast<std::size_t>(expected));
    std::uint8_t chunk[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd, chunk, sizeof chunk);
      if (n == 0) break;
      if (n < 0) {
        if (errno == EINTR) continue;
        return ReadFileFailure{Kind::Read, errno};
      }
      if (bytes.size() + static_cast<std::uint64_t>(n) > max_bytes) return ReadFileFailure{Kind::GrewTooLarge};
      bytes.insert(bytes.end(), chunk, chunk + n);
    }
  } catch (const std::bad_alloc&) {
    return ReadFileFailure{Kind::OutOfMemory};
  }
  return ReadFileResult(std::move(bytes));
}

}  // namespace

ReadFileResult read_whole_file(const std::filesystem::path& path, std::uint64_t max_bytes, bool follow_links) {
  // O_NONBLOCK: a FIFO swapped in after a caller's checks must not hang the open.
  int flags = O_RDONLY | O_NONBLOCK | O_CLOEXEC;
  if (!follow_links) flags |= O_NOFOLLOW;
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) return ReadFileFailure{errno == ENOENT ? Kind::NotFound : Kind::Open, errno};
  struct stat st {};
  ReadFileResult result = ReadFileFailure{Kind::Stat};
  if (::fstat(fd, &st) != 0) {
    result = ReadFileFailure{Kind::Stat, errno};
  } else if (!S_ISREG(st.st_mode)) {
    result = ReadFileFailure{Kind::NotRegular};
  } else if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    result = ReadFileFailure{Kind::TooLarge, 0, static_cast<std::uint64_t>(st.st_size)};
  } else {
    // Regular files never block; clear O_NONBLOCK anyway so reads behave normally.
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    result = read_fd(fd, static_cast<std::uint64_t>(st.st_size), max_bytes);
  }
  ::close(fd);
  return result;
}

std::string describe(const ReadFileFailure& f, std::uint64_t max_bytes) {
  switch (f.kind) {
    case Kind::NotFound:
    case Kind::Open: return std::string("cannot open: ") + std::strerror(f.error);
    case Kind::Stat: return std::string("cannot stat: ") + std::strerror(f.error);
    case Kind::NotRegular: return "cannot read: not a regular file (a directory, FIFO, device or socket)";
    case Kind::TooLarge:
      return "the file is " + std::to_string(f.size) + " bytes, more than the limit of " + std::to_string(max_bytes);
    case Kind::Read: return std::string("cannot read: ") + std::strerror(f.error);
    case Kind::GrewTooLarge: return "the file grew past the limit of " + std::to_string(max_bytes) + " bytes while being read";
    case Kind::OutOfMemory: return "not enough memory to read it";
  }
  return "cannot read";
}

}  // namespace diorama
