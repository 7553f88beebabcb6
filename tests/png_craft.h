// Hand-built PNG files for the decoder's tests: chunks with correct or deliberately wrong CRCs,
// zlib streams with correct or wrong Adler-32 checksums, in any chunk order. zlib does the
// compression and the checksums, so only the mistakes are hand-made.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <string>
#include <vector>

namespace diorama::testing::png {

using Bytes = std::vector<std::uint8_t>;

inline const Bytes kSignature = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};

inline void put_be32(Bytes& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

struct Chunk {
  std::string type;  // four letters
  Bytes data;
  bool bad_crc = false;  // write the CRC with its low bit flipped
};

inline Bytes chunk_bytes(const Chunk& c) {
  // Sized once and filled by index: GCC 12's -Wstringop-overflow misreads chained inserts.
  const std::size_t n = c.data.size();
  Bytes out(12 + n);
  for (int i = 0; i < 4; ++i) out[std::size_t(i)] = static_cast<std::uint8_t>(n >> (24 - 8 * i));
  for (std::size_t i = 0; i < 4; ++i) out[4 + i] = static_cast<std::uint8_t>(c.type[i]);
  for (std::size_t i = 0; i < n; ++i) out[8 + i] = c.data[i];
  std::uint32_t crc = static_cast<std::uint32_t>(::crc32(0L, out.data() + 4, static_cast<uInt>(4 + n)));
  if (c.bad_crc) crc ^= 1u;
  for (int i = 0; i < 4; ++i) out[8 + n + std::size_t(i)] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
  return out;
}

inline Bytes file(const std::vector<Chunk>& chunks) {
  Bytes out = kSignature;
  for (const Chunk& c : chunks) {
    const Bytes b = chunk_bytes(c);
    const std::size_t at = out.size();
    out.resize(at + b.size());
    for (std::size_t i = 0; i < b.size(); ++i) out[at + i] = b[i];
  }
  return out;
}

inline Bytes ihdr(std::uint32_t w, std::uint32_t h, std::uint8_t depth, std::uint8_t colour_type,
                  std::uint8_t interlace = 0) {
  Bytes d;
  put_be32(d, w);
  put_be32(d, h);
  d.insert(d.end(), {depth, colour_type, 0, 0, interlace});
  return d;
}

// `raw` (filtered scanlines, each with its filter byte) compressed by zlib; with
// `bad_adler` the stream's final checksum has one bit flipped.
inline Bytes zlib(const Bytes& raw, bool bad_adler = false) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  Bytes z(size);
  if (compress2(z.data(), &size, raw.data(), static_cast<uLong>(raw.size()), 9) != Z_OK) return {};
  z.resize(size);
  if (bad_adler) z.back() ^= 1u;
  return z;
}

// Scanlines of `rows` rows of `row_bytes` bytes each, filter type 0, every byte `value`.
inline Bytes uniform_rows(std::uint32_t rows, std::uint32_t row_bytes, std::uint8_t value) {
  Bytes raw;
  for (std::uint32_t y = 0; y < rows; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), row_bytes, value);
  }
  return raw;
}

// A well-formed 4x2 8-bit palette PNG with a 3-entry palette (red, green, blue), every pixel
// using index `index` (valid for 0..2). The base every palette mutation starts from.
inline std::vector<Chunk> palette_chunks(std::uint8_t index) {
  return {{"IHDR", ihdr(4, 2, 8, 3)},
          {"PLTE", {255, 0, 0, 0, 255, 0, 0, 0, 255}},
          {"IDAT", zlib(uniform_rows(2, 4, index))},
          {"IEND", {}}};
}

// A well-formed 3x2 8-bit RGB PNG, every pixel (10, 20, 30).
inline std::vector<Chunk> rgb_chunks() {
  Bytes raw;
  for (int y = 0; y < 2; ++y) {
    raw.push_back(0);
    for (int x = 0; x < 3; ++x) raw.insert(raw.end(), {10, 20, 30});
  }
  return {{"IHDR", ihdr(3, 2, 8, 2)}, {"IDAT", zlib(raw)}, {"IEND", {}}};
}

}  // namespace diorama::testing::png
