// Reading and writing the PNG files diorama-diff compares and produces, through stb_image and
// stb_image_write (Debian's libstb provides both implementations; none is compiled here).
//
// Decoding keeps the file's channel count and accepts 8-bit PNGs only: 16-bit files are refused
// rather than quietly rounded to 8 bits, which could hide the very differences being looked for.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "diff/diff_error.h"
#include "diff/image.h"

namespace diorama::diff {

// Caps on what is decoded, checked from the PNG header before any pixel memory is allocated, so
// a hostile or damaged header cannot make the tool allocate gigabytes.
struct DecodeLimits {
  int max_side = 16384;                     // per side, in pixels
  std::int64_t max_pixels = std::int64_t{1} << 28;  // width * height
};

// Decodes PNG bytes. `name` is the file the bytes came from; every error is DiffCode::ImageRead
// with `where` = name, and says what was found: not a PNG (with what it looks like when that is
// recognisable), a file cut short (it must end with the IEND chunk), a size over `limits`, a
// 16-bit PNG, or stb's own reason for rejecting damaged data. On success the Image is valid().
// stb does not check chunk CRCs, so damage inside compressed pixel data may decode to wrong
// pixels rather than fail; that shows up as a difference, never as an out-of-bounds read.
Result<Image> decode_png(std::span<const std::uint8_t> bytes, const std::string& name,
                         const DecodeLimits& limits = {});

// Reads the whole file and decodes it. A missing or unreadable file is DiffCode::ImageRead with
// `where` = the path and the system's reason in the message. Files larger than 1 GiB are refused
// before reading (no PNG within the default limits needs that much).
Result<Image> read_png(const std::filesystem::path& path, const DecodeLimits& limits = {});

// The image as PNG bytes with stb_image_write's default settings, so equal images give equal
// bytes on every run. Returns an empty vector when `image` is not valid() or stb fails (out of
// memory); a PNG is never empty, so the two cannot be confused.
std::vector<std::uint8_t> encode_png(const Image& image);

// Encodes and writes `image` to `path` atomically (common/atomic_write.h): readers see the old
// file or the whole new one. Errors are DiffCode::Output with `where` = the path.
Status write_png(const std::filesystem::path& path, const Image& image);

}  // namespace diorama::diff
