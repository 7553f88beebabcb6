// The pack writer and the reader's acceptance: byte layout, determinism, round trip of every
// record and blob, the version 4.0 golden file, and newer minor versions.
#include <gtest/gtest.h>

#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "pack/pack_reader.h"
#include "pack/pack_writer.h"
#include "tests/pack_test_util.h"

namespace diorama::pack {
namespace {

using namespace test_util;

// ---------------------------------------------------------------------------------------------
// Writer

TEST(StringTable, StoresEachDistinctStringOnceInOrder) {
  std::string blob;
  StringTable t(blob);
  const StringRef a = t.add("camera");
  const StringRef b = t.add("light");
  const StringRef a2 = t.add("camera");
  const StringRef inner = t.add("ame");  // inside "camera", but only whole strings are shared
  const StringRef inner2 = t.add("ame");
  const StringRef empty = t.add("");
  EXPECT_EQ(blob, "cameralightame");
  EXPECT_TRUE(same(inner2, inner));
  EXPECT_TRUE(same(a, StringRef{0, 6}));
  EXPECT_TRUE(same(b, StringRef{6, 5}));
  EXPECT_TRUE(same(a2, a));
  EXPECT_EQ(blob.substr(inner.offset, inner.length), "ame");
  EXPECT_EQ(empty.length, 0u);
  EXPECT_LE(empty.offset, blob.size());
}

TEST(PackWriter, LaysOutHeaderAndSectionsAsDocumented) {
  const PackContents c = make_contents();
  const Bytes b = write_pack(c);
  ASSERT_GE(b.size(), kHeaderSize);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 8), "DIORPACK");
  EXPECT_EQ(get_le(b, 8, 2), kVersionMajor);
  EXPECT_EQ(get_le(b, 10, 2), kVersionMinor);
  EXPECT_EQ(get32(b, 12), 0u);
  EXPECT_EQ(get64(b, 16), b.size());
  EXPECT_EQ(get32(b, 32), 29u);
  EXPECT_EQ(get32(b, 36), kHeaderSize);
  for (std::size_t i = 40; i < kHeaderSize; ++i) EXPECT_EQ(b[i], 0) << "reserved byte " << i;

  // The checksum is XXH3-64 of the file with its own field zeroed, computed here directly.
  Bytes zeroed = b;
  put64(zeroed, kChecksumAt, 0);
  EXPECT_EQ(get64(b, kChecksumAt), XXH3_64bits(zeroed.data(), zeroed.size()));
  EXPECT_EQ(get64(b, kChecksumAt), compute_checksum(b.data(), b.size()));

