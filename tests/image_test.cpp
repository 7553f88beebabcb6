// The image stage: format sniffing, strict decoding with size limits checked before decoding, mip
// chains in linear light, and equirectangular-to-cube resampling.
#include "compiler/image/image.h"

#include <gtest/gtest.h>
#include <stb_image_write.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "pack/pack_format.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot open " << path;
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

std::filesystem::path shared(const char* rel) {
  return std::filesystem::path(DIORAMA_SHARED_ASSETS) / rel;
}

void append_to(void* context, void* data, int size) {
  auto* out = static_cast<Bytes*>(context);
  const auto* p = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), p, p + size);
}

Bytes encode_png(int w, int h, int comp, const Bytes& pixels) {
  Bytes out;
  EXPECT_TRUE(stbi_write_png_to_func(append_to, &out, w, h, comp, pixels.data(), w * comp));
  return out;
}

Bytes encode_jpeg(int w, int h, int comp, const Bytes& pixels, int quality) {
  Bytes out;
  EXPECT_TRUE(stbi_write_jpg_to_func(append_to, &out, w, h, comp, pixels.data(), quality));
  return out;
}

struct Decoded {
  std::optional<Image> image;
  Diagnostics diags;
};

Decoded decode(const Bytes& bytes, const ImageLimits& limits = {}, std::string_view what = "img") {
  Decoded d;
  d.image = decode_image(bytes, limits, SourceLoc{"scene.yaml", 3, 7}, what, d.diags);
  return d;
}

// The single error a failed decode reported.
const Diagnostic& only_error(const Decoded& d) {
  EXPECT_EQ(d.diags.items().size(), 1u);
  EXPECT_TRUE(d.diags.has_errors());
  return d.diags.items().front();
}

// --- Hand-made PNG files, for headers stb_image_write cannot produce --------------------------

std::uint32_t crc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void put_be32(Bytes& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(std::uint8_t(v >> s));
}

void put_chunk(Bytes& png, const char* type, const Bytes& data) {
  put_be32(png, std::uint32_t(data.size()));
  const std::size_t start = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data.begin(), data.end());
  put_be32(png, crc32(png.data() + start, png.size() - start));
}

Bytes ihdr(std::uint32_t w, std::uint32_t h, std::uint8_t depth, std::uint8_t color_type) {
  Bytes d;
  put_be32(d, w);
  put_be32(d, h);
  d.insert(d.end(), {depth, color_type, 0, 0, 0});
  return d;
}

std::uint32_t adler32_of_zeros(std::uint64_t n) {
  return std::uint32_t(((n % 65521) << 16) | 1);
}

// A zlib stream of `raw` in stored (uncompressed) blocks.
Bytes zlib_stored(const Bytes& raw) {
  Bytes z = {0x78, 0x01};
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(raw.size() - pos, 65535);
    z.push_back(pos + n == raw.size() ? 1 : 0);
    const std::uint16_t len = std::uint16_t(n), nlen = std::uint16_t(~len);
    z.insert(z.end(), {std::uint8_t(len), std::uint8_t(len >> 8), std::uint8_t(nlen),
                       std::uint8_t(nlen >> 8)});
    z.insert(z.end(), raw.begin() + std::ptrdiff_t(pos), raw.begin() + std::ptrdiff_t(pos + n));
    pos += n;
  } while (pos < raw.size());
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t v : raw) {
    a = (a + v) % 65521;
    b = (b + a) % 65521;
  }
  put_be32(z, b << 16 | a);
  return z;
}

// A zlib stream inflating to `n` zero bytes, about 1000 times smaller: one literal, then
// fixed-Huffman copies of 258 bytes at distance 1.
Bytes zlib_zeros(std::uint64_t n) {
  Bytes z = {0x78, 0x01};
  std::uint32_t acc = 0;
  int bits = 0;
  const auto put = [&](std::uint32_t v, int count) {  // LSB first
    acc |= v << bits;
    bits += count;
    while (bits >= 8) {
      z.push_back(std::uint8_t(acc));
      acc >>= 8;
      bits -= 8;
    }
  };
  const auto put_code = [&](std::uint32_t code, int count) {  // Huffman codes go MSB first
    for (int i = count - 1; i >= 0; --i) put((code >> i) & 1, 1);
  };
  put(1, 1);                // final block
  put(1, 2);                // fixed Huffman
  put_code(0x30, 8);        // literal 0
  std::uint64_t left = n - 1;
  for (; left >= 258; left -= 258) {
    put_code(0xC5, 8);      // length 258 (symbol 285)
    put_code(0, 5);         // distance 1
  }
  for (; left > 0; --left) put_code(0x30, 8);
  put_code(0, 7);           // end of block
  if (bits) put(0, 8 - bits);
  put_be32(z, adler32_of_zeros(n));
  return z;
}

