// read_pack(): the framing (header, section table, section bounds) and the decoding of every
// record; what the records say is checked afterwards by verify_records() (pack_verify.cpp).
#include "pack/pack_reader.h"

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string_view>
#include <type_traits>

#include "pack/pack_verify.h"
#include "pack/pack_writer.h"

namespace diorama::pack {
namespace {

using namespace detail;

// ---------------------------------------------------------------------------------------------
// Decoding, field by field: no struct is ever copied from the buffer.

template <class T> void load_field(T& v, const std::uint8_t* p) {
  if constexpr (IsStdArray<T>::value) {
    constexpr std::size_t step = field_size<typename T::value_type>();
    for (std::size_t i = 0; i < v.size(); ++i) load_field(v[i], p + i * step);
  } else {
    v = load<T>(p);
  }
}

// `p` must have serialized_size<R>() readable bytes; callers check the section bounds first.
template <class R> R decode(const std::uint8_t* p) {
  R r{};
  std::size_t at = 0;
  visit_fields(r, [&](auto& field, const char*) {
    load_field(field, p + at);
    at += field_size<std::remove_cvref_t<decltype(field)>>();
  });
  return r;
}

std::string kind_text(std::uint32_t kind) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const auto c = char((kind >> (8 * i)) & 0xFF);
    if (c < 0x20 || c > 0x7e) return hex(kind);
    s += c;
  }
  return "'" + s + "' (" + hex(kind) + ")";
}

std::optional<std::size_t> slot_of(std::uint32_t kind) {
  for (std::size_t i = 0; i < kKinds.size(); ++i) {
    if (static_cast<std::uint32_t>(kKinds[i].kind) == kind) return i;
  }
  return std::nullopt;
}

// Records are e.record_size bytes apart: a newer minor version's records may be longer than
// the fields this reader knows (check_sections() refused shorter ones), and the tail is ignored.
template <class R> void decode_section(std::span<const std::uint8_t> bytes, const SectionEntry& e,
                                       std::vector<R>& out) {
  out.reserve(e.count);
  for (std::uint64_t i = 0; i < e.count; ++i) {
    out.push_back(decode<R>(bytes.data() + e.offset + i * e.record_size));
  }
}

std::span<const std::uint8_t> blob(std::span<const std::uint8_t> bytes, const SectionEntry& e) {
  return bytes.subspan(e.offset, e.size);
}

// ---------------------------------------------------------------------------------------------
// Framing: header, section table, sections.

