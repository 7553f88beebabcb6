// The parse stage: a schema-valid tree to a SceneDesc, with the format's defaults filled in.
// It also judges every value that can be judged on its own (a positive near plane, a
// non-zero axis), because here the value's own line and column are still known; what needs
// two values or two elements (near < far, references) is check_scene's.
//
// The walk does not trust the schema stage to have run: a value of the wrong shape is an
// E0102 here too, never an exception.
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "compiler/scene/expression_parse.h"
#include "compiler/scene/scene_stages.h"
#include "compiler/scene/texgen.h"
#include "compiler/scene/yaml_scalar.h"
#include "shading/catalogue.h"

namespace diorama {
namespace {

constexpr std::pair<std::string_view, pack::AlphaMode> kAlphaModes[] = {
    {"opaque", pack::AlphaMode::Opaque}, {"mask", pack::AlphaMode::Mask}, {"blend", pack::AlphaMode::Blend}};
constexpr std::pair<std::string_view, pack::OutlineMode> kOutlineModes[] = {
    {"hull", pack::OutlineMode::Hull}, {"screen", pack::OutlineMode::Screen}};
constexpr std::pair<std::string_view, pack::TexGen> kTexGenModes[] = {
    {"planar", pack::TexGen::Planar},       {"cylindrical", pack::TexGen::Cylindrical},
    {"spherical", pack::TexGen::Spherical}, {"triplanar", pack::TexGen::Triplanar},
    {"projector", pack::TexGen::Projector}};
constexpr std::pair<std::string_view, pack::TexGenSpace> kTexGenSpaces[] = {
    {"object", pack::TexGenSpace::Object}, {"world", pack::TexGenSpace::World}};
constexpr std::pair<std::string_view, int> kTexGenAxes[] = {{"x", 0}, {"y", 1}, {"z", 2}};
// The material keys that are not catalogue parameters (the record's version 4 fields, and
// the uv transform); everything else a material holds is looked up in the catalogue.
constexpr std::string_view kMaterialKeys[] = {"shading", "uv", "alpha_mode", "alpha_cutoff", "double_sided",
                                              "cast_shadows", "receive_shadows", "outline", "texgen", "shader"};

// The types of a custom shader's uniforms (docs/custom-shaders.md).
constexpr std::pair<std::string_view, pack::ParamType> kUniformTypes[] = {
    {"float", pack::ParamType::Float}, {"vec2", pack::ParamType::Vec2},   {"vec3", pack::ParamType::Vec3},
    {"vec4", pack::ParamType::Vec4},   {"color", pack::ParamType::Color}, {"texture", pack::ParamType::Texture}};
// Longer uniform names are not a shading function's; the cap keeps messages and packs small.
constexpr std::size_t kMaxUniformName = 64;

constexpr std::pair<std::string_view, PrimitiveDesc::Kind> kPrimitives[] = {
    {"cube", PrimitiveDesc::Kind::Cube},         {"sphere", PrimitiveDesc::Kind::Sphere},
    {"plane", PrimitiveDesc::Kind::Plane},       {"cylinder", PrimitiveDesc::Kind::Cylinder},
    {"torus", PrimitiveDesc::Kind::Torus},
};
constexpr std::pair<std::string_view, pack::Wrap> kWraps[] = {
    {"repeat", pack::Wrap::Repeat}, {"clamp", pack::Wrap::ClampToEdge}, {"mirror", pack::Wrap::MirroredRepeat}};
constexpr std::pair<std::string_view, pack::Filter> kFilters[] = {
    {"linear", pack::Filter::Linear}, {"nearest", pack::Filter::Nearest}};
constexpr std::pair<std::string_view, pack::ColorSpace> kColorSpaces[] = {
    {"srgb", pack::ColorSpace::Srgb}, {"linear", pack::ColorSpace::Linear}};
constexpr std::pair<std::string_view, pack::LightKind> kLightKinds[] = {
    {"point", pack::LightKind::Point}, {"directional", pack::LightKind::Directional}, {"spot", pack::LightKind::Spot}};
constexpr std::pair<std::string_view, pack::PathMode> kPathModes[] = {
    {"loop", pack::PathMode::Loop}, {"once", pack::PathMode::Once}, {"pingpong", pack::PathMode::PingPong}};
constexpr std::pair<std::string_view, pack::Channel> kChannels[] = {
    {"translate", pack::Channel::Translate}, {"rotate", pack::Channel::Rotate}, {"scale", pack::Channel::Scale}};
constexpr std::pair<std::string_view, pack::PathInterpolation> kInterpolations[] = {
    {"linear", pack::PathInterpolation::Linear},
    {"step", pack::PathInterpolation::Step},
    {"catmull_rom", pack::PathInterpolation::CatmullRom},
    {"bezier", pack::PathInterpolation::Bezier}};
static_assert(std::size(kInterpolations) == pack::kPathInterpolationCount, "every interpolation needs a scene name");
constexpr std::pair<std::string_view, pack::Easing> kEasings[] = {
    {"linear", pack::Easing::Linear},
    {"ease_in", pack::Easing::EaseIn},
    {"ease_out", pack::Easing::EaseOut},
    {"ease_in_out", pack::Easing::EaseInOut}};
static_assert(std::size(kEasings) == pack::kEasingCount, "every easing needs a scene name");
constexpr std::pair<std::string_view, pack::Orient> kOrients[] = {
    {"none", pack::Orient::None}, {"along_path", pack::Orient::AlongPath}};
static_assert(std::size(kOrients) == pack::kOrientCount, "every orientation needs a scene name");

// Bounces a ballistic animator may be given: beyond this the bounces are shorter than any
// frame anyway, and the player's closed form walks them one by one.
constexpr int kMaxBounces = 1000;

constexpr int kMaxSegments = 1024;

// A colour component above this is almost certainly a 0-255 value: linear colours are 0 to 1,
// and brighter light is what a light's intensity is for.
constexpr float kColorWarnAbove = 1.5f;

std::string join(const std::string& prefix, const std::string& key) {
  const std::string k = key_in_path(key);
  return prefix.empty() ? k : prefix + "." + k;
}

std::string join(const std::string& prefix, std::size_t index) { return prefix + "[" + std::to_string(index) + "]"; }

class Parser {
 public:
  Parser(const SceneSource& source, Diagnostics& diags) : source_(source), diags_(diags) {}

