#include "pack/pack_writer.h"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <span>
#include <string_view>
#include <type_traits>

// The streaming state lives on the stack, which needs its definition.
#define XXH_STATIC_LINKING_ONLY
#include <xxhash.h>

namespace diorama::pack {
namespace {

// Appends values as little-endian bytes whatever the host order, so the file never depends
// on the machine that wrote it.
class ByteSink {
 public:
  explicit ByteSink(std::vector<std::uint8_t>& out) : out_(out) {}

  template <class T> void put(const T& v) {
    if constexpr (IsStdArray<T>::value) {
      for (const auto& e : v) put(e);
    } else if constexpr (std::is_same_v<T, float>) {
      put(std::bit_cast<std::uint32_t>(v));
    } else {
      static_assert(std::is_integral_v<T>, "only integers, floats and arrays of them are stored");
      using U = std::make_unsigned_t<T>;
      const U u = static_cast<U>(v);
      for (std::size_t i = 0; i < sizeof(U); ++i) out_.push_back(std::uint8_t(u >> (8 * i)));
    }
  }

  void put_bytes(std::span<const std::uint8_t> bytes) {
    out_.insert(out_.end(), bytes.begin(), bytes.end());
  }
  void pad_to(std::uint64_t offset) { out_.resize(offset, 0); }