  const std::array<std::pair<const char*, std::uint32_t>, 29> order = {{
      {"STRS", 1}, {"SCNE", 216}, {"CAMS", 56}, {"LGHT", 112}, {"TEXR", 64}, {"MATL", 192},
      {"MESH", 64}, {"MODL", 80}, {"PART", 80}, {"ENTS", 136}, {"ANIM", 136}, {"KEYS", 48},
      {"VTXS", 1}, {"IDXS", 1}, {"TEXD", 1}, {"STRM", 32}, {"MRPH", 24}, {"FRMS", 40},
      {"NODE", 64}, {"SKIN", 24}, {"JNTS", 72}, {"CLIP", 24}, {"CHAN", 16}, {"SMPL", 24},
      {"TAGS", 16}, {"ANMD", 1}, {"EXPR", 1}, {"PARM", 64}, {"SHDR", 16}}};
  std::uint64_t end = kHeaderSize + 29 * kEntrySize;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::size_t e = kHeaderSize + i * kEntrySize;
    EXPECT_EQ(std::string(b.begin() + e, b.begin() + e + 4), order[i].first);
    EXPECT_EQ(get32(b, e + 4), order[i].second) << order[i].first;
    const std::uint64_t offset = get64(b, e + 8);
    const std::uint64_t size = get64(b, e + 16);
    EXPECT_EQ(offset % kSectionAlignment, 0u) << order[i].first;
    EXPECT_GE(offset, end) << order[i].first << " must follow the previous section";
    EXPECT_LT(offset, end + kSectionAlignment) << order[i].first << " must not leave a gap";
    for (std::uint64_t p = end; p < offset; ++p) EXPECT_EQ(b[p], 0) << "padding byte " << p;
    EXPECT_EQ(size, get64(b, e + 24) * order[i].second) << order[i].first;
    end = offset + size;
  }
  EXPECT_EQ(end, b.size());

  // A few fields at their documented offsets, as little-endian bytes.
  const std::uint64_t cams = section_offset(b, SectionKind::Cameras);
  EXPECT_EQ(get32(b, cams + 56 + 20), std::bit_cast<std::uint32_t>(35.0f));  // cameras[1].yfov
  const std::uint64_t meshes = section_offset(b, SectionKind::Meshes);
  EXPECT_EQ(get32(b, meshes + 64 + 4), 6u);    // meshes[1].index_count
  EXPECT_EQ(get64(b, meshes + 64 + 8), 16u);   // meshes[1].index_offset
  EXPECT_EQ(get32(b, meshes + 64 + 16), 3u);   // meshes[1].first_stream
  EXPECT_EQ(get32(b, meshes + 64 + 20), 3u);   // meshes[1].stream_count
  const std::uint64_t streams = section_offset(b, SectionKind::Streams);
  EXPECT_EQ(get32(b, streams + 5 * 32 + 0), u(StreamSemantic::TexCoord));  // streams[5].semantic
  EXPECT_EQ(get32(b, streams + 5 * 32 + 12), 2u);    // streams[5].components
  EXPECT_EQ(get64(b, streams + 5 * 32 + 16), 224u);  // streams[5].offset
  EXPECT_EQ(get64(b, streams + 5 * 32 + 24), 32u);   // streams[5].size
  const std::uint64_t ents = section_offset(b, SectionKind::Entities);
  EXPECT_EQ(get32(b, ents + 2 * 136 + 8), 1u);  // entities[2].parent
  EXPECT_EQ(get32(b, ents + 0 * 136 + 56 + 12), std::bit_cast<std::uint32_t>(0.9238795f));  // rotation.w
  EXPECT_EQ(get32(b, ents + 0 * 136 + 12), kNone);  // entities[0].model: a pivot
  EXPECT_EQ(get32(b, ents + 0 * 136 + 88), kNone);  // entities[0].clip
  const std::uint64_t mats = section_offset(b, SectionKind::Materials);
  EXPECT_EQ(get32(b, mats + 3 * 192 + 8), 4u);  // materials[3].shading: Unlit
  EXPECT_EQ(get32(b, mats + 1 * 192 + 48 + 4), std::bit_cast<std::uint32_t>(0.5f));   // emissive.g
  EXPECT_EQ(get32(b, mats + 1 * 192 + 60), 0u);                                       // pad0
  EXPECT_EQ(get32(b, mats + 1 * 192 + 64 + 8), std::bit_cast<std::uint32_t>(0.25f));  // uv_transform[2]
  EXPECT_EQ(get32(b, mats + 1 * 192 + 64 + 20), std::bit_cast<std::uint32_t>(-0.5f)); // uv_transform[5]
  const std::uint64_t anims = section_offset(b, SectionKind::Animators);
  EXPECT_EQ(get32(b, anims + 2 * 136 + 48 + 4), 3u);  // animators[2].track_first[Rotate]
  const std::uint64_t strs = section_offset(b, SectionKind::Strings);
  EXPECT_EQ(std::string(b.begin() + strs, b.begin() + strs + 10), "demo scene");
}

TEST(PackWriter, OutputIsDeterministicAndPaddingIsZeroed) {
  const PackContents c = make_contents();
  const Bytes first = write_pack(c);
  EXPECT_EQ(first, write_pack(c));
  EXPECT_EQ(first, write_pack(make_contents()));
  PackContents dirty = c;
  dirty.scene.pad2 = 0xDEADBEEF;
  dirty.cameras[0].pad = {1, 2};
  dirty.entities[3].pad0 = 9;
  dirty.lights[1].pad4 = 5;
  dirty.materials[2].pad1 = 7;
  dirty.animators[0].pad0 = 3;
  dirty.materials[1].pad0 = 0xFFFFFFFF;
  EXPECT_EQ(write_pack(dirty), first);
}

