// BMP, PCX and TGA decoding through decode_image: the shared MD2 skins decode to the pixels an
// independent reading of their bytes gives, small valid files of each supported kind decode,
// and truncations, bad runs, palette indices out of range and sizes over the limits are
// refused with E0401/E0402, never read past the buffer (the tests run under ASan too).
#include <gtest/gtest.h>

#include <functional>

#include "compiler/image/image.h"
#include "tests/quake_test_util.h"

namespace diorama {
namespace {

using testing::Writer;
using Bytes = std::vector<std::uint8_t>;

struct Decoded {
  Diagnostics diags;
  std::optional<Image> image;
  std::string code() const { return diags.items().empty() ? "" : std::string(info(diags.items()[0].code).id); }
  std::string messages() const {
    std::string s;
    for (const Diagnostic& d : diags.items()) s += format(d) + "\n";
    return s;
  }
};

Decoded decode(const Bytes& b, ImageLimits limits = {}) {
  Decoded d;
  d.image = decode_image(b, limits, SourceLoc{"scene.yaml", 2, 3}, "texture 't'", d.diags);
  return d;
}

// An independent reading of an uncompressed 8-bit BMP with a 40-byte header: rows bottom to
// top, padded to 4 bytes, palette entries as B, G, R, reserved.
std::array<std::uint8_t, 3> bmp8_pixel(const Bytes& b, std::uint32_t x, std::uint32_t y) {
  const auto le32 = [&](std::size_t at) { return std::uint32_t(b[at]) | b[at + 1] << 8 | b[at + 2] << 16 | std::uint32_t(b[at + 3]) << 24; };
  const std::uint32_t offset = le32(10), w = le32(18), h = le32(22);
  const std::uint32_t stride = (w + 3) / 4 * 4;
  const std::uint8_t index = b[offset + (h - 1 - y) * stride + x];
  const std::size_t p = 14 + 40 + std::size_t(index) * 4;
  return {b[p + 2], b[p + 1], b[p]};
}

TEST(ImageFormats, TheSharedMd2SkinsDecodeToTheirPalettedPixels) {
  DIORAMA_NEED_SHARED_ASSETS("md2");
  for (const char* name : {"faerie2.bmp", "sydney.bmp"}) {
    const Bytes b = testing::read_bytes(testing::shared_assets() / "md2" / name);
    const Decoded d = decode(b);
    ASSERT_TRUE(d.image) << d.messages();
    EXPECT_EQ(sniff_any_image(b), ImageFormat::Bmp);
    EXPECT_EQ(sniff_image(b), ImageFormat::Unknown);  // glTF's sniff stays PNG/JPEG only
    const Image& img = *d.image;
    ASSERT_EQ(img.rgba.size(), std::size_t(img.width) * img.height * 4);
    std::size_t nonblack = 0;
    for (std::uint32_t y = 0; y < img.height; y += 7) {
      for (std::uint32_t x = 0; x < img.width; x += 5) {
        const auto expect = bmp8_pixel(b, x, y);
        const std::uint8_t* got = &img.rgba[(std::size_t(y) * img.width + x) * 4];
        ASSERT_EQ(got[0], expect[0]) << name << " " << x << "," << y;
        ASSERT_EQ(got[1], expect[1]);
        ASSERT_EQ(got[2], expect[2]);
        ASSERT_EQ(got[3], 255);
        nonblack += expect[0] + expect[1] + expect[2] > 0;
      }
    }
    EXPECT_GT(nonblack, 100u);  // a skin, not an empty picture
  }
}

// --- PCX -------------------------------------------------------------------------------------

// A w x h PCX: 8-bit paletted (planes 1) or 24-bit (planes 3), pixel (x, y) = index/value
// (x + 3y) & 255, written as one literal or run per byte (values >= 0xC0 as runs of 1).
Bytes make_pcx(std::uint32_t w, std::uint32_t h, int planes, bool runs = false) {
  Writer out;
  const std::uint32_t bpl = (w + 1) / 2 * 2;
  out.u8(0x0A), out.u8(5), out.u8(1), out.u8(8);
  out.u16(0), out.u16(0), out.u16(w - 1), out.u16(h - 1), out.u16(72), out.u16(72);
  out.text("", 48);
  out.u8(0), out.u8(std::uint32_t(planes)), out.u16(bpl), out.u16(1), out.u16(0), out.u16(0);
  out.text("", 54);
  for (std::uint32_t y = 0; y < h; ++y) {
    for (int p = 0; p < planes; ++p) {
      for (std::uint32_t x = 0; x < bpl; ++x) {
        const std::uint8_t v = static_cast<std::uint8_t>((x + 3 * y + 50 * std::uint32_t(p)) & 255);
        if (runs || v >= 0xC0) out.u8(0xC1);
        out.u8(v);
      }
    }
  }
  if (planes == 1) {
    out.u8(0x0C);
    for (int i = 0; i < 256; ++i) out.u8(std::uint32_t(i)), out.u8(255 - std::uint32_t(i)), out.u8(std::uint32_t(i) / 2);
  }
  return out.b;
}

TEST(Pcx, PalettedAndTrueColourImagesDecode) {
  for (bool runs : {false, true}) {
    const Decoded p8 = decode(make_pcx(5, 3, 1, runs));
    ASSERT_TRUE(p8.image) << p8.messages();
    EXPECT_EQ(p8.image->width, 5u);
    EXPECT_EQ(p8.image->height, 3u);
    const std::uint8_t* px = &p8.image->rgba[(2 * 5 + 4) * 4];  // (4, 2): index 10
    EXPECT_EQ(px[0], 10);
    EXPECT_EQ(px[1], 245);
    EXPECT_EQ(px[2], 5);
    EXPECT_EQ(px[3], 255);
    const Decoded p24 = decode(make_pcx(5, 3, 3, runs));
    ASSERT_TRUE(p24.image) << p24.messages();
    const std::uint8_t* q = &p24.image->rgba[(1 * 5 + 2) * 4];  // (2, 1): 5, 55, 105
    EXPECT_EQ(q[0], 5);
    EXPECT_EQ(q[1], 55);
    EXPECT_EQ(q[2], 105);
  }
}

TEST(Pcx, ARunMayCrossAScanlineButNotTheEndOfTheImage) {
  // 2 x 2, 8-bit: one run of 4 fills the image.
  Bytes b = make_pcx(2, 2, 1);
  Bytes crafted(b.begin(), b.begin() + 128);
  crafted.push_back(0xC4);
  crafted.push_back(7);
  crafted.insert(crafted.end(), b.end() - 769, b.end());
  const Decoded ok = decode(crafted);
  ASSERT_TRUE(ok.image) << ok.messages();
  EXPECT_EQ(ok.image->rgba[12], 7);
  crafted[128] = 0xC5;  // a run of 5 into a 4-byte image
  const Decoded bad = decode(crafted);
  EXPECT_FALSE(bad.image);
  EXPECT_EQ(bad.code(), "E0401");
  EXPECT_NE(bad.messages().find("the run of 5 bytes at byte 128 goes past the end of the image"), std::string::npos)
      << bad.messages();
}

TEST(Pcx, EveryTruncationIsRefused) {
  for (int planes : {1, 3}) {
    const Bytes full = make_pcx(6, 4, planes, planes == 1);
    for (std::size_t n = 0; n < full.size(); ++n) {
      const Decoded d = decode(Bytes(full.begin(), full.begin() + std::ptrdiff_t(n)));
      ASSERT_FALSE(d.image) << planes << " planes, " << n << " bytes";
      // A 1-3 byte start is not recognisably PCX (E0400); after that, the decoder says why.
      ASSERT_TRUE(d.code() == (n < 4 ? "E0400" : "E0401")) << n << ": " << d.messages();
    }
  }
}

TEST(Pcx, BadHeadersAndSizesOverTheLimitsAreRefused) {
  Bytes b = make_pcx(4, 4, 1);
  Bytes wide = b;
  wide[8] = 0xFF, wide[9] = 0xFF;  // xmax 65535: 65536 pixels wide
  EXPECT_EQ(decode(wide).code(), "E0402");
  Bytes inverted = b;
  inverted[4] = 9;  // xmin 9 > xmax 3
  EXPECT_EQ(decode(inverted).code(), "E0402");
  Bytes planes = b;
  planes[65] = 2;
  EXPECT_EQ(decode(planes).code(), "E0401");
  Bytes bpl = b;
  bpl[66] = 2;  // bytes per line 2 < width 4
  const Decoded d = decode(bpl);
  EXPECT_EQ(d.code(), "E0401");
  EXPECT_NE(d.messages().find("bytes per line"), std::string::npos) << d.messages();
  Bytes no_palette = b;
  no_palette[no_palette.size() - 769] = 0;
  EXPECT_NE(decode(no_palette).messages().find("256-colour palette"), std::string::npos);
  ImageLimits small;
  small.max_pixels = 15;
  EXPECT_EQ(decode(b, small).code(), "E0402");
}

// --- BMP -------------------------------------------------------------------------------------

// A w x h BMP with a 40-byte header: 8-bit with a `palette`-entry palette, or 24-bit.
Bytes make_bmp(std::uint32_t w, std::uint32_t h, int bpp, std::uint32_t palette = 4) {
  Writer out;
  const std::uint32_t stride = (w * std::uint32_t(bpp) + 31) / 32 * 4;
  const std::uint32_t offset = 54 + (bpp == 8 ? 4 * palette : 0);
  out.text("BM", 2);
  out.u32(offset + stride * h), out.u32(0), out.u32(offset);
  out.u32(40), out.u32(w), out.u32(h), out.u16(1), out.u16(std::uint32_t(bpp)), out.u32(0), out.u32(stride * h);
  out.u32(2835), out.u32(2835), out.u32(bpp == 8 ? palette : 0), out.u32(0);
  if (bpp == 8)
    for (std::uint32_t i = 0; i < palette; ++i) out.u8(i * 10), out.u8(i * 20), out.u8(i * 30), out.u8(0);  // B G R
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < stride; ++x) out.u8(bpp == 8 ? (x < w ? (x + y) % palette : 0) : (x + 7 * y) & 255);
  }
  return out.b;
}

