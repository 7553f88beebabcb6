// The strict PNG decoder (common/png_decode.h) through both of its users: the compiler's image
// stage (E0401/E0402) and diorama-diff (E0801). Every file the PNG specification forbids is
// refused by both, real damaged files included, and a texture's pack is the same on every run.
#include "common/png_decode.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "compiler/image/image.h"
#include "diff/png_io.h"
#include "tests/png_craft.h"
#include "tests/test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
namespace craft = diorama::testing::png;
using Bytes = std::vector<std::uint8_t>;
using diorama::testing::q;
using diorama::testing::read_bytes;
using diorama::testing::run_program;
using diorama::testing::TempDir;

fs::path data_image(const char* name) { return diorama::testing::source_dir() / "tests/data/images" / name; }

struct Both {
  std::optional<Image> compiler;
  Diagnostics diags;
  diff::Result<diff::Image> diff = diff::DiffError{diff::DiffCode::ImageRead, "", "not run"};
};

Both decode_both(const Bytes& bytes, const std::string& name = "t.png") {
  Both b;
  b.compiler = decode_image(bytes, ImageLimits{}, SourceLoc{"scene.yaml", 4, 9}, "texture 't' (" + name + ")",
                            b.diags);
  b.diff = diff::decode_png(bytes, name);
  return b;
}