  std::optional<SceneDesc> run() {
    SceneDesc scene;
    scene.file = source_.path;
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(source_.path, ec);
    scene.root = (ec ? source_.path : absolute).lexically_normal().parent_path();
    scene.name = source_.path.stem().string();
    if (!source_.root.IsMap()) {
      wrong_shape(source_.root, "top level", "a mapping");
      return std::nullopt;
    }
    for (auto it = source_.root.begin(); it != source_.root.end(); ++it) {
      const std::string key = it->first.Scalar();
      const yaml::Node v = it->second;  // a copy: `it->` yields a temporary
      if (key == "scene") {
        parse_settings(v, scene);
      } else if (key == "cameras") {
        each_named(v, key, [&](const yaml::Node& k, const yaml::Node& n, const std::string& p) {
          scene.cameras.push_back(parse_camera(k, n, p));
        });
      } else if (key == "lights") {
        each_named(v, key, [&](const yaml::Node& k, const yaml::Node& n, const std::string& p) {
          scene.lights.push_back(parse_light(k, n, p));
        });
      } else if (key == "ambient") {
        each_field(v, key, [&](const std::string& f, const yaml::Node& n, const std::string& p) {
          if (f == "top") color(n, p, scene.ambient.top);
          if (f == "bottom") color(n, p, scene.ambient.bottom);
        });
      } else if (key == "sky") {
        parse_sky(v, key, scene.sky);
      } else if (key == "models") {
        each_named(v, key, [&](const yaml::Node& k, const yaml::Node& n, const std::string& p) {
          scene.models.push_back(parse_model(k, n, p));
        });
      } else if (key == "textures") {
        each_named(v, key, [&](const yaml::Node& k, const yaml::Node& n, const std::string& p) {
          scene.textures.push_back(parse_texture(k, n, p));
        });
      } else if (key == "materials") {
        each_named(v, key, [&](const yaml::Node& k, const yaml::Node& n, const std::string& p) {
          scene.materials.push_back(parse_material(k, n, p));
        });
      } else if (key == "entities") {
        each_named(v, key, [&](const yaml::Node& k, const yaml::Node& n, const std::string& p) {
          scene.entities.push_back(parse_entity(k, n, p));
        });
      }
    }
    if (!scene.camera.empty()) choose_camera(scene);
    const bool any_default = std::any_of(scene.cameras.begin(), scene.cameras.end(),
                                         [](const CameraDesc& c) { return c.is_default; });
    // With scene.camera the choice is made (here, or once a model's cameras are known).
    if (!any_default && !scene.cameras.empty() && scene.camera.empty()) scene.cameras.front().is_default = true;
    // Warnings wait until here: `scene: {ignore_warnings}` may come after what it silences.
    for (Diagnostic& w : pending_) {
      if (!ignores_warning(scene, w.code)) diags_.warning(w.code, std::move(w.loc), std::move(w.message));
    }
    if (unusable_) return std::nullopt;
    return scene;
  }

 private:
  // `scene: {camera}` makes that camera the default. A camera marked default that is another
  // one contradicts it; a name that is no scene camera is check_scene's (or, MODEL/CAMERA, the
  // bake stage's, once the model's cameras are known).
  void choose_camera(SceneDesc& scene) {
    for (CameraDesc& c : scene.cameras) {
      if (c.is_default && c.name != scene.camera) {
        diags_.error(Code::InvalidValue, c.loc,
                     "camera '" + c.name + "' is marked default, but scene.camera chooses '" + scene.camera +
                         "'; keep one of the two");
      }
    }
    for (CameraDesc& c : scene.cameras) c.is_default = c.name == scene.camera;
  }

  // ----- locations and reports

  SourceLoc loc(const yaml::Node& n) const { return mark_loc(source_.path, n.Mark()); }

  void wrong_shape(const yaml::Node& n, const std::string& path, std::string_view expected) {
    diags_.error(Code::SceneSchema, loc(n), path + ": expected " + std::string(expected));
    unusable_ = true;
  }

  void invalid(const yaml::Node& n, const std::string& message) { diags_.error(Code::InvalidValue, loc(n), message); }

  void warn(Code code, const yaml::Node& n, std::string message) {
    pending_.push_back(Diagnostic{Severity::Warning, code, loc(n), std::move(message)});
  }

  // ----- walking mappings in file order

  template <class F>
  void each_field(const yaml::Node& map, const std::string& path, F&& f) {
    if (!map.IsMap()) return wrong_shape(map, path, "a mapping");
    for (auto it = map.begin(); it != map.end(); ++it) f(it->first.Scalar(), it->second, join(path, it->first.Scalar()));
  }

  // Named elements keep duplicates (check_scene reports them) and their key's place.
  template <class F>
  void each_named(const yaml::Node& map, const std::string& path, F&& f) {
    if (!map.IsMap()) return wrong_shape(map, path, "a mapping");
    for (auto it = map.begin(); it != map.end(); ++it) f(it->first, it->second, join(path, it->first.Scalar()));
  }

  // ----- values

  bool number(const yaml::Node& n, const std::string& path, double& out) {
    const std::optional<double> v = n.IsScalar() && n.Tag() != "!" ? number_value(n.Scalar()) : std::nullopt;
    if (!v) {
      wrong_shape(n, path, "a number");
      return false;
    }
    // Floats are 32-bit from here on; a double too large for one is as unusable as .inf.
    if (!std::isfinite(*v) || !std::isfinite(static_cast<float>(*v))) {
      diags_.error(Code::NonFinite, loc(n),
                   path + ": '" + n.Scalar() + "' is " +
                       (std::isfinite(*v) ? "too large for a 32-bit float" : "not a finite number"));
      unusable_ = true;
      return false;
    }
    out = *v;
    return true;
  }

  bool real(const yaml::Node& n, const std::string& path, float& out) {
    double v = 0.0;
    if (!number(n, path, v)) return false;
    out = static_cast<float>(v);
    return true;
  }

  bool integer(const yaml::Node& n, const std::string& path, int& out) {
    double v = 0.0;
    if (!number(n, path, v)) return false;
    if (std::trunc(v) != v) {
      wrong_shape(n, path, "a whole number");
      return false;
    }
    // Out-of-range values keep their sign so that the range check below still reports them.
    out = static_cast<int>(std::clamp(v, double(std::numeric_limits<int>::min()), double(std::numeric_limits<int>::max())));
    return true;
  }

  void at_least(const yaml::Node& n, const std::string& path, float& out, float minimum, bool exclusive) {
    if (!real(n, path, out)) return;
    if (exclusive ? !(out > minimum) : !(out >= minimum)) {
      invalid(n, path + ": must be " + (exclusive ? "greater than " : "at least ") + format_number(minimum) +
                     ", found " + format_number(out));
    }
  }

  void boolean(const yaml::Node& n, const std::string& path, bool& out) {
    const std::optional<bool> v = n.IsScalar() && n.Tag() != "!" ? bool_value(n.Scalar()) : std::nullopt;
    if (v) out = *v;
    else wrong_shape(n, path, "true or false");
  }

  void text(const yaml::Node& n, const std::string& path, std::string& out) {
    if (!n.IsScalar()) return wrong_shape(n, path, "a string");
    out = n.Scalar();
  }

  template <class E, std::size_t N>
  void choice(const yaml::Node& n, const std::string& path, const std::pair<std::string_view, E> (&table)[N], E& out) {
    if (n.IsScalar()) {
      for (const auto& [name, value] : table) {
        if (n.Scalar() == name) {
          out = value;
          return;
        }
      }
    }
    wrong_shape(n, path, "one of the names the schema lists");
  }

  bool vec(const yaml::Node& n, const std::string& path, float* out, std::size_t count) {
    if (!n.IsSequence() || n.size() != count) {
      wrong_shape(n, path, "an array of " + std::to_string(count) + " numbers");
      return false;
    }
    bool ok = true;
    std::size_t i = 0;
    for (const yaml::Node& item : n) {
      ok = real(item, join(path, i), out[i]) && ok;
      ++i;
    }
    return ok;
  }

  bool vec3(const yaml::Node& n, const std::string& path, glm::vec3& out) {
    glm::vec3 v(0.0f);
    if (!vec(n, path, &v.x, 3)) return false;
    out = v;
    return true;
  }