TEST(Bmp, PalettedAndTrueColourImagesDecode) {
  const Decoded p8 = decode(make_bmp(3, 2, 8));
  ASSERT_TRUE(p8.image) << p8.messages();
  // Bottom-up rows: the file's first row is the image's last. (1, 1) is file row 0, index 1.
  const std::uint8_t* px = &p8.image->rgba[(1 * 3 + 1) * 4];
  EXPECT_EQ(px[0], 30);
  EXPECT_EQ(px[1], 20);
  EXPECT_EQ(px[2], 10);
  const Decoded p24 = decode(make_bmp(3, 2, 24));
  ASSERT_TRUE(p24.image) << p24.messages();
  const std::uint8_t* q = &p24.image->rgba[0];  // (0, 0) is file row 1: bytes 7, 8, 9 as B, G, R
  EXPECT_EQ(q[0], 9);
  EXPECT_EQ(q[1], 8);
  EXPECT_EQ(q[2], 7);
}

TEST(Bmp, APaletteIndexPastThePaletteIsRefusedNotReadFromUninitialisedMemory) {
  Bytes b = make_bmp(3, 2, 8, 4);
  b[54 + 16 + 2] = 4;  // file row 0, pixel 2: entry 4 of a 4-entry palette
  const Decoded d = decode(b);
  EXPECT_FALSE(d.image);
  EXPECT_EQ(d.code(), "E0401");
  EXPECT_NE(d.messages().find("row 0 of the file, pixel 2 uses palette entry 4; the palette has 4"), std::string::npos)
      << d.messages();
}

