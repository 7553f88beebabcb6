// A pack file read into memory and verified by the pack reader before anything uses it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pack/pack_contents.h"
#include "player/play_error.h"

namespace diorama::play {

class LoadedPack {
 public:
  // Reads the whole file and runs read_pack() over it. A file that cannot be read is
  // PlayCode::PackRead; one that fails verification is PlayCode::PackInvalid, with the
  // reader's code, byte offset and message. The file is read rather than mapped so that a
  // file truncated by someone else while we draw cannot fault the player.
  static Result<std::unique_ptr<LoadedPack>> open(const std::string& path);

  const pack::PackView& view() const { return view_; }
  std::size_t file_size() const { return bytes_.size(); }

 private:
  LoadedPack() = default;
  std::vector<std::uint8_t> bytes_;
  pack::PackView view_;  // views into bytes_
};

}  // namespace diorama::play
