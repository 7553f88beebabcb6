// The checked reader's refusal of damaged or hostile files: framing, section table and
// records. Every tampering test re-fixes the checksum so the check under test, not the
// checksum, is what refuses the file.
#include <gtest/gtest.h>

#include <bit>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "pack/pack_reader.h"
#include "pack/pack_writer.h"
#include "tests/pack_test_util.h"

namespace diorama::pack {
namespace {

using namespace test_util;

// Reads `bytes` and expects refusal with `code`; returns the failure (or a blank one).
ReadFailure expect_refused(const Bytes& bytes, ReadError code) {
  const ReadResult r = read_pack(bytes);
  const ReadFailure* f = failure_of(r);
  if (f == nullptr) {
    ADD_FAILURE() << "pack was accepted; expected " << read_error_name(code);
    return ReadFailure{code, 0, ""};
  }
  EXPECT_EQ(f->code, code) << describe(r);
  EXPECT_FALSE(f->message.empty());
  return *f;
}

TEST(PackReader, ErrorNamesAreStable) {
  EXPECT_STREQ(read_error_name(ReadError::Truncated), "truncated");
  EXPECT_STREQ(read_error_name(ReadError::BadMagic), "bad-magic");
  EXPECT_STREQ(read_error_name(ReadError::UnsupportedVersion), "unsupported-version");
  EXPECT_STREQ(read_error_name(ReadError::BadChecksum), "bad-checksum");
  EXPECT_STREQ(read_error_name(ReadError::BadSectionTable), "bad-section-table");
  EXPECT_STREQ(read_error_name(ReadError::BadRecord), "bad-record");
}

// ---------------------------------------------------------------------------------------------
// Reader: framing

TEST(PackReader, RejectsTruncatedAtEveryByteOfTheHeader) {
  const Bytes b = write_pack(make_contents());
  for (std::size_t n = 0; n < kHeaderSize; ++n) {
    const Bytes cut(b.begin(), b.begin() + n);
    const ReadFailure f = expect_refused(cut, ReadError::Truncated);
    EXPECT_EQ(f.offset, n);
  }
}

TEST(PackReader, RejectsTruncatedAtEverySectionBoundary) {
  const Bytes b = write_pack(make_contents());
  std::vector<std::size_t> cuts = {kHeaderSize, kHeaderSize + 27 * kEntrySize - 1};
  for (std::size_t i = 0; i < 27; ++i) {
    const std::size_t e = kHeaderSize + i * kEntrySize;
    cuts.push_back(get64(b, e + 8));
    cuts.push_back(get64(b, e + 8) + get64(b, e + 16));
  }
  for (std::size_t n : cuts) {
    if (n >= b.size()) continue;
    SCOPED_TRACE("cut at " + std::to_string(n));
    const Bytes cut(b.begin(), b.begin() + n);
    EXPECT_EQ(expect_refused(cut, ReadError::Truncated).offset, n);
    // A consistent truncation (file_size and checksum fixed) must still be refused by the
    // structure it cuts: the table, or a section running past the end.
    Bytes consistent = cut;
    put64(consistent, 16, n);
    refix_checksum(consistent);
    const ReadResult r = read_pack(consistent);
    const ReadFailure* f = failure_of(r);
    ASSERT_NE(f, nullptr);
    if (n < kHeaderSize + 27 * kEntrySize) {
      EXPECT_EQ(f->code, ReadError::Truncated) << describe(r);
    } else {
      EXPECT_EQ(f->code, ReadError::BadSectionTable) << describe(r);
      EXPECT_NE(f->message.find("past the end"), std::string::npos) << f->message;
    }
  }
}

TEST(PackReader, RejectsTrailingBytes) {
  Bytes b = write_pack(make_contents());
  b.push_back(0);
  EXPECT_EQ(expect_refused(b, ReadError::BadSectionTable).offset, 16u);
}

TEST(PackReader, RejectsWrongMagic) {
  Bytes b = write_pack(make_contents());
  b[3] = 'X';
  refix_checksum(b);
  const ReadFailure f = expect_refused(b, ReadError::BadMagic);
  EXPECT_EQ(f.offset, 0u);
  EXPECT_NE(f.message.find("DIOXPACK"), std::string::npos) << f.message;
}

TEST(PackReader, RejectsUnknownMajorVersion) {
  Bytes b = write_pack(make_contents());
  put_le(b, 8, 5, 2);
  refix_checksum(b);
  const ReadFailure f = expect_refused(b, ReadError::UnsupportedVersion);
  EXPECT_EQ(f.message,
            "pack version 5.0 was written by a newer diorama-compile; this reader reads version 4.x: "
            "recompile the scene with this diorama-compile");
  EXPECT_EQ(f.offset, 8u);
  // A version 2 pack's meshes point into one interleaved vertex blob: read as version 3 they
  // would be garbage.
  put_le(b, 8, 2, 2);
  refix_checksum(b);
  EXPECT_EQ(expect_refused(b, ReadError::UnsupportedVersion).message,
            "pack version 2.0 was written by an older diorama-compile; this reader reads version 4.x: "
            "recompile the scene with this diorama-compile");
  put_le(b, 8, 0, 2);
  put_le(b, 10, 7, 2);
  refix_checksum(b);
  EXPECT_NE(expect_refused(b, ReadError::UnsupportedVersion).message.find("0.7"), std::string::npos);
}

TEST(PackReader, ChecksumCatchesEveryFlippedByte) {
  const Bytes b = write_pack(make_contents());
  for (std::size_t p = 0; p < b.size(); ++p) {
    Bytes bad = b;
    bad[p] ^= 0x10;
    SCOPED_TRACE("byte " + std::to_string(p));
    if (p < 8) {
      expect_refused(bad, ReadError::BadMagic);
    } else if (p < 10) {
      expect_refused(bad, ReadError::UnsupportedVersion);
    } else if (p >= 16 && p < 24) {
      const ReadResult r = read_pack(bad);
      const ReadFailure* f = failure_of(r);
      ASSERT_NE(f, nullptr);
      EXPECT_TRUE(f->code == ReadError::Truncated || f->code == ReadError::BadSectionTable);
    } else {
      expect_refused(bad, ReadError::BadChecksum);
    }
  }
}

// With the checksum re-fixed after each change, every deeper check faces hostile bytes. The
// test passes if nothing crashes (run it under ASan) and whatever is accepted is drawable.
TEST(PackReader, MemorySafeOnFlippedBytes) {
  const Bytes b = write_pack(make_contents());
  std::size_t accepted = 0;
  for (std::size_t p = 0; p < b.size(); ++p) {
    for (std::uint8_t mask : {std::uint8_t(0x01), std::uint8_t(0x80), std::uint8_t(0xFF)}) {
      Bytes bad = b;
      bad[p] ^= mask;
      if (p < kChecksumAt || p >= kChecksumAt + 8) refix_checksum(bad);
      const ReadResult r = read_pack(bad);
      if (const PackView* v = std::get_if<PackView>(&r)) {
        ++accepted;
        SCOPED_TRACE("byte " + std::to_string(p));
        expect_drawable(*v);
      }
    }
  }
  EXPECT_LT(accepted, 3 * b.size());  // most single-byte changes break something checked
  // Random multi-byte damage, deterministic: also large values in offsets and counts.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto next = [&state] {  // xorshift64
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return state;
  };
  for (int round = 0; round < 3000; ++round) {
    Bytes bad = b;
    const int edits = 1 + int(next() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t p = kHeaderSize + next() % (b.size() - kHeaderSize - 4);
      if (next() % 2 == 0) {
        put32(bad, p, std::uint32_t(next()));
      } else {
        bad[p] = std::uint8_t(next());
      }
    }
    refix_checksum(bad);
    const ReadResult r = read_pack(bad);
    if (const PackView* v = std::get_if<PackView>(&r)) expect_drawable(*v);
  }
}

TEST(PackReader, RejectsMisalignedSection) {
  Bytes b = write_pack(make_contents());
  const std::size_t e = entry_at(b, SectionKind::Cameras);
  put64(b, e + 8, get64(b, e + 8) + 4);
  refix_checksum(b);
  const ReadFailure f = expect_refused(b, ReadError::BadSectionTable);
  EXPECT_EQ(f.offset, e + 8);
  EXPECT_NE(f.message.find("multiple of 16"), std::string::npos) << f.message;
}

TEST(PackReader, RejectsOverlappingSections) {
  Bytes b = write_pack(make_contents());
  const std::size_t lights = entry_at(b, SectionKind::Lights);
  put64(b, lights + 8, section_offset(b, SectionKind::Cameras));
  refix_checksum(b);
  EXPECT_NE(expect_refused(b, ReadError::BadSectionTable).message.find("overlaps"), std::string::npos);

  Bytes into_table = write_pack(make_contents());
  put64(into_table, entry_at(into_table, SectionKind::Lights) + 8, kHeaderSize + kEntrySize);
  refix_checksum(into_table);
  EXPECT_NE(expect_refused(into_table, ReadError::BadSectionTable).message.find("section table"),
            std::string::npos);
}

TEST(PackReader, RejectsBadSectionEntries) {
  const Bytes good = write_pack(make_contents());
  // `edit` gets the file offset of `kind`'s entry: kind +0, record_size +4, offset +8,
  // size +16, count +24.
  struct Case {
    const char* message;  // a part of the expected message
    SectionKind kind;
    void (*edit)(Bytes&, std::size_t);
  };
  const Case cases[] = {
      {"duplicate", SectionKind::Lights, [](auto& b, auto e) { put32(b, e, u(SectionKind::Cameras)); }},
      {"unknown section kind", SectionKind::Lights,
       [](auto& b, auto e) { put32(b, e, fourcc('Z', 'Z', 'Z', 'Z')); }},
      {"expected at least 56", SectionKind::Cameras,  // half the record size, twice the count
       [](auto& b, auto e) { put32(b, e + 4, 28); put64(b, e + 24, get64(b, e + 24) * 2); }},
      {"not count", SectionKind::Meshes, [](auto& b, auto e) { put64(b, e + 24, get64(b, e + 24) + 1); }},
      {"record size 0", SectionKind::Vertices, [](auto& b, auto e) { put32(b, e + 4, 0); }},
      {"expected 1 for the Indices blob", SectionKind::Indices,  // a blob is bytes, whatever the version
       [](auto& b, auto e) { put32(b, e + 4, 4); put64(b, e + 24, get64(b, e + 24) / 4); }},
      {"past the end", SectionKind::Shaders,
       [](auto& b, auto e) { put64(b, e + 16, get64(b, e + 16) + 16); put64(b, e + 24, get64(b, e + 24) + 16); }},
      {"past the end", SectionKind::Indices, [](auto& b, auto e) { put64(b, e + 8, ~std::uint64_t(15)); }},
      {"exactly one", SectionKind::Scene, [](auto& b, auto e) { put64(b, e + 16, 0); put64(b, e + 24, 0); }},
      {"(Expressions) is missing", SectionKind::Strings, [](auto& b, auto) { put32(b, 32, 26); }},
      {"section table", SectionKind::Strings, [](auto& b, auto) { put32(b, 32, 0x7FFFFFFF); }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    Bytes b = good;
    c.edit(b, entry_at(b, c.kind));
    refix_checksum(b);
    const ReadResult r = read_pack(b);
    const ReadFailure* f = failure_of(r);
    ASSERT_NE(f, nullptr);
    EXPECT_TRUE(f->code == ReadError::BadSectionTable || f->code == ReadError::Truncated) << describe(r);
    EXPECT_NE(f->message.find(c.message), std::string::npos) << f->message;
  }
  // AnimData holds float32 values: a size that is not a multiple of 4 is refused.
  PackContents with_anim = make_contents();
  with_anim.anim_data = {1.0f, 2.0f};
  Bytes odd = write_pack(with_anim);
  put64(odd, entry_at(odd, SectionKind::AnimData) + 16, 6);
  put64(odd, entry_at(odd, SectionKind::AnimData) + 24, 6);
  refix_checksum(odd);
  EXPECT_NE(expect_refused(odd, ReadError::BadSectionTable).message.find("the AnimData section is 6 bytes"),
            std::string::npos);
  // A known kind added by a newer minor version is still a duplicate.
  const Bytes dup = with_extra_section(good, u(SectionKind::Strings), kVersionMinor + 1);
  EXPECT_NE(expect_refused(dup, ReadError::BadSectionTable).message.find("duplicate"), std::string::npos);
  const Bytes old = with_extra_section(good, fourcc('N', 'E', 'W', 'S'), kVersionMinor);
  EXPECT_NE(expect_refused(old, ReadError::BadSectionTable).message.find("unknown"), std::string::npos);
}

// The version rule: a newer minor version may append fields to any record; the reader accepts a
// record size at least the one it knows and ignores the tail, and refuses a shorter one.
TEST(PackReader, ReadsLongerRecordsOfANewerMinorVersionIgnoringTheirTail) {
  const PackContents c = make_contents();
  const Bytes longer = with_longer_records(write_pack(c), 12, kVersionMinor + 1);
  const ReadResult r = read_pack(longer);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  EXPECT_EQ(v.sections[entry_index(longer, SectionKind::Entities)].record_size, sizeof(EntityRecord) + 12);
  expect_same_records(v.cameras, c.cameras, "camera");
  expect_same_records(v.meshes, c.meshes, "mesh");
  expect_same_records(v.streams, c.streams, "stream");
  expect_same_records(v.entities, c.entities, "entity");
  expect_same_records(v.animators, c.animators, "animator");
  expect_same_records(v.keyframes, c.keyframes, "keyframe");
  EXPECT_TRUE(same(v.scene, c.scene));
  expect_drawable(v);
  // A failure names the field's byte in the longer layout.
  PackContents bad = c;
  bad.entities[3].model = 9;
  const Bytes bad_longer = with_longer_records(write_pack(bad), 12, kVersionMinor + 1);
  EXPECT_EQ(expect_refused(bad_longer, ReadError::BadRecord).offset,
            section_offset(bad_longer, SectionKind::Entities) + 3 * (sizeof(EntityRecord) + 12) +
                offsetof(EntityRecord, model));
}

TEST(PackReader, RefusesRecordsShorterThanItKnows) {
  const Bytes shorter = with_longer_records(write_pack(make_contents()), -4, kVersionMinor);
  const ReadFailure f = expect_refused(shorter, ReadError::BadSectionTable);
  EXPECT_NE(f.message.find("record size is 212; expected at least 216 for Scene"), std::string::npos) << f.message;
}

// ---------------------------------------------------------------------------------------------
// Reader: records. The writer does not validate, so each case breaks the contents and the
// file is otherwise well formed with a correct checksum.

void put_f32_at(Bytes& blob, std::size_t at, float f) { put32(blob, at, std::bit_cast<std::uint32_t>(f)); }

TEST(PackReader, RejectsInvalidRecords) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  struct Case {
    const char* message;  // a part of the expected message
    void (*edit)(PackContents&);
  };
  const Case cases[] = {
      // references
      {"entity 2 \"hand\": model is 2; expected an index below 2 or none (0xffffffff) (the pack has 2 models)",
       [](auto& c) { c.entities[2].model = 2; }},
      {"entity 3 \"ground\": model is 4294967294; expected an index below 2 or none (0xffffffff) (the pack has 2 models)",
       [](auto& c) { c.entities[3].model = kNone - 1; }},  // only kNone itself means no model
      {"entity 1 \"arm\": material is 4; expected an index below 4 or none (0xffffffff) (the pack has 4 materials)",
       [](auto& c) { c.entities[1].material = 4; }},
      {"parent is 2; expected an entity before this one", [](auto& c) { c.entities[1].parent = 2; }},
      {"entity 2 \"hand\": parent is 2", [](auto& c) { c.entities[2].parent = 2; }},  // itself
      {"entity 0 \"root\": parent is 2", [](auto& c) { c.entities[0].parent = 2; }},  // a cycle
      {"animators [2, 4)", [](auto& c) { c.entities[2].animator_count = 2; }},
      {"animators [4294967294, 4294967298)",
       [](auto& c) { c.entities[2].first_animator = 0xFFFFFFFE; c.entities[2].animator_count = 4; }},
      {"part 1: mesh is 5", [](auto& c) { c.parts[1].mesh = 5; }},
      {"part 1: material is 4", [](auto& c) { c.parts[1].material = 4; }},
      {"parts [1, 4)", [](auto& c) { c.models[1].part_count = 3; }},
      {"diffuse_texture is 2", [](auto& c) { c.materials[1].diffuse_texture = 2; }},
      {"not a 2D texture", [](auto& c) { c.materials[1].diffuse_texture = 1; }},
      {"default_camera is 2", [](auto& c) { c.scene.default_camera = 2; }},
      {"not a cube texture", [](auto& c) { c.scene.environment = 0; }},
      {"environment is none", [](auto& c) { c.scene.environment = kNone; }},
      {"expected none", [](auto& c) { c.scene.sky_kind = u(SkyKind::Gradient); }},
      {"rotate track [3, 6)", [](auto& c) { c.animators[2].track_count[1] = 3; }},
      {"scale track [4294967295, 4294967297)",
       [](auto& c) { c.animators[2].track_first[2] = kNone; c.animators[2].track_count[2] = 2; }},
      {"keyframe 2 has time 1, not after the previous key's 1", [](auto& c) { c.keyframes[2].time = 1; }},
      {"light 1: name", [](auto& c) { c.lights[1].name.length = 1000; }},
      {"model 0: name", [](auto& c) { c.models[0].name = StringRef{0xFFFFFFF0, 0x20}; }},
      // meshes
      {"mesh 1: index 5 is 4; expected below the mesh's vertex_count (4)",
       [](auto& c) { put32(c.index_data, 16 + 4 * 5, 4); }},
      {"stream 3: size is 48; expected 60 (5 vertices of 12 bytes) for mesh 1",
       [](auto& c) { c.meshes[1].vertex_count = 5; }},
      {"9 indices at offset 16", [](auto& c) { c.meshes[1].index_count = 9; }},
      {"multiple of 3", [](auto& c) { c.meshes[0].index_count = 2; }},
      {"stream 4: offset 8 is not a multiple of 16", [](auto& c) { c.streams[4].offset = 8; }},
      {"index_offset 4 is not a multiple of 16", [](auto& c) { c.meshes[1].index_offset = 4; }},
      {"stream 4 (semantic 1): element 1 component 1 holds nan",
       [](auto& c) { put_f32_at(c.vertex_data, 176 + 12 + 4, kNaN); }},
      // streams
      {"stream 5: 32 bytes at offset 240 must lie inside the 256-byte Vertices section",
       [](auto& c) { c.streams[5].offset = 240; }},
      {"mesh 0: has no Normal stream", [](auto& c) {
         c.streams[1] = {u(StreamSemantic::TexCoord), 1, u(ComponentType::Float32), 2, 48, 24};
       }},
      {"stream 1: components is 3; semantic 2 has 4",
       [](auto& c) { c.streams[1].semantic = u(StreamSemantic::Tangent); c.streams[1].size = 48; }},
      {"mesh 1: stream 5 repeats semantic 1 set 0",
       [](auto& c) { c.streams[5] = c.streams[4]; }},
      {"mesh 1: streams [3, 7) must lie inside the 6 streams", [](auto& c) { c.meshes[1].stream_count = 4; }},
      {"mesh 1: stream 2 already belongs to another mesh", [](auto& c) { c.meshes[1].first_stream = 2; }},
      {"stream 0: format is 3, which semantic 0 does not allow (expected Float32)",
       [](auto& c) { c.streams[0].format = u(ComponentType::Uint8); }},
      {"stream 2: set is 2; expected 0 or 1 for TexCoord", [](auto& c) { c.streams[2].set = 2; }},
      {"stream 0: set is 1; expected 0 for this semantic", [](auto& c) { c.streams[0].set = 1; }},
      {"not a known StreamSemantic", [](auto& c) { c.streams[3].semantic = kStreamSemanticCount; }},
      {"not a known ComponentType", [](auto& c) { c.streams[3].format = kComponentTypeCount; }},
      {"mesh 0: morph targets [0, 1) must lie inside the 0 morph targets",
       [](auto& c) { c.meshes[0].morph_count = 1; }},
      {"mesh 0: vertex frames [0, 2) must lie inside the 0 vertex frames",
       [](auto& c) { c.meshes[0].frame_count = 2; }},
      {"part 2: node is 0; expected an index below 0 or none", [](auto& c) { c.parts[2].node = 0; }},
      {"part 0: skin is 3; expected an index below 0 or none", [](auto& c) { c.parts[0].skin = 3; }},
      {"entity 1 \"arm\": clip is 0; expected an index below 0 or none", [](auto& c) { c.entities[1].clip = 0; }},
      {"entity 3 \"ground\": fade_clip is 1", [](auto& c) { c.entities[3].fade_clip = 1; }},
      // enumerations
      {"kind is 3, not a known LightKind", [](auto& c) { c.lights[0].kind = 3; }},
      // version 4: spot lights, shadows, parameter blocks, shaders
      {"spot_outer_degrees is 0; expected more than 0 and less than 90", [](auto& c) { c.lights[1].kind = 2; }},
      {"spot_inner_degrees is 50; expected 0 to spot_outer_degrees (40)",
       [](auto& c) { c.lights[1].kind = 2; c.lights[1].spot_outer_degrees = 40; c.lights[1].spot_inner_degrees = 50; }},
      {"shadow_resolution is 1000; expected a power of two from 64 to 8192", [](auto& c) { c.lights[0].shadow_resolution = 1000; }},
      {"a point light casts no shadow map", [](auto& c) { c.lights[1].shadow = 1; }},
      {"shadow is 2; expected 0 or 1", [](auto& c) { c.lights[0].shadow = 2; }},
      {"shadow_bias, shadow_slope_bias and shadow_softness are -1", [](auto& c) { c.lights[0].shadow_bias = -1; }},
      {"alpha_cutoff is 1.5; expected 0 to 1", [](auto& c) { c.materials[0].alpha_cutoff = 1.5f; }},
      {"alpha_mode is 3, not a known AlphaMode", [](auto& c) { c.materials[0].alpha_mode = 3; }},
      {"flags is 0x8; expected only the bits 0x7", [](auto& c) { c.materials[0].flags = 8; }},
      {"shader is 0; expected none for a built-in shading model", [](auto& c) { c.materials[0].shader = 0; c.shaders.push_back({}); }},
      {"material 3 \"lamp\": shader is none; expected an index below 0",
       [](auto& c) { c.materials[3].shading = u(Shading::Custom); }},
      {"parameters [0, 2) must lie inside", [](auto& c) { c.materials[2].param_count = 2; }},
      {"outline_width is 100; expected 0 to 64 pixels", [](auto& c) { c.materials[1].outline_width = 100; }},
      {"texgen is 6, not a known TexGen", [](auto& c) { c.materials[1].texgen = 6; }},
      {"parameter 0 \"opacity\": type is 7, not a known ParamType", [](auto& c) { c.params[0].type = 7; }},
      {"parameter 0 \"opacity\": texture is 0; expected none", [](auto& c) { c.params[0].texture = 0; }},
      {"texture is texture 1, which is not a 2D texture",
       [](auto& c) { c.params[0].type = u(ParamType::Texture); c.params[0].texture = 1; }},
      {"value[0] is 0.5; expected a whole option index", [](auto& c) { c.params[0].type = u(ParamType::Choice); }},
      {"parameter 0 \"opacity\": value[2] is nan", [](auto& c) { c.params[0].value[2] = kNaN; }},
      {"shadow_flags is 0x4; expected only the bits 0x3", [](auto& c) { c.entities[1].shadow_flags = 4; }},
      {"ibl_specular is texture 0, which is not a cube texture", [](auto& c) { c.scene.ibl_specular = 0; }},
      {"not a known Shading", [](auto& c) { c.materials[2].shading = kShadingCount; }},
      {"not a known SkyKind", [](auto& c) { c.scene.sky_kind = 3; }},
      {"wrap_t is 3", [](auto& c) { c.textures[0].wrap_t = 3; }},
      {"mag_filter is 9", [](auto& c) { c.textures[1].mag_filter = 9; }},
      {"not a known ColorSpace", [](auto& c) { c.textures[1].color_space = 2; }},
      {"not a known RotationMode", [](auto& c) { c.entities[3].rotation_mode = 2; }},
      {"not a known AnimatorKind", [](auto& c) { c.animators[1].kind = kAnimatorKindCount; }},
      {"not a known Channel", [](auto& c) { c.animators[0].channel = 3; }},
      {"component is 3", [](auto& c) { c.animators[0].component = 3; }},
      {"not a known PathMode", [](auto& c) { c.animators[2].path_mode = 3; }},
      // floats
      {"camera 1 \"close-up\": rotation[2] is nan", [](auto& c) { c.cameras[1].rotation[2] = kNaN; }},
      {"transform[12] is inf", [](auto& c) { c.parts[2].transform[12] = kInf; }},
      {"keyframe 1: time is nan", [](auto& c) { c.keyframes[1].time = kNaN; }},
      {"duration is 0", [](auto& c) { c.scene.duration = 0; }},
      {"frame_rate is -30", [](auto& c) { c.scene.frame_rate = -30; }},
      {"near_plane is 0", [](auto& c) { c.cameras[0].near_plane = 0; }},
      {"far_plane is 0.1", [](auto& c) { c.cameras[0].far_plane = 0.1f; }},
      {"yfov_degrees is 180", [](auto& c) { c.cameras[0].yfov_degrees = 180; }},
      {"material 1 \"checkered\": emissive[1] is -0.5; expected 0 or more",
       [](auto& c) { c.materials[1].emissive[1] = -0.5f; }},
      {"material 0 \"matte\": emissive[2] is -1e-30",
       [](auto& c) { c.materials[0].emissive[2] = -1e-30f; }},  // no tolerance below zero
      {"material 3 \"lamp\": emissive[0] is nan; expected a finite number",
       [](auto& c) { c.materials[3].emissive[0] = kNaN; }},
      {"material 2 \"mirror\": emissive[1] is inf", [](auto& c) { c.materials[2].emissive[1] = kInf; }},
      {"material 1 \"checkered\": uv_transform[5] is nan; expected a finite number",
       [](auto& c) { c.materials[1].uv_transform[5] = kNaN; }},
      {"material 0 \"matte\": uv_transform[0] is -inf", [](auto& c) { c.materials[0].uv_transform[0] = -kInf; }},
      // textures
      {"faces is 1; expected 6", [](auto& c) { c.textures[1].faces = 1; }},
      {"mip_count is 4; expected 1 to 3", [](auto& c) { c.textures[0].mip_count = 4; }},
      {"data_size is 40; expected 44", [](auto& c) { c.textures[0].data_size = 40; }},
      {"texel data (offset 64", [](auto& c) { c.textures[1].data_offset = 64; }},
      {"texel data", [](auto& c) { c.textures[1].data_offset = ~std::uint64_t(0) - 8; }},
      {"size is 0x2", [](auto& c) { c.textures[0].width = 0; }},
      {"expected square faces", [](auto& c) { c.textures[1].height = 1; }},
  };
  for (const Case& rc : cases) {
    SCOPED_TRACE(rc.message);
    PackContents c = make_contents();
    rc.edit(c);
    const ReadFailure f = expect_refused(write_pack(c), ReadError::BadRecord);
    EXPECT_NE(f.message.find(rc.message), std::string::npos) << f.message;
  }
}

TEST(PackReader, AcceptsEveryVersion3Record) {
  const PackContents c = make_posed_contents();
  const Bytes b = write_pack(c);
  const ReadResult r = read_pack(b);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  expect_same_records(v.morphs, c.morphs, "morph");
  expect_same_records(v.frames, c.frames, "frame");
  expect_same_records(v.nodes, c.nodes, "node");
  expect_same_records(v.skins, c.skins, "skin");
  expect_same_records(v.joints, c.joints, "joint");
  expect_same_records(v.clips, c.clips, "clip");
  expect_same_records(v.channels, c.channels, "channel");
  expect_same_records(v.samplers, c.samplers, "sampler");
  expect_same_records(v.tags, c.tags, "tag");
  EXPECT_EQ(v.anim_data, c.anim_data);
  EXPECT_TRUE(blob_equals(v.expression_data, c.expression_data));
  expect_drawable(v);
}

// Each check of the version 3 records, on the posed pack (see make_posed_contents()).
TEST(PackReader, RejectsInvalidVersion3Records) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    const char* message;  // a part of the expected message
    void (*edit)(PackContents&);
  };
  const Case cases[] = {
      // models own disjoint ranges
      {"model 2 \"walker\": nodes [0, 3) must lie inside the 2 nodes", [](auto& c) { c.models[2].node_count = 3; }},
      {"model 2 \"walker\": node 0 already belongs to model 1",
       [](auto& c) { c.models[1].first_node = 0; c.models[1].node_count = 1; }},
      {"model 2 \"walker\": part 3 already belongs to model 1", [](auto& c) { c.models[1].part_count = 3; }},
      {"model 2 \"walker\": skins [0, 2) must lie inside the 1 skins", [](auto& c) { c.models[2].skin_count = 2; }},
      {"model 2 \"walker\": clips [1, 3) must lie inside the 2 clips", [](auto& c) { c.models[2].first_clip = 1; }},
      {"model 2 \"walker\": tags [0, 2) must lie inside the 1 tags", [](auto& c) { c.models[2].tag_count = 2; }},
      // nodes
      {"node 1 \"arm\": parent is 1; expected a node before this one", [](auto& c) { c.nodes[1].parent = 1; }},
      {"node 1 \"arm\": parent is 0, which is not in the node's model",
       [](auto& c) { c.models[2].first_node = 1; c.models[2].node_count = 1; c.models[1].node_count = 1; c.skins[0].joint_count = 1; c.joints[0].node = 1; c.skins[0].skeleton = kNone; c.parts[3].node = kNone; c.parts[4].node = kNone; c.channels[1].node = 1; c.channels[1].path = u(ChannelPath::Translation); }},
      {"node 0 \"root\": weights (offset 42, 2 floats) must lie inside the 43 floats of AnimData",
       [](auto& c) { c.nodes[0].weight_count = 2; }},
      // parts
      {"part 3: node is 2; expected a node of its model",
       [](auto& c) { c.parts[3].node = 2; c.nodes.push_back(c.nodes[1]); c.nodes.back().parent = kNone; }},
      {"part 1: skin is 0; expected a skin of its model", [](auto& c) { c.parts[1].skin = 0; }},
      {"part 4: skin is 0, but mesh 3 has no Joints and Weights streams", [](auto& c) { c.parts[4].skin = 0; }},
      {"part 3: mesh 2 has joint index 2, not below skin 0's joint_count (2)",
       [](auto& c) { c.vertex_data[c.streams[8].offset + 5] = 2; }},
      {"mesh 2: the weights of vertex 1 sum to 0.5; expected 1",
       [](auto& c) { std::memcpy(&c.vertex_data[c.streams[9].offset + 16], "\0\0\0\x3f", 4); }},
      // skins and joints
      {"skin 0 \"body\": joint_count is 0; expected 1 to 256", [](auto& c) { c.skins[0].joint_count = 0; }},
      {"skin 0 \"body\": joints [1, 3) must lie inside the 2 joints", [](auto& c) { c.skins[0].first_joint = 1; }},
      {"joint 1: node is 2; expected a node of skin 0's model",
       [](auto& c) { c.joints[1].node = 2; c.nodes.push_back(c.nodes[1]); c.nodes.back().parent = kNone; }},
      {"skin 0 \"body\": skeleton is 5", [](auto& c) { c.skins[0].skeleton = 5; }},
      {"joint 0: inverse_bind[3] is nan", [](auto& c) { c.joints[0].inverse_bind[3] = kNaN; }},
      // morphs
      {"mesh 2: morph_count is 65; expected at most 64", [](auto& c) { c.meshes[2].morph_count = 65; }},
      {"morph target 0 \"bulge\": has a stream other than Position, Normal or Tangent",
       [](auto& c) { c.streams[10] = c.streams[8]; c.streams[10].offset = c.streams[8].offset; }},
      // frames
      {"vertex frame 1 \"run2\": stream_count is 1; expected 2", [](auto& c) { c.frames[1].stream_count = 1; }},
      // clips, channels, samplers
      {"clip 0 \"wave\": duration is -1", [](auto& c) { c.clips[0].duration = -1; }},
      {"clip 1 \"still\": channel 2 already belongs to clip 0",
       [](auto& c) { c.clips[1].first_channel = 2; c.clips[1].channel_count = 1; }},
      {"channel 0: node is 2; expected a node of clip 0's model",
       [](auto& c) { c.channels[0].node = 2; c.nodes.push_back(c.nodes[1]); c.nodes.back().parent = kNone; }},
      {"channel 0: sampler is 3", [](auto& c) { c.channels[0].sampler = 3; }},
      {"channel 1: sampler 0 is already used by channel 0", [](auto& c) { c.channels[1].sampler = 0; }},
      {"channel 2: path is 5, not a known ChannelPath", [](auto& c) { c.channels[2].path = kChannelPathCount; }},
      {"channel 2: node is 0; expected none for a VertexFrame channel", [](auto& c) { c.channels[2].node = 0; }},
      {"channel 0: sampler 0 has 3 components; a Rotation channel has 4", [](auto& c) { c.samplers[0].components = 3; }},
      {"channel 1: sampler 1 has 2 components; the node's meshes have 1 morph targets",
       [](auto& c) { c.samplers[1].components = 2; }},
      {"sampler 0: interpolation is 3, not a known Interpolation", [](auto& c) { c.samplers[0].interpolation = 3; }},
      {"sampler 0: key_count is 0; expected at least 1", [](auto& c) { c.samplers[0].key_count = 0; }},
      {"sampler 1: key time 1 is 0, not after the previous key's 0; expected strictly increasing times",
       [](auto& c) { c.anim_data[11] = 0; }},
      {"sampler 1: the first key time is -1; expected 0 or more", [](auto& c) { c.anim_data[10] = -1; c.anim_data[11] = 0; }},
      {"sampler 1: outputs (offset 40, 6 floats) must lie inside the 43 floats of AnimData",
       [](auto& c) { c.samplers[1].interpolation = u(Interpolation::CubicSpline); c.samplers[1].output_offset = 40; }},
      {"sampler 2: inputs (offset 42, 2 floats) must lie inside the 43 floats of AnimData",
       [](auto& c) { c.samplers[2].input_offset = 42; }},
      {"channel 2: sampler 2 value 1 is 2; expected a whole frame index below the model's 2 frames",
       [](auto& c) { c.anim_data[17] = 2; }},
      {"channel 2: sampler 2 value 0 is 0.5; expected a whole frame index", [](auto& c) { c.anim_data[16] = 0.5f; }},
      {"AnimData float 5 is nan", [](auto& c) { c.anim_data[5] = kNaN; }},
      // tags
      {"tag 0 \"tag_weapon\": frame_count is 3; expected the model's 2 vertex frames",
       [](auto& c) { c.tags[0].frame_count = 3; c.anim_data.resize(60, 0); }},
      {"tag 0 \"tag_weapon\": data (offset 30, 24 floats) must lie inside the 43 floats of AnimData",
       [](auto& c) { c.tags[0].data_offset = 30; }},
      {"model 2 \"walker\": mesh 3 has 2 vertex frames but mesh 2 has 1",
       [](auto& c) {
         c.meshes[2].first_frame = 2;
         c.meshes[2].frame_count = 1;
         c.frames.push_back({{}, static_cast<std::uint32_t>(c.streams.size()), 2, {0, 0, 0}, {1, 1, 0}});
         append_stream(c, StreamSemantic::Position, 3, {0, 0, 0, 1, 0, 0, 0, 1, 0});
         append_stream(c, StreamSemantic::Normal, 3, {0, 0, 1, 0, 0, 1, 0, 0, 1});
       }},
      // entities
      {"entity 4 \"walker\": clip is 2; expected a clip of its model", [](auto& c) { c.clips.push_back(c.clips[1]); c.entities[4].clip = 2; }},
      {"entity 3 \"ground\": clip is 0; expected a clip of its model", [](auto& c) { c.entities[3].clip = 0; }},
      {"entity 4 \"walker\": clip_mode is 3, not a known PathMode", [](auto& c) { c.entities[4].clip_mode = kPathModeCount; }},
      {"entity 4 \"walker\": fade_mode is 3, not a known PathMode", [](auto& c) { c.entities[4].fade_mode = 3; }},
      {"entity 4 \"walker\": fade_duration is -1", [](auto& c) { c.entities[4].fade_duration = -1; }},
      {"entity 5 \"sword\": attach_kind is 3, not a known AttachKind", [](auto& c) { c.entities[5].attach_kind = 3; }},
      {"entity 5 \"sword\": attach_index is 1; expected a tag of the parent's model",
       [](auto& c) { c.entities[5].attach_index = 1; }},
      {"entity 5 \"sword\": attach_index is 2; expected a node of the parent's model",
       [](auto& c) { c.entities[5].attach_kind = u(AttachKind::Node); c.entities[5].attach_index = 2; }},
      {"entity 3 \"ground\": attach_kind is 1 without a parent",
       [](auto& c) { c.entities[3].attach_kind = u(AttachKind::Tag); c.entities[3].attach_index = 0; }},
      // animators
      {"not a known AnimatorKind", [](auto& c) { c.animators[1].kind = kAnimatorKindCount; }},
      {"animator 3: expression [0, 2) must lie inside the 1-byte Expressions section",
       [](auto& c) { c.animators[3].expression_size = 2; }},
      {"animator 3: expression code is invalid", [](auto& c) { c.expression_data = {u8(ExprOp::Add)}; }},
      {"animator 3: component is 3", [](auto& c) { c.animators[3].component = 3; }},
      {"animator 4: restitution is 1.5; expected 0 to 1", [](auto& c) { c.animators[4].restitution = 1.5f; }},
      {"animator 4: max_bounces is 1001; expected at most 1000", [](auto& c) { c.animators[4].max_bounces = 1001; }},
      {"animator 2: interpolation is 4, not a known PathInterpolation",
       [](auto& c) { c.animators[2].interpolation = kPathInterpolationCount; }},
      {"animator 2: orient is 2, not a known Orient", [](auto& c) { c.animators[2].orient = kOrientCount; }},
      {"keyframe 1: easing is 4, not a known Easing", [](auto& c) { c.keyframes[1].easing = kEasingCount; }},
  };
  for (const Case& rc : cases) {
    SCOPED_TRACE(rc.message);
    PackContents c = make_posed_contents();
    rc.edit(c);
    const Bytes b = write_pack(c);
    const ReadResult r = read_pack(b);
    const ReadFailure* f = failure_of(r);
    ASSERT_NE(f, nullptr) << "accepted";
    EXPECT_EQ(f->code, ReadError::BadRecord) << describe(r);
    EXPECT_NE(f->message.find(rc.message), std::string::npos) << f->message;
  }
}

