// The shading catalogue: every shading model Diorama draws, with its scene name, its
// parameters (type, range, default, what the schema says), what it needs from the mesh and the
// scene, and the GLSL file that implements it. The schema's `shading` enum and material
// properties, the compiler's parser and checks, the pack's parameter blocks and the player's
// programs all take what they need from here (tests/shading_catalogue_test.cpp checks the
// schema agrees), so adding a model is: a row here, its GLSL under shading/glsl/models/, and
// its tests.
//
// Parameters are of two kinds. The record parameters are the fields every MaterialRecord has
// had since pack 2 (diffuse, diffuse_texture, specular, shininess, reflectivity, emissive):
// the seed models' own, shared by most models, set as uniforms of those names. Every other
// parameter lives in the material's parameter block (pack::ParamRecord), named, and becomes
// the uniform u_<name> of the model's program.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "pack/pack_format.h"

namespace diorama::shading {

// What a model needs besides its parameters (ModelSpec::needs bits).
inline constexpr std::uint32_t kNeedsTangents = 1u << 0;        // tangent frame: anisotropy
inline constexpr std::uint32_t kNeedsEnvironment = 1u << 1;     // an environment sky
inline constexpr std::uint32_t kNeedsDiffuseTexture = 1u << 2;  // diffuse_texture set
inline constexpr std::uint32_t kNeedsLights = 1u << 3;          // lit at all: false for unlit

// Where a parameter is stored.
enum class Storage : std::uint32_t {
  Record = 0,  // a MaterialRecord field of the same name
  Block = 1,   // a ParamRecord in the material's parameter block
};

struct ParamSpec {
  std::string_view name;  // the scene key, and the GLSL uniform u_<name> (Block) or u_<name> field (Record)
  pack::ParamType type;
  Storage storage;
  std::array<float, 4> default_value;  // Texture: unused; Choice: the default option's index
  float minimum;                       // every component, inclusive; -inf when unbounded
  float maximum;                       // every component, inclusive; +inf when unbounded
  std::span<const std::string_view> choices;  // Choice: the option names, in index order
  std::string_view description;               // what the schema and docs say
};

struct ModelSpec {
  pack::Shading id;
  std::string_view name;         // the scene's `shading:` value
  std::string_view glsl;         // under shading/glsl/, e.g. "models/toon.glsl"; empty for custom
  std::uint32_t needs;           // kNeeds* bits
  std::span<const ParamSpec> params;  // the record parameters it uses, then its own block
  std::string_view description;  // one sentence for the schema and docs
};

// Parameters every model takes, whatever its own list says (normal maps, opacity).
std::span<const ParamSpec> common_params();

// All models, in pack::Shading order: models()[k].id == Shading(k).
std::span<const ModelSpec> models();
const ModelSpec& model(pack::Shading id);
// nullptr when no model has that scene name.
const ModelSpec* find_model(std::string_view name);
// The model's own parameter or a common one of that name, else nullptr.
const ParamSpec* find_param(const ModelSpec& m, std::string_view name);

// The constants the C++ side and GLSL share, as #define lines: light and sky kinds, the most
// lights, shadow maps and active morph targets, texture units, texgen and alpha modes. GLSL
// never spells these numbers itself.
std::string glsl_constants();

// Texture units, fixed for every program. Parameter textures take consecutive units from
// kFirstParamUnit, in the order of the model's parameter list (common ones last).
inline constexpr int kDiffuseUnit = 0;
inline constexpr int kEnvironmentUnit = 1;
inline constexpr int kMorphUnit = 2;
inline constexpr int kJointUnit = 3;
inline constexpr int kIblSpecularUnit = 4;
inline constexpr int kFirstParamUnit = 5;
inline constexpr int kMaxParamTextures = 6;    // units 5..10
inline constexpr int kFirstShadowUnit = 11;
inline constexpr int kMaxShadowMaps = 4;       // units 11..14
inline constexpr int kFrameUnit = 15;          // screen-space passes: the frame's depth/normals
// The most lights one draw shades with; a pack with more is refused by the player.
inline constexpr int kMaxLights = 16;

}  // namespace diorama::shading