// Both users refuse `bytes`: the compiler with E0401 naming the file, the diff tool with E0801
// naming it; `fragment` must appear in both messages.
void expect_refused(const Bytes& bytes, const std::string& fragment, const char* what) {
  SCOPED_TRACE(what);
  const Both b = decode_both(bytes, "t.png");
  EXPECT_FALSE(b.compiler) << "the compiler decoded it";
  ASSERT_EQ(b.diags.items().size(), 1u);
  const Diagnostic& d = b.diags.items()[0];
  EXPECT_EQ(d.code, Code::ImageMalformed) << d.message;
  EXPECT_NE(d.message.find("t.png"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find(fragment), std::string::npos) << d.message;
  ASSERT_FALSE(b.diff) << "the diff tool decoded it";
  EXPECT_EQ(b.diff.error().code, diff::DiffCode::ImageRead);
  EXPECT_EQ(b.diff.error().where, "t.png");
  EXPECT_NE(b.diff.error().message.find(fragment), std::string::npos) << b.diff.error().message;
}

// --- The good files the mutations start from ---------------------------------------------------

TEST(PngDecode, WellFormedBasesDecodeInBoth) {
  const Both pal = decode_both(craft::file(craft::palette_chunks(2)));
  ASSERT_TRUE(pal.compiler) << pal.diags.items().at(0).message;
  EXPECT_EQ(pal.compiler->rgba, (Bytes{0, 0, 255, 255, 0, 0, 255, 255, 0, 0, 255, 255, 0, 0, 255, 255,
                                       0, 0, 255, 255, 0, 0, 255, 255, 0, 0, 255, 255, 0, 0, 255, 255}));
  ASSERT_TRUE(pal.diff) << diff::format_error(pal.diff.error());
  EXPECT_EQ(pal.diff->pixels, pal.compiler->rgba);

  const Both rgb = decode_both(craft::file(craft::rgb_chunks()));
  ASSERT_TRUE(rgb.compiler);
  ASSERT_TRUE(rgb.diff);
  EXPECT_EQ(rgb.diff->pixels, rgb.compiler->rgba);
  EXPECT_EQ(rgb.compiler->rgba[0], 10);
  EXPECT_EQ(rgb.compiler->rgba[3], 255);
}

// --- Palette indices -----------------------------------------------------------------------------

TEST(PngDecode, PaletteIndexPastTheEndIsRefused) {
  // Index 3 of a 3-entry palette: one past the end, the boundary libpng 1.6.39 compares with >.
  expect_refused(craft::file(craft::palette_chunks(3)), "palette index 3", "index == entries");
  expect_refused(craft::file(craft::palette_chunks(200)), "palette index 200", "index 200");
  // Low bit depths: a 2-bit image whose pixels are all index 3, with a 2-entry palette.
  expect_refused(craft::file({{"IHDR", craft::ihdr(8, 1, 2, 3)},
                              {"PLTE", {1, 2, 3, 4, 5, 6}},
                              {"IDAT", craft::zlib({0, 0xFF, 0xFF})},
                              {"IEND", {}}}),
                 "palette index 3", "2-bit");
}

TEST(PngDecode, SharedPaletteFilesAreRefused) {
  const Bytes out_of_range = read_bytes(data_image("palette_index_out_of_range.png"));
  ASSERT_EQ(out_of_range.size(), 89u);
  expect_refused(out_of_range, "palette index 200", "palette_index_out_of_range.png");
  const Bytes bad_adler = read_bytes(data_image("bad_adler_palette.png"));
  ASSERT_FALSE(bad_adler.empty());
  expect_refused(bad_adler, "", "bad_adler_palette.png (any reason: it has two faults)");
}

// --- Checksums -----------------------------------------------------------------------------------

TEST(PngDecode, BadCrcsAreRefused) {
  auto chunks = craft::palette_chunks(1);
  chunks[2].bad_crc = true;
  expect_refused(craft::file(chunks), "IDAT: CRC error", "IDAT");
  chunks = craft::palette_chunks(1);
  chunks[0].bad_crc = true;
  expect_refused(craft::file(chunks), "IHDR: CRC error", "IHDR");
  chunks = craft::palette_chunks(1);
  chunks[3].bad_crc = true;
  expect_refused(craft::file(chunks), "IEND: CRC error", "IEND");
  // Ancillary chunks: libpng would only warn and drop them by default.
  auto rgb = craft::rgb_chunks();
  rgb.insert(rgb.begin() + 1, craft::Chunk{"tEXt", {'K', 'e', 'y', 0, 'v'}, true});
  expect_refused(craft::file(rgb), "tEXt: CRC error", "tEXt before IDAT");
  rgb = craft::rgb_chunks();
  rgb.insert(rgb.begin() + 2, craft::Chunk{"tEXt", {'K', 'e', 'y', 0, 'v'}, true});
  expect_refused(craft::file(rgb), "tEXt: CRC error", "tEXt after IDAT");
  rgb = craft::rgb_chunks();
  rgb.insert(rgb.begin() + 1, craft::Chunk{"prIv", {1, 2, 3}, true});
  expect_refused(craft::file(rgb), "CRC error", "an unknown ancillary chunk");
}

TEST(PngDecode, BadAdlerIsRefused) {
  auto chunks = craft::palette_chunks(1);
  chunks[2].data = craft::zlib(craft::uniform_rows(2, 4, 1), true);
  expect_refused(craft::file(chunks), "incorrect data check", "palette");
  auto rgb = craft::rgb_chunks();
  Bytes raw;
  for (int y = 0; y < 2; ++y) raw.insert(raw.end(), {0, 10, 20, 30, 10, 20, 30, 10, 20, 30});
  rgb[1].data = craft::zlib(raw, true);
  expect_refused(craft::file(rgb), "incorrect data check", "RGB");
}

// --- Chunk order ---------------------------------------------------------------------------------

TEST(PngDecode, ChunksOutOfOrderAreRefused) {
  const auto base = craft::palette_chunks(1);
  expect_refused(craft::file({base[2], base[0], base[1], base[3]}), "", "IDAT before IHDR");
  expect_refused(craft::file({base[0], base[2], base[1], base[3]}), "", "PLTE after IDAT (palette)");
  expect_refused(craft::file({base[0], base[1], base[3], base[2]}), "", "IDAT after IEND");
  expect_refused(craft::file({base[0], base[1], base[3]}), "", "no IDAT");
  // An RGB image may carry a suggested palette, but only before its IDAT.
  auto rgb = craft::rgb_chunks();
  rgb.insert(rgb.begin() + 2, craft::Chunk{"PLTE", {1, 2, 3}});
  expect_refused(craft::file(rgb), "", "PLTE after IDAT (RGB)");
  // Split IDATs must be consecutive.
  auto split = craft::rgb_chunks();
  const Bytes z = split[1].data;
  split[1].data.assign(z.begin(), z.begin() + 5);
  split.insert(split.begin() + 2, craft::Chunk{"tEXt", {'K', 0, 'v'}});
  split.insert(split.begin() + 3, craft::Chunk{"IDAT", Bytes(z.begin() + 5, z.end())});
  expect_refused(craft::file(split), "", "IDAT, tEXt, IDAT");
  // Two IHDRs.
  expect_refused(craft::file({base[0], base[0], base[1], base[2], base[3]}), "", "IHDR twice");
}

// --- Header values -------------------------------------------------------------------------------

TEST(PngDecode, BadBitDepthsAndMethodsAreRefused) {
  const struct {
    std::uint8_t depth, colour;
  } bad[] = {{4, 2}, {3, 0}, {16, 3}, {1, 6}, {8, 1}, {8, 5}, {0, 0}, {32, 2}};
  for (const auto& b : bad) {
    expect_refused(craft::file({{"IHDR", craft::ihdr(2, 2, b.depth, b.colour)},
                                {"IDAT", craft::zlib(craft::uniform_rows(2, 8, 0))},
                                {"IEND", {}}}),
                   "", ("depth " + std::to_string(b.depth) + " colour " + std::to_string(b.colour)).c_str());
  }
  auto rgb = craft::rgb_chunks();
  rgb[0].data[10] = 1;  // compression method
  expect_refused(craft::file(rgb), "", "compression method 1");
  rgb = craft::rgb_chunks();
  rgb[0].data[11] = 1;  // filter method
  expect_refused(craft::file(rgb), "", "filter method 1");
  rgb = craft::rgb_chunks();
  rgb[0].data[12] = 2;  // interlace method
  expect_refused(craft::file(rgb), "", "interlace method 2");
  // A scanline with filter type 5.
  rgb = craft::rgb_chunks();
  Bytes raw;
  for (int y = 0; y < 2; ++y) raw.insert(raw.end(), {5, 10, 20, 30, 10, 20, 30, 10, 20, 30});
  rgb[1].data = craft::zlib(raw);
  expect_refused(craft::file(rgb), "", "filter type 5");
}

TEST(PngDecode, ZeroAndOversizedSizesAreLimitsInBoth) {
  for (const auto& [w, h] : {std::pair{0u, 2u}, std::pair{3u, 0u}, std::pair{20000u, 1u}, std::pair{1u, 1u << 31}}) {
    auto rgb = craft::rgb_chunks();
    rgb[0].data = craft::ihdr(w, h, 8, 2);
    const Both b = decode_both(craft::file(rgb));
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    EXPECT_FALSE(b.compiler);
    ASSERT_EQ(b.diags.items().size(), 1u);
    EXPECT_EQ(b.diags.items()[0].code, Code::ImageLimit) << b.diags.items()[0].message;
    ASSERT_FALSE(b.diff);
    EXPECT_EQ(b.diff.error().code, diff::DiffCode::ImageRead);
  }
}

// --- Short and long files ------------------------------------------------------------------------

TEST(PngDecode, TruncatedImageDataIsRefused) {
  // The file cut inside its IDAT chunk.
  const Bytes whole = craft::file(craft::rgb_chunks());
  const Bytes cut(whole.begin(), whole.begin() + 33 + 8 + 4);
  expect_refused(cut, "", "cut inside IDAT");
  // A complete, correctly checksummed IDAT whose zlib stream holds one row of two.
  auto rgb = craft::rgb_chunks();
  rgb[1].data = craft::zlib({0, 10, 20, 30, 10, 20, 30, 10, 20, 30});
  expect_refused(craft::file(rgb), "", "one row of two");
  // A zlib stream cut short (no final block, no checksum), in a chunk whose CRC is right.
  rgb = craft::rgb_chunks();
  rgb[1].data.resize(rgb[1].data.size() - 6);
  expect_refused(craft::file(rgb), "", "zlib stream cut short");
  // Every prefix of a good file.
  for (std::size_t n = 0; n < whole.size(); ++n) {
    const Both b = decode_both(Bytes(whole.begin(), whole.begin() + std::ptrdiff_t(n)));
    EXPECT_FALSE(b.compiler) << n;
    EXPECT_FALSE(b.diff) << n;
  }
}

TEST(PngDecode, ExtraImageDataIsRefused) {
  auto rgb = craft::rgb_chunks();
  Bytes raw;
  for (int y = 0; y < 3; ++y) raw.insert(raw.end(), {0, 10, 20, 30, 10, 20, 30, 10, 20, 30});
  rgb[1].data = craft::zlib(raw);  // three rows for a two-row image
  expect_refused(craft::file(rgb), "", "a row too many");
}

TEST(PngDecode, BytesAfterIendAreRefused) {
  Bytes png = craft::file(craft::rgb_chunks());
  png.push_back(0);
  expect_refused(png, "after the IEND chunk", "one byte");
  png = craft::file(craft::rgb_chunks());
  const Bytes again = craft::file(craft::rgb_chunks());
  png.insert(png.end(), again.begin(), again.end());
  expect_refused(png, "after the IEND chunk", "two files concatenated");
}

TEST(PngDecode, EverySingleByteFlipIsRefused) {
  // Every byte after the signature is inside a chunk that a CRC covers.
  const Bytes png = craft::file(craft::palette_chunks(1));
  for (std::size_t i = 8; i < png.size(); ++i) {
    Bytes bad = png;
    bad[i] ^= 0x10;
    const Both b = decode_both(bad);
    EXPECT_FALSE(b.compiler) << "byte " << i;
    EXPECT_FALSE(b.diff) << "byte " << i;
  }
}

// --- Legal variety decodes to the same picture ---------------------------------------------------

TEST(PngDecode, InterlacedAndTransparentPalettesDecode) {
  // 9x9 RGBA, interlaced and not: the same pixels.
  Bytes raw;
  Bytes expect;
  for (std::uint32_t y = 0; y < 9; ++y) {
    raw.push_back(0);
    for (std::uint32_t x = 0; x < 9; ++x) {
      const Bytes px = {std::uint8_t(x * 20), std::uint8_t(y * 25), std::uint8_t(x + y), std::uint8_t(255 - x)};
      raw.insert(raw.end(), px.begin(), px.end());
      expect.insert(expect.end(), px.begin(), px.end());
    }
  }
  const auto plain = png::decode_rgba8(craft::file({{"IHDR", craft::ihdr(9, 9, 8, 6)},
                                                     {"IDAT", craft::zlib(raw)},
                                                     {"IEND", {}}}));
  ASSERT_TRUE(plain) << plain.error().reason;
  EXPECT_EQ(plain->rgba, expect);
  EXPECT_EQ(png::describe(plain->source), "8-bit RGBA");

  // Adam7 passes of the same image, built by hand: pass p takes rows/cols by its start and step.
  const int xs[7] = {0, 4, 0, 2, 0, 1, 0}, ys[7] = {0, 0, 4, 0, 2, 0, 1};
  const int dx[7] = {8, 8, 4, 4, 2, 2, 1}, dy[7] = {8, 8, 8, 4, 4, 2, 2};
  Bytes passes;
  for (int p = 0; p < 7; ++p) {
    for (int y = ys[p]; y < 9; y += dy[p]) {
      bool any = false;
      Bytes row = {0};
      for (int x = xs[p]; x < 9; x += dx[p]) {
        any = true;
        row.insert(row.end(), expect.begin() + (y * 9 + x) * 4, expect.begin() + (y * 9 + x) * 4 + 4);
      }
      if (any) passes.insert(passes.end(), row.begin(), row.end());
    }
  }
  const auto laced = png::decode_rgba8(craft::file({{"IHDR", craft::ihdr(9, 9, 8, 6, 1)},
                                                     {"IDAT", craft::zlib(passes)},
                                                     {"IEND", {}}}));
  ASSERT_TRUE(laced) << laced.error().reason;
  EXPECT_EQ(laced->rgba, expect);
  EXPECT_TRUE(laced->source.interlaced);

  // A 4-bit palette with tRNS: entry 1 half transparent, entry 2 without a tRNS value (opaque).
  const auto pal = png::decode_rgba8(craft::file({{"IHDR", craft::ihdr(2, 1, 4, 3)},
                                                   {"PLTE", {9, 9, 9, 200, 100, 50, 1, 2, 3}},
                                                   {"tRNS", {255, 128}},
                                                   {"IDAT", craft::zlib({0, 0x12})},
                                                   {"IEND", {}}}));
  ASSERT_TRUE(pal) << pal.error().reason;
  EXPECT_EQ(pal->rgba, (Bytes{200, 100, 50, 128, 1, 2, 3, 255}));
  EXPECT_EQ(png::describe(pal->source), "4-bit palette (3 entries) with tRNS transparency");

  // 1-bit grey scales to 0 and 255.
  const auto grey = png::decode_rgba8(craft::file({{"IHDR", craft::ihdr(3, 1, 1, 0)},
                                                    {"IDAT", craft::zlib({0, 0xA0})},
                                                    {"IEND", {}}}));
  ASSERT_TRUE(grey) << grey.error().reason;
  EXPECT_EQ(grey->rgba, (Bytes{255, 255, 255, 255, 0, 0, 0, 255, 255, 255, 255, 255}));
}

TEST(PngDecode, SixteenBitIsTheCallersChoice) {
  const Bytes png = craft::file({{"IHDR", craft::ihdr(1, 1, 16, 0)}, {"IDAT", craft::zlib({0, 0x12, 0x34})}, {"IEND", {}}});
  const auto kept = png::decode_rgba8(png);
  ASSERT_TRUE(kept) << kept.error().reason;
  EXPECT_EQ(kept->rgba, (Bytes{0x12, 0x12, 0x12, 255}));
  const auto refused = png::decode_rgba8(png, {.limits = {}, .sixteen_bit = png::SixteenBit::Refuse});
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().failure, png::Failure::Unsupported);
}

