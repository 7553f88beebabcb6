// What the compiler stores for image-based lighting: an environment sky gets the prefiltered
// cube and the irradiance coefficients of compiler/image/ibl.h in its SceneRecord, computed from the
// same cube the sky shows; any other sky gets none.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "authoring_test.h"
#include "compiler/image/ibl.h"
#include "compiler/pack_info/pack_info.h"
#include "diff/image.h"
#include "diff/png_io.h"

namespace diorama {
namespace {

using authoring::compile_scene;
using authoring::Compiled;

constexpr const char* kFaceNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};

// Six 8x8 faces, each a gradient of its own colour, so every face and level is distinct.
std::array<Image, 6> faces() {
  std::array<Image, 6> out;
  for (int f = 0; f < 6; ++f) {
    Image& img = out[std::size_t(f)];
    img.width = img.height = 8;
    for (std::uint32_t j = 0; j < 8; ++j)
      for (std::uint32_t i = 0; i < 8; ++i)
        img.rgba.insert(img.rgba.end(), {std::uint8_t(30 * f + 8 * i), std::uint8_t(200 - 20 * j),
                                         std::uint8_t(f % 2 ? 220 : 40), 255});
  }
  return out;
}

// With `pbr`, a material that reads the prefiltered cube (environment_filtered()).
std::string sky_scene(const testing::TempDir& tmp, const std::array<Image, 6>& f = faces(), bool pbr = true) {
  std::string yaml = "cameras:\n  front: {position: [0, 0, 3], look_at: [0, 0, 0]}\nsky:\n  environment:\n    faces:\n";
  for (int i = 0; i < 6; ++i) {
    diff::Image img{8, 8, 4, f[std::size_t(i)].rgba};
    const auto written = diff::write_png(tmp / (std::string(kFaceNames[i]) + ".png"), img);
    EXPECT_TRUE(written.ok());
    yaml += std::string("      ") + kFaceNames[i] + ": " + kFaceNames[i] + ".png\n";
  }
  if (pbr) yaml += "materials:\n  shiny: {shading: pbr, metallic: 1, roughness: 0.3}\n";
  return yaml;
}

TEST(IblPack, EnvironmentSkyStoresItsPrefilteredCubeAndIrradiance) {
  const testing::TempDir tmp;
  const Compiled c = compile_scene(tmp, sky_scene(tmp));
  ASSERT_TRUE(c.bytes.has_value()) << c.messages();
  const pack::PackView v = c.view();

  std::vector<std::vector<Image>> chains;
  for (const Image& f : faces()) chains.push_back(build_mip_chain(f, true));
  const auto expected = compute_ibl(chains);
  ASSERT_TRUE(expected.ok());

  ASSERT_NE(v.scene.environment, pack::kNone);
  ASSERT_NE(v.scene.ibl_specular, pack::kNone);
  ASSERT_LT(v.scene.ibl_specular, v.textures.size());
  ASSERT_NE(v.scene.ibl_specular, v.scene.environment);
  const pack::TextureRecord& t = v.textures[v.scene.ibl_specular];
  EXPECT_EQ(t.kind, std::uint32_t(pack::TextureKind::Cube));
  EXPECT_EQ(t.color_space, std::uint32_t(pack::ColorSpace::Srgb));
  EXPECT_EQ(t.min_filter, std::uint32_t(pack::Filter::Linear));
  ASSERT_EQ(t.width, 8u);
  ASSERT_EQ(t.mip_count, 4u);
  // Face-major, then level, as every cube texture.
  std::vector<std::uint8_t> want;
  for (const auto& chain : expected->specular)
    for (const Image& level : chain) want.insert(want.end(), level.rgba.begin(), level.rgba.end());
  ASSERT_EQ(t.data_size, want.size());
  EXPECT_TRUE(std::equal(want.begin(), want.end(), v.texel_data.begin() + std::ptrdiff_t(t.data_offset)));
  EXPECT_EQ(v.scene.irradiance_sh, expected->irradiance_sh);
  EXPECT_GT(v.scene.irradiance_sh[0], 0.0f);
}

// No material reads the prefiltered cube (the seed models and the other catalogue models use the
// sky itself and its irradiance): it is neither computed nor stored, and the irradiance is
// the same as with it.
TEST(IblPack, WithoutAPbrOrCustomMaterialOnlyTheIrradianceIsStored) {
  const testing::TempDir tmp;
  const Compiled c = compile_scene(tmp, sky_scene(tmp, faces(), false) +
                                            "materials:\n  chrome: {shading: phong_environment}\n");
  ASSERT_TRUE(c.bytes.has_value()) << c.messages();
  const pack::PackView v = c.view();
  std::vector<std::vector<Image>> chains;
  for (const Image& f : faces()) chains.push_back(build_mip_chain(f, true));
  const auto expected = compute_ibl(chains);
  ASSERT_TRUE(expected.ok());
  ASSERT_NE(v.scene.environment, pack::kNone);
  EXPECT_EQ(v.scene.ibl_specular, pack::kNone);
  EXPECT_EQ(v.textures.size(), 1u);  // the sky alone
  EXPECT_EQ(v.scene.irradiance_sh, expected->irradiance_sh);
  const auto sh_only = compute_ibl(chains, false);
  ASSERT_TRUE(sh_only.ok());
  EXPECT_TRUE(sh_only->specular.empty());
  EXPECT_EQ(sh_only->irradiance_sh, expected->irradiance_sh);
}

// A uniform sky prefilters to itself byte for byte, so the pack stores one cube for both, and
// --info counts it as shared.
TEST(IblPack, AUniformSkyIsItsOwnPrefilteredCube) {
  std::array<Image, 6> uniform;
  for (Image& f : uniform) {
    f.width = f.height = 8;
    for (int i = 0; i < 64; ++i) f.rgba.insert(f.rgba.end(), {90, 140, 200, 255});
  }
  const testing::TempDir tmp;
  const Compiled c = compile_scene(tmp, sky_scene(tmp, uniform));
  ASSERT_TRUE(c.bytes.has_value()) << c.messages();
  const pack::PackView v = c.view();
  ASSERT_NE(v.scene.environment, pack::kNone);
  EXPECT_EQ(v.scene.ibl_specular, v.scene.environment);
  EXPECT_EQ(summarize(v).shared_textures, 1u);
}

TEST(IblPack, OtherSkiesHaveNoImageBasedLighting) {
  for (const char* sky : {"sky: {color: [0.2, 0.3, 0.4]}\n", "sky: {gradient: {top: [0, 0, 1], bottom: [1, 1, 1]}}\n"}) {
    const testing::TempDir tmp;
    const Compiled c = compile_scene(tmp, std::string("cameras:\n  front: {position: [0, 0, 3], look_at: [0, 0, 0]}\n") + sky);
    ASSERT_TRUE(c.bytes.has_value()) << c.messages();
    const pack::PackView v = c.view();
    EXPECT_EQ(v.scene.ibl_specular, pack::kNone) << sky;
    for (float x : v.scene.irradiance_sh) EXPECT_EQ(x, 0.0f) << sky;
  }
}

}  // namespace
}  // namespace diorama
