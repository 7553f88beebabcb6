// The import cache's on-disk entries: a checked header and a payload that holds an imported
// model (with the files its import read and the diagnostics it reported) or decoded,
// mipmapped images. The reader treats every entry as untrusted input: each count, size and
// index is checked against what remains and against the model's own arrays, so a corrupt,
// truncated, foreign or other-version entry is refused with a reason and never becomes a
// model that could bake into a wrong pack or make the bake stage read out of bounds.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "compiler/base/diagnostics.h"
#include "compiler/image/image.h"
#include "compiler/import/import.h"

namespace diorama::cache {

// Bump kEntryFormat when the byte layout below changes, kImporterRevision when an importer's
// output changes without a project version change: either makes every old entry a miss (their
// keys include both, and the header repeats them).
inline constexpr std::uint32_t kEntryFormat = 1;
inline constexpr std::uint32_t kImporterRevision = 1;
// The project version (CMake's) and the two revisions: what an entry's header must repeat.
std::string compiler_version();

using Key = std::array<std::uint8_t, 16>;  // XXH3-128, big-endian bytes
std::string key_hex(const Key& key);

enum class EntryKind : std::uint32_t { Model = 1, Images = 2 };

// Header: magic "DIORCACH", format, kind, key, payload size, payload XXH3-128, the compiler
// version (length-prefixed), then the payload.
std::vector<std::uint8_t> seal_entry(EntryKind kind, const Key& key, std::span<const std::uint8_t> payload);
// The payload of a well-formed entry of `kind` and `key` made by this compiler version, or a
// sentence saying why the entry is refused.
std::variant<std::span<const std::uint8_t>, std::string> open_entry(std::span<const std::uint8_t> entry,
                                                                    EntryKind kind, const Key& key);

// One file the import read besides the model file itself: where, relative to the model's
// folder, and its content then.
struct Dependency {
  std::string path;  // generic form, relative to the model file's folder
  std::uint64_t size = 0;
  std::string xxh3_128;  // 32 lowercase hex digits
};

// A diagnostic the import reported, replayed on a hit. `at_context` marks one reported at the
// place in the scene that named the model: it is re-pointed at the current scene's place.
struct StoredDiagnostic {
  Severity severity = Severity::Warning;
  Code code = Code::Internal;
  bool at_context = false;
  SourceLoc loc;
  std::string message;
};

struct ModelEntry {
  std::vector<Dependency> dependencies;
  std::vector<std::string> absent;  // names looked for and not found (relative, generic form)
  std::vector<StoredDiagnostic> diagnostics;
  ImportedModel model;
};

std::vector<std::uint8_t> write_model_entry(const ModelEntry& entry);
std::variant<ModelEntry, std::string> read_model_entry(std::span<const std::uint8_t> payload);

// Images: a list of mip chains (one for a texture, six for a sky's cube faces).
using ImageChains = std::vector<std::vector<Image>>;
std::vector<std::uint8_t> write_images_entry(const ImageChains& chains);
std::variant<ImageChains, std::string> read_images_entry(std::span<const std::uint8_t> payload);

// Why `model` could not have come from an importer (an index out of range, a stream of the
// wrong length), or nullopt when it is consistent.
std::optional<std::string> check_model(const ImportedModel& model);

}  // namespace diorama::cache