// The strict checks must not refuse legal files: every PNG under `roots` decodes, except the
// deliberately broken ones, which must not. Returns how many were decoded.
int decode_every_png(const std::vector<fs::path>& roots) {
  const std::set<std::string> broken = {"palette_index_out_of_range.png", "bad_adler_palette.png",
                                        "png_eos.png", "unrecognized_format.png"};
  int decoded = 0;
  for (const fs::path& root : roots) {
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      if (!entry.is_regular_file() || entry.path().extension() != ".png") continue;
      const auto r = png::decode_rgba8(read_bytes(entry.path()));
      if (broken.count(entry.path().filename().string())) {
        EXPECT_FALSE(r) << entry.path();
        continue;
      }
      EXPECT_TRUE(r) << entry.path() << ": " << (r ? "" : r.error().reason);
      ++decoded;
    }
  }
  return decoded;
}

TEST(PngDecode, EveryRealPngInTheRepositoryDecodes) {
  const fs::path src = diorama::testing::source_dir();
  EXPECT_GT(decode_every_png({src / "scenes", src / "tests", src / "docs"}), 10);
}

TEST(PngDecode, EveryRealPngInSharedAssetsDecodes) {
  const fs::path shared = diorama::testing::shared_assets();
  if (!fs::is_directory(shared)) GTEST_SKIP() << "no third-party assets at " << shared << " (../shared is optional)";
  EXPECT_GT(decode_every_png({shared}), 5);
}