Bytes make_png(const Bytes& header, const Bytes& zlib) {
  Bytes png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  put_chunk(png, "IHDR", header);
  if (!zlib.empty()) put_chunk(png, "IDAT", zlib);
  put_chunk(png, "IEND", {});
  return png;
}

// --- Sniffing -----------------------------------------------------------------------------------

TEST(SniffImage, DecidesByMagicBytes) {
  const Bytes png = encode_png(1, 1, 3, {1, 2, 3});
  const Bytes jpeg = encode_jpeg(8, 8, 3, Bytes(8 * 8 * 3, 99), 90);
  EXPECT_EQ(sniff_image(png), ImageFormat::Png);
  EXPECT_EQ(sniff_image(jpeg), ImageFormat::Jpeg);
  EXPECT_EQ(sniff_image(Bytes{0xFF, 0xD8, 0xFF}), ImageFormat::Jpeg);
  EXPECT_EQ(sniff_image(Bytes{0xFF, 0xD8}), ImageFormat::Unknown);
  EXPECT_EQ(sniff_image(Bytes(png.begin(), png.begin() + 7)), ImageFormat::Unknown);
  EXPECT_EQ(sniff_image(Bytes{}), ImageFormat::Unknown);
  EXPECT_EQ(sniff_image(Bytes{'G', 'I', 'F', '8', '9', 'a'}), ImageFormat::Unknown);
}

TEST(DecodeImage, IgnoresTheNameGiven) {
  const Bytes png = encode_png(2, 1, 3, {10, 20, 30, 40, 50, 60});
  const Bytes jpeg = encode_jpeg(8, 8, 3, Bytes(8 * 8 * 3, 128), 95);
  const Decoded a = decode(png, {}, "texture 'a' (a.jpg)");
  ASSERT_TRUE(a.image) << (a.diags.items().empty() ? "" : a.diags.items()[0].message);
  EXPECT_EQ(a.image->width, 2u);
  const Decoded b = decode(jpeg, {}, "texture 'b' (b.png)");
  ASSERT_TRUE(b.image);
  EXPECT_EQ(b.image->width, 8u);
  EXPECT_TRUE(b.diags.items().empty());
}

TEST(DecodeImage, NamesWhatUnknownBytesLookLike) {
  struct Case {
    Bytes bytes;
    const char* expect;
  };
  const Case cases[] = {
      {{}, "empty file"},
      {{'G', 'I', 'F', '8', '9', 'a', 1, 0, 1, 0}, "GIF"},
      {{'R', 'I', 'F', 'F', 0x24, 0, 0, 0, 'W', 'E', 'B', 'P', 'V', 'P', '8', ' '}, "WebP"},
      {{0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, 0x0D, 0x0A, 0x1A, 0x0A}, "KTX2"},
      {{'D', 'D', 'S', ' ', 124, 0, 0, 0}, "DDS"},
      {{0x89, 'P', 'N', 'G', 0x0D}, "PNG signature cut off"},
      {{0x12, 0x34, 0x56}, "12 34 56"},
  };
  for (const Case& c : cases) {
    const Decoded d = decode(c.bytes, {}, "texture 'sky' (sky.png)");
    EXPECT_FALSE(d.image);
    const Diagnostic& e = only_error(d);
    EXPECT_EQ(e.code, Code::ImageFormat);
    EXPECT_NE(e.message.find(c.expect), std::string::npos) << e.message;
    EXPECT_NE(e.message.find("texture 'sky' (sky.png)"), std::string::npos) << e.message;
    EXPECT_EQ(e.loc.file, "scene.yaml");
    EXPECT_EQ(e.loc.line, 3);
    EXPECT_EQ(e.loc.column, 7);
  }
}

// --- Decoding -----------------------------------------------------------------------------------

TEST(DecodeImage, PngPixelsExactWithAlpha) {
  const Bytes rgba = {255, 0, 0, 255, 0, 255, 0, 128, 0, 0, 255, 0,
                      1, 2, 3, 4, 250, 251, 252, 253, 77, 88, 99, 111};
  const Decoded d = decode(encode_png(3, 2, 4, rgba));
  ASSERT_TRUE(d.image);
  EXPECT_EQ(d.image->width, 3u);
  EXPECT_EQ(d.image->height, 2u);
  EXPECT_EQ(d.image->rgba, rgba);
}

TEST(DecodeImage, ExpandsGreyAndRgbToRgba) {
  const Decoded grey = decode(encode_png(2, 1, 1, {17, 200}));
  ASSERT_TRUE(grey.image);
  EXPECT_EQ(grey.image->rgba, (Bytes{17, 17, 17, 255, 200, 200, 200, 255}));
  const Decoded rgb = decode(encode_png(1, 2, 3, {1, 2, 3, 4, 5, 6}));
  ASSERT_TRUE(rgb.image);
  EXPECT_EQ(rgb.image->rgba, (Bytes{1, 2, 3, 255, 4, 5, 6, 255}));
}

