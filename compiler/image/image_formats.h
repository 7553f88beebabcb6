// The image formats that model files bring with them: BMP and PCX (Quake 2 skins) and TGA
// (Quake 3 skins). Internal to diorama_image: decode_image (compiler/image/image.h) recognises them,
// checks the size a header claims against the limits, then calls the decoder here.
//
// PCX is decoded by our own code (compiler/image/image_pcx.cpp; Debian packages no PCX library
// that is not a whole toolkit). BMP and TGA go through Debian's stb_image after our own
// checks of everything stb would otherwise trust (compiler/image/image_bmp_tga.cpp): stb reads
// pixels past the end of a short file as zeros or leaves them uninitialised, and looks up
// palette entries it never read, so every size, offset and index is checked here first.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "compiler/image/image.h"

namespace diorama::image_io {

struct Claimed {
  std::uint64_t width = 0, height = 0;
};

// Whether the leading bytes are those of the format (a signature, or for TGA, which has
// none, a header whose every field holds a value the format allows).
bool looks_like_bmp(std::span<const std::uint8_t> bytes);
bool looks_like_pcx(std::span<const std::uint8_t> bytes);
bool looks_like_tga(std::span<const std::uint8_t> bytes);

// The size the header claims, or nullopt when the header is cut short (the decoder then
// says so).
std::optional<Claimed> bmp_size(std::span<const std::uint8_t> bytes);
std::optional<Claimed> pcx_size(std::span<const std::uint8_t> bytes);
std::optional<Claimed> tga_size(std::span<const std::uint8_t> bytes);

// A decoded image, or why the file is refused (a phrase that completes "... is a damaged or
// unsupported BMP file: "). Callers have checked the claimed size against their limits;
// `max_pixels` is checked again so a decoder never allocates more on its own account.
struct Outcome {
  std::optional<Image> image;
  std::string error;
};
Outcome decode_bmp(std::span<const std::uint8_t> bytes, std::uint64_t max_pixels);
Outcome decode_pcx(std::span<const std::uint8_t> bytes, std::uint64_t max_pixels);
Outcome decode_tga(std::span<const std::uint8_t> bytes, std::uint64_t max_pixels);

}  // namespace diorama::image_io
