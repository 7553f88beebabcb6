// BMP and TGA through Debian's stb_image, after checks of our own: stb_image 2.27 reads what
// lies past the end of a short file as zeros (or, for uncompressed TGA rows, leaves the
// pixels uninitialised), and looks BMP palette entries up in a 256-entry stack array of
// which it filled only the entries the file had. So before stb sees a file, everything it
// would read is checked to be there: the headers, the palette, every row, every run-length
// packet, and every palette index. What is left to stb is turning valid data into pixels.
#include <climits>
#include <cstring>
#include <string>

#include <stb/stb_image.h>

#include "compiler/image/image_formats.h"

namespace diorama::image_io {
namespace {

std::uint32_t le16(std::span<const std::uint8_t> b, std::size_t at) {
  return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8;
}
std::uint32_t le32(std::span<const std::uint8_t> b, std::size_t at) { return le16(b, at) | le16(b, at + 2) << 16; }

Outcome fail(std::string why) { return Outcome{std::nullopt, std::move(why)}; }

std::string n(std::uint64_t v) { return std::to_string(v); }

// stb's decode of a file whose every byte we have checked; `w` x `h` is what the header said.
Outcome through_stb(std::span<const std::uint8_t> b, std::uint64_t w, std::uint64_t h) {
  int sw = 0, sh = 0, comp = 0;
  stbi_uc* pixels = stbi_load_from_memory(b.data(), static_cast<int>(b.size()), &sw, &sh, &comp, 4);
  if (!pixels) return fail(std::string("the decoder refuses it (") + stbi_failure_reason() + ")");
  Outcome out;
  if (std::uint64_t(sw) != w || std::uint64_t(sh) != h) {
    out.error = "the decoder read a " + n(std::uint64_t(sw)) + " x " + n(std::uint64_t(sh)) + " image from a " +
                n(w) + " x " + n(h) + " header";
  } else {
    Image image;
    image.width = static_cast<std::uint32_t>(w);
    image.height = static_cast<std::uint32_t>(h);
    image.rgba.assign(pixels, pixels + w * h * 4);
    out.image = std::move(image);
  }
  stbi_image_free(pixels);
  return out;
}

// --- BMP ------------------------------------------------------------------------------------

struct BmpHeader {
  std::uint32_t offset = 0, header_size = 0, bpp = 0, compression = 0, planes = 0;
  std::int64_t width = 0, height = 0;  // height < 0: rows top to bottom
};

bool known_bmp_header_size(std::uint32_t s) {
  return s == 12 || s == 40 || s == 56 || s == 108 || s == 124;  // stb's list
}

std::optional<BmpHeader> bmp_header(std::span<const std::uint8_t> b) {
  if (b.size() < 18) return std::nullopt;
  BmpHeader h;
  h.offset = le32(b, 10);
  h.header_size = le32(b, 14);
  if (!known_bmp_header_size(h.header_size) || b.size() < 14 + std::size_t(h.header_size)) return std::nullopt;
  if (h.header_size == 12) {
    h.width = le16(b, 18);
    h.height = le16(b, 20);
    h.planes = le16(b, 22);
    h.bpp = le16(b, 24);
  } else {
    h.width = static_cast<std::int32_t>(le32(b, 18));
    h.height = static_cast<std::int32_t>(le32(b, 22));
    h.planes = le16(b, 26);
    h.bpp = le16(b, 28);
    h.compression = le32(b, 30);
  }
  return h;
}

// --- TGA ------------------------------------------------------------------------------------

struct TgaHeader {
  std::uint32_t id_length, colormap_type, type, cmap_first, cmap_length, cmap_bits, width, height, bpp, descriptor;
  bool indexed() const { return type == 1 || type == 9; }
  bool rle() const { return type >= 9; }
};

TgaHeader tga_header(std::span<const std::uint8_t> b) {
  return TgaHeader{b[0], b[1], b[2], le16(b, 3), le16(b, 5), b[7], le16(b, 12), le16(b, 14), b[16], b[17]};
}

}  // namespace

bool looks_like_bmp(std::span<const std::uint8_t> b) {
  return b.size() >= 2 && b[0] == 'B' && b[1] == 'M';
}

std::optional<Claimed> bmp_size(std::span<const std::uint8_t> b) {
  const auto h = bmp_header(b);
  if (!h) return std::nullopt;
  return Claimed{h->width > 0 ? std::uint64_t(h->width) : 0,
                 h->height < 0 ? std::uint64_t(-h->height) : std::uint64_t(h->height)};
}

Outcome decode_bmp(std::span<const std::uint8_t> b, std::uint64_t max_pixels) {
  if (b.size() < 18) return fail("the file is " + n(b.size()) + " bytes, too short for a BMP header");
  if (!known_bmp_header_size(le32(b, 14)))
    return fail("byte 14: an info header of " + n(le32(b, 14)) + " bytes is not one of the BMP versions read (12, 40, 56, 108, 124)");
  const auto h = bmp_header(b);
  if (!h) return fail("the file ends inside its " + n(le32(b, 14)) + "-byte info header");
  if (h->width <= 0 || h->height == 0) return fail("the image is " + n(std::uint64_t(std::max<std::int64_t>(h->width, 0))) + " pixels wide and " + std::to_string(h->height) + " high");
  const std::uint64_t w = std::uint64_t(h->width), rows = std::uint64_t(h->height < 0 ? -h->height : h->height);
  if (w * rows > max_pixels) return fail("the image is larger than the limit");
  if (h->planes != 1) return fail("byte 26: " + n(h->planes) + " planes; a BMP has 1");
  const std::uint32_t bpp = h->bpp;
  if (bpp != 1 && bpp != 4 && bpp != 8 && bpp != 16 && bpp != 24 && bpp != 32)
    return fail(n(bpp) + " bits per pixel is not a BMP depth");
  if (h->compression == 1 || h->compression == 2) return fail("run-length compressed BMP files are not supported");
  if (h->compression != 0 && !(h->compression == 3 && (bpp == 16 || bpp == 32)))
    return fail("compression " + n(h->compression) + " is not supported (only uncompressed, and bit fields at 16 or 32 bits)");
  // Where stb expects the palette and the pixels: the bit-field masks of a 40-byte header
  // follow it, and the palette fills the gap up to the pixel offset.
  const std::uint64_t masks = (h->header_size == 40 && h->compression == 3) ? 12 : 0;
  const std::uint64_t headers = 14 + std::uint64_t(h->header_size) + masks;
  if (headers > b.size()) return fail("the file ends inside its bit-field masks");
  if (h->offset < headers)
    return fail("byte 10: the pixel data offset " + n(h->offset) + " lies inside the headers, which end at byte " + n(headers));
  std::uint64_t palette = 0;
  if (bpp <= 8) {
    // As stb counts the entries (for the 12-byte OS/2 header it leaves 24 bytes, not 12).
    const std::uint64_t entry = h->header_size == 12 ? 3 : 4;
    const std::uint64_t start = h->header_size == 12 ? 14 + 24 : headers;
    palette = h->offset >= start ? (h->offset - start) / entry : 0;
    if (palette == 0 || palette > 256)
      return fail("the gap before the pixel data holds " + n(palette) + " palette entries; a " + n(bpp) +
                  "-bit image needs 1 to 256");
  }
  const std::uint64_t stride = (w * bpp + 31) / 32 * 4;
  if (h->offset > b.size() || stride * rows > b.size() - h->offset)
    return fail("the file is " + n(b.size()) + " bytes, and its " + n(rows) + " rows of " + n(stride) +
                " bytes from byte " + n(h->offset) + " need " + n(h->offset + stride * rows));
  if (bpp <= 8) {
    for (std::uint64_t y = 0; y < rows; ++y) {
      const std::uint8_t* row = b.data() + h->offset + y * stride;
      for (std::uint64_t x = 0; x < w; ++x) {
        const std::uint32_t bit = static_cast<std::uint32_t>(x * bpp);
        const std::uint32_t index = (row[bit / 8] >> (8 - bpp - bit % 8)) & ((1u << bpp) - 1);
        if (index >= palette)
          return fail("row " + n(y) + " of the file, pixel " + n(x) + " uses palette entry " + n(index) +
                      "; the palette has " + n(palette));
      }
    }
  }
  return through_stb(b, w, rows);
}

bool looks_like_tga(std::span<const std::uint8_t> b) {
  if (b.size() < 18) return false;
  const TgaHeader h = tga_header(b);
  if (h.colormap_type > 1 || h.width == 0 || h.height == 0) return false;
  if (h.indexed()) return h.colormap_type == 1 && (h.bpp == 8 || h.bpp == 16);
  if (h.colormap_type != 0) return false;
  if (h.type == 2 || h.type == 10) return h.bpp == 15 || h.bpp == 16 || h.bpp == 24 || h.bpp == 32;
  if (h.type == 3 || h.type == 11) return h.bpp == 8 || h.bpp == 16;
  return false;
}

std::optional<Claimed> tga_size(std::span<const std::uint8_t> b) {
  if (b.size() < 18) return std::nullopt;
  return Claimed{le16(b, 12), le16(b, 14)};
}

Outcome decode_tga(std::span<const std::uint8_t> b, std::uint64_t max_pixels) {
  if (!looks_like_tga(b)) return fail("the 18-byte header is cut short or holds values TGA does not allow");
  const TgaHeader h = tga_header(b);
  const std::uint64_t pixels = std::uint64_t(h.width) * h.height;
  if (pixels > max_pixels) return fail("the image is larger than the limit");
  if (h.descriptor & 0x10) return fail("right-to-left pixel order (byte 17, bit 4) is not supported");
  if (h.indexed() && h.bpp != 8) return fail("16-bit colour-map indices are not supported");
  std::uint64_t pos = 18 + std::uint64_t(h.id_length);
  if (h.indexed()) {
    if (h.cmap_bits != 8 && h.cmap_bits != 15 && h.cmap_bits != 16 && h.cmap_bits != 24 && h.cmap_bits != 32)
      return fail("byte 7: colour-map entries of " + n(h.cmap_bits) + " bits are not a TGA size");
    if (h.cmap_first != 0) return fail("a colour map that starts at entry " + n(h.cmap_first) + " is not supported");
    if (h.cmap_length == 0) return fail("the image is colour-mapped and its colour map is empty");
    pos += std::uint64_t(h.cmap_length) * ((h.cmap_bits + 7) / 8);
  }
  if (pos > b.size()) return fail("the file ends inside its image ID or colour map, before byte " + n(pos));
  const std::uint64_t bytes_pp = (h.bpp + 7) / 8;
  const auto index_ok = [&](std::uint64_t at) { return !h.indexed() || b[at] < h.cmap_length; };
  const auto bad_index = [&](std::uint64_t at) {
    return fail("byte " + n(at) + ": colour-map index " + n(b[at]) + ", but the map has " + n(h.cmap_length) + " entries");
  };
  if (!h.rle()) {
    if (pixels * bytes_pp > b.size() - pos)
      return fail("the file ends in the pixel data: " + n(pixels) + " pixels of " + n(bytes_pp) + " bytes from byte " +
                  n(pos) + " need " + n(pos + pixels * bytes_pp) + " bytes, the file has " + n(b.size()));
    for (std::uint64_t i = 0; i < pixels; ++i)
      if (!index_ok(pos + i)) return bad_index(pos + i);
  } else {
    std::uint64_t done = 0;
    while (done < pixels) {
      if (pos >= b.size())
        return fail("the file ends (at byte " + n(pos) + ") after " + n(done) + " of " + n(pixels) + " pixels");
      const std::uint64_t at = pos;
      const std::uint8_t packet = b[pos++];
      const std::uint64_t count = (packet & 0x7Fu) + 1;
      if (count > pixels - done)
        return fail("the run-length packet at byte " + n(at) + " holds " + n(count) + " pixels, past the end of the image");
      const std::uint64_t data = (packet & 0x80) ? bytes_pp : count * bytes_pp;
      if (data > b.size() - pos)
        return fail("the file ends inside the run-length packet at byte " + n(at));
      for (std::uint64_t i = 0; i < data; i += bytes_pp)
        if (!index_ok(pos + i)) return bad_index(pos + i);
      pos += data;
      done += count;
    }
  }
  return through_stb(b, h.width, h.height);
}

}  // namespace diorama::image_io