 private:
  std::vector<std::uint8_t>& out_;
};

// The format promises zero padding; clearing it here keeps the output a function of the
// meaningful fields only, whatever the caller left in the pad members.
void clear_padding(SceneRecord& r) { r.pad0 = r.pad1 = r.pad2 = r.pad3 = 0; }
void clear_padding(CameraRecord& r) { r.pad = {}; }
void clear_padding(LightRecord& r) { r.pad0 = r.pad1 = r.pad2 = r.pad3 = r.pad4 = 0; }
void clear_padding(TextureRecord&) {}
void clear_padding(MaterialRecord& r) { r.pad0 = r.pad1 = 0; }
void clear_padding(ParamRecord& r) { r.pad0 = 0; }
void clear_padding(ShaderRecord&) {}
void clear_padding(MeshRecord&) {}
void clear_padding(ModelRecord& r) { r.pad0 = r.pad1 = 0; }
void clear_padding(PartRecord&) {}
void clear_padding(EntityRecord& r) { r.pad0 = 0; }
void clear_padding(AnimatorRecord& r) { r.pad0 = 0; }
void clear_padding(KeyframeRecord&) {}
void clear_padding(StreamRecord&) {}
void clear_padding(MorphTargetRecord& r) { r.pad0 = 0; }
void clear_padding(VertexFrameRecord&) {}
void clear_padding(NodeRecord& r) { r.pad0 = 0; }
void clear_padding(SkinRecord& r) { r.pad0 = 0; }
void clear_padding(JointRecord& r) { r.pad0 = 0; }
void clear_padding(ClipRecord&) {}
void clear_padding(ChannelRecord& r) { r.pad0 = 0; }
void clear_padding(SamplerRecord& r) { r.pad0 = 0; }
void clear_padding(TagRecord&) {}

template <class R> void put_record(ByteSink& sink, R r) {
  visit_fields(r, [&sink](auto& field, const char*) { sink.put(field); });
}

template <class R> void put_records(ByteSink& sink, std::span<const R> records) {
  for (R r : records) {
    clear_padding(r);
    put_record(sink, r);
  }
}

std::uint64_t align_up(std::uint64_t v) {
  return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment;
}

// One section of the output: its table entry and how to emit its payload.
struct Planned {
  SectionEntry entry{};
  std::span<const std::uint8_t> blob;  // for blob sections
  void (*emit)(ByteSink&, const PackContents&) = nullptr;  // for record sections
};

template <class R> Planned plan_records(std::size_t count,
                                        void (*emit)(ByteSink&, const PackContents&)) {
  Planned p;
  p.entry.kind = static_cast<std::uint32_t>(SectionOf<R>::kind);
  p.entry.record_size = static_cast<std::uint32_t>(serialized_size<R>());
  p.entry.count = count;
  p.entry.size = std::uint64_t(count) * serialized_size<R>();
  p.emit = emit;
  return p;
}

// The section of one of PackContents' record vectors.
template <auto Member> Planned plan_vector(const PackContents& c) {
  using R = typename std::remove_cvref_t<decltype(c.*Member)>::value_type;
  return plan_records<R>((c.*Member).size(), [](ByteSink& s, const PackContents& pc) {
    put_records<R>(s, pc.*Member);
  });
}

// The AnimData blob: floats, written little-endian like every record field.
Planned plan_anim_data(const PackContents& c) {
  Planned p;
  p.entry.kind = static_cast<std::uint32_t>(SectionKind::AnimData);
  p.entry.record_size = 1;
  p.entry.count = c.anim_data.size() * sizeof(float);
  p.entry.size = p.entry.count;
  p.emit = [](ByteSink& s, const PackContents& pc) {
    for (float f : pc.anim_data) s.put(f);
  };
  return p;
}

Planned plan_blob(SectionKind kind, std::span<const std::uint8_t> bytes) {
  Planned p;
  p.entry.kind = static_cast<std::uint32_t>(kind);
  p.entry.record_size = 1;
  p.entry.count = bytes.size();
  p.entry.size = bytes.size();
  p.blob = bytes;
  return p;
}

}  // namespace

StringRef StringTable::add(std::string_view s) {
  if (s.empty()) return StringRef{0, 0};
  // The blob stays a pure function of the order of add() calls: a string is appended the
  // first time it is seen and found again by the map after that.
  const auto [it, inserted] = known_.try_emplace(std::string(s), StringRef{kNone, 0});
  if (!inserted) return it->second;
  // A StringRef cannot address past 4 GiB; an unaddressable reference is refused by every
  // reader instead of silently aliasing another name.
  if (blob_.size() > kNone - s.size()) return it->second;
  it->second = StringRef{static_cast<std::uint32_t>(blob_.size()), static_cast<std::uint32_t>(s.size())};
  blob_.append(s);
  return it->second;
}

std::uint64_t compute_checksum(const std::uint8_t* bytes, std::size_t size) {
  constexpr std::size_t kAt = offsetof(Header, checksum);
  constexpr std::size_t kLen = sizeof(std::uint64_t);
  static constexpr std::array<std::uint8_t, kLen> kZero{};
  XXH3_state_t state;
  XXH3_INITSTATE(&state);
  XXH3_64bits_reset(&state);
  if (size <= kAt) {
    XXH3_64bits_update(&state, bytes, size);
    return XXH3_64bits_digest(&state);
  }
  XXH3_64bits_update(&state, bytes, kAt);
  XXH3_64bits_update(&state, kZero.data(), std::min(kLen, size - kAt));
  if (size > kAt + kLen) XXH3_64bits_update(&state, bytes + kAt + kLen, size - kAt - kLen);
  return XXH3_64bits_digest(&state);
}

namespace {

// Writes `c`; with `release` (the same object), frees each blob once it is in the output.
std::vector<std::uint8_t> write(const PackContents& c, PackContents* release) {
  const auto as_bytes = [](std::string_view s) {
    return std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  // The fixed order of pack_format.h; readers must not depend on it, but stable output does.
  std::array<Planned, 29> plan = {
      plan_blob(SectionKind::Strings, as_bytes(c.strings)),
      plan_records<SceneRecord>(1, [](ByteSink& s, const PackContents& pc) {
        put_records(s, std::span<const SceneRecord>(&pc.scene, 1));
      }),
      plan_vector<&PackContents::cameras>(c),
      plan_vector<&PackContents::lights>(c),
      plan_vector<&PackContents::textures>(c),
      plan_vector<&PackContents::materials>(c),
      plan_vector<&PackContents::meshes>(c),
      plan_vector<&PackContents::models>(c),
      plan_vector<&PackContents::parts>(c),
      plan_vector<&PackContents::entities>(c),
      plan_vector<&PackContents::animators>(c),
      plan_vector<&PackContents::keyframes>(c),
      plan_blob(SectionKind::Vertices, c.vertex_data),
      plan_blob(SectionKind::Indices, c.index_data),
      plan_blob(SectionKind::TexelData, c.texel_data),
      plan_vector<&PackContents::streams>(c),
      plan_vector<&PackContents::morphs>(c),
      plan_vector<&PackContents::frames>(c),
      plan_vector<&PackContents::nodes>(c),
      plan_vector<&PackContents::skins>(c),
      plan_vector<&PackContents::joints>(c),
      plan_vector<&PackContents::clips>(c),
      plan_vector<&PackContents::channels>(c),
      plan_vector<&PackContents::samplers>(c),
      plan_vector<&PackContents::tags>(c),
      plan_anim_data(c),
      plan_blob(SectionKind::Expressions, c.expression_data),
      plan_vector<&PackContents::params>(c),
      plan_vector<&PackContents::shaders>(c),
  };

  const std::uint64_t table_offset = sizeof(Header);
  std::uint64_t end = table_offset + plan.size() * sizeof(SectionEntry);
  for (Planned& p : plan) {
    p.entry.offset = align_up(end);
    end = p.entry.offset + p.entry.size;
  }

  Header header{};
  header.magic = kMagic;
  header.version_major = kVersionMajor;
  header.version_minor = kVersionMinor;
  header.flags = 0;
  header.file_size = end;
  header.checksum = 0;  // filled in once every other byte is known
  header.section_count = static_cast<std::uint32_t>(plan.size());
  header.section_table_offset = static_cast<std::uint32_t>(table_offset);

  std::vector<std::uint8_t> out;
  out.reserve(end);
  ByteSink sink(out);
  put_record(sink, header);
  for (const Planned& p : plan) put_record(sink, p.entry);
  for (const Planned& p : plan) {
    sink.pad_to(p.entry.offset);
    if (p.emit != nullptr) {
      p.emit(sink, c);
    } else {
      sink.put_bytes(p.blob);
      if (release != nullptr) {
        // Freed (not just cleared) so that the memory goes back before the next one is copied.
        if (p.blob.data() == release->vertex_data.data()) std::vector<std::uint8_t>().swap(release->vertex_data);
        else if (p.blob.data() == release->index_data.data()) std::vector<std::uint8_t>().swap(release->index_data);
        else if (p.blob.data() == release->texel_data.data()) std::vector<std::uint8_t>().swap(release->texel_data);
      }
    }
  }

  const std::uint64_t sum = compute_checksum(out.data(), out.size());
  for (std::size_t i = 0; i < sizeof(sum); ++i) {
    out[offsetof(Header, checksum) + i] = std::uint8_t(sum >> (8 * i));
  }
  return out;
}

}  // namespace

std::vector<std::uint8_t> write_pack(const PackContents& c) { return write(c, nullptr); }

std::vector<std::uint8_t> write_pack(PackContents&& c) { return write(c, &c); }

}  // namespace diorama::pack