TEST(DecodeImage, SixteenBitPngBecomesEightBit) {
  // 2x1 RGB16: (0xFFFF, 0x8000, 0x0000), (0x1234, 0xABCD, 0x00FF); filter byte 0 first.
  const Bytes raw = {0, 0xFF, 0xFF, 0x80, 0x00, 0x00, 0x00, 0x12, 0x34, 0xAB, 0xCD, 0x00, 0xFF};
  const Decoded d = decode(make_png(ihdr(2, 1, 16, 2), zlib_stored(raw)));
  ASSERT_TRUE(d.image) << d.diags.items().at(0).message;
  // stb keeps the high byte.
  EXPECT_EQ(d.image->rgba, (Bytes{0xFF, 0x80, 0x00, 255, 0x12, 0xAB, 0x00, 255}));
}

TEST(DecodeImage, JpegDecodesCloseToTheSource) {
  Bytes rgb;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) rgb.insert(rgb.end(), {200, 60, 30});
  const Decoded d = decode(encode_jpeg(16, 16, 3, rgb, 100));
  ASSERT_TRUE(d.image);
  ASSERT_EQ(d.image->rgba.size(), 16u * 16 * 4);
  for (std::size_t i = 0; i < d.image->rgba.size(); i += 4) {
    EXPECT_NEAR(d.image->rgba[i], 200, 4);
    EXPECT_NEAR(d.image->rgba[i + 1], 60, 4);
    EXPECT_NEAR(d.image->rgba[i + 2], 30, 4);
    EXPECT_EQ(d.image->rgba[i + 3], 255);
  }
}

TEST(DecodeImage, RealFiles) {
  DIORAMA_NEED_SHARED_ASSETS();
  const Decoded logo = decode(read_file(shared("gltf/BoxTextured-glTF/CesiumLogoFlat.png")));
  ASSERT_TRUE(logo.image);  // a palette PNG
  EXPECT_EQ(logo.image->width, 211u);
  EXPECT_EQ(logo.image->height, 211u);
  EXPECT_EQ(logo.image->rgba.size(), 211u * 211 * 4);

  const Decoded magenta = decode(read_file(shared("gltf-validator/image/magenta.png")));
  ASSERT_TRUE(magenta.image);
  EXPECT_EQ(magenta.image->rgba, (Bytes{255, 0, 255, 255}));

  const Decoded npot = decode(read_file(shared("gltf-validator/image/npot.png")));
  ASSERT_TRUE(npot.image);
  EXPECT_EQ(npot.image->width, 5u);
  EXPECT_EQ(npot.image->height, 3u);

  const Decoded cyan = decode(read_file(shared("gltf-validator/image/cyan.jpg")));
  ASSERT_TRUE(cyan.image);
  ASSERT_EQ(cyan.image->width, 2u);
  EXPECT_NEAR(cyan.image->rgba[0], 0, 8);
  EXPECT_NEAR(cyan.image->rgba[1], 255, 8);
  EXPECT_NEAR(cyan.image->rgba[2], 255, 8);

  const Decoded wood = decode(read_file(shared("meshes/OBJ/drkwood2.jpg")));
  ASSERT_TRUE(wood.image);
  EXPECT_EQ(wood.image->width, 768u);
  EXPECT_EQ(wood.image->height, 768u);
}

TEST(DecodeImage, BrokenRealFilesAreRefusedWithTheRightCode) {
  DIORAMA_NEED_SHARED_ASSETS();
  const Decoded bad_jpeg = decode(read_file(shared("gltf-validator/image/invalid_image_data.jpg")));
  EXPECT_FALSE(bad_jpeg.image);
  EXPECT_EQ(only_error(bad_jpeg).code, Code::ImageMalformed);
  EXPECT_NE(only_error(bad_jpeg).message.find("JPEG"), std::string::npos);

  const Decoded eos = decode(read_file(shared("gltf-validator/image/png_eos.png")));
  EXPECT_FALSE(eos.image);
  EXPECT_EQ(only_error(eos).code, Code::ImageMalformed);

  const Decoded unknown = decode(read_file(shared("gltf-validator/image/unrecognized_format.png")));
  EXPECT_FALSE(unknown.image);
  EXPECT_EQ(only_error(unknown).code, Code::ImageFormat);
  EXPECT_NE(only_error(unknown).message.find("damaged signature"), std::string::npos);
}

TEST(DecodeImage, RefusesOversizedJpegHuffmanTables) {
  // stb 2.27 would write 4080 code lengths into a 257-entry array; the file must be refused
  // before stb reads it (even for stbi_info, which parses tables ahead of the frame header).
  Bytes jpeg = encode_jpeg(8, 8, 3, Bytes(8 * 8 * 3, 50), 90);
  const std::uint8_t marker[] = {0xFF, 0xC4};
  const auto dht = std::search(jpeg.begin(), jpeg.end(), std::begin(marker), std::end(marker));
  ASSERT_NE(dht, jpeg.end());
  ASSERT_TRUE(decode(jpeg).image);
  std::fill(dht + 5, dht + 21, 0xFF);  // marker, length (2), class/id, then the 16 counts
  const Decoded d = decode(jpeg);
  EXPECT_FALSE(d.image);
  EXPECT_EQ(only_error(d).code, Code::ImageMalformed);
  EXPECT_NE(only_error(d).message.find("Huffman table claims 4080 codes"), std::string::npos)
      << only_error(d).message;
}

