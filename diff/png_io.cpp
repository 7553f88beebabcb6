#include "diff/png_io.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <climits>
#include <cstring>
#include <memory>
#include <new>

#include "common/atomic_write.h"
#include "common/read_file.h"

namespace diorama::diff {
namespace {

constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
// Every PNG ends with an empty IEND chunk: length 0, type, CRC. stb stops at IEND but tolerates
// some files that stop short of it, so the trailer is what proves the file arrived whole.
constexpr std::uint8_t kIendChunk[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};

constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{1} << 30;

bool has_prefix(std::span<const std::uint8_t> bytes, std::span<const std::uint8_t> prefix) {
  return bytes.size() >= prefix.size() && std::equal(prefix.begin(), prefix.end(), bytes.begin());
}

bool has_text(std::span<const std::uint8_t> bytes, std::size_t offset, std::string_view text) {
  return bytes.size() >= offset + text.size() &&
         std::memcmp(bytes.data() + offset, text.data(), text.size()) == 0;
}

// What non-PNG bytes look like, for the error message: the usual suspects by their magic.
std::string describe_non_png(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return "the file is empty";
  const std::size_t n = std::min<std::size_t>(bytes.size(), sizeof kPngSignature);
  if (bytes.size() < sizeof kPngSignature && std::memcmp(bytes.data(), kPngSignature, n) == 0)
    return "the file stops inside the PNG signature, after " + std::to_string(bytes.size()) + " bytes";
  if (has_text(bytes, 1, "PNG")) return "the PNG signature is damaged";
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF)
    return "the file is a JPEG image";
  if (has_text(bytes, 0, "GIF87a") || has_text(bytes, 0, "GIF89a")) return "the file is a GIF image";
  if (has_text(bytes, 0, "BM")) return "the file is a BMP image";
  if (has_text(bytes, 0, "RIFF") && has_text(bytes, 8, "WEBP")) return "the file is a WebP image";
  if (has_text(bytes, 0, "qoif")) return "the file is a QOI image";
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (std::size_t i = 0; i < n; ++i) {
    if (i) hex += ' ';
    hex += kHex[bytes[i] >> 4];
    hex += kHex[bytes[i] & 15];
  }
  return "the file does not start with the PNG signature (it starts with " + hex + ")";
}

DiffError read_error(const std::string& name, std::string message) {
  return {DiffCode::ImageRead, name, std::move(message)};
}

std::string stb_reason() {
  const char* r = stbi_failure_reason();
  return r ? r : "unknown reason";
}

struct StbFree {
  void operator()(stbi_uc* p) const { stbi_image_free(p); }
};

}  // namespace

Result<Image> decode_png(std::span<const std::uint8_t> bytes, const std::string& name,
                         const DecodeLimits& limits) {
  if (!has_prefix(bytes, kPngSignature)) return read_error(name, "not a PNG: " + describe_non_png(bytes));
  if (!has_prefix(bytes.last(std::min(bytes.size(), sizeof kIendChunk)), kIendChunk))
    return read_error(name, "the PNG is truncated: it does not end with the IEND chunk");
  if (bytes.size() > static_cast<std::size_t>(INT_MAX))
    return read_error(name, "the file is too large to decode (" + std::to_string(bytes.size()) + " bytes)");
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int len = static_cast<int>(bytes.size());

  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(data, len, &w, &h, &comp))
    return read_error(name, "the PNG header cannot be read (" + stb_reason() + ")");
  if (w <= 0 || h <= 0) return read_error(name, "the PNG header gives an empty image");
  if (w > limits.max_side || h > limits.max_side)
    return read_error(name, "the image is " + std::to_string(w) + "x" + std::to_string(h) +
                                ", larger than the limit of " + std::to_string(limits.max_side) +
                                " pixels per side");
  if (static_cast<std::int64_t>(w) * h > limits.max_pixels)
    return read_error(name, "the image is " + std::to_string(w) + "x" + std::to_string(h) + ", more than " +
                                std::to_string(limits.max_pixels) + " pixels");
  if (stbi_is_16_bit_from_memory(data, len))
    return read_error(name, "the PNG has 16 bits per channel; only 8-bit PNGs are compared");

  int dw = 0, dh = 0, dcomp = 0;
  const std::unique_ptr<stbi_uc, StbFree> pixels(stbi_load_from_memory(data, len, &dw, &dh, &dcomp, 0));
  if (!pixels) return read_error(name, "the PNG data cannot be decoded (" + stb_reason() + ")");
  // stb reports the same header twice; checking keeps a disagreement from becoming an overrun.
  if (dw != w || dh != h || dcomp != comp || comp < 1 || comp > 4)
    return read_error(name, "the PNG decoded to an unexpected shape");

  Image image;
  image.width = w;
  image.height = h;
  image.channels = comp;
  const std::size_t size = image.pixel_count() * static_cast<std::size_t>(comp);
  image.pixels.assign(pixels.get(), pixels.get() + size);
  return image;
}

Result<Image> read_png(const std::filesystem::path& path, const DecodeLimits& limits) {
  const std::string name = path.string();
  auto read = read_whole_file(path, kMaxFileBytes);
  if (auto* f = std::get_if<ReadFileFailure>(&read)) return read_error(name, describe(*f, kMaxFileBytes));
  const auto& bytes = std::get<std::vector<std::uint8_t>>(read);
  return decode_png(bytes, name, limits);
}

std::vector<std::uint8_t> encode_png(const Image& image) {
  if (!image.valid()) return {};
  struct Sink {
    std::vector<std::uint8_t> bytes;
    bool failed = false;
  } sink;
  // The callback runs inside C code, so it must not throw; a failed append is remembered.
  auto append = [](void* context, void* data, int size) {
    auto* s = static_cast<Sink*>(context);
    if (s->failed || size <= 0) return;
    try {
      const auto* p = static_cast<const std::uint8_t*>(data);
      s->bytes.insert(s->bytes.end(), p, p + size);
    } catch (const std::bad_alloc&) {
      s->failed = true;
    }
  };
  const int ok = stbi_write_png_to_func(append, &sink, image.width, image.height, image.channels,
                                        image.pixels.data(), image.width * image.channels);
  if (!ok || sink.failed) return {};
  return std::move(sink.bytes);
}

Status write_png(const std::filesystem::path& path, const Image& image) {
  const std::vector<std::uint8_t> bytes = encode_png(image);
  if (bytes.empty()) return DiffError{DiffCode::Output, path.string(), "cannot encode the image as PNG"};
  if (auto failure = write_file_atomically(path, bytes))
    return DiffError{DiffCode::Output, path.string(), *failure};
  return Ok{};
}

}  // namespace diorama::diff
