// PCX (ZSoft) decoding: 8-bit paletted images with the 256-colour palette at the end of the
// file (what Quake 2 skins are), and 24- or 32-bit images stored as 3 or 4 planes of 8 bits.
// The run-length stream is decoded as one sequence of bytes over all scanlines, since common
// encoders let runs cross a scanline's end, but never past the end of the image: every run
// and every literal is checked against both the image and the file before it is written.
#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "compiler/image/image_formats.h"

namespace diorama::image_io {
namespace {

constexpr std::size_t kHeader = 128;
constexpr std::size_t kPaletteTail = 769;  // 0x0C then 256 RGB triples

std::uint32_t le16(std::span<const std::uint8_t> b, std::size_t at) {
  return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8;
}

Outcome fail(std::string why) { return Outcome{std::nullopt, std::move(why)}; }

}  // namespace

bool looks_like_pcx(std::span<const std::uint8_t> b) {
  if (b.size() < 4 || b[0] != 0x0A) return false;
  const std::uint8_t version = b[1], encoding = b[2], bpp = b[3];
  return (version == 0 || (version >= 2 && version <= 5)) && encoding <= 1 &&
         (bpp == 1 || bpp == 2 || bpp == 4 || bpp == 8);
}

std::optional<Claimed> pcx_size(std::span<const std::uint8_t> b) {
  if (b.size() < kHeader) return std::nullopt;
  const std::uint32_t xmin = le16(b, 4), ymin = le16(b, 6), xmax = le16(b, 8), ymax = le16(b, 10);
  // An inverted window is an empty image: width or height 0, which the limits refuse.
  return Claimed{xmax >= xmin ? std::uint64_t(xmax - xmin) + 1 : 0, ymax >= ymin ? std::uint64_t(ymax - ymin) + 1 : 0};
}

Outcome decode_pcx(std::span<const std::uint8_t> b, std::uint64_t max_pixels) {
  if (b.size() < kHeader)
    return fail("the file is " + std::to_string(b.size()) + " bytes, shorter than the 128-byte PCX header");
  const std::uint8_t encoding = b[2], bpp = b[3], planes = b[65];
  const std::uint32_t bytes_per_line = le16(b, 66);
  const auto size = pcx_size(b);
  const std::uint64_t width = size->width, height = size->height;
  if (width == 0 || height == 0) return fail("the header's window is empty (xmax < xmin or ymax < ymin)");
  if (width * height > max_pixels) return fail("the image is larger than the limit");
  if (bpp != 8 || (planes != 1 && planes != 3 && planes != 4))
    return fail(std::to_string(bpp) + " bits per pixel in " + std::to_string(planes) +
                " planes is not supported (only 8-bit paletted images, and 24- or 32-bit ones in 3 or 4 planes)");
  if (bytes_per_line < width)
    return fail("byte 66 (bytes per line) is " + std::to_string(bytes_per_line) + ", less than the width " +
                std::to_string(width));

  std::size_t data_end = b.size();
  std::array<std::uint8_t, 768> palette{};
  if (planes == 1) {
    if (b.size() < kHeader + kPaletteTail || b[b.size() - kPaletteTail] != 0x0C)
      return fail("an 8-bit image needs the 256-colour palette at the end of the file (0x0C, then 768 bytes), "
                  "and there is none");
    data_end = b.size() - kPaletteTail;
    std::copy_n(b.begin() + static_cast<std::ptrdiff_t>(data_end + 1), 768, palette.begin());
  }

  // One scanline of all planes at a time: the memory held is bounded by the header's
  // bytes_per_line, never by what the file claims in total.
  const std::size_t scan = std::size_t(planes) * bytes_per_line;
  const std::uint64_t total = std::uint64_t(scan) * height;
  std::vector<std::uint8_t> line(scan, 0);
  Image image;
  image.width = static_cast<std::uint32_t>(width);
  image.height = static_cast<std::uint32_t>(height);
  image.rgba.assign(std::size_t(width * height * 4), 0);

  std::size_t pos = kHeader;
  std::uint64_t written = 0;  // bytes of the decoded stream so far
  std::size_t in_line = 0;
  std::uint32_t y = 0;
  const auto flush = [&] {
    std::uint8_t* out = image.rgba.data() + std::size_t(y) * width * 4;
    for (std::size_t x = 0; x < width; ++x, out += 4) {
      if (planes == 1) {
        const std::size_t p = std::size_t(line[x]) * 3;
        out[0] = palette[p];
        out[1] = palette[p + 1];
        out[2] = palette[p + 2];
        out[3] = 255;
      } else {
        out[0] = line[x];
        out[1] = line[bytes_per_line + x];
        out[2] = line[2 * std::size_t(bytes_per_line) + x];
        out[3] = planes == 4 ? line[3 * std::size_t(bytes_per_line) + x] : 255;
      }
    }
    ++y;
    in_line = 0;
  };
  while (written < total) {
    if (pos >= data_end)
      return fail("the file ends (at byte " + std::to_string(pos) + ") in row " + std::to_string(y) + " of " +
                  std::to_string(height));
    const std::size_t at = pos;
    std::uint8_t value = b[pos++];
    std::uint64_t count = 1;
    if (encoding == 1 && (value & 0xC0) == 0xC0) {
      count = value & 0x3F;
      if (pos >= data_end)
        return fail("the file ends (at byte " + std::to_string(pos) + ") inside a run in row " + std::to_string(y));
      value = b[pos++];
      if (count > total - written)
        return fail("the run of " + std::to_string(count) + " bytes at byte " + std::to_string(at) +
                    " goes past the end of the image");
    }
    for (std::uint64_t i = 0; i < count; ++i) {
      line[in_line++] = value;
      if (in_line == scan) flush();
    }
    written += count;
  }
  return Outcome{std::move(image), ""};
}

}  // namespace diorama::image_io
