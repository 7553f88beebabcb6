#include "player/pack_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "pack/pack_reader.h"

namespace diorama::play {

namespace {

// Larger than any pack the compiler writes for a real scene, small enough to refuse a wrong
// file (a disk image, a video) before trying to hold it in memory.
constexpr std::uint64_t kMaxPackBytes = std::uint64_t{16} << 30;

}  // namespace

Result<std::unique_ptr<LoadedPack>> LoadedPack::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return PlayError{PlayCode::PackRead, path, std::string("cannot open: ") + std::strerror(errno)};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return PlayError{PlayCode::PackRead, path, std::string("cannot stat: ") + std::strerror(e)};
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return PlayError{PlayCode::PackRead, path, "not a regular file"};
  }
  if (static_cast<std::uint64_t>(st.st_size) > kMaxPackBytes) {
    ::close(fd);
    return PlayError{PlayCode::PackRead, path, "is " + std::to_string(st.st_size) + " bytes, more than the 16 GiB a pack may have"};
  }
  std::unique_ptr<LoadedPack> p(new LoadedPack);
  p->bytes_.resize(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < p->bytes_.size()) {
    const ssize_t n = ::read(fd, p->bytes_.data() + done, p->bytes_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      return PlayError{PlayCode::PackRead, path, std::string("cannot read: ") + std::strerror(e)};
    }
    if (n == 0) break;  // shrank while we read: verification below reports the truncation
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  p->bytes_.resize(done);

  auto result = pack::read_pack(p->bytes_);
  if (auto* failure = std::get_if<pack::ReadFailure>(&result)) {
    return PlayError{PlayCode::PackInvalid, path,
                     std::string("not a valid pack (") + pack::read_error_name(failure->code) + " at byte " +
                         std::to_string(failure->offset) + "): " + failure->message};
  }
  p->view_ = std::move(std::get<pack::PackView>(result));
  return p;
}

}  // namespace diorama::play
