// Writing rendered frames: PNG encoding of a bottom-up RGBA8 readback and file names for
// numbered sequences.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "player/frame.h"
#include "player/play_error.h"

namespace diorama::play {

// PNG bytes of the frame, top row first, RGB (alpha dropped: frames are opaque). The
// encoding is deterministic: the same pixels give the same bytes.
std::vector<std::uint8_t> encode_png(const Frame& frame);

// Encodes and writes atomically; an error names `path`.
Status write_png(const std::string& path, const Frame& frame);

// Checks that `path` ends in ".png" (in any case), the only image format the player writes;
// else a PlayCode::Usage error naming `path` and the extension it has.
Status check_png_path(const std::string& path);

// Checks that `pattern` has exactly one printf-style integer field (%d, %4d, %04d; %% is a
// literal percent) and nothing else printf would interpret.
Status check_sequence_pattern(const std::string& pattern);

// The pattern with its field replaced by `frame`; the pattern must have passed the check.
std::string sequence_path(const std::string& pattern, std::int64_t frame);

}  // namespace diorama::play