TEST(PackReader, ReportsTheOffsetOfTheBadField) {
  PackContents c = make_contents();
  c.entities[3].model = 9;
  Bytes b = write_pack(c);
  EXPECT_EQ(expect_refused(b, ReadError::BadRecord).offset,
            section_offset(b, SectionKind::Entities) + 3 * sizeof(EntityRecord) + offsetof(EntityRecord, model));

  // The material fields of version 2, at the element that is wrong (offsets 48 and 64 as
  // documented, written here as numbers so a layout change cannot move both sides at once).
  c = make_contents();
  c.materials[2].emissive[2] = -2;
  b = write_pack(c);
  EXPECT_EQ(expect_refused(b, ReadError::BadRecord).offset, section_offset(b, SectionKind::Materials) + 2 * 192 + 48 + 8);
  c = make_contents();
  c.materials[1].uv_transform[4] = std::numeric_limits<float>::infinity();
  b = write_pack(c);
  EXPECT_EQ(expect_refused(b, ReadError::BadRecord).offset, section_offset(b, SectionKind::Materials) + 1 * 192 + 64 + 16);

  // The same kind of damage made to the file's bytes, checksum re-fixed.
  b = write_pack(make_contents());
  const std::uint64_t parent_at =
      section_offset(b, SectionKind::Entities) + 1 * sizeof(EntityRecord) + offsetof(EntityRecord, parent);
  put32(b, parent_at, 1);
  refix_checksum(b);
  const ReadFailure f = expect_refused(b, ReadError::BadRecord);
  EXPECT_EQ(f.offset, parent_at);
  EXPECT_NE(f.message.find("entity 1 \"arm\": parent is 1"), std::string::npos) << f.message;

  PackContents bad_index = make_contents();
  put32(bad_index.index_data, 8, 3);
  b = write_pack(bad_index);
  EXPECT_EQ(expect_refused(b, ReadError::BadRecord).offset, section_offset(b, SectionKind::Indices) + 8);
}