  void color(const yaml::Node& n, const std::string& path, glm::vec3& out) {
    if (!vec3(n, path, out)) return;
    if (out.r < 0.0f || out.g < 0.0f || out.b < 0.0f) invalid(n, path + ": colour components must be at least 0");
    for (int i = 0; i < 3; ++i) {
      if (!(out[i] > kColorWarnAbove)) continue;
      // One warning per colour, at its first large component, naming it.
      const auto k = static_cast<std::size_t>(i);
      warn(Code::ColorRange, n[k],
           join(path, k) + " is " + format_number(out[i]) +
               ", which looks like a 0-255 value; colours are linear, 0 to 1 (" + format_number(out[i]) + "/255 is " +
               format_number(out[i] / 255.0f) +
               "; brighter light is a light's intensity). If it is meant, add W0120 to scene.ignore_warnings");
      break;
    }
  }

  void warn_zero_scale(const yaml::Node& n, const std::string& path, const glm::vec3& s, const std::string& what) {
    for (int i = 0; i < 3; ++i) {
      if (s[i] != 0.0f) continue;
      const auto k = static_cast<std::size_t>(i);
      warn(Code::ZeroScale, n.IsSequence() ? n[k] : n,
           (n.IsSequence() ? join(path, k) : path) + " is 0, so " + what +
               " and its children are flattened to nothing; to hide an entity give it no model, or add W0121 to "
               "scene.ignore_warnings");
      return;
    }
  }

  // A direction or axis: zero has none; the compiler normalises the rest.
  void direction(const yaml::Node& n, const std::string& path, glm::vec3& out, bool normalise) {
    if (!vec3(n, path, out)) return;
    if (glm::dot(out, out) == 0.0f) return invalid(n, path + ": must not be [0, 0, 0]; it gives a direction");
    if (normalise) out = glm::normalize(out);
  }

  void rotation(const yaml::Node& n, const std::string& path, Rotation& out) {
    if (n.IsSequence()) {
      out.mode = pack::RotationMode::EulerXYZ;
      vec3(n, path, out.euler_degrees);
      return;
    }
    if (!n.IsMap()) return wrong_shape(n, path, "Euler angles [x, y, z] or {quaternion: [x, y, z, w]}");
    each_field(n, path, [&](const std::string& f, const yaml::Node& q, const std::string& p) {
      if (f != "quaternion") return;
      float xyzw[4] = {0, 0, 0, 1};
      if (!vec(q, p, xyzw, 4)) return;
      out.mode = pack::RotationMode::Quaternion;
      out.quaternion = glm::quat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
      if (glm::length(out.quaternion) == 0.0f) return invalid(q, p + ": a rotation quaternion must not be zero");
      out.quaternion = glm::normalize(out.quaternion);
    });
  }

  void scale(const yaml::Node& n, const std::string& path, glm::vec3& out) {
    if (n.IsSequence()) {
      vec3(n, path, out);
      return;
    }
    float s = 1.0f;
    if (real(n, path, s)) out = glm::vec3(s);
  }

  // ----- the scene's parts

  void parse_settings(const yaml::Node& n, SceneDesc& scene) {
    each_field(n, "scene", [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "name") text(v, p, scene.name);
      if (f == "duration") at_least(v, p, scene.duration, 0.0f, true);
      if (f == "frame_rate") at_least(v, p, scene.frame_rate, 0.0f, true);
      if (f == "ignore_warnings") ignore_warnings(v, p, scene.ignored_warnings);
      if (f == "camera") {
        text(v, p, scene.camera);
        scene.camera_loc = loc(v);
      }
    });
  }

  void ignore_warnings(const yaml::Node& n, const std::string& path, std::vector<Code>& out) {
    if (!n.IsSequence()) return wrong_shape(n, path, "an array of warning codes");
    std::size_t i = 0;
    for (const yaml::Node& item : n) {
      const std::string p = join(path, i++);
      if (!item.IsScalar()) {
        wrong_shape(item, p, "a warning code such as W0120");
        continue;
      }
      bool found = false;
      std::string codes;
      for (const CodeInfo& c : all_codes()) {
        if (c.id.front() != 'W') continue;
        codes += (codes.empty() ? "" : ", ") + std::string(c.id);
        if (c.id == item.Scalar()) {
          out.push_back(c.code);
          found = true;
        }
      }
      if (!found) {
        invalid(item, p + ": '" + item.Scalar() + "' is not a warning code (errors cannot be ignored); the warnings are " +
                          codes);
      }
    }
  }

