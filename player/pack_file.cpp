#include "player/pack_file.h"

#include "common/read_file.h"
#include "pack/pack_reader.h"

namespace diorama::play {

Result<std::unique_ptr<LoadedPack>> LoadedPack::open(const std::string& path) {
  auto read = read_whole_file(path, pack::kMaxPackFileBytes);
  if (!read) return PlayError{PlayCode::PackRead, path, describe(read.error(), pack::kMaxPackFileBytes)};
  std::unique_ptr<LoadedPack> p(new LoadedPack);
  p->bytes_ = std::move(*read);

  auto result = pack::read_pack(p->bytes_);
  if (auto* failure = std::get_if<pack::ReadFailure>(&result)) {
    return PlayError{PlayCode::PackInvalid, path, "not a valid pack: " + pack::describe(*failure)};
  }
  p->view_ = std::move(std::get<pack::PackView>(result));
  return p;
}

}  // namespace diorama::play
