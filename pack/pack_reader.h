// Verifies and decodes a pack. Safe for untrusted input: every offset, size, count, index
// and enumeration value is checked before it is used, with overflow-safe arithmetic, and the
// reader never reads outside `bytes`. A pack that passes read_pack() can be drawn without
// further checks: every index in it refers to an existing record (or is kNone where the
// format allows it, as an entity's model may be), every range lies inside its blob, every mesh
// index is below its mesh's vertex count, every float is finite, every emissive component >= 0.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <variant>

#include "pack/pack_contents.h"

namespace diorama::pack {

enum class ReadError : std::uint8_t {
  Truncated,        // the file ends before a structure it announces
  BadMagic,         // not a pack file
  UnsupportedVersion,  // major version other than kVersionMajor
  BadChecksum,
  BadSectionTable,  // overlapping, misaligned, duplicated, missing or out-of-file sections
  BadRecord,        // a record's index, range, enumeration or value is invalid
};

struct ReadFailure {
  ReadError code;
  std::uint64_t offset = 0;  // byte offset in the file where the problem was found
  std::string message;       // says what was expected and what was found
};

// Stable short name of a code, e.g. "bad-checksum".
const char* read_error_name(ReadError code);

// The one way a read failure is told to a person, in every program:
// "bad-checksum at byte 96: <message>" (callers add the file and their own context).
std::string describe(const ReadFailure& failure);

// The largest pack file any program reads (diorama-compile --info, diorama-play): larger than
// any pack the compiler writes for a real scene, small enough to refuse a wrong file (a disk
// image, a video) before trying to hold it in memory. One figure, so a pack one tool accepts
// is never refused by another for its size.
inline constexpr std::uint64_t kMaxPackFileBytes = std::uint64_t{16} << 30;

using ReadResult = std::variant<PackView, ReadFailure>;

// `bytes` is the whole file; the returned view refers into it.
ReadResult read_pack(std::span<const std::uint8_t> bytes);

}  // namespace diorama::pack