  CameraDesc parse_camera(const yaml::Node& key, const yaml::Node& n, const std::string& path) {
    CameraDesc c;
    c.name = key.Scalar();
    c.loc = loc(key);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "position") vec3(v, p, c.position);
      if (f == "look_at") vec3(v, p, c.look_at.emplace(0.0f));
      if (f == "rotation") rotation(v, p, c.rotation.emplace());
      if (f == "up") direction(v, p, c.up, false);
      if (f == "fov" && real(v, p, c.yfov_degrees) && !(c.yfov_degrees > 0.0f && c.yfov_degrees < 180.0f)) {
        invalid(v, p + ": the vertical field of view must be between 0 and 180 degrees, found " +
                       format_number(c.yfov_degrees));
      }
      if (f == "near") at_least(v, p, c.near_plane, 0.0f, true);
      if (f == "far") at_least(v, p, c.far_plane, 0.0f, true);
      if (f == "default") boolean(v, p, c.is_default);
    });
    return c;
  }

  LightDesc parse_light(const yaml::Node& key, const yaml::Node& n, const std::string& path) {
    LightDesc l;
    std::optional<yaml::Node> cone, shadow;  // where they are, for the checks that need the light's type
    l.name = key.Scalar();
    l.loc = loc(key);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "type") choice(v, p, kLightKinds, l.kind);
      if (f == "color") color(v, p, l.color);
      if (f == "intensity") at_least(v, p, l.intensity, 0.0f, false);
      if (f == "position") vec3(v, p, l.position);
      if (f == "direction") direction(v, p, l.direction, true);
      if (f == "attenuation") parse_attenuation(v, p, l.attenuation);
      if (f == "cone") {
        cone.emplace(v);
        parse_cone(v, p, l);
      }
      if (f == "shadow") {
        shadow.emplace(v);
        parse_shadow(v, p, l);
      }
    });
    // After the loop: `type` may come after the keys that depend on it.
    if (cone && l.kind != pack::LightKind::Spot) invalid(*cone, join(path, "cone") + ": only a spot light has a cone");
    if (shadow && l.shadow && l.kind == pack::LightKind::Point) {
      invalid(*shadow, join(path, "shadow") + ": a point light casts no shadow map (directional and spot lights do)");
    }
    return l;
  }

  void parse_cone(const yaml::Node& n, const std::string& path, LightDesc& l) {
    const auto angle = [&](const yaml::Node& v, const std::string& p, float& out, bool zero_ok) {
      if (!real(v, p, out)) return;
      if (!((zero_ok ? out >= 0.0f : out > 0.0f) && out < 90.0f)) {
        invalid(v, p + ": must be " + (zero_ok ? "at least 0" : "greater than 0") + " and less than 90 degrees, found " +
                       format_number(out));
      }
    };
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "inner") angle(v, p, l.spot_inner_degrees, true);
      if (f == "outer") angle(v, p, l.spot_outer_degrees, false);
    });
    if (n.IsMap() && l.spot_inner_degrees > l.spot_outer_degrees) {
      invalid(n, path + ": inner (" + format_number(l.spot_inner_degrees) + ") must not be more than outer (" +
                     format_number(l.spot_outer_degrees) + ")");
    }
  }

  // `shadow: true` takes every default; a mapping sets some of them.
  void parse_shadow(const yaml::Node& n, const std::string& path, LightDesc& l) {
    if (n.IsScalar()) return boolean(n, path, l.shadow);
    l.shadow = true;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "resolution") {
        int r = 0;
        if (!integer(v, p, r)) return;
        if (r < int(pack::kMinShadowResolution) || r > int(pack::kMaxShadowResolution)) {
          invalid(v, p + ": must be from " + std::to_string(pack::kMinShadowResolution) + " to " +
                         std::to_string(pack::kMaxShadowResolution) + " texels, found " + std::to_string(r));
        } else {
          // Maps are powers of two (pack_format.h); an edge in between takes the next one up.
          l.shadow_resolution = std::bit_ceil(static_cast<std::uint32_t>(r));
        }
      }
      if (f == "bias") at_least(v, p, l.shadow_bias, 0.0f, false);
      if (f == "slope_bias") at_least(v, p, l.shadow_slope_bias, 0.0f, false);
      if (f == "softness") at_least(v, p, l.shadow_softness, 0.0f, false);
    });
  }

  void parse_attenuation(const yaml::Node& n, const std::string& path, glm::vec3& out) {
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "constant") at_least(v, p, out.x, 0.0f, false);
      if (f == "linear") at_least(v, p, out.y, 0.0f, false);
      if (f == "quadratic") at_least(v, p, out.z, 0.0f, false);
    });
    if (out.x == 0.0f && out.y == 0.0f && out.z == 0.0f) {
      invalid(n, path + ": at least one term must be positive, or the light is infinitely bright at its position");
    }
  }

  void parse_sky(const yaml::Node& n, const std::string& path, SkyDesc& sky) {
    sky.loc = loc(n);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "color") {
        sky.kind = SkyDesc::Kind::Color;
        color(v, p, sky.color);
      } else if (f == "gradient") {
        sky.kind = SkyDesc::Kind::Gradient;
        each_field(v, p, [&](const std::string& g, const yaml::Node& c, const std::string& q) {
          if (g == "top") color(c, q, sky.top);
          if (g == "bottom") color(c, q, sky.bottom);
        });
      } else if (f == "environment") {
        each_field(v, p, [&](const std::string& e, const yaml::Node& c, const std::string& q) {
          if (e == "equirect") {
            sky.kind = SkyDesc::Kind::Equirect;
            text(c, q, sky.equirect);
            sky.equirect_loc = loc(c);
          } else if (e == "faces") {
            sky.kind = SkyDesc::Kind::CubeFaces;
            parse_faces(c, q, sky);
          }
        });
      }
    });
  }

  void parse_faces(const yaml::Node& n, const std::string& path, SkyDesc& sky) {
    static constexpr std::string_view kFaces[6] = {"px", "nx", "py", "ny", "pz", "nz"};  // the pack's face order
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      for (std::size_t i = 0; i < 6; ++i) {
        if (f == kFaces[i]) {
          text(v, p, sky.faces[i]);
          sky.face_locs[i] = loc(v);
        }
      }
    });
  }

  ModelDesc parse_model(const yaml::Node& key, const yaml::Node& n, const std::string& path) {
    ModelDesc m;
    m.name = key.Scalar();
    m.loc = loc(key);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "file") {
        text(v, p, m.file);
        m.file_loc = loc(v);
      } else if (f == "primitive") {
        m.primitive = parse_primitive(v, p);
      } else if (f == "import") {
        each_field(v, p, [&](const std::string& g, const yaml::Node& o, const std::string& q) {
          if (g == "scale") at_least(o, q, m.options.scale, 0.0f, true);
          if (g == "up_axis") {
            constexpr std::pair<std::string_view, ImportOptions::UpAxis> kAxes[] = {
                {"y", ImportOptions::UpAxis::Y}, {"z", ImportOptions::UpAxis::Z}};
            choice(o, q, kAxes, m.options.up);
          }
          if (g == "recompute_normals") boolean(o, q, m.options.recompute_normals);
          if (g == "frame_rate") at_least(o, q, m.options.frame_rate, 0.0f, true);
          if (g == "normals" || g == "weld" || g == "simplify") topology_option(g, o, q, m.options);
        });
      }
    });
    return m;
  }

  // import: normals {crease_angle}, weld (true | {tolerance}), simplify ({triangles} | {ratio}):
  // OpenMesh's topology work (compiler/import/mesh_topology.h). Targets that depend on the
  // mesh (more triangles than it has) are refused when it is imported.
  void topology_option(const std::string& g, const yaml::Node& o, const std::string& q, ImportOptions& options) {
    if (g == "weld" && !o.IsMap()) {
      bool on = false;
      boolean(o, q, on);
      if (on) options.weld_tolerance = 0.0f;
      return;
    }
    each_field(o, q, [&](const std::string& h, const yaml::Node& x, const std::string& r) {
      float value = 0.0f;
      int count = 0;
      if (g == "normals" && h == "crease_angle" && real(x, r, value)) {
        if (value >= 0.0f && value <= 180.0f) options.crease_angle_degrees = value;
        else invalid(x, r + ": must be between 0 and 180 degrees, found " + format_number(value));
      }
      if (g == "weld" && h == "tolerance" && real(x, r, value)) {
        if (value >= 0.0f) options.weld_tolerance = value;
        else invalid(x, r + ": must be at least 0, found " + format_number(value));
      }
      if (g == "simplify" && h == "triangles" && integer(x, r, count)) {
        if (count >= 1) options.simplify_triangles = static_cast<std::uint32_t>(count);
        else invalid(x, r + ": must be at least 1, found " + x.Scalar());
      }
      if (g == "simplify" && h == "ratio" && real(x, r, value)) {
        if (value > 0.0f && value <= 1.0f) options.simplify_ratio = value;
        else invalid(x, r + ": must be greater than 0 and at most 1, found " + format_number(value));
      }
    });
    if (g == "weld" && !options.weld_tolerance) options.weld_tolerance = 0.0f;  // {}: positions that are equal
    if (g == "simplify" && options.simplify_triangles && options.simplify_ratio)
      invalid(o, q + ": give triangles or ratio, not both");
  }

  void count(const yaml::Node& n, const std::string& path, int& out, int minimum) {
    if (integer(n, path, out) && (out < minimum || out > kMaxSegments)) {
      invalid(n, path + ": must be between " + std::to_string(minimum) + " and " + std::to_string(kMaxSegments) +
                     ", found " + n.Scalar());
    }
  }

  PrimitiveDesc parse_primitive(const yaml::Node& n, const std::string& path) {
    PrimitiveDesc d;
    yaml::Node rings(yaml::NodeType::Undefined);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "type") choice(v, p, kPrimitives, d.kind);
      if (f == "size") at_least(v, p, d.size, 0.0f, true);
      if (f == "radius") at_least(v, p, d.radius, 0.0f, true);
      if (f == "height") at_least(v, p, d.height, 0.0f, true);
      if (f == "major_radius") at_least(v, p, d.major_radius, 0.0f, true);
      if (f == "minor_radius") at_least(v, p, d.minor_radius, 0.0f, true);
      if (f == "segments") count(v, p, d.segments, 3);
      if (f == "rings") rings.reset(v);
    });
    // A sphere needs two latitude bands at least; a torus's tube needs three sides.
    if (rings.IsDefined()) count(rings, join(path, "rings"), d.rings, d.kind == PrimitiveDesc::Kind::Sphere ? 2 : 3);
    if (d.kind == PrimitiveDesc::Kind::Torus && !(d.major_radius > d.minor_radius)) {
      invalid(n, path + ": a torus needs major_radius (" + format_number(d.major_radius) +
                     ") greater than minor_radius (" + format_number(d.minor_radius) + ")");
    }
    return d;
  }

  TextureDesc parse_texture(const yaml::Node& key, const yaml::Node& n, const std::string& path) {
    TextureDesc t;
    t.name = key.Scalar();
    t.loc = loc(key);
    // wrap and filter set both axes; the specific keys win whatever the order in the file.
    std::optional<pack::Wrap> wrap_s, wrap_t;
    std::optional<pack::Filter> min_filter, mag_filter;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "file") {
        text(v, p, t.file);
        t.file_loc = loc(v);
      }
      if (f == "color_space") choice(v, p, kColorSpaces, t.color_space);
      if (f == "wrap") {
        choice(v, p, kWraps, t.wrap_s);
        t.wrap_t = t.wrap_s;
      }
      if (f == "wrap_s") choice(v, p, kWraps, wrap_s.emplace(t.wrap_s));
      if (f == "wrap_t") choice(v, p, kWraps, wrap_t.emplace(t.wrap_t));
      if (f == "filter") {
        choice(v, p, kFilters, t.min_filter);
        t.mag_filter = t.min_filter;
      }
      if (f == "min_filter") choice(v, p, kFilters, min_filter.emplace(t.min_filter));
      if (f == "mag_filter") choice(v, p, kFilters, mag_filter.emplace(t.mag_filter));
    });
    t.wrap_s = wrap_s.value_or(t.wrap_s);
    t.wrap_t = wrap_t.value_or(t.wrap_t);
    t.min_filter = min_filter.value_or(t.min_filter);
    t.mag_filter = mag_filter.value_or(t.mag_filter);
    return t;
  }

  MaterialDesc parse_material(const yaml::Node& key, const yaml::Node& n, const std::string& path) {
    MaterialDesc m;
    m.name = key.Scalar();
    m.loc = loc(key);
    TexGenDesc texgen;
    // Parameters are looked up once the model is known, which may be named after them.
    std::vector<std::tuple<std::string, yaml::Node, std::string>> params;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "shading") {
        m.shading_loc = loc(v);
        const shading::ModelSpec* spec = v.IsScalar() ? shading::find_model(v.Scalar()) : nullptr;
        if (spec != nullptr) m.shading = spec->id;
        else wrong_shape(v, p, "one of the shading models the schema lists");
      }
      if (f == "uv") parse_uv(v, p, m.uv_transform);
      if (f == "alpha_mode") choice(v, p, kAlphaModes, m.alpha_mode);
      if (f == "alpha_cutoff" && real(v, p, m.alpha_cutoff) && !(m.alpha_cutoff >= 0.0f && m.alpha_cutoff <= 1.0f)) {
        invalid(v, p + ": must be between 0 and 1, found " + format_number(m.alpha_cutoff));
      }
      if (f == "double_sided") boolean(v, p, m.double_sided);
      if (f == "cast_shadows") boolean(v, p, m.cast_shadows);
      if (f == "receive_shadows") boolean(v, p, m.receive_shadows);
      if (f == "outline") parse_outline(v, p, m.outline);
      if (f == "texgen") parse_texgen(v, p, texgen);
      if (f == "shader") parse_shader(v, p, m.shader.emplace());
      if (std::find(std::begin(kMaterialKeys), std::end(kMaterialKeys), f) == std::end(kMaterialKeys)) {
        params.emplace_back(f, v, p);
      }
    });
    const shading::ModelSpec& spec = shading::model(m.shading);
    for (const auto& [f, v, p] : params) parse_param(m, spec, f, v, p);
    if (texgen.mode != pack::TexGen::None) {
      m.texgen = texgen.mode;
      m.texgen_space = texgen.space;
      m.texgen_loc = texgen.loc;
      m.texgen_matrix = texgen_matrix(texgen);
      // Every texture of the material reads the generated coordinates, scaled and offset
      // first (compiler/scene/texgen.h says why this is not in the matrix).
      m.uv_transform = fold_texgen_scale(texgen, m.uv_transform);
      for (ParamDesc& d : m.params) {
        if (d.type == pack::ParamType::Texture) d.uv_transform = fold_texgen_scale(texgen, d.uv_transform);
      }
    }
    return m;
  }

  // shader: {file, uniforms: {name: {type, value}}}, for shading: custom (docs/custom-shaders.md).
  // A uniform's name is judged here, on its own: an identifier GLSL lets the author use, which
  // the program's own u_ and gl_ names cannot take. Whether it clashes with the program's
  // names, and whether a texture it names exists, is check_scene's.
  void parse_shader(const yaml::Node& n, const std::string& path, ShaderDesc& s) {
    s.loc = loc(n);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "file") {
        text(v, p, s.file);
        s.file_loc = loc(v);
      }
      if (f == "uniforms") {
        each_named(v, p, [&](const yaml::Node& k, const yaml::Node& u, const std::string& q) {
          s.uniforms.push_back(parse_uniform(k, u, q));
        });
      }
    });
  }

  ParamDesc parse_uniform(const yaml::Node& key, const yaml::Node& n, const std::string& path) {
    ParamDesc d;
    d.name = key.Scalar();
    d.loc = loc(key);
    uniform_name(key, path, d.name);
    yaml::Node value(yaml::NodeType::Undefined);
    std::string value_path;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "type") choice(v, p, kUniformTypes, d.type);
      if (f == "value") {
        value = v;
        value_path = p;
      }
    });
    if (!value.IsDefined()) {
      wrong_shape(n, path, "{type, value}");
      return d;
    }
    switch (d.type) {
      case pack::ParamType::Float: real(value, value_path, d.value[0]); break;
      case pack::ParamType::Vec2: vec(value, value_path, d.value.data(), 2); break;
      case pack::ParamType::Vec3: vec(value, value_path, d.value.data(), 3); break;
      case pack::ParamType::Vec4: vec(value, value_path, d.value.data(), 4); break;
      case pack::ParamType::Color: {
        glm::vec3 c(0.0f);
        color(value, value_path, c);
        d.value = {c.r, c.g, c.b, 0.0f};
        break;
      }
      case pack::ParamType::Texture:
        text(value, value_path, d.texture);
        break;
      case pack::ParamType::Choice: break;  // not a uniform type (kUniformTypes has none)
    }
    return d;
  }

  void uniform_name(const yaml::Node& key, const std::string& path, const std::string& name) {
    const bool identifier = !name.empty() && !(name[0] >= '0' && name[0] <= '9') &&
                            std::all_of(name.begin(), name.end(), [](char c) {
                              return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
                            });
    const auto bad = [&](const std::string& why) {
      diags_.error(Code::UniformName, loc(key), path + ": the uniform name '" + name + "' " + why);
    };
    if (!identifier) return bad("is not a GLSL identifier (letters, digits and _, not starting with a digit)");
    if (name.size() > kMaxUniformName) return bad("is longer than " + std::to_string(kMaxUniformName) + " characters");
    if (name.starts_with("gl_")) return bad("starts with gl_, which GLSL reserves");
    if (name.starts_with("u_")) return bad("starts with u_; the shader sees it as u_" + name + " already, so leave the u_ out");
    if (name.find("__") != std::string::npos) return bad("holds __, which GLSL reserves");
  }

  // texgen: {mode, space, axis, center, scale, offset, projector: {position, look_at, up, fov,
  // aspect}}. What a schema cannot say is checked here: a projector must look somewhere, with
  // an up that is not along its view.
  void parse_texgen(const yaml::Node& n, const std::string& path, TexGenDesc& t) {
    t.loc = loc(n);
    yaml::Node projector(yaml::NodeType::Undefined);
    std::string projector_path;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "mode") choice(v, p, kTexGenModes, t.mode);
      if (f == "space") choice(v, p, kTexGenSpaces, t.space);
      if (f == "axis") choice(v, p, kTexGenAxes, t.axis);
      if (f == "center") vec3(v, p, t.center);
      if (f == "scale" && vec(v, p, &t.scale.x, 2) && (t.scale.x == 0.0f || t.scale.y == 0.0f)) {
        invalid(v, p + ": a texgen scale of 0 maps the whole surface to one line of texels; use a non-zero factor");
      }
      if (f == "offset") vec(v, p, &t.offset.x, 2);
      if (f == "projector") {
        projector = v;
        projector_path = p;
      }
    });
    if (t.mode == pack::TexGen::Projector) {
      if (!projector.IsDefined()) {
        invalid(n, path + ": mode projector needs projector: {position, look_at, fov}");
        return;
      }
      each_field(projector, projector_path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
        if (f == "position") vec3(v, p, t.position);
        if (f == "look_at") vec3(v, p, t.look_at);
        if (f == "up") vec3(v, p, t.up);
        if (f == "fov" && real(v, p, t.fov_degrees) && !(t.fov_degrees > 0.0f && t.fov_degrees < 180.0f)) {
          invalid(v, p + ": must be more than 0 and less than 180 degrees, found " + format_number(t.fov_degrees));
        }
        if (f == "aspect") at_least(v, p, t.aspect, 0.0f, true);
      });
      const glm::vec3 view = t.look_at - t.position;
      if (!(glm::length(view) > 0.0f)) {
        invalid(projector, projector_path + ": look_at is the projector's position, so it looks nowhere");
      } else if (!(glm::length(glm::cross(glm::normalize(view), t.up)) > 1e-4f)) {
        invalid(projector, projector_path + ": up is along the direction the projector looks; give an up across it");
      }
    } else if (projector.IsDefined()) {
      invalid(projector, projector_path + ": projector is only used with mode: projector");
    }
  }

  // One catalogue parameter of `spec` (record fields go to their MaterialDesc members).
  void parse_param(MaterialDesc& m, const shading::ModelSpec& spec, const std::string& f, const yaml::Node& v,
                   const std::string& p) {
    const shading::ParamSpec* ps = shading::find_param(spec, f);
    if (ps == nullptr) {
      std::string takers;
      for (const shading::ModelSpec& other : shading::models()) {
        if (shading::find_param(other, f) != nullptr) takers += (takers.empty() ? "" : ", ") + std::string(other.name);
      }
      // A warning, not an error: switching a material's model should not make its old
      // parameters fatal; the author is told they do nothing now.
      warn(Code::ParamIgnored, v,
           p + ": shading " + std::string(spec.name) + " has no parameter '" + f + "'" +
               (takers.empty() ? "" : " (" + takers + " do)") + "; it has no effect");
      return;
    }
    if (ps->storage == shading::Storage::Record) {
      if (f == "diffuse") color(v, p, m.diffuse);
      if (f == "diffuse_texture") {
        text(v, p, m.diffuse_texture);
        m.diffuse_texture_loc = loc(v);
      }
      if (f == "specular") color(v, p, m.specular);
      if (f == "shininess") at_least(v, p, m.shininess, 0.0f, false);
      if (f == "reflectivity" && real(v, p, m.reflectivity) && !(m.reflectivity >= 0.0f && m.reflectivity <= 1.0f)) {
        invalid(v, p + ": must be between 0 and 1, found " + format_number(m.reflectivity));
      }
      if (f == "emissive") color(v, p, m.emissive);
      return;
    }
    ParamDesc d;
    d.name = f;
    d.loc = loc(v);
    d.type = ps->type;
    const auto in_range = [&](const yaml::Node& at, float x) {
      if (x >= ps->minimum && x <= ps->maximum) return;
      invalid(at, p + ": must be between " + format_number(ps->minimum) + " and " + format_number(ps->maximum) +
                      ", found " + format_number(x));
    };
    switch (ps->type) {
      case pack::ParamType::Float:
        if (!real(v, p, d.value[0])) return;
        in_range(v, d.value[0]);
        break;
      case pack::ParamType::Vec2:
      case pack::ParamType::Vec3:
      case pack::ParamType::Vec4: {
        const std::size_t count = ps->type == pack::ParamType::Vec2 ? 2 : ps->type == pack::ParamType::Vec3 ? 3 : 4;
        if (!vec(v, p, d.value.data(), count)) return;
        for (std::size_t k = 0; k < count; ++k) in_range(v[k], d.value[k]);
        break;
      }
      case pack::ParamType::Color: {
        glm::vec3 c(0.0f);
        if (!vec3(v, p, c)) return;
        color(v, p, c);
        d.value = {c.r, c.g, c.b, 0.0f};
        for (std::size_t k = 0; k < 3; ++k) in_range(v[k], d.value[k]);
        break;
      }
      case pack::ParamType::Choice: {
        const auto it = v.IsScalar() ? std::find(ps->choices.begin(), ps->choices.end(), v.Scalar()) : ps->choices.end();
        if (it == ps->choices.end()) {
          std::string options;
          for (std::string_view c : ps->choices) options += (options.empty() ? "" : ", ") + std::string(c);
          return wrong_shape(v, p, "one of " + options);
        }
        d.value[0] = static_cast<float>(it - ps->choices.begin());
        break;
      }
      case pack::ParamType::Texture:
        // A texture's name, or {texture, set, uv} for its own coordinates.
        if (v.IsScalar()) {
          text(v, p, d.texture);
        } else {
          each_field(v, p, [&](const std::string& g, const yaml::Node& w, const std::string& q) {
            if (g == "texture") {
              text(w, q, d.texture);
              d.loc = loc(w);
            }
            if (g == "set") {
              int set = 0;
              // The pack can say set 1, but the player binds only set 0 so far (GL 3.3's 16
              // vertex attributes are all taken): refused rather than drawn with set 0's.
              if (integer(w, q, set) && set == 0) d.texcoord_set = 0;
              else invalid(w, q + ": only texture coordinate set 0 is drawn so far");
            }
            if (g == "uv") parse_uv(w, q, d.uv_transform);
          });
          if (d.texture.empty()) return wrong_shape(v, p, "a texture name or {texture: name, set, uv}");
        }
        break;
    }
    m.params.push_back(std::move(d));
  }

  void parse_outline(const yaml::Node& n, const std::string& path, OutlineDesc& out) {
    out.loc = loc(n);
    out.mode = pack::OutlineMode::Hull;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "mode") choice(v, p, kOutlineModes, out.mode);
      if (f == "width" && real(v, p, out.width) && !(out.width > 0.0f && out.width <= 64.0f)) {
        invalid(v, p + ": must be more than 0 and at most 64 pixels, found " + format_number(out.width));
      }
      if (f == "color") color(v, p, out.color);
    });
  }

  // uv: {scale, offset, rotation} as one affine map on texture coordinates: scale first, then
  // rotate about the origin, then offset, u' = offset + R(rotation) (scale * u): the order of
  // glTF's KHR_texture_transform, with the rotation in degrees.
  void parse_uv(const yaml::Node& n, const std::string& path, std::array<float, 6>& out) {
    float scale[2] = {1.0f, 1.0f};
    float offset[2] = {0.0f, 0.0f};
    float degrees = 0.0f;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "scale" && vec(v, p, scale, 2) && (scale[0] == 0.0f || scale[1] == 0.0f)) {
        invalid(v, p + ": a uv scale of 0 maps the whole surface to one line of texels; use a non-zero factor");
      }
      if (f == "offset") vec(v, p, offset, 2);
      if (f == "rotation") real(v, p, degrees);
    });
    const double rad = static_cast<double>(degrees) * std::numbers::pi / 180.0;
    const auto c = static_cast<float>(std::cos(rad)), s = static_cast<float>(std::sin(rad));
    out = {c * scale[0], -s * scale[1], offset[0], s * scale[0], c * scale[1], offset[1]};
  }

  EntityDesc parse_entity(const yaml::Node& key, const yaml::Node& n, const std::string& path) {
    EntityDesc e;
    e.name = key.Scalar();
    e.loc = loc(key);
    yaml::Node animators(yaml::NodeType::Undefined);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "model") {
        text(v, p, e.model);
        e.model_loc = loc(v);
      }
      if (f == "material") {
        text(v, p, e.material);
        e.material_loc = loc(v);
      }
      if (f == "parent") {
        text(v, p, e.parent);
        e.parent_loc = loc(v);
      }
      if (f == "translate") vec3(v, p, e.translate);
      if (f == "rotate") rotation(v, p, e.rotate);
      if (f == "scale") {
        scale(v, p, e.scale);
        e.scale_loc = loc(v);
        warn_zero_scale(v, p, e.scale, "entity '" + e.name + "'");
      }
      if (f == "animators") animators.reset(v);  // never operator=: it writes through to the tree
      if (f == "animation") parse_animation(v, p, e);
      if (f == "attach") parse_attach(v, p, e.attach.emplace());
      if (f == "cast_shadows") boolean(v, p, e.cast_shadows);
      if (f == "receive_shadows") boolean(v, p, e.receive_shadows);
    });
    // attach names the parent; a parent that is another entity contradicts it.
    if (e.attach && !e.attach->to.empty()) {
      if (e.parent.empty()) {
        e.parent = e.attach->to;
        e.parent_loc = e.attach->loc;
      } else if (e.parent != e.attach->to) {
        diags_.error(Code::InvalidValue, e.attach->loc,
                     join(path, "attach") + ".to: entity '" + e.name + "' attaches to '" + e.attach->to +
                         "' but its parent is '" + e.parent +
                         "'; attach sets the parent, so leave parent out (or give the same entity)");
      }
    }
    // After the transform: an oscillation's offset defaults to the entity's own value.
    if (!animators.IsDefined()) return e;
    const std::string list = join(path, "animators");
    if (!animators.IsSequence()) {
      wrong_shape(animators, list, "an array");
      return e;
    }
    std::size_t i = 0;
    for (const yaml::Node& a : animators) {
      const std::string p = join(list, i++);
      each_field(a, p, [&](const std::string& f, const yaml::Node& v, const std::string& q) {
        AnimatorDesc anim;
        anim.loc = loc(a);
        if (f == "oscillate") parse_oscillate(v, q, e, anim);
        else if (f == "spin") parse_spin(v, q, anim);
        else if (f == "path") parse_path(v, q, anim);
        else if (f == "expression") parse_expression(v, q, anim);
        else if (f == "ballistic") parse_ballistic(v, q, anim);
        else return;
        e.animators.push_back(std::move(anim));
      });
    }
    return e;
  }

  void parse_oscillate(const yaml::Node& n, const std::string& path, const EntityDesc& e, AnimatorDesc& a) {
    a.kind = pack::AnimatorKind::Oscillate;
    std::optional<float> offset;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "target") target(v, p, a);
      if (f == "amplitude") real(v, p, a.amplitude);
      if (f == "frequency") at_least(v, p, a.frequency, 0.0f, false);
      if (f == "phase") real(v, p, a.phase_degrees);
      if (f == "offset") {
        float o = 0.0f;
        if (real(v, p, o)) offset = o;
      }
    });
    const glm::vec3& base = a.channel == pack::Channel::Translate ? e.translate
                            : a.channel == pack::Channel::Scale   ? e.scale
                                                                  : e.rotate.euler_degrees;
    a.offset = offset.value_or(base[a.component]);
  }

  // `translate.y` and the like: the channel and component an oscillation or expression drives.
  void target(const yaml::Node& v, const std::string& p, AnimatorDesc& a) {
    const std::string t = v.IsScalar() ? v.Scalar() : std::string();
    const std::size_t dot = t.find('.');
    const std::string_view axis = dot == std::string::npos ? std::string_view() : std::string_view(t).substr(dot + 1);
    bool known = false;
    for (const auto& [name, channel] : kChannels) {
      if (dot != std::string::npos && t.compare(0, dot, name) == 0 && axis.size() == 1 && axis[0] >= 'x' && axis[0] <= 'z') {
        a.channel = channel;
        a.component = axis[0] - 'x';
        known = true;
      }
    }
    if (!known) wrong_shape(v, p, "translate, rotate or scale followed by .x, .y or .z");
  }

  // `animation: run` or `animation: {clip, speed, mode, start, then: {clip, at, fade, speed, mode}}`.
  void parse_animation(const yaml::Node& n, const std::string& path, EntityDesc& e) {
    ClipPlayDesc& c = e.animation.emplace();
    c.loc = loc(n);
    if (n.IsScalar()) {
      text(n, path, c.clip);
      return;
    }
    if (!n.IsMap()) return wrong_shape(n, path, "a clip name or a mapping {clip, speed, mode, start, then}");
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "clip") {
        text(v, p, c.clip);
        c.loc = loc(v);
      }
      if (f == "speed") real(v, p, c.speed);
      if (f == "mode") choice(v, p, kPathModes, c.mode);
      if (f == "start") real(v, p, c.start);
      if (f == "then") parse_fade(v, p, e);
    });
  }

  // The clip faded to: its playback starts at `at`, the fade's start.
  void parse_fade(const yaml::Node& n, const std::string& path, EntityDesc& e) {
    ClipPlayDesc& c = e.fade.emplace();
    c.loc = loc(n);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "clip") {
        text(v, p, c.clip);
        c.loc = loc(v);
      }
      if (f == "at") at_least(v, p, c.start, 0.0f, false);
      if (f == "fade") at_least(v, p, e.fade_duration, 0.0f, false);
      if (f == "speed") real(v, p, c.speed);
      if (f == "mode") choice(v, p, kPathModes, c.mode);
    });
  }

  void parse_attach(const yaml::Node& n, const std::string& path, AttachDesc& a) {
    a.loc = loc(n);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "to") {
        text(v, p, a.to);
        a.loc = loc(v);
      }
      if (f == "tag" || f == "joint") {
        if (a.kind != pack::AttachKind::None) {
          diags_.error(Code::SceneSchema, loc(v), p + ": give either tag or joint, not both");
          unusable_ = true;
        }
        a.kind = f == "tag" ? pack::AttachKind::Tag : pack::AttachKind::Node;
        text(v, p, a.target);
        a.target_loc = loc(v);
      }
    });
    if (a.kind == pack::AttachKind::None) wrong_shape(n, path, "a mapping with to and one of tag or joint");
  }

  // The formula is compiled here, where the string's place in the file is still known, so an
  // error points at the offending character inside it.
  void parse_expression(const yaml::Node& n, const std::string& path, AnimatorDesc& a) {
    a.kind = pack::AnimatorKind::Expression;
    yaml::Node value(yaml::NodeType::Undefined);
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "target") target(v, p, a);
      if (f == "value") {
        text(v, p, a.expression);
        a.expression_loc = loc(v);
        value.reset(v);
      }
    });
    if (value.IsDefined() && value.IsScalar()) compile(value, join(path, "value"), a);
  }

  void compile(const yaml::Node& value, const std::string& path, AnimatorDesc& a) {
    const Result<CompiledExpression, ExpressionError> r = diorama::parse_expression(a.expression);
    if (r.ok()) {
      a.expression_code = r->code;
      return;
    }
    const ExpressionError& e = r.error();
    SourceLoc at = loc(value);
    const yaml::Mark mark = value.Mark();
    if (mark.line >= 0) {
      const ScalarPlace place =
          place_in_scalar(source_.text, {mark.pos, mark.line, mark.column}, value.Tag() != "!", value.Scalar(), e.offset);
      at = SourceLoc{at.file, place.line + 1, place.column + 1};
    }
    diags_.error(e.code, at, path + ": " + e.message);
  }

  void parse_ballistic(const yaml::Node& n, const std::string& path, AnimatorDesc& a) {
    a.kind = pack::AnimatorKind::Ballistic;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "velocity") vec3(v, p, a.velocity);
      if (f == "acceleration") vec3(v, p, a.acceleration);
      if (f == "start") real(v, p, a.start);
      if (f == "ground") {
        float g = 0.0f;
        if (real(v, p, g)) a.ground_height = g;
      }
      if (f == "restitution" && real(v, p, a.restitution) && !(a.restitution >= 0.0f && a.restitution <= 1.0f)) {
        invalid(v, p + ": must be between 0 and 1, found " + format_number(a.restitution));
      }
      if (f == "max_bounces" && integer(v, p, a.max_bounces) && (a.max_bounces < 0 || a.max_bounces > kMaxBounces)) {
        invalid(v, p + ": must be between 0 and " + std::to_string(kMaxBounces) + ", found " + v.Scalar());
      }
    });
  }

  void parse_spin(const yaml::Node& n, const std::string& path, AnimatorDesc& a) {
    a.kind = pack::AnimatorKind::Spin;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "axis") direction(v, p, a.axis, true);
      if (f == "degrees_per_second") real(v, p, a.degrees_per_second);
    });
  }

  void parse_path(const yaml::Node& n, const std::string& path, AnimatorDesc& a) {
    a.kind = pack::AnimatorKind::Path;
    yaml::Node orient(yaml::NodeType::Undefined);
    // Keys with handles, judged once the interpolation is known (it may come after the keys).
    std::vector<std::pair<yaml::Node, std::string>> handles;
    each_field(n, path, [&](const std::string& f, const yaml::Node& v, const std::string& p) {
      if (f == "mode") choice(v, p, kPathModes, a.mode);
      if (f == "interpolation") choice(v, p, kInterpolations, a.interpolation);
      if (f == "orient") {
        choice(v, p, kOrients, a.orient);
        orient.reset(v);
      }
      if (f != "keys") return;
      if (!v.IsSequence()) return wrong_shape(v, p, "an array");
      std::size_t i = 0;
      for (const yaml::Node& k : v) {
        KeyframeDesc key;
        key.loc = loc(k);
        each_field(k, join(p, i++), [&](const std::string& g, const yaml::Node& x, const std::string& q) {
          if (g == "time") {
            key.loc = loc(x);  // E0107 points at the time that is out of order
            at_least(x, q, key.time, 0.0f, false);
          }
          if (g == "translate") vec3(x, q, key.translate.emplace(0.0f));
          if (g == "rotate") rotation(x, q, key.rotate.emplace());
          if (g == "scale") {
            scale(x, q, key.scale.emplace(1.0f));
            key.scale_loc = loc(x);
            warn_zero_scale(x, q, *key.scale, "at this keyframe the entity");
          }
          if (g == "easing") choice(x, q, kEasings, key.easing);
          if (g == "handle_in" || g == "handle_out") {
            vec3(x, q, g == "handle_in" ? key.handle_in : key.handle_out);
            if (handles.empty() || !handles.back().first.is(k)) handles.emplace_back(k, join(p, i - 1) + "." + g);
          }
        });
        a.keys.push_back(std::move(key));
      }
    });
    // Two values disagree (a key's handle, the path's interpolation): reported at the key, as
    // a torus's radii are at the primitive.
    if (a.interpolation != pack::PathInterpolation::Bezier) {
      for (const auto& [key, p] : handles) {
        invalid(key, p + " shapes a bezier curve, but the path's interpolation is " +
                         std::string(kInterpolations[static_cast<std::size_t>(a.interpolation)].first) +
                         "; give interpolation: bezier or leave the handles out");
      }
    }
    if (a.orient != pack::Orient::AlongPath) return;
    const auto translated = std::count_if(a.keys.begin(), a.keys.end(), [](const KeyframeDesc& k) { return k.translate.has_value(); });
    const auto rotating = std::find_if(a.keys.begin(), a.keys.end(), [](const KeyframeDesc& k) { return k.rotate.has_value(); });
    if (translated < 2) {
      invalid(orient, join(path, "orient") + ": along_path faces the direction of travel, which needs at least 2 keys with translate");
    }
    if (rotating != a.keys.end()) {
      invalid(orient, join(path, "orient") + ": along_path replaces the rotation, so no key may give rotate (key " +
                          std::to_string(rotating - a.keys.begin() + 1) + " does)");
    }
  }

  const SceneSource& source_;
  Diagnostics& diags_;
  bool unusable_ = false;  // a value could not be read at all (E0102, E0108)
  std::vector<Diagnostic> pending_;  // warnings, reported at the end unless ignored
};

}  // namespace

std::optional<SceneDesc> parse_scene(const SceneSource& source, Diagnostics& diags) {
  try {
    return Parser(source, diags).run();
  } catch (const std::bad_alloc&) {
    diags.error(Code::SceneLimit, {source.path.string(), 0, 0}, "not enough memory to read the scene");
  } catch (const std::exception& e) {
    diags.error(Code::Internal, {source.path.string(), 0, 0}, std::string("reading the scene failed: ") + e.what());
  }
  return std::nullopt;
}

}  // namespace diorama