// --- Limits -------------------------------------------------------------------------------------

TEST(DecodeImage, RefusesHugeClaimedSizeFromTheHeader) {
  // A 57-byte file claiming 100000 x 100000 RGBA: 40 GB if anyone believed it.
  const Bytes bomb = make_png(ihdr(100000, 100000, 8, 6), {});
  const Decoded d = decode(bomb);
  EXPECT_FALSE(d.image);
  EXPECT_EQ(only_error(d).code, Code::ImageLimit);
  EXPECT_NE(only_error(d).message.find("100000 x 100000"), std::string::npos)
      << only_error(d).message;
}

TEST(DecodeImage, LimitsAreTheCallersAndEdgesAndAreaBothCount) {
  const Bytes png = encode_png(64, 32, 3, Bytes(64 * 32 * 3, 7));
  EXPECT_TRUE(decode(png, {.max_pixels = 2048, .max_edge = 64}).image);
  const Decoded edge = decode(png, {.max_pixels = 1 << 20, .max_edge = 63});
  EXPECT_FALSE(edge.image);
  EXPECT_EQ(only_error(edge).code, Code::ImageLimit);
  EXPECT_NE(only_error(edge).message.find("64 x 32"), std::string::npos);
  const Decoded area = decode(png, {.max_pixels = 2047, .max_edge = 64});
  EXPECT_FALSE(area.image);
  EXPECT_EQ(only_error(area).code, Code::ImageLimit);
  // The same limits hold for JPEG, whose size is in its frame header.
  const Bytes jpeg = encode_jpeg(64, 32, 3, Bytes(64 * 32 * 3, 7), 80);
  EXPECT_TRUE(decode(jpeg, {.max_pixels = 2048, .max_edge = 64}).image);
  EXPECT_EQ(only_error(decode(jpeg, {.max_pixels = 2047, .max_edge = 64})).code, Code::ImageLimit);
}

