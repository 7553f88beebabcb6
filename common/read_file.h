// Reading a whole input file safely: without blocking on a FIFO or device swapped in for the
// file, without following a final symbolic link when asked not to, refusing anything but a
// regular file, and never holding more than a caller's limit in memory. Shared by the three
// programs; each turns a failure into its own diagnostic.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/result.h"

namespace diorama {

struct ReadFileFailure {
  enum class Kind {
    NotFound,     // open: no such file
    Open,         // open failed otherwise; `error` is errno
    Stat,         // fstat failed; `error` is errno
    NotRegular,   // a directory, FIFO, device or socket
    TooLarge,     // `size` bytes, more than the limit
    Read,         // read failed; `error` is errno
    GrewTooLarge, // the file grew past the limit while being read
    OutOfMemory,
  };
  Kind kind;
  int error = 0;           // errno, for Open, Stat and Read
  std::uint64_t size = 0;  // for TooLarge
};

using ReadFileResult = Result<std::vector<std::uint8_t>, ReadFileFailure>;

// The whole of `path`, at most `max_bytes`. With follow_links false a final symbolic link is
// refused (as Open, with ELOOP).
ReadFileResult read_whole_file(const std::filesystem::path& path, std::uint64_t max_bytes, bool follow_links = true);

// A sentence for a tool's error line, without the path (the caller names the file), e.g.
// "cannot open: No such file or directory". `max_bytes` is the limit that was passed.
std::string describe(const ReadFileFailure& failure, std::uint64_t max_bytes);

}  // namespace diorama
