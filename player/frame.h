// A rendered image as the renderer's read-back produces it and the outputs (PNG, video)
// consume it. Its own header so the renderer library does not depend on the output code.
#pragma once

#include <cstdint>
#include <vector>

namespace diorama::play {

// An image as read back from GL: rows bottom-up, RGBA8, sRGB-encoded.
struct Frame {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4
};

}  // namespace diorama::play