Failure check_sections(const Header& h, std::span<const std::uint8_t> bytes,
                       const std::vector<SectionEntry>& entries,
                       std::array<std::optional<std::size_t>, kSlotCount>& where) {
  const std::uint64_t n = bytes.size();
  const auto bad = [](std::uint64_t at, std::string message) {
    return failure(ReadError::BadSectionTable, at, std::move(message));
  };
  const bool newer_minor = h.version_minor > kVersionMinor;
  const auto entry_at = [&](std::size_t i) { return h.section_table_offset + i * sizeof(SectionEntry); };
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const SectionEntry& e = entries[i];
    const std::uint64_t at = entry_at(i);
    const auto w = [&] { return cat("section ", i, " ", kind_text(e.kind)); };
    const std::optional<std::size_t> slot = slot_of(e.kind);
    if (!slot && !newer_minor) {
      return bad(at, cat(w(), ": unknown section kind; version ", kVersionMajor, ".", h.version_minor,
                         " defines no such section"));
    }
    if (slot && where[*slot]) {
      return bad(at, cat(w(), ": duplicate ", kKinds[*slot].name, " section (first is section ",
                         *where[*slot], "); expected one of each kind"));
    }
    if (e.offset % kSectionAlignment != 0) {
      return bad(at + offsetof(SectionEntry, offset),
                 cat(w(), ": offset ", e.offset, " is not a multiple of ", kSectionAlignment));
    }
    if (!range_inside(e.offset, e.size, n)) {
      return bad(at + offsetof(SectionEntry, size),
                 cat(w(), ": ", e.size, " bytes at offset ", e.offset, " run past the end of the ",
                     n, "-byte file"));
    }
    if (e.record_size == 0 || e.size % e.record_size != 0 || e.size / e.record_size != e.count) {
      return bad(at + offsetof(SectionEntry, size),
                 cat(w(), ": size ", e.size, " is not count ", e.count, " times record size ",
                     e.record_size));
    }
    // The version rule: records may grow at the end (a minor version appends fields), never
    // shrink; blobs are bytes.
    const std::uint32_t known = slot ? kKinds[*slot].record_size : 0;
    if (slot && known == 1 && e.record_size != 1) {
      return bad(at + offsetof(SectionEntry, record_size),
                 cat(w(), ": record size is ", e.record_size, "; expected 1 for the ", kKinds[*slot].name, " blob"));
    }
    if (slot && e.record_size < known) {
      return bad(at + offsetof(SectionEntry, record_size),
                 cat(w(), ": record size is ", e.record_size, "; expected at least ", known, " for ",
                     kKinds[*slot].name));
    }
    if (slot) where[*slot] = i;
  }

  // Header, table and every non-empty section must be disjoint: a byte means one thing.
  constexpr std::size_t kHeaderSpan = SIZE_MAX;
  constexpr std::size_t kTableSpan = SIZE_MAX - 1;
  struct Span { std::uint64_t begin, end; std::size_t entry; };  // entry, or one of the above
  const auto describe = [&](const Span& sp) {
    const std::string what =
        sp.entry == kHeaderSpan  ? std::string("the header")
        : sp.entry == kTableSpan ? std::string("the section table")
                                 : cat("section ", sp.entry, " ", kind_text(entries[sp.entry].kind));
    return cat(what, " (bytes ", sp.begin, " to ", sp.end, ")");
  };
  std::vector<Span> spans;
  spans.push_back({0, sizeof(Header), kHeaderSpan});
  if (!entries.empty()) {
    spans.push_back({h.section_table_offset,
                     h.section_table_offset + entries.size() * sizeof(SectionEntry), kTableSpan});
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const SectionEntry& e = entries[i];
    if (e.size > 0) spans.push_back({e.offset, e.offset + e.size, i});
  }
  std::stable_sort(spans.begin(), spans.end(),
                   [](const Span& a, const Span& b) { return a.begin < b.begin; });
  std::size_t widest = 0;  // the span reaching furthest so far
  for (std::size_t k = 1; k < spans.size(); ++k) {
    if (spans[k].begin < spans[widest].end) {
      const std::uint64_t at = spans[k].entry == kTableSpan
                                   ? offsetof(Header, section_table_offset)
                                   : entry_at(spans[k].entry) + offsetof(SectionEntry, offset);
      return bad(at, cat(describe(spans[k]), " overlaps ", describe(spans[widest])));
    }
    if (spans[k].end > spans[widest].end) widest = k;
  }

  for (std::size_t s = 0; s < kSlotCount; ++s) {
    if (!where[s]) {
      return bad(offsetof(Header, section_count),
                 cat("required section ", kind_text(static_cast<std::uint32_t>(kKinds[s].kind)),
                     " (", kKinds[s].name, ") is missing"));
    }
  }
  const SectionEntry& anim = entries[*where[kAnimData]];
  if (anim.size % sizeof(float) != 0) {
    return bad(entry_at(*where[kAnimData]) + offsetof(SectionEntry, size),
               cat("the AnimData section is ", anim.size, " bytes; expected a multiple of ",
                   sizeof(float), " (it holds float32 values)"));
  }
  const std::size_t scene = *where[kScene];
  if (entries[scene].count != 1) {
    return bad(entry_at(scene) + offsetof(SectionEntry, count),
               cat("the Scene section holds ", entries[scene].count,
                   " records; expected exactly one"));
  }
  return std::nullopt;
}

}  // namespace

std::string describe(const ReadFailure& failure) {
  return std::string(read_error_name(failure.code)) + " at byte " + std::to_string(failure.offset) + ": " +
         failure.message;
}

const char* read_error_name(ReadError code) {
  switch (code) {
    case ReadError::Truncated: return "truncated";
    case ReadError::BadMagic: return "bad-magic";
    case ReadError::UnsupportedVersion: return "unsupported-version";
    case ReadError::BadChecksum: return "bad-checksum";
    case ReadError::BadSectionTable: return "bad-section-table";
    case ReadError::BadRecord: return "bad-record";
  }
  return "unknown";
}

