// Image decoding and baking: PNG and JPEG, and the BMP, PCX and TGA images that model files
// (MD2, MD3) use as skins, recognised by their leading bytes (never by file name), with
// dimensions read and capped before any pixel is decoded.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "compiler/base/diagnostics.h"

namespace diorama {

enum class ImageFormat { Png, Jpeg, Unknown, Bmp, Pcx, Tga };

// Looks only at the leading bytes, for PNG and JPEG alone (the formats glTF allows): never
// returns Bmp, Pcx or Tga.
ImageFormat sniff_image(std::span<const std::uint8_t> bytes);
// Every format decode_image reads. TGA has no signature: a header whose every field holds a
// value TGA allows is taken as one.
ImageFormat sniff_any_image(std::span<const std::uint8_t> bytes);

struct ImageLimits {
  std::uint64_t max_pixels = 64ull << 20;  // 64 Mpx: 256 MiB of RGBA8
  std::uint32_t max_edge = 16384;          // pack::kMaxTextureSize
};

// An 8-bit RGBA image, rows top to bottom.
struct Image {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4
};

// Decodes `bytes` into RGBA8. `what` names the image in messages (e.g. "texture 'wood'
// (wood.png)"); errors are reported at `at`.
std::optional<Image> decode_image(std::span<const std::uint8_t> bytes, const ImageLimits& limits,
                                  const SourceLoc& at, std::string_view what, Diagnostics& diags);

// The full mip chain of `base` down to 1x1, level 0 first (a copy of `base`). Each level is a
// 2x2 box filter of the one above (odd edges clamp), done in linear light: sRGB texels are
// decoded to linear before averaging and encoded again after, so mips do not darken.
// Alpha is always linear.
std::vector<Image> build_mip_chain(const Image& base, bool srgb);

// Resamples an equirectangular (longitude-latitude) panorama into six square cube faces in
// the order +x, -x, +y, -y, +z, -z, using the OpenGL cube map face orientation. Filtering is
// bilinear, in linear light when `srgb`.
std::array<Image, 6> equirect_to_cube(const Image& panorama, std::uint32_t face_size, bool srgb);

// sRGB transfer functions on [0, 1].
float srgb_to_linear(float c);
float linear_to_srgb(float c);

}  // namespace diorama