TEST(DecodeImage, RefusesFilesTooLongForStb) {
  // stb takes an int length. Reserve 2 GiB + 1 page without backing it: only the page holding
  // the header is ever touched.
  const std::size_t size = (std::size_t(1) << 31) + 4096;
  void* map = mmap(nullptr, size, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (map == MAP_FAILED) GTEST_SKIP() << "cannot reserve 2 GiB of address space";
  const Bytes png = encode_png(1, 1, 3, {1, 2, 3});
  std::memcpy(map, png.data(), png.size());
  Diagnostics diags;
  const auto image = decode_image(std::span(static_cast<const std::uint8_t*>(map), size), {}, {},
                                  "huge.png", diags);
  munmap(map, size);
  EXPECT_FALSE(image);
  ASSERT_EQ(diags.items().size(), 1u);
  EXPECT_EQ(diags.items()[0].code, Code::ImageLimit);
  EXPECT_NE(diags.items()[0].message.find("2147487744 bytes"), std::string::npos)
      << diags.items()[0].message;
}

TEST(DecodeImage, ZeroSizedImagesHitTheLimit) {
  const Bytes raw = {0, 1, 2, 3};
  for (const auto& [w, h] : {std::pair{0u, 1u}, std::pair{1u, 0u}}) {
    const Decoded d = decode(make_png(ihdr(w, h, 8, 2), zlib_stored(raw)));
    EXPECT_FALSE(d.image);
    EXPECT_EQ(only_error(d).code, Code::ImageLimit);
  }
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// Caps this process's address space at what it uses now plus `headroom` bytes.
void cap_address_space(std::uint64_t headroom) {
  std::ifstream status("/proc/self/status");
  std::string key;
  std::uint64_t kib = 0;
  while (status >> key) {
    if (key == "VmSize:") {
      status >> kib;
      break;
    }
  }
  const rlimit limit{kib * 1024 + headroom, kib * 1024 + headroom};
  if (kib == 0 || setrlimit(RLIMIT_AS, &limit) != 0) std::_Exit(3);
}

// A valid 16384 x 16384 PNG of 7 MB whose pixels would take 1 GiB, decoded in a child process
// whose address space can grow by only 256 MiB: refusing it by its header works there, and
// trying to decode it (limits lifted) runs out of memory, which is what the refusal spares.
// Running out of memory is E0402 (a limit of this machine), not E0401: the file is valid.
TEST(DecodeImageDeathTest, RefusalNeedsNoPixelMemory) {
  if (kSanitized) GTEST_SKIP() << "sanitizers reserve address space; RLIMIT_AS would break them";
  const std::uint32_t edge = 16384;
  const Bytes bomb =
      make_png(ihdr(edge, edge, 8, 6), zlib_zeros(std::uint64_t(edge) * (1 + edge * 4)));
  ASSERT_LT(bomb.size(), 8u << 20);
  const auto run = [&bomb](const ImageLimits& limits, Code expect) {
    cap_address_space(256u << 20);
    Diagnostics diags;
    const auto image = decode_image(bomb, limits, {}, "bomb", diags);
    const bool ok = !image && diags.items().size() == 1 && diags.items()[0].code == expect;
    std::_Exit(ok ? 0 : 1);
  };
  EXPECT_EXIT(run(ImageLimits{}, Code::ImageLimit), ::testing::ExitedWithCode(0), "");
  EXPECT_EXIT(run(ImageLimits{.max_pixels = 1ull << 30, .max_edge = edge}, Code::ImageLimit),
              ::testing::ExitedWithCode(0), "");
}

// --- Damaged input ------------------------------------------------------------------------------

// Every prefix of a file either fails with a format or damage error, or decodes to a
// well-formed image of the full size; none may crash (run under ASan to see reads too).
void check_prefixes(const Bytes& file, std::size_t must_fail_below, const char* what) {
  SCOPED_TRACE(what);
  const Decoded full = decode(file);
  ASSERT_TRUE(full.image);
  const std::size_t step = std::max<std::size_t>(1, file.size() / 400);
  std::vector<std::size_t> sizes;
  for (std::size_t n = 0; n < file.size(); n += (n < 64 ? 1 : step)) sizes.push_back(n);
  for (std::size_t cut = 1; cut <= 4 && cut < file.size(); ++cut) sizes.push_back(file.size() - cut);  // the trailer
  for (const std::size_t n : sizes) {
    const Decoded d = decode(Bytes(file.begin(), file.begin() + std::ptrdiff_t(n)));
    if (d.image) {
      EXPECT_GE(n, must_fail_below) << "a " << n << "-byte prefix decoded";
      EXPECT_EQ(d.image->width, full.image->width);
      EXPECT_EQ(d.image->rgba.size(), full.image->rgba.size());
      EXPECT_TRUE(d.diags.items().empty());
    } else {
      ASSERT_EQ(d.diags.items().size(), 1u) << n;
      const Code code = d.diags.items()[0].code;
      EXPECT_TRUE(code == Code::ImageFormat || code == Code::ImageMalformed)
          << n << ": " << d.diags.items()[0].message;
    }
  }
}

TEST(DecodeImage, TruncatedFilesNeverCrash) {
  DIORAMA_NEED_SHARED_ASSETS();
  Bytes rgba;
  for (int i = 0; i < 32 * 32; ++i)
    rgba.insert(rgba.end(), {std::uint8_t(i * 7), std::uint8_t(i / 3), std::uint8_t(i), 200});
  // No prefix decodes: a PNG is whole only with its IEND chunk and its CRC, and a JPEG only
  // with its EOI marker (stb decoded cut JPEGs, inventing the missing rows).
  const Bytes png = encode_png(32, 32, 4, rgba);
  check_prefixes(png, png.size(), "stb-written png");
  const Bytes jpeg = encode_jpeg(32, 32, 4, rgba, 75);
  check_prefixes(jpeg, jpeg.size(), "stb-written jpeg");
  if (!std::filesystem::is_directory(DIORAMA_SHARED_ASSETS)) GTEST_SKIP() << "no ../shared assets for the real files";
  const Bytes logo = read_file(shared("gltf/BoxTextured-glTF/CesiumLogoFlat.png"));
  check_prefixes(logo, logo.size(), "CesiumLogoFlat.png");
  const Bytes cyan = read_file(shared("gltf-validator/image/cyan.jpg"));
  check_prefixes(cyan, cyan.size(), "cyan.jpg");
  const Bytes uv = read_file(shared("gltf/MorphPrimitivesTest/glTF/uv_texture.jpg"));
  check_prefixes(uv, uv.size(), "uv.jpg");
}

TEST(DecodeImage, CorruptedBytesNeverCrash) {
  DIORAMA_NEED_SHARED_ASSETS();
  const Bytes jpeg = read_file(shared("gltf-validator/image/cyan.jpg"));
  const Bytes png = read_file(shared("gltf/BoxTextured-glTF/CesiumLogoFlat.png"));
  std::uint32_t state = 12345;
  const auto next = [&state] { return state = state * 1664525u + 1013904223u; };
  for (const Bytes* file : {&jpeg, &png}) {
    for (int round = 0; round < 300; ++round) {
      Bytes b = *file;
      for (int k = 0; k < 1 + round % 8; ++k)
        b[8 + next() % (b.size() - 8)] = std::uint8_t(next() >> 24);
      // A corrupted header may claim a large size; keep what stb would then decode small.
      const Decoded d = decode(b, {.max_pixels = 1 << 20, .max_edge = 4096});
      if (d.image) {
        EXPECT_EQ(d.image->rgba.size(), std::size_t(d.image->width) * d.image->height * 4);
      } else {
        EXPECT_EQ(d.diags.items().size(), 1u);
      }
    }
  }
}

// --- Transfer functions -------------------------------------------------------------------------

TEST(Srgb, TransferFunctions) {
  EXPECT_EQ(srgb_to_linear(0.0f), 0.0f);
  EXPECT_EQ(srgb_to_linear(1.0f), 1.0f);
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404, 1e-5);
  EXPECT_NEAR(srgb_to_linear(0.04045f), 0.04045 / 12.92, 1e-7);  // the linear segment
  EXPECT_NEAR(linear_to_srgb(0.5f), 0.73536, 1e-5);
  EXPECT_NEAR(linear_to_srgb(0.001f), 0.01292, 1e-7);
  EXPECT_EQ(linear_to_srgb(-1.0f), 0.0f);
  EXPECT_EQ(linear_to_srgb(2.0f), 1.0f);
  EXPECT_EQ(srgb_to_linear(std::nanf("")), 0.0f);
  for (int i = 0; i < 256; ++i) {
    const float back = linear_to_srgb(srgb_to_linear(float(i) / 255.0f)) * 255.0f;
    EXPECT_NEAR(back, float(i), 1e-3) << i;
  }
}

// --- Mip chains ---------------------------------------------------------------------------------

Image uniform(std::uint32_t w, std::uint32_t h, std::array<std::uint8_t, 4> texel) {
  Image img{w, h, {}};
  for (std::uint32_t i = 0; i < w * h; ++i)
    img.rgba.insert(img.rgba.end(), texel.begin(), texel.end());
  return img;
}

TEST(MipChain, LevelSizes) {
  const auto chain = build_mip_chain(uniform(256, 64, {1, 2, 3, 4}), true);
  ASSERT_EQ(chain.size(), pack::full_mip_count(256, 64));
  ASSERT_EQ(chain.size(), 9u);
  for (std::uint32_t i = 0; i < chain.size(); ++i) {
    EXPECT_EQ(chain[i].width, std::max(1u, 256u >> i));
    EXPECT_EQ(chain[i].height, std::max(1u, 64u >> i));
    EXPECT_EQ(chain[i].rgba.size(), std::size_t(chain[i].width) * chain[i].height * 4);
  }
  const auto odd = build_mip_chain(uniform(5, 3, {0, 0, 0, 0}), false);
  ASSERT_EQ(odd.size(), 3u);
  EXPECT_EQ(odd[1].width, 2u);
  EXPECT_EQ(odd[1].height, 1u);
  EXPECT_EQ(odd[2].width, 1u);
  EXPECT_EQ(build_mip_chain(uniform(1, 1, {9, 9, 9, 9}), true).size(), 1u);
  EXPECT_TRUE(build_mip_chain(Image{}, true).empty());
  EXPECT_TRUE(build_mip_chain(Image{2, 2, Bytes(3)}, true).empty());  // wrong byte count
}

TEST(MipChain, LevelZeroIsTheBaseAndUniformStaysUniform) {
  for (int v : {0, 1, 77, 128, 254, 255}) {
    const std::array<std::uint8_t, 4> texel = {std::uint8_t(v), std::uint8_t(255 - v), 13, 200};
    const Image base = uniform(12, 6, texel);
    for (bool srgb : {false, true}) {
      const auto chain = build_mip_chain(base, srgb);
      EXPECT_EQ(chain[0].rgba, base.rgba);
      for (const Image& level : chain)
        EXPECT_EQ(level.rgba, uniform(level.width, level.height, texel).rgba) << v;
    }
  }
}

TEST(MipChain, CheckerAveragesInLinearLight) {
  Image checker{8, 8, {}};
  for (std::uint32_t y = 0; y < 8; ++y)
    for (std::uint32_t x = 0; x < 8; ++x) {
      const std::uint8_t v = (x + y) % 2 ? 255 : 0;
      checker.rgba.insert(checker.rgba.end(), {v, v, v, std::uint8_t(255 - v)});
    }
  const auto srgb = build_mip_chain(checker, true);
  const auto lin = build_mip_chain(checker, false);
  for (std::size_t level = 1; level < srgb.size(); ++level) {
    for (std::size_t i = 0; i < srgb[level].rgba.size(); i += 4) {
      // linear 0.5 encodes to sRGB 0.7354 * 255 = 187.5 -> 188; averaging the codes gives 128.
      EXPECT_EQ(srgb[level].rgba[i], 188);
      EXPECT_EQ(srgb[level].rgba[i + 2], 188);
      EXPECT_EQ(srgb[level].rgba[i + 3], 128);  // alpha is always linear
      EXPECT_EQ(lin[level].rgba[i], 128);
      EXPECT_EQ(lin[level].rgba[i + 3], 128);
    }
  }
}

TEST(MipChain, OddEdgesClamp) {
  // A 1x4 column (linear): levels average pairs of rows; the single column clamps onto itself.
  Image col{1, 4, {}};
  for (std::uint8_t v : {0, 100, 200, 60}) col.rgba.insert(col.rgba.end(), {v, v, v, 255});
  const auto chain = build_mip_chain(col, false);
  ASSERT_EQ(chain.size(), 3u);
  EXPECT_EQ(chain[1].rgba, (Bytes{50, 50, 50, 255, 130, 130, 130, 255}));
  EXPECT_EQ(chain[2].rgba, (Bytes{90, 90, 90, 255}));

  // 3x3 -> 1x1 takes the top-left 2x2 block; the odd last row and column fall outside it.
  Image odd = uniform(3, 3, {40, 40, 40, 255});
  for (std::uint32_t i = 0; i < 3; ++i) {
    odd.rgba[(i * 3 + 2) * 4] = 250;
    odd.rgba[(2 * 3 + i) * 4] = 250;
  }
  const auto odd_chain = build_mip_chain(odd, false);
  ASSERT_EQ(odd_chain.size(), 2u);
  EXPECT_EQ(odd_chain[1].rgba, (Bytes{40, 40, 40, 255}));
}

// --- Equirectangular to cube --------------------------------------------------------------------

struct Dir {
  double x, y, z;
};

// The direction through texel centre (i, j) of `face`, from the OpenGL cube map table.
Dir face_dir(int face, std::uint32_t i, std::uint32_t j, std::uint32_t n) {
  const double s = (i + 0.5) / n * 2 - 1, t = (j + 0.5) / n * 2 - 1;
  const Dir d[6] = {{1, -t, -s}, {-1, -t, s}, {s, 1, t}, {s, -1, -t}, {s, -t, 1}, {-s, -t, -1}};
  const Dir r = d[face];
  const double len = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
  return {r.x / len, r.y / len, r.z / len};
}

// A panorama whose texels hold f(direction): the centre column looks down -z, the top row up.
template <class F>
Image panorama(std::uint32_t w, std::uint32_t h, F f) {
  Image img{w, h, {}};
  const double pi = std::numbers::pi;
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const double lon = ((x + 0.5) / w - 0.5) * 2 * pi, lat = (0.5 - (y + 0.5) / h) * pi;
      const Dir d{std::cos(lat) * std::sin(lon), std::sin(lat), -std::cos(lat) * std::cos(lon)};
      const std::array<std::uint8_t, 4> c = f(d);
      img.rgba.insert(img.rgba.end(), c.begin(), c.end());
    }
  return img;
}