// The compiler writes its contents by move, so that a large mesh is not held twice: the same
// bytes, and the big blobs freed (capacity 0) once they are copied.
TEST(PackWriter, WritingMovedContentsGivesTheSameBytesAndFreesTheBlobs) {
  PackContents c = make_contents();
  ASSERT_FALSE(c.vertex_data.empty());
  ASSERT_FALSE(c.index_data.empty());
  ASSERT_FALSE(c.texel_data.empty());
  const Bytes copied = write_pack(static_cast<const PackContents&>(c));
  EXPECT_FALSE(c.vertex_data.empty());  // the copying overload leaves them
  EXPECT_EQ(write_pack(std::move(c)), copied);
  EXPECT_EQ(c.vertex_data.capacity(), 0u);  // NOLINT(bugprone-use-after-move): what it promises
  EXPECT_EQ(c.index_data.capacity(), 0u);
  EXPECT_EQ(c.texel_data.capacity(), 0u);
}

TEST(PackWriter, WritesEveryRecordSectionEvenWhenEmpty) {
  PackContents c;
  c.scene.duration = 1;
  c.scene.frame_rate = 24;
  c.scene.environment = kNone;
  c.cameras.push_back({{}, {0, 0, 0}, 60, {0, 0, 0, 1}, 1, 2, {}});
  const Bytes b = write_pack(c);
  const ReadResult r = read_pack(b);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  EXPECT_EQ(v.sections.size(), 29u);
  EXPECT_TRUE(v.entities.empty());
  EXPECT_TRUE(v.vertex_data.empty());
  for (const SectionEntry& e : v.sections) EXPECT_EQ(e.offset % kSectionAlignment, 0u);
}

// ---------------------------------------------------------------------------------------------
// Reader: acceptance

TEST(PackReader, RoundTripsEveryRecordAndBlob) {
  const PackContents c = make_contents();
  const Bytes b = write_pack(c);
  const ReadResult r = read_pack(b);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  EXPECT_EQ(v.header.version_major, kVersionMajor);
  EXPECT_EQ(v.header.file_size, b.size());
  EXPECT_TRUE(same(v.scene, c.scene));
  expect_same_records(v.cameras, c.cameras, "camera");
  expect_same_records(v.lights, c.lights, "light");
  expect_same_records(v.textures, c.textures, "texture");
  expect_same_records(v.materials, c.materials, "material");
  expect_same_records(v.meshes, c.meshes, "mesh");
  expect_same_records(v.models, c.models, "model");
  expect_same_records(v.parts, c.parts, "part");
  expect_same_records(v.entities, c.entities, "entity");
  expect_same_records(v.animators, c.animators, "animator");
  expect_same_records(v.keyframes, c.keyframes, "keyframe");
  expect_same_records(v.streams, c.streams, "stream");
  EXPECT_EQ(v.strings, c.strings);
  EXPECT_TRUE(blob_equals(v.vertex_data, c.vertex_data));
  EXPECT_TRUE(blob_equals(v.index_data, c.index_data));
  EXPECT_TRUE(blob_equals(v.texel_data, c.texel_data));
  // Blobs are views into the caller's buffer, not copies.
  EXPECT_GE(v.texel_data.data(), b.data());
  EXPECT_LE(v.texel_data.data() + v.texel_data.size(), b.data() + b.size());
  EXPECT_EQ(v.str(v.cameras[1].name), "close-up");
  EXPECT_EQ(v.str(v.entities[2].name), "hand");
  // The version 2 fields at values other than their neutral ones (expect_same_records compares
  // bytes; these say which values those are).
  EXPECT_EQ(v.entities[0].model, kNone);
  EXPECT_EQ(v.materials[3].shading, u(Shading::Unlit));
  EXPECT_EQ(v.materials[1].emissive, (std::array<float, 3>{0.25f, 0.5f, 1.5f}));
  EXPECT_EQ(v.materials[1].uv_transform, (std::array<float, 6>{2, 0, 0.25f, 0, 3, -0.5f}));
  EXPECT_EQ(v.materials[1].alpha_mode, u(AlphaMode::Mask));
  EXPECT_EQ(v.materials[1].outline_width, 3.0f);
  EXPECT_EQ(v.materials[2].param_count, 1u);
  EXPECT_EQ(v.lights[0].shadow_resolution, 1024u);
  ASSERT_EQ(v.sections.size(), 29u);
  EXPECT_EQ(v.sections[0].kind, u(SectionKind::Strings));
  EXPECT_EQ(v.sections[14].kind, u(SectionKind::TexelData));
  EXPECT_EQ(v.sections[26].kind, u(SectionKind::Expressions));
  EXPECT_EQ(v.sections[27].kind, u(SectionKind::Params));
  EXPECT_EQ(v.sections[28].kind, u(SectionKind::Shaders));
  expect_drawable(v);
}