ReadResult read_pack(std::span<const std::uint8_t> bytes) {
  const std::uint64_t n = bytes.size();
  if (n < sizeof(Header)) {
    return failure(ReadError::Truncated, n,
                   cat("file is ", n, " bytes; expected at least the ", sizeof(Header), "-byte header"));
  }
  PackView view;
  Header& h = view.header;
  h = decode<Header>(bytes.data());
  if (h.magic != kMagic) {
    return failure(ReadError::BadMagic, 0,
                   cat("not a pack file: expected magic \"DIORPACK\", found ",
                       quoted(std::string_view(h.magic.data(), h.magic.size()))));
  }
  if (h.version_major != kVersionMajor) {
    // Another major version lays records out differently: reading it would draw garbage. The
    // scene's sources are what the user has; recompiling them is the fix either way.
    return failure(ReadError::UnsupportedVersion, offsetof(Header, version_major),
                   cat("pack version ", h.version_major, ".", h.version_minor, " was written by ",
                       h.version_major < kVersionMajor ? "an older" : "a newer",
                       " diorama-compile; this reader reads version ", kVersionMajor,
                       ".x: recompile the scene with this diorama-compile"));
  }
  if (h.file_size > n) {
    return failure(ReadError::Truncated, n,
                   cat("file is ", n, " bytes; the header says it is ", h.file_size, " bytes"));
  }
  if (h.file_size < n) {
    return failure(ReadError::BadSectionTable, offsetof(Header, file_size),
                   cat("file is ", n, " bytes; the header says it is ", h.file_size,
                       " bytes, so ", n - h.file_size, " unexpected bytes follow the pack"));
  }
  const std::uint64_t sum = compute_checksum(bytes.data(), bytes.size());
  if (sum != h.checksum) {
    return failure(ReadError::BadChecksum, offsetof(Header, checksum),
                   cat("checksum mismatch: the header says ", hex(h.checksum),
                       ", the contents hash to ", hex(sum), " (the file is damaged)"));
  }
  const std::uint64_t table_end =
      std::uint64_t(h.section_table_offset) + std::uint64_t(h.section_count) * sizeof(SectionEntry);
  if (table_end > n) {
    return failure(ReadError::Truncated, offsetof(Header, section_count),
                   cat("the section table (", h.section_count, " entries at offset ",
                       h.section_table_offset, ") ends at byte ", table_end, ", past the end of the ",
                       n, "-byte file"));
  }
  view.sections.reserve(h.section_count);
  const std::uint8_t* table = bytes.data() + h.section_table_offset;
  for (std::uint64_t i = 0; i < h.section_count; ++i) {
    view.sections.push_back(decode<SectionEntry>(table + i * sizeof(SectionEntry)));
  }
  std::array<std::optional<std::size_t>, kSlotCount> where{};
  if (auto f = check_sections(h, bytes, view.sections, where)) return *f;

  SectionPlaces places{};
  for (std::size_t s = 0; s < kSlotCount; ++s) {
    places.offset[s] = view.sections[*where[s]].offset;
    places.stride[s] = view.sections[*where[s]].record_size;
  }
  const auto entry = [&](Slot s) -> const SectionEntry& { return view.sections[*where[s]]; };

  view.scene = decode<SceneRecord>(bytes.data() + entry(kScene).offset);
  decode_section(bytes, entry(kCameras), view.cameras);
  decode_section(bytes, entry(kLights), view.lights);
  decode_section(bytes, entry(kTextures), view.textures);
  decode_section(bytes, entry(kMaterials), view.materials);
  decode_section(bytes, entry(kMeshes), view.meshes);
  decode_section(bytes, entry(kModels), view.models);
  decode_section(bytes, entry(kParts), view.parts);
  decode_section(bytes, entry(kEntities), view.entities);
  decode_section(bytes, entry(kAnimators), view.animators);
  decode_section(bytes, entry(kKeyframes), view.keyframes);
  decode_section(bytes, entry(kStreams), view.streams);
  decode_section(bytes, entry(kMorphs), view.morphs);
  decode_section(bytes, entry(kFrames), view.frames);
  decode_section(bytes, entry(kNodes), view.nodes);
  decode_section(bytes, entry(kSkins), view.skins);
  decode_section(bytes, entry(kJoints), view.joints);
  decode_section(bytes, entry(kClips), view.clips);
  decode_section(bytes, entry(kChannels), view.channels);
  decode_section(bytes, entry(kSamplers), view.samplers);
  decode_section(bytes, entry(kTags), view.tags);
  decode_section(bytes, entry(kParams), view.params);
  decode_section(bytes, entry(kShaders), view.shaders);
  {
    const auto anim = blob(bytes, entry(kAnimData));
    view.anim_data.reserve(anim.size() / sizeof(float));
    for (std::size_t at = 0; at + sizeof(float) <= anim.size(); at += sizeof(float)) {
      view.anim_data.push_back(load<float>(anim.data() + at));
    }
  }
  view.expression_data = blob(bytes, entry(kExpressions));
  const auto strings = blob(bytes, entry(kStrings));
  view.strings = std::string_view(reinterpret_cast<const char*>(strings.data()), strings.size());
  view.vertex_data = blob(bytes, entry(kVertices));
  view.index_data = blob(bytes, entry(kIndices));
  view.texel_data = blob(bytes, entry(kTexelData));

  if (auto f = verify_records(view, places)) return *f;
  return view;
}

}  // namespace diorama::pack