TEST(PackReader, ChecksIndicesSharedBetweenMeshesAgainstEachMesh) {
  // Mesh 0 reuses the quad's indices but owns only 3 vertices: index 3 is out of its range
  // even though the quad alone would accept it.
  PackContents c = make_contents();
  c.meshes[0].index_offset = 16;
  c.meshes[0].index_count = 6;
  const ReadFailure f = expect_refused(write_pack(c), ReadError::BadRecord);
  EXPECT_NE(f.message.find("mesh 0: index 5 is 3"), std::string::npos) << f.message;
  // Sharing is fine when every mesh's vertex count covers the indices (mesh 0 given its own
  // streams of 4 vertices; the old ones are left unused, which is allowed).
  c.meshes[0].first_stream = static_cast<std::uint32_t>(c.streams.size());
  append_stream(c, StreamSemantic::Position, 3, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  append_stream(c, StreamSemantic::Normal, 3, {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
  c.meshes[0].stream_count = 2;
  c.meshes[0].vertex_count = 4;
  const Bytes b = write_pack(c);  // the view refers into it
  const ReadResult r = read_pack(b);
  EXPECT_FALSE(failure_of(r)) << describe(r);
}

// What version 2 added, at values other than the neutral ones: glowing and unlit materials, a
// transformed texture, entities without a model at the root and under a parent.
TEST(PackReader, AcceptsVersion2MaterialsAndModelLessEntities) {
  PackContents c = make_contents();
  c.materials[0].emissive = {0, 0, 0};  // zero is allowed, also as -0
  c.materials[0].emissive[1] = -0.0f;
  c.materials[2].shading = u(Shading::Unlit);
  c.materials[2].uv_transform = {0, -1, 1, 1, 0, 0};  // a quarter turn: any finite values
  c.entities[2].model = kNone;  // a model-less child of a model-less root's child
  c.entities[3].model = kNone;
  const Bytes b = write_pack(c);
  const ReadResult r = read_pack(b);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  expect_drawable(v);
  EXPECT_EQ(v.entities[0].model, kNone);
  EXPECT_EQ(v.entities[2].model, kNone);
  EXPECT_EQ(v.materials[3].shading, u(Shading::Unlit));
}

TEST(PackReader, AcceptsEmptyRangesAndUnusedFields) {
  PackContents c = make_contents();
  c.models[0] = {{}, kNone, 0, {0, 0, 0}, 0, {0, 0, 0}, 0, kNone, 0, kNone, 0, kNone, 0, kNone, 0};  // an empty range may point anywhere
  c.entities[3].first_animator = kNone;
  c.animators[1].channel = 77;  // Spin does not use channel, component or path_mode
  c.animators[1].component = c.animators[1].path_mode = 9;
  c.scene.sky_kind = u(SkyKind::Color);
  c.scene.environment = kNone;
  const Bytes b = write_pack(c);  // the view refers into it
  const ReadResult r = read_pack(b);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  expect_drawable(std::get<PackView>(r));
}

}  // namespace
}  // namespace diorama::pack
