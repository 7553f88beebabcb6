// Writing a whole output file so that readers only ever see the old file or the complete new
// one: a temporary file in the same folder, flushed, then renamed over the target. Shared by
// the three programs, whose outputs (packs, frames, diff images) must never be half-written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

namespace diorama {

// Returns std::nullopt on success, else a sentence saying what failed (no path prefix: the
// caller names the target). On failure the target is untouched and no temporary file is left.
std::optional<std::string> write_file_atomically(const std::filesystem::path& target,
                                                 std::span<const std::uint8_t> bytes);

}  // namespace diorama
