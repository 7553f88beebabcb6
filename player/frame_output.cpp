#include "player/frame_output.h"

// stb_image_write's implementation comes compiled in Debian's libstb (linked through pkg-config).
#include <stb/stb_image_write.h>

#include <algorithm>
#include <climits>
#include <cstring>

#include "common/atomic_write.h"

namespace diorama::play {
namespace {

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

bool frame_is_valid(const Frame& f) {
  if (f.width <= 0 || f.height <= 0) return false;
  // stb_image_write indexes with int: the filtered image (one filter byte per row) must fit.
  const auto w = static_cast<std::uint64_t>(f.width);
  const auto h = static_cast<std::uint64_t>(f.height);
  if ((w * 3 + 1) * h > static_cast<std::uint64_t>(INT_MAX)) return false;
  return f.rgba.size() == w * h * 4;
}

// One integer field of a sequence pattern: where it starts and ends in the pattern, and how
// printf would pad it.
struct Field {
  std::size_t begin = 0;
  std::size_t end = 0;  // one past the 'd'
  int width = 0;
  bool zero_pad = false;
};

constexpr int kMaxFieldWidth = 20;  // wider than any int64; more is surely a typo

// Scans the pattern; a non-empty string is the reason it is refused.
std::string scan_pattern(const std::string& pattern, Field& field) {
  int fields = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') continue;
    const std::size_t start = i++;
    if (i < pattern.size() && pattern[i] == '%') continue;
    Field f;
    f.begin = start;
    if (i < pattern.size() && pattern[i] == '0') {
      f.zero_pad = true;
      ++i;
    }
    const std::size_t digits = i;
    while (i < pattern.size() && pattern[i] >= '0' && pattern[i] <= '9' && i - digits < 3) {
      f.width = f.width * 10 + (pattern[i] - '0');
      ++i;
    }
    const bool width_ok = f.width <= kMaxFieldWidth && (i > digits || !f.zero_pad);
    if (i >= pattern.size() || pattern[i] != 'd' || !width_ok) {
      const std::size_t shown = std::min(pattern.size(), i + 1);
      return "the field '" + pattern.substr(start, shown - start) +
             "' is not one of %d, %Nd or %0Nd (N from 1 to " + std::to_string(kMaxFieldWidth) +
             "; %% for a literal %)";
    }
    f.end = i + 1;
    field = f;
    ++fields;
  }
  if (fields == 0) return "it has no %d, %4d or %04d field for the frame number";
  if (fields > 1) return "it has " + std::to_string(fields) + " frame number fields, expected exactly one";
  return {};
}

// The literal text of a pattern piece: %% becomes %.
std::string unescape(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '%' && i + 1 < s.size() && s[i + 1] == '%') ++i;
  }
  return out;
}

}  // namespace

// Compression: stb_image_write's level and filter choice are process-wide mutable globals
// (stbi_write_png_compression_level, stbi_write_force_png_filter); they are left at their
// defaults and never written, so the bytes depend on the pixels alone.
std::vector<std::uint8_t> encode_png(const Frame& frame) {
  if (!frame_is_valid(frame)) return {};
  const auto w = static_cast<std::size_t>(frame.width);
  const auto h = static_cast<std::size_t>(frame.height);
  std::vector<std::uint8_t> rgb(w * h * 3);
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint8_t* src = frame.rgba.data() + (h - 1 - y) * w * 4;  // GL rows are bottom-up
    std::uint8_t* dst = rgb.data() + y * w * 3;
    for (std::size_t x = 0; x < w; ++x) {
      dst[x * 3 + 0] = src[x * 4 + 0];
      dst[x * 3 + 1] = src[x * 4 + 1];
      dst[x * 3 + 2] = src[x * 4 + 2];
    }
  }
  std::vector<std::uint8_t> png;
  if (!stbi_write_png_to_func(append_bytes, &png, frame.width, frame.height, 3, rgb.data(), frame.width * 3)) {
    return {};
  }
  return png;
}

Status write_png(const std::string& path, const Frame& frame) {
  if (!frame_is_valid(frame)) {
    return PlayError{PlayCode::Output, path,
                     "cannot encode a " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                         " frame of " + std::to_string(frame.rgba.size()) + " bytes as PNG"};
  }
  const auto png = encode_png(frame);
  if (png.empty()) return PlayError{PlayCode::Output, path, "PNG encoding failed (out of memory)"};
  if (auto failure = write_file_atomically(path, png)) return PlayError{PlayCode::Output, path, *failure};
  return Ok{};
}

Status check_sequence_pattern(const std::string& pattern) {
  Field field;
  const std::string problem = scan_pattern(pattern, field);
  if (problem.empty()) return Ok{};
  return PlayError{PlayCode::Usage, pattern,
                   "expected a file name pattern with one frame number field such as 'frame_%04d.png', got '" +
                       pattern + "': " + problem};
}

std::string sequence_path(const std::string& pattern, std::int64_t frame) {
  Field field;
  if (!scan_pattern(pattern, field).empty()) return pattern;  // contract broken; never reached by the player
  std::string number = std::to_string(frame);
  if (static_cast<int>(number.size()) < field.width) {
    number.insert(0, static_cast<std::size_t>(field.width) - number.size(), field.zero_pad ? '0' : ' ');
  }
  return unescape(std::string_view(pattern).substr(0, field.begin)) + number +
         unescape(std::string_view(pattern).substr(field.end));
}

}  // namespace diorama::play