TEST(PackReader, ReadsFromAnUnalignedBuffer) {
  const Bytes b = write_pack(make_contents());
  std::vector<std::uint8_t> storage(b.size() + 1);
  std::copy(b.begin(), b.end(), storage.begin() + 1);
  const ReadResult r = read_pack(std::span<const std::uint8_t>(storage.data() + 1, b.size()));
  ASSERT_FALSE(failure_of(r)) << describe(r);
  EXPECT_TRUE(same(std::get<PackView>(r).meshes[1], make_contents().meshes[1]));
}

Bytes read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  return Bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A version 4.0 pack kept as bytes: the writer's output may change only on purpose, and every
// later reader of major version 4 must still accept it. On a mismatch the new bytes are left in
// the working folder for review; copy them over the golden file only with a format change.
TEST(PackFormat, MatchesTheVersion4GoldenBlob) {
  const std::string path = DIORAMA_SOURCE_DIR "/tests/data/pack/demo-v4.0.pack";
  const Bytes golden = read_bytes(path);
  const Bytes written = write_pack(make_contents());
  if (golden != written) {
    std::ofstream("demo-v4.0.actual.pack", std::ios::binary)
        .write(reinterpret_cast<const char*>(written.data()), std::streamsize(written.size()));
    const auto diff = std::mismatch(golden.begin(), golden.end(), written.begin(), written.end());
    ADD_FAILURE() << path << " (" << golden.size() << " bytes) differs from the writer's "
                  << written.size() << " bytes from byte " << (diff.first - golden.begin());
  }
  const ReadResult r = read_pack(golden);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  expect_same_records(std::get<PackView>(r).animators, make_contents().animators, "animator");
  expect_same_records(std::get<PackView>(r).materials, make_contents().materials, "material");
  expect_same_records(std::get<PackView>(r).params, make_contents().params, "parameter");
  expect_same_records(std::get<PackView>(r).lights, make_contents().lights, "light");
}

// The last version 1.0, 2.0 and 3.0 goldens, kept to show that a pack from an older compiler
// is refused by name and version (recompile it), not misread: 1 and 2 point meshes at one
// interleaved vertex blob, which version 3 replaced with streams; version 4 grew the scene,
// light and material records and added shading models.
TEST(PackFormat, RefusesTheOlderGoldenBlobsByVersion) {
  for (const char* version : {"1.0", "2.0", "3.0"}) {
    const Bytes old = read_bytes(std::string(DIORAMA_SOURCE_DIR "/tests/data/pack/demo-v") + version + ".pack");
    ASSERT_GT(old.size(), 64u);
    const ReadResult r = read_pack(old);
    const ReadFailure* f = failure_of(r);
    ASSERT_NE(f, nullptr) << "a version " << version << " pack was accepted";
    EXPECT_EQ(f->code, ReadError::UnsupportedVersion);
    EXPECT_EQ(f->offset, 8u);
    EXPECT_EQ(f->message, std::string("pack version ") + version +
                              " was written by an older diorama-compile; this reader reads version 4.x: "
                              "recompile the scene with this diorama-compile");
  }
}

TEST(PackReader, AcceptsNewerMinorVersionAndSkipsItsUnknownSections) {
  const Bytes b = write_pack(make_contents());
  Bytes newer = b;
  put_le(newer, 10, kVersionMinor + 1, 2);
  refix_checksum(newer);
  ASSERT_FALSE(failure_of(read_pack(newer))) << describe(read_pack(newer));

  const Bytes extended = with_extra_section(b, fourcc('N', 'E', 'W', 'S'), kVersionMinor + 1);
  const ReadResult r = read_pack(extended);
  ASSERT_FALSE(failure_of(r)) << describe(r);
  const PackView& v = std::get<PackView>(r);
  EXPECT_EQ(v.sections.size(), 30u);
  EXPECT_EQ(v.sections[29].kind, fourcc('N', 'E', 'W', 'S'));
  expect_same_records(v.entities, make_contents().entities, "entity");
  EXPECT_TRUE(blob_equals(v.texel_data, make_contents().texel_data));
}

}  // namespace
}  // namespace diorama::pack