// --- The programs --------------------------------------------------------------------------------

std::string texture_scene(const std::string& file) {
  return "scene: { name: tex, duration: 1, frame_rate: 30 }\n"
         "models:\n  box: { primitive: { type: cube, size: 1 } }\n"
         "textures:\n  t: { file: " + file + " }\n"
         "materials:\n  m: { shading: phong_hemisphere_texture, diffuse_texture: t }\n"
         "entities:\n  e: { model: box, material: m }\n";
}

TEST(PngDecodeCli, CompilerRefusesASceneWithABadPaletteTexture) {
  TempDir tmp;
  for (const char* name : {"palette_index_out_of_range.png", "bad_adler_palette.png"}) {
    SCOPED_TRACE(name);
    fs::copy_file(data_image(name), tmp / name, fs::copy_options::overwrite_existing);
    const auto scene = tmp.write("s.yaml", texture_scene(name));
    const auto out = tmp / "s.pack";
    const auto r = run_program(DIORAMA_COMPILE_EXE, q(scene) + " -o " + q(out), tmp);
    EXPECT_NE(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("error[E0401]"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(PngDecodeCli, ATextureCompilesToTheSamePackSixTimes) {
  TempDir tmp;
  // A valid palette texture with a 2-bit depth and tRNS, so the decoder's own palette
  // expansion is on the path from file to pack.
  craft::Bytes raw;
  for (int y = 0; y < 8; ++y) raw.insert(raw.end(), {0, std::uint8_t(0x1B + y), 0xE4});
  const Bytes png = craft::file({{"IHDR", craft::ihdr(8, 8, 2, 3)},
                                 {"PLTE", {255, 0, 0, 0, 255, 0, 0, 0, 255, 9, 9, 9}},
                                 {"tRNS", {255, 100}},
                                 {"IDAT", craft::zlib(raw)},
                                 {"IEND", {}}});
  std::ofstream(tmp / "pal.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()),
                                                         std::streamsize(png.size()));
  ASSERT_TRUE(png::decode_rgba8(png)) << "the texture itself is valid";
  const auto scene = tmp.write("s.yaml", texture_scene("pal.png"));
  Bytes first;
  for (int i = 0; i < 6; ++i) {
    const auto out = tmp / ("s" + std::to_string(i) + ".pack");
    const auto r = run_program(DIORAMA_COMPILE_EXE, q(scene) + " -o " + q(out), tmp);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Bytes pack = read_bytes(out);
    ASSERT_FALSE(pack.empty());
    if (i == 0) first = pack;
    EXPECT_TRUE(pack == first) << "compile " << i << " gave a different pack";
  }
}

TEST(PngDecodeCli, DiffRefusesBadPaletteFilesEveryTime) {
  TempDir tmp;
  for (const char* name : {"palette_index_out_of_range.png", "bad_adler_palette.png"}) {
    SCOPED_TRACE(name);
    const fs::path file = data_image(name);
    for (int i = 0; i < 3; ++i) {
      const auto r = run_program(DIORAMA_DIFF_EXE, q(file) + " " + q(file), tmp);
      EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
      EXPECT_EQ(r.err.rfind(file.string() + ": error[E0801]: ", 0), 0u) << r.err;
      EXPECT_EQ(r.out, "");
    }
  }
}

TEST(PngDecodeCli, CraftedDamageIsRefusedByTheDiffTool) {
  TempDir tmp;
  auto crc = craft::palette_chunks(1);
  crc[2].bad_crc = true;
  auto adler = craft::palette_chunks(1);
  adler[2].data = craft::zlib(craft::uniform_rows(2, 4, 1), true);
  const auto base = craft::palette_chunks(1);
  const Bytes good_bytes = craft::file(base);
  const std::pair<const char*, Bytes> cases[] = {
      {"crc.png", craft::file(crc)},
      {"adler.png", craft::file(adler)},
      {"order.png", craft::file({base[2], base[0], base[1], base[3]})},
      {"plte_late.png", craft::file({base[0], base[2], base[1], base[3]})},
      {"depth.png", craft::file({{"IHDR", craft::ihdr(2, 2, 4, 2)}, base[2], base[3]})},
      {"cut.png", Bytes(good_bytes.begin(), good_bytes.end() - 20)},
  };
  const auto good = tmp / "good.png";
  std::ofstream(good, std::ios::binary).write(reinterpret_cast<const char*>(good_bytes.data()),
                                              std::streamsize(good_bytes.size()));
  for (const auto& [name, bytes] : cases) {
    SCOPED_TRACE(name);
    const auto path = tmp / name;
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                std::streamsize(bytes.size()));
    const auto r = run_program(DIORAMA_DIFF_EXE, q(good) + " " + q(path), tmp);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_EQ(r.err.rfind(path.string() + ": error[E0801]: ", 0), 0u) << r.err;
  }
}

}  // namespace
}  // namespace diorama
