#include "shading/catalogue.h"

#include <limits>

namespace diorama::shading {
namespace {

using pack::ParamType;
using pack::Shading;
constexpr float kInf = std::numeric_limits<float>::infinity();

// Record parameters: MaterialRecord fields, shared by the models that list them.
constexpr ParamSpec kDiffuse{"diffuse", ParamType::Color, Storage::Record, {0.8f, 0.8f, 0.8f, 0}, 0, kInf, {},
                             "Diffuse (base) colour, linear RGB; multiplies diffuse_texture and vertex colours."};
constexpr ParamSpec kDiffuseTexture{"diffuse_texture", ParamType::Texture, Storage::Record, {}, 0, 0, {},
                                    "The name of a texture giving the diffuse (base) colour and alpha."};
constexpr ParamSpec kSpecular{"specular", ParamType::Color, Storage::Record, {0, 0, 0, 0}, 0, kInf, {},
                              "Specular colour rho_s, linear RGB."};
constexpr ParamSpec kShininess{"shininess", ParamType::Float, Storage::Record, {32, 0, 0, 0}, 0, kInf, {},
                               "Specular exponent s, >= 0; higher is a smaller, sharper highlight."};
constexpr ParamSpec kReflectivity{"reflectivity", ParamType::Float, Storage::Record, {0, 0, 0, 0}, 0, 1, {},
                                  "How much of the environment is reflected, 0 to 1."};
constexpr ParamSpec kEmissive{"emissive", ParamType::Color, Storage::Record, {0, 0, 0, 0}, 0, kInf, {},
                              "Light the surface gives off, linear RGB added to the shaded colour."};

constexpr ParamSpec kCommon[] = {
    {"normal_texture", ParamType::Texture, Storage::Block, {}, 0, 0, {},
     "A tangent-space normal map (linear texture, glTF convention: +y up in the texture). Needs tangents, "
     "which the compiler generates (MikkTSpace) where the model has texture coordinates but none."},
    {"normal_scale", ParamType::Float, Storage::Block, {1, 0, 0, 0}, 0, 10, {},
     "Scales the normal map's x and y, as glTF's normalTexture.scale."},
    {"opacity", ParamType::Float, Storage::Block, {1, 0, 0, 0}, 0, 1, {},
     "Alpha factor, multiplied by the diffuse texture's and the vertex colour's alpha; used by alpha mask and blend."},
};

constexpr ParamSpec kLambert[] = {kDiffuse, kDiffuseTexture, kEmissive};
constexpr ParamSpec kPhong[] = {kDiffuse, kDiffuseTexture, kSpecular, kShininess, kEmissive};
constexpr ParamSpec kPhongEnvironment[] = {kDiffuse, kDiffuseTexture, kSpecular, kShininess, kReflectivity, kEmissive};

constexpr ParamSpec kToon[] = {
    kDiffuse, kDiffuseTexture, kSpecular, kShininess, kEmissive,
    {"bands", ParamType::Float, Storage::Block, {3, 0, 0, 0}, 1, 16, {},
     "Number of flat lit tones, a whole number (a fraction is dropped): where N.wi lies in ((k - 1) / bands, "
     "k / bands] the surface shows k / bands of the diffuse colour, so facing the light it shows all of it. "
     "Ignored when ramp is set."},
    {"ramp", ParamType::Texture, Storage::Block, {}, 0, 0, {},
     "A ramp texture read along u at max(0, N.wi) (v = 0.5) giving the diffuse tone, on the unlit side too "
     "(u = 0), so its left end colours the shadow; replaces bands. Use filter: nearest for hard steps."},
    {"specular_threshold", ParamType::Float, Storage::Block, {0.5f, 0, 0, 0}, 0, 1, {},
     "The specular band: where the Blinn-Phong highlight max(0, N.h)^shininess reaches this, specular is added in full."},
};

constexpr std::string_view kDistributions[] = {"ggx", "beckmann"};
constexpr ParamSpec kCookTorrance[] = {
    kDiffuse, kDiffuseTexture, kEmissive,
    {"roughness", ParamType::Float, Storage::Block, {0.3f, 0, 0, 0}, 0.02f, 1, {},
     "Perceptual roughness r; the distribution's alpha is r^2."},
    {"distribution", ParamType::Choice, Storage::Block, {0, 0, 0, 0}, 0, 1, kDistributions,
     "Microfacet normal distribution: ggx (Trowbridge-Reitz) or beckmann, each with its matching Smith masking term."},
    {"f0", ParamType::Color, Storage::Block, {0.04f, 0.04f, 0.04f, 0}, 0, 1, {},
     "Fresnel reflectance at normal incidence (Schlick), linear RGB; ignored when ior is set."},
    {"ior", ParamType::Float, Storage::Block, {0, 0, 0, 0}, 0, 10, {},
     "Index of refraction; when > 0, f0 = ((ior - 1) / (ior + 1))^2 for every channel. 0: use f0."},
};

constexpr ParamSpec kWard[] = {
    kDiffuse, kDiffuseTexture, kSpecular, kEmissive,
    {"roughness_x", ParamType::Float, Storage::Block, {0.15f, 0, 0, 0}, 0.01f, 1, {},
     "Ward's alpha_x: the highlight's spread along the tangent (the RMS slope of the surface's microfacets)."},
    {"roughness_y", ParamType::Float, Storage::Block, {0.4f, 0, 0, 0}, 0.01f, 1, {},
     "Ward's alpha_y: the highlight's spread along the bitangent (the RMS slope of the surface's microfacets)."},
};

constexpr ParamSpec kAshikhminShirley[] = {
    kDiffuse, kDiffuseTexture, kSpecular, kEmissive,
    {"exponent_u", ParamType::Float, Storage::Block, {10, 0, 0, 0}, 1, 10000, {},
     "Phong-like exponent n_u along the tangent; higher is a narrower highlight across that direction."},
    {"exponent_v", ParamType::Float, Storage::Block, {100, 0, 0, 0}, 1, 10000, {},
     "Phong-like exponent n_v along the bitangent; higher is a narrower highlight across that direction."},
};

constexpr ParamSpec kPbr[] = {
    kDiffuse, kDiffuseTexture, kEmissive,
    {"metallic", ParamType::Float, Storage::Block, {1, 0, 0, 0}, 0, 1, {}, "glTF metallicFactor."},
    {"roughness", ParamType::Float, Storage::Block, {1, 0, 0, 0}, 0, 1, {}, "glTF roughnessFactor."},
    {"metallic_roughness_texture", ParamType::Texture, Storage::Block, {}, 0, 0, {},
     "glTF metallicRoughnessTexture (linear): roughness in green, metallic in blue."},
    {"occlusion_texture", ParamType::Texture, Storage::Block, {}, 0, 0, {},
     "glTF occlusionTexture (linear, red channel): darkens ambient and image-based light."},
    {"occlusion_strength", ParamType::Float, Storage::Block, {1, 0, 0, 0}, 0, 1, {}, "glTF occlusionTexture.strength."},
    {"emissive_texture", ParamType::Texture, Storage::Block, {}, 0, 0, {},
     "glTF emissiveTexture (sRGB), multiplied by emissive."},
};

constexpr ParamSpec kCustom[] = {kDiffuse, kDiffuseTexture, kSpecular, kShininess, kEmissive};

constexpr std::uint32_t kLit = kNeedsLights;

constexpr ModelSpec kModels[] = {
    {Shading::Lambert, "lambert", "models/lambert.glsl", kLit, kLambert, "Diffuse only: Llight * rho_d * max(0, N.wi)."},
    {Shading::Phong, "phong", "models/phong.glsl", kLit, kPhong,
     "Diffuse and Phong specular with the hemisphere's average ambient."},
    {Shading::PhongHemisphereTexture, "phong_hemisphere_texture", "models/phong_hemisphere_texture.glsl",
     kLit | kNeedsDiffuseTexture, kPhong, "Phong with diffuse_texture lit by the hemisphere ambient (needs diffuse_texture)."},
    {Shading::PhongEnvironment, "phong_environment", "models/phong_environment.glsl", kLit | kNeedsEnvironment,
     kPhongEnvironment, "Phong with hemisphere ambient plus a reflection of the environment sky (needs an environment sky)."},
    {Shading::Unlit, "unlit", "models/unlit.glsl", 0, kLambert,
     "The diffuse colour (times diffuse_texture) plus emissive; no lights, no ambient."},
    {Shading::BlinnPhong, "blinn_phong", "models/blinn_phong.glsl", kLit, kPhong,
     "Diffuse and Blinn-Phong specular rho_s max(0, N.h)^shininess, both times max(0, N.wi), with the hemisphere's average ambient."},
    {Shading::Toon, "toon", "models/toon.glsl", kLit, kToon,
     "Cartoon shading: a few flat diffuse tones (bands or a ramp texture) and a hard specular band; pair with outline."},
    {Shading::CookTorrance, "cook_torrance", "models/cook_torrance.glsl", kLit, kCookTorrance,
     "Torrance-Sparrow microfacet specular D F G / (4 N.wi N.wo) with Schlick Fresnel, plus Lambertian diffuse."},
    {Shading::Ward, "ward", "models/ward.glsl", kLit | kNeedsTangents, kWard,
     "Ward's anisotropic Gaussian lobe with two roughness values along tangent and bitangent (needs tangents)."},
    {Shading::AshikhminShirley, "ashikhmin_shirley", "models/ashikhmin_shirley.glsl", kLit | kNeedsTangents,
     kAshikhminShirley, "Ashikhmin-Shirley anisotropic Phong with Fresnel, two exponents (needs tangents)."},
    {Shading::Pbr, "pbr", "models/pbr.glsl", kLit, kPbr,
     "glTF metallic-roughness, lit by the lights and by image-based lighting from the environment."},
    {Shading::Custom, "custom", "", kLit, kCustom,
     "The material's own GLSL function `vec3 shade(Surface s)` (shader: {file, uniforms}), checked at compile time."},
};
static_assert(std::size(kModels) == pack::kShadingCount, "every pack::Shading needs a catalogue entry");

constexpr bool in_order() {
  for (std::size_t k = 0; k < std::size(kModels); ++k) {
    if (static_cast<std::size_t>(kModels[k].id) != k) return false;
  }
  return true;
}
static_assert(in_order(), "the catalogue lists models in pack::Shading order");

}  // namespace

std::span<const ParamSpec> common_params() { return kCommon; }
std::span<const ModelSpec> models() { return kModels; }
const ModelSpec& model(pack::Shading id) { return kModels[static_cast<std::size_t>(id)]; }

const ModelSpec* find_model(std::string_view name) {
  for (const ModelSpec& m : kModels) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const ParamSpec* find_param(const ModelSpec& m, std::string_view name) {
  for (const ParamSpec& p : m.params) {
    if (p.name == name) return &p;
  }
  for (const ParamSpec& p : kCommon) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::string glsl_constants() {
  std::string s;
  const auto define = [&s](std::string_view name, long long value) {
    s += "#define ";
    s += name;
    s += ' ';
    s += std::to_string(value);
    s += '\n';
  };
  define("MAX_LIGHTS", kMaxLights);
  define("MAX_SHADOW_MAPS", kMaxShadowMaps);
  define("MAX_MORPHS", pack::kMaxActiveMorphTargets);
  define("LIGHT_POINT", static_cast<int>(pack::LightKind::Point));
  define("LIGHT_DIRECTIONAL", static_cast<int>(pack::LightKind::Directional));
  define("LIGHT_SPOT", static_cast<int>(pack::LightKind::Spot));
  define("SKY_COLOR", static_cast<int>(pack::SkyKind::Color));
  define("SKY_GRADIENT", static_cast<int>(pack::SkyKind::Gradient));
  define("SKY_ENVIRONMENT", static_cast<int>(pack::SkyKind::Environment));
  define("ALPHA_OPAQUE", static_cast<int>(pack::AlphaMode::Opaque));
  define("ALPHA_MASK", static_cast<int>(pack::AlphaMode::Mask));
  define("ALPHA_BLEND", static_cast<int>(pack::AlphaMode::Blend));
  define("TEXGEN_NONE", static_cast<int>(pack::TexGen::None));
  define("TEXGEN_PLANAR", static_cast<int>(pack::TexGen::Planar));
  define("TEXGEN_CYLINDRICAL", static_cast<int>(pack::TexGen::Cylindrical));
  define("TEXGEN_SPHERICAL", static_cast<int>(pack::TexGen::Spherical));
  define("TEXGEN_TRIPLANAR", static_cast<int>(pack::TexGen::Triplanar));
  define("TEXGEN_PROJECTOR", static_cast<int>(pack::TexGen::Projector));
  define("TEXGEN_OBJECT", static_cast<int>(pack::TexGenSpace::Object));
  define("TEXGEN_WORLD", static_cast<int>(pack::TexGenSpace::World));
  return s;
}

}  // namespace diorama::shading
