#include "player/pack_file.h"

#include "common/read_file.h"
#include "pack/pack_reader.h"

namespace diorama::play {

namespace {

// Larger than any pack the compiler writes for a real scene, small enough to refuse a wrong
// file (a disk image, a video) before trying to hold it in memory.
constexpr std::uint64_t kMaxPackBytes = std::uint64_t{16} << 30;

}  // namespace

Result<std::unique_ptr<LoadedPack>> LoadedPack::open(const std::string& path) {
  auto read = read_whole_file(path, kMaxPackBytes);
  if (auto* f = std::get_if<ReadFileFailure>(&read)) return PlayError{PlayCode::PackRead, path, describe(*f, kMaxPackBytes)};
  std::unique_ptr<LoadedPack> p(new LoadedPack);
  p->bytes_ = std::move(std::get<std::vector<std::uint8_t>>(read));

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