TEST(Bmp, EveryTruncationIsRefused) {
  for (int bpp : {8, 24}) {
    const Bytes full = make_bmp(5, 3, bpp);
    for (std::size_t n = 0; n < full.size(); ++n) {
      const Decoded d = decode(Bytes(full.begin(), full.begin() + std::ptrdiff_t(n)));
      ASSERT_FALSE(d.image) << n;
      ASSERT_TRUE(d.code() == (n < 2 ? "E0400" : "E0401")) << n << ": " << d.messages();
    }
  }
}

TEST(Bmp, AFileCutOffInItsHeaderIsADamagedBmpNotAnUnknownFormat) {
  const Decoded d = decode(Bytes{'B', 'M', 0x3A, 0, 0, 0, 0, 0});
  EXPECT_EQ(d.code(), "E0401");
  EXPECT_NE(d.messages().find("is a damaged or unsupported BMP file: the file is 8 bytes, too short for a BMP header"),
            std::string::npos)
      << d.messages();
}

TEST(Bmp, BadHeadersAndSizesOverTheLimitsAreRefused) {
  const Bytes b = make_bmp(4, 4, 24);
  Bytes huge = b;
  huge[21] = 0x7F;  // width 2^31 - ...
  EXPECT_EQ(decode(huge).code(), "E0402");
  Bytes rle = b;
  rle[30] = 1;
  EXPECT_NE(decode(rle).messages().find("run-length compressed BMP files are not supported"), std::string::npos);
  Bytes offset = b;
  offset[10] = 20;  // pixel data inside the headers
  EXPECT_NE(decode(offset).messages().find("lies inside the headers"), std::string::npos) << decode(offset).messages();
  Bytes header = b;
  header[14] = 41;
  EXPECT_EQ(decode(header).code(), "E0401");
  Bytes depth = b;
  depth[28] = 7;
  EXPECT_EQ(decode(depth).code(), "E0401");
}

