// `diorama-compile --diff OLD NEW`: what changed between two verified packs, for reviewing a
// change in CI. Records are compared field by field through pack::visit_fields, so a field
// added to the format is diffed without code here; what this file knows per record is only
// which fields are references (shown as the referent's name or content hash, not as an index
// that shifts when something before it is added) and which are ranges or blob offsets (shown
// as the records or bytes they select).
//
// Matching: the records of a section are matched by name when every name in that section is
// unique in both packs, else by index; meshes (which have no names) by the XXH3-64 of their
// stored streams and indices, and textures without unique names by the XXH3-64 of their
// texels, so a pack whose content is only re-ordered reports no change. Each section says how
// it was matched.
//
// Values are written as JSON text in both outputs: numbers as the shortest text that reads
// back as the same float, arrays as [a, b], names and enumerations as "strings", a missing
// reference (kNone) as null.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pack/pack_contents.h"

namespace diorama {

struct FieldChange {
  std::string field;      // "color", "animators[0].frequency", "params.roughness.value"
  std::string old_value;  // JSON text; empty when the field exists only in the new record
  std::string new_value;  // JSON text; empty when the field exists only in the old record
};

struct ItemDiff {
  enum class Kind : std::uint8_t { Added, Removed, Changed };
  Kind kind = Kind::Changed;
  std::string key;      // the name ("sun"), "#3" when matched by index, "xxh3:..." by content
  std::string summary;  // Added and Removed: a few words on what the record is
  std::vector<FieldChange> changes;  // Changed: in field order
};

struct SectionDiff {
  std::string name;        // "scene", "cameras", "lights", "materials", ...
  std::string record;      // "camera", "light", ...: how one item is called in the text
  std::string matched_by;  // "name", "index" or "content"
  std::uint64_t old_count = 0, new_count = 0;
  std::vector<ItemDiff> items;  // old order (changed, removed), then added in new order
};

struct SizeDiff {
  std::string section;  // the four-character tag, "LGHT"
  std::uint64_t old_bytes = 0, new_bytes = 0;
  bool in_old = false, in_new = false;
};

struct PackDiff {
  std::vector<SectionDiff> sections;  // every compared section, in a fixed order
  std::vector<SizeDiff> sizes;        // every section tag in either pack, sorted by tag
  std::uint64_t old_bytes = 0, new_bytes = 0;  // whole files

  // True when any record, content or size differs: what the exit status reports.
  bool differs() const;
};

// Both views must come from pack::read_pack (verified): every index is then in range.
PackDiff diff_packs(const pack::PackView& old_pack, const pack::PackView& new_pack);

// Readable in a CI log, one change a line, deterministic; `old_name` and `new_name` label the
// packs (their paths). Ends in a newline.
std::string diff_text(const PackDiff& diff, const std::string& old_name, const std::string& new_name);
// One JSON object: {"old", "new", "differ", "sections", "sizes"}; see docs/cli.md.
std::string diff_json(const PackDiff& diff, const std::string& old_name, const std::string& new_name);

}  // namespace diorama