std::array<std::uint8_t, 4> axis_colour(const Dir& d) {
  const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  if (ax >= ay && ax >= az) return d.x > 0 ? std::array<std::uint8_t, 4>{255, 0, 0, 255}
                                           : std::array<std::uint8_t, 4>{0, 255, 255, 255};
  if (ay >= az) return d.y > 0 ? std::array<std::uint8_t, 4>{0, 255, 0, 255}
                               : std::array<std::uint8_t, 4>{255, 0, 255, 255};
  return d.z > 0 ? std::array<std::uint8_t, 4>{0, 0, 255, 255}
                 : std::array<std::uint8_t, 4>{255, 255, 0, 255};
}

TEST(EquirectToCube, EachAxisLandsOnItsFace) {
  const Image pano = panorama(256, 128, axis_colour);
  const auto faces = equirect_to_cube(pano, 16, true);
  // Order +x, -x, +y, -y, +z, -z: red, cyan, green, magenta, blue, yellow.
  const std::array<std::array<std::uint8_t, 4>, 6> expect = {{{255, 0, 0, 255},
                                                              {0, 255, 255, 255},
                                                              {0, 255, 0, 255},
                                                              {255, 0, 255, 255},
                                                              {0, 0, 255, 255},
                                                              {255, 255, 0, 255}}};
  for (int f = 0; f < 6; ++f) {
    ASSERT_EQ(faces[f].width, 16u);
    ASSERT_EQ(faces[f].height, 16u);
    ASSERT_EQ(faces[f].rgba.size(), 16u * 16 * 4);
    for (std::uint32_t j = 5; j < 11; ++j)
      for (std::uint32_t i = 5; i < 11; ++i)
        for (int k = 0; k < 4; ++k)
          EXPECT_EQ(faces[f].rgba[(j * 16 + i) * 4 + k], expect[f][k]) << f << " " << i << "," << j;
  }
}