// --- TGA -------------------------------------------------------------------------------------

// A w x h TGA of `type` (2 true colour, 10 its RLE, 1 colour-mapped, 9 its RLE), 24-bit
// pixels (x, y, 40) as B, G, R, or 8-bit indices x % 3 into a 3-entry 24-bit map. RLE files
// store each row as one raw packet except the last row, one run.
Bytes make_tga(std::uint32_t w, std::uint32_t h, int type, bool top_down = true) {
  Writer out;
  const bool mapped = type == 1 || type == 9, rle = type >= 9;
  out.u8(0), out.u8(mapped ? 1 : 0), out.u8(std::uint32_t(type));
  out.u16(0), out.u16(mapped ? 3 : 0), out.u8(mapped ? 24 : 0);
  out.u16(0), out.u16(0), out.u16(w), out.u16(h), out.u8(mapped ? 8 : 24), out.u8(top_down ? 0x20 : 0);
  if (mapped)
    for (std::uint32_t i = 0; i < 3; ++i) out.u8(0), out.u8(0), out.u8(100 * i);  // B G R: red 0, 100, 200
  const auto pixel = [&](std::uint32_t x, std::uint32_t y) {
    if (mapped) out.u8(x % 3);
    else out.u8(40), out.u8(y), out.u8(x);
  };
  for (std::uint32_t y = 0; y < h; ++y) {
    if (rle && y + 1 == h) {
      out.u8(0x80 | (w - 1));
      pixel(0, y);
      continue;
    }
    if (rle) out.u8(w - 1);
    for (std::uint32_t x = 0; x < w; ++x) pixel(x, y);
  }
  return out.b;
}

