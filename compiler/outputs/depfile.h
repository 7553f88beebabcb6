// -MD -MF FILE: the depfile that tells a build system which files a pack was made from, in the
// Makefile syntax GCC writes and that GNU Make includes and Ninja reads (`deps = gcc`), and the
// one place that writes the pack and its depfile together, so that neither is left changed
// when the other cannot be written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "compiler/base/diagnostics.h"
#include "compiler/base/paths.h"

namespace diorama {

// One path as a Make rule's target or prerequisite, escaped as GCC's -MD escapes it (libcpp's
// mkdeps.cc): a space or tab gets a backslash, and the backslashes right before it are
// doubled (GNU Make reads 2N+1 backslashes and a space as N backslashes and a space); '#'
// becomes "\#"; '$' becomes "$$". One addition to GCC: ':' becomes "\:", which GNU Make and
// Ninja (1.10 and later) read as a colon; unescaped, a colon in a prerequisite makes GNU Make
// stop ("target pattern contains no '%'"). Returns nullopt for a path holding a newline or a
// NUL, which neither tool can read back from a depfile.
std::optional<std::string> escape_make_path(std::string_view path);

// The depfile's text: "target: dep dep \" with continuation lines of one prerequisite each,
// ending in a newline; deduplicated in first-seen order. Returns nullopt, and sets
// `*unwritable` to the offending path when given, if any path cannot be escaped.
std::optional<std::string> depfile_text(const std::filesystem::path& target,
                                        std::span<const std::filesystem::path> prerequisites,
                                        std::filesystem::path* unwritable = nullptr);

// Writes the pack `bytes` to `pack` and, when `depfile` is not empty, the depfile naming
// `pack` as target (as written here, the path the build system gave) and every file in
// `inputs` as prerequisites (their canonical paths), both atomically.
//
// Both files are first written in full to unnamed temporaries in their folders and the
// pack's is flushed to disk; only then is the depfile renamed over its target, and then the
// pack. Every way the depfile can fail (a missing or read-only folder, a directory in its
// place, a full disk, a path it cannot express) therefore happens before the pack changes:
// E0503 and nothing written. Should the pack's own rename fail after that (E0500), the new
// depfile stands beside the old pack, which is harmless: the compile fails, and a build
// system reruns a failed command whatever its depfile says. The depfile is refused (E0502)
// when it is one of the inputs, or the pack itself.
bool write_pack_and_depfile(const std::filesystem::path& pack, std::span<const std::uint8_t> bytes,
                            const std::filesystem::path& depfile, const InputFiles& inputs, Diagnostics& diags);

}  // namespace diorama