// Every texel of every face samples the panorama at its own direction: a smooth colour
// f(d) = 127.5 * (1 + d) checks face order, orientation within faces, the longitude wrap
// behind the viewer (+z) and the poles.
TEST(EquirectToCube, TexelsSampleTheirDirection) {
  const auto f = [](const Dir& d) {
    return std::array<std::uint8_t, 4>{std::uint8_t(std::lround(127.5 * (1 + d.x))),
                                       std::uint8_t(std::lround(127.5 * (1 + d.y))),
                                       std::uint8_t(std::lround(127.5 * (1 + d.z))), 255};
  };
  const Image pano = panorama(512, 256, f);
  const std::uint32_t n = 9;  // odd, so the centre texel looks straight along the axis
  const auto faces = equirect_to_cube(pano, n, false);
  for (int face = 0; face < 6; ++face)
    for (std::uint32_t j = 0; j < n; ++j)
      for (std::uint32_t i = 0; i < n; ++i) {
        const auto want = f(face_dir(face, i, j, n));
        const std::uint8_t* got = &faces[face].rgba[(j * n + i) * 4];
        for (int k = 0; k < 4; ++k)
          EXPECT_NEAR(got[k], want[k], 3) << "face " << face << " texel " << i << "," << j;
      }
  // The centres exactly: +x centre is (255, 128, 128) and so on.
  const std::uint32_t c = (n / 2 * n + n / 2) * 4;
  EXPECT_NEAR(faces[0].rgba[c + 0], 255, 1);
  EXPECT_NEAR(faces[1].rgba[c + 0], 0, 1);
  EXPECT_NEAR(faces[2].rgba[c + 1], 255, 2);  // the pole row is half a texel from the pole
  EXPECT_NEAR(faces[3].rgba[c + 1], 0, 2);
  EXPECT_NEAR(faces[4].rgba[c + 2], 255, 1);
  EXPECT_NEAR(faces[5].rgba[c + 2], 0, 1);
}