TEST(Tga, TrueColourAndColourMappedImagesDecodeRawAndRunLength) {
  for (int type : {2, 10}) {
    const Decoded d = decode(make_tga(4, 3, type));
    ASSERT_TRUE(d.image) << type << ": " << d.messages();
    const std::uint8_t* px = &d.image->rgba[(1 * 4 + 3) * 4];  // (3, 1)
    EXPECT_EQ(px[0], 3);
    EXPECT_EQ(px[1], 1);
    EXPECT_EQ(px[2], 40);
    EXPECT_EQ(px[3], 255);
    const std::uint8_t* last = &d.image->rgba[(2 * 4 + 3) * 4];  // (3, 2): RLE's run repeats (0, 2)
    EXPECT_EQ(last[0], type == 10 ? 0 : 3);
    EXPECT_EQ(last[1], 2);
  }
  for (int type : {1, 9}) {
    const Decoded d = decode(make_tga(4, 3, type));
    ASSERT_TRUE(d.image) << type << ": " << d.messages();
    EXPECT_EQ(d.image->rgba[(0 * 4 + 2) * 4], 200);  // (2, 0): index 2
  }
  // Bottom-up (the TGA default): the file's first row is the image's last.
  const Decoded up = decode(make_tga(4, 3, 2, false));
  ASSERT_TRUE(up.image);
  EXPECT_EQ(up.image->rgba[(2 * 4 + 1) * 4 + 1], 0);  // (1, 2) is file row 0
}

TEST(Tga, EveryTruncationIsRefused) {
  for (int type : {1, 2, 9, 10}) {
    const Bytes full = make_tga(4, 3, type);
    for (std::size_t n = 0; n < full.size(); ++n) {
      const Decoded d = decode(Bytes(full.begin(), full.begin() + std::ptrdiff_t(n)));
      ASSERT_FALSE(d.image) << type << ", " << n;
      // Shorter than the header, a TGA is not recognisable: E0400.
      ASSERT_TRUE(d.code() == (n < 18 ? "E0400" : "E0401")) << type << ", " << n << ": " << d.messages();
    }
  }
}

TEST(Tga, BadRunsIndicesAndSizesAreRefused) {
  Bytes run = make_tga(4, 3, 10);
  run[18] = 0x80 | 12;  // a run of 13 pixels in a 12-pixel image
  Decoded d = decode(run);
  EXPECT_EQ(d.code(), "E0401");
  EXPECT_NE(d.messages().find("the run-length packet at byte 18 holds 13 pixels, past the end of the image"), std::string::npos)
      << d.messages();
  Bytes index = make_tga(4, 3, 1);
  index[18 + 9 + 5] = 3;  // index 3 of a 3-entry map
  d = decode(index);
  EXPECT_EQ(d.code(), "E0401");
  EXPECT_NE(d.messages().find("colour-map index 3, but the map has 3 entries"), std::string::npos) << d.messages();
  Bytes rle_index = make_tga(4, 3, 9);
  rle_index[18 + 9 + 1] = 200;
  EXPECT_EQ(decode(rle_index).code(), "E0401");
  Bytes mirrored = make_tga(4, 3, 2);
  mirrored[17] |= 0x10;
  EXPECT_EQ(decode(mirrored).code(), "E0401");
  ImageLimits small;
  small.max_pixels = 11;
  EXPECT_EQ(decode(make_tga(4, 3, 2), small).code(), "E0402");
  small = {};
  small.max_edge = 3;
  EXPECT_EQ(decode(make_tga(4, 3, 2), small).code(), "E0402");
}

TEST(ImageFormats, AnUnknownFormatNamesEveryFormatRead) {
  const Decoded d = decode(Bytes{'G', 'I', 'F', '8', '9', 'a', 0, 0});
  EXPECT_EQ(d.code(), "E0400");
  EXPECT_NE(d.messages().find("is not PNG, JPEG, BMP, PCX or TGA: it looks like a GIF image"), std::string::npos)
      << d.messages();
}

}  // namespace
}  // namespace diorama
