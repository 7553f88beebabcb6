// An 8-bit image in memory, the unit diorama-diff compares: rows top to bottom, pixels left to
// right, channels interleaved, 1 grey, 2 grey+alpha, 3 RGB or 4 RGBA. Images decoded from PNG
// files are always RGBA (png_io.h expands grey, palette and missing alpha, and remembers the
// file's own format for the report), so the same picture compares equal however it was saved;
// images built in memory (the heat map, tests) may use any of the four layouts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace diorama::diff {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;                  // 1..4
  std::vector<std::uint8_t> pixels;  // width * height * channels bytes

  // Sizes positive, 1..4 channels, the pixel buffer exactly as long as the sizes say, and a row
  // short enough to index with an int (what stb needs). Functions taking an Image state whether
  // they require this.
  bool valid() const {
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4) return false;
    const auto row = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(channels);
    if (row > 0x7fffffffu) return false;
    return pixels.size() == row * static_cast<std::uint64_t>(height);
  }

  std::size_t pixel_count() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
};

// "grey", "grey+alpha", "RGB", "RGBA"; "N channels" for anything else.
inline std::string channel_layout_name(int channels) {
  switch (channels) {
    case 1: return "grey";
    case 2: return "grey+alpha";
    case 3: return "RGB";
    case 4: return "RGBA";
    default: return std::to_string(channels) + " channels";
  }
}

}  // namespace diorama::diff