TEST(EquirectToCube, FiltersInLinearLightWhenSrgb) {
  // Black left half, white right half: the -z face's single texel looks at the seam between
  // them, halfway between the two texels.
  Image pano{2, 2, {0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0, 255, 255, 255, 255, 0}};
  const auto srgb = equirect_to_cube(pano, 1, true);
  const auto lin = equirect_to_cube(pano, 1, false);
  EXPECT_EQ(srgb[5].rgba, (Bytes{188, 188, 188, 128}));
  EXPECT_EQ(lin[5].rgba, (Bytes{128, 128, 128, 128}));
}

TEST(EquirectToCube, WrapsInLongitudeBehindTheViewer) {
  // The +z face's centre looks at the panorama's left/right edge: it must blend the last
  // column (white) with the first (black), not clamp to either.
  Image pano{4, 1, {0, 0, 0, 255, 90, 90, 90, 255, 90, 90, 90, 255, 255, 255, 255, 255}};
  const auto faces = equirect_to_cube(pano, 1, false);
  EXPECT_EQ(faces[4].rgba, (Bytes{128, 128, 128, 255}));
  EXPECT_EQ(faces[5].rgba, (Bytes{90, 90, 90, 255}));  // -z looks at the centre
}

// The project's sky (scenes/assets, made by tools/make_scene_assets) comes as six faces and
// as a panorama of the same sky: resampling the panorama must give the faces, which ties the
// tool's face convention to equirect_to_cube's.
TEST(EquirectToCube, ProjectSkyPanoramaMatchesItsFaces) {
  const std::filesystem::path dir = std::filesystem::path(DIORAMA_SOURCE_DIR) / "scenes/assets";
  const Decoded pano = decode(read_file(dir / "sky_equirect.png"));
  ASSERT_TRUE(pano.image);
  ASSERT_EQ(pano.image->width, 256u);
  ASSERT_EQ(pano.image->height, 128u);
  const auto faces = equirect_to_cube(*pano.image, 128, true);
  const char* names[6] = {"sky_px.png", "sky_nx.png", "sky_py.png",
                          "sky_ny.png", "sky_pz.png", "sky_nz.png"};
  for (int f = 0; f < 6; ++f) {
    SCOPED_TRACE(names[f]);
    const Decoded face = decode(read_file(dir / names[f]));
    ASSERT_TRUE(face.image);
    ASSERT_EQ(face.image->width, 128u);
    ASSERT_EQ(face.image->height, 128u);
    // Resampling softens the sun and the clouds' edges, which costs under one level on
    // average; a face from another direction is off by 7 to 55.
    double sum = 0;
    for (std::size_t i = 0; i < face.image->rgba.size(); ++i)
      sum += std::abs(int(face.image->rgba[i]) - int(faces[f].rgba[i]));
    EXPECT_LT(sum / double(face.image->rgba.size()), 1.5);
  }
}

TEST(EquirectToCube, DegenerateInput) {
  const auto none = equirect_to_cube(uniform(4, 2, {1, 2, 3, 4}), 0, true);
  for (const Image& f : none) EXPECT_TRUE(f.rgba.empty());
  const auto one = equirect_to_cube(uniform(1, 1, {10, 20, 30, 40}), 3, true);
  for (const Image& f : one) EXPECT_EQ(f.rgba, uniform(3, 3, {10, 20, 30, 40}).rgba);
}

}  // namespace
}  // namespace diorama
