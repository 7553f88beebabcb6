// The check stage: what no single value can say. Names are unique per kind and resolve,
// parents form a forest, keyframes are in order, values agree with each other, and every
// referenced file is a regular file under the scene's folder. Every problem is reported; the
// order is by kind of check, then by file order, so the output is the same run to run.
#include <algorithm>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "compiler/glsl/custom_shader.h"
#include "compiler/base/paths.h"
#include "compiler/scene/scene_stages.h"

#include "shading/catalogue.h"

namespace diorama {
namespace {

constexpr std::size_t kListedNames = 8;  // in "the models are: ..." when nothing is close

template <class Desc>
std::vector<std::string> names_of(const std::vector<Desc>& items) {
  std::vector<std::string> out;
  out.reserve(items.size());
  for (const Desc& d : items) out.push_back(d.name);
  return out;
}

class Checker {
 public:
  Checker(const SceneDesc& scene, Diagnostics& diags) : scene_(scene), diags_(diags) {}

  void run() {
    duplicates("camera", scene_.cameras);
    duplicates("light", scene_.lights);
    duplicates("model", scene_.models);
    duplicates("texture", scene_.textures);
    duplicates("material", scene_.materials);
    duplicates("entity", scene_.entities);
    references();
    parent_cycles();
    keyframes();
    cameras();
    materials();
    animators();
    files();
  }

 private:
  template <class Desc>
  void duplicates(std::string_view kind, const std::vector<Desc>& items) {
    std::unordered_map<std::string, const Desc*> first;
    for (const Desc& d : items) {
      const auto [it, inserted] = first.emplace(d.name, &d);
      if (inserted) continue;
      diags_.error(Code::DuplicateName, d.loc,
                   std::string(kind) + " '" + d.name + "' is defined more than once");
      diags_.note(it->second->loc, "'" + d.name + "' was first defined here");
    }
  }

  struct Names {
    std::vector<std::string> list;  // file order, for suggestions
    std::unordered_set<std::string> set;
  };

  template <class Desc>
  static Names names(const std::vector<Desc>& items) {
    Names n;
    n.list = names_of(items);
    n.set.insert(n.list.begin(), n.list.end());
    return n;
  }

  void reference(const std::string& name, const SourceLoc& at, const std::string& who, std::string_view kind,
                 std::string_view plural, const Names& names) {
    if (names.set.count(name) != 0) return;
    const std::vector<std::string>& known = names.list;
    std::string message = who + " uses " + std::string(kind) + " '" + name + "', which is not defined";
    // A suggestion compares the name with every candidate; thousands of misses against
    // thousands of names would take minutes, and the first suggestions are the useful ones.
    const std::string guess = suggestions_left_ > 0 ? (--suggestions_left_, closest_match(name, known)) : "";
    if (!guess.empty()) {
      message += " (did you mean '" + guess + "'?)";
    } else if (known.empty()) {
      message += "; the scene defines no " + std::string(plural);
    } else {
      message += "; the " + std::string(plural) + " are ";
      for (std::size_t i = 0; i < known.size() && i < kListedNames; ++i) {
        message += (i > 0 ? ", '" : "'") + known[i] + "'";
      }
      if (known.size() > kListedNames) message += ", ...";
    }
    diags_.error(Code::UnknownReference, at, message);
  }

  void references() {
    const Names models = names(scene_.models);
    const Names materials = names(scene_.materials);
    const Names textures = names(scene_.textures);
    const Names entities = names(scene_.entities);
    for (const MaterialDesc& m : scene_.materials) {
      for (const ParamDesc& p : m.params) {
        if (p.type == pack::ParamType::Texture) {
          reference(p.texture, p.loc, "material '" + m.name + "'", "texture", "textures", textures);
        }
      }
      if (!m.diffuse_texture.empty()) {
        reference(m.diffuse_texture, m.diffuse_texture_loc, "material '" + m.name + "'", "texture", "textures",
                  textures);
      }
      for (const ParamDesc& u : m.shader ? m.shader->uniforms : no_uniforms_) {
        if (u.type == pack::ParamType::Texture) {
          reference(u.texture, u.loc, "material '" + m.name + "', shader uniform '" + u.name + "'", "texture",
                    "textures", textures);
        }
      }
    }
    for (const EntityDesc& e : scene_.entities) {
      const std::string who = "entity '" + e.name + "'";
      if (!e.model.empty()) reference(e.model, e.model_loc, who, "model", "models", models);
      if (!e.material.empty()) reference(e.material, e.material_loc, who, "material", "materials", materials);
      // The schema says so too; this holds for a tree that skipped it.
      if (e.model.empty() && !e.material.empty()) {
        diags_.error(Code::InvalidValue, e.material_loc,
                     who + " has a material but no model; a pivot without a model draws nothing to apply it to");
      }
      // An entity parented to itself is a cycle, reported as one. attach sets the parent
      // (scene_parse), so an unknown `to` is reported once, as what it is.
      const bool attached = e.attach && e.attach->to == e.parent;
      if (!e.parent.empty() && e.parent != e.name) {
        reference(e.parent, e.parent_loc, who, attached ? "entity to attach to" : "parent entity", "entities",
                  entities);
      }
      if ((e.animation || e.fade) && e.model.empty()) {
        diags_.error(Code::InvalidValue, (e.animation ? e.animation : e.fade)->loc,
                     who + " plays a clip but has no model; clips belong to a model");
      }
    }
    attachments(entities);
    scene_camera(models);
  }

  // A tag or joint belongs to the model of the entity attached to, so that entity needs one;
  // whether the model has the tag is known after import (the bake stage says).
  void attachments(const Names& entities) {
    std::unordered_map<std::string, const EntityDesc*> by_name;
    for (const EntityDesc& e : scene_.entities) by_name.emplace(e.name, &e);
    for (const EntityDesc& e : scene_.entities) {
      if (!e.attach || e.attach->to.empty() || entities.set.count(e.attach->to) == 0) continue;
      const EntityDesc& to = *by_name.at(e.attach->to);
      if (!to.model.empty() || to.name == e.name) continue;
      diags_.error(Code::InvalidValue, e.attach->loc,
                   "entity '" + e.name + "' attaches to " +
                       (e.attach->kind == pack::AttachKind::Tag ? "tag '" : "joint '") + e.attach->target +
                       "' of entity '" + to.name + "', which has no model to have it");
    }
  }

  // scene.camera: a scene camera, or MODEL/CAMERA of a model file, whose cameras are known
  // only after import (the bake stage looks the camera up).
  void scene_camera(const Names& models) {
    const std::string& name = scene_.camera;
    if (name.empty()) return;
    if (std::any_of(scene_.cameras.begin(), scene_.cameras.end(), [&](const CameraDesc& c) { return c.name == name; })) {
      return;
    }
    const std::size_t slash = name.find('/');
    if (slash != std::string::npos && models.set.count(name.substr(0, slash)) != 0) return;
    Names cameras = names(scene_.cameras);
    if (slash != std::string::npos) {
      return reference(name.substr(0, slash), scene_.camera_loc, "scene.camera '" + name + "'", "model", "models",
                       models);
    }
    reference(name, scene_.camera_loc, "scene.camera", "camera", "cameras", cameras);
  }

  // Each entity has at most one parent, so following parents from any entity either ends at a
  // root or enters exactly one cycle; marking visited entities reports each cycle once.
  void parent_cycles() {
    const std::size_t n = scene_.entities.size();
    std::unordered_map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < n; ++i) index.emplace(scene_.entities[i].name, i);
    constexpr std::size_t kNoParent = static_cast<std::size_t>(-1);
    std::vector<std::size_t> parent(n, kNoParent);
    for (std::size_t i = 0; i < n; ++i) {
      const auto it = index.find(scene_.entities[i].parent);
      if (!scene_.entities[i].parent.empty() && it != index.end()) parent[i] = it->second;
    }
    enum : unsigned char { kUnseen, kOnPath, kDone };
    std::vector<unsigned char> state(n, kUnseen);
    for (std::size_t start = 0; start < n; ++start) {
      std::vector<std::size_t> path;
      std::size_t at = start;
      while (at != kNoParent && state[at] == kUnseen) {
        state[at] = kOnPath;
        path.push_back(at);
        at = parent[at];
      }
      if (at != kNoParent && state[at] == kOnPath) {
        std::vector<std::size_t> cycle(std::find(path.begin(), path.end(), at), path.end());
        // Name the cycle from its member that comes first in the file.
        std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
        const EntityDesc& first = scene_.entities[cycle.front()];
        std::string chain;
        for (const std::size_t i : cycle) chain += "'" + scene_.entities[i].name + "' → ";
        chain += "'" + first.name + "'";
        diags_.error(Code::ParentCycle, first.parent_loc,
                     cycle.size() == 1 ? "entity '" + first.name + "' is its own parent"
                                       : "entity parents form a cycle: " + chain);
      }
      for (const std::size_t i : path) state[i] = kDone;
    }
  }

  void keyframes() {
    for (const EntityDesc& e : scene_.entities) {
      for (std::size_t a = 0; a < e.animators.size(); ++a) {
        const std::vector<KeyframeDesc>& keys = e.animators[a].keys;
        if (e.animators[a].kind != pack::AnimatorKind::Path) continue;
        for (std::size_t k = 1; k < keys.size(); ++k) {
          if (keys[k].time > keys[k - 1].time) continue;
          diags_.error(Code::KeyframeOrder, keys[k].loc,
                       "entity '" + e.name + "', animator " + std::to_string(a + 1) + ": keyframe " +
                           std::to_string(k + 1) + " is at " + format_number(keys[k].time) +
                           " s, not after the keyframe before it at " + format_number(keys[k - 1].time) +
                           " s; times must strictly increase");
        }
      }
    }
  }

  void cameras() {
    const CameraDesc* first_default = nullptr;
    for (const CameraDesc& c : scene_.cameras) {
      const std::string who = "camera '" + c.name + "'";
      if (c.is_default) {
        if (first_default) {
          diags_.error(Code::InvalidValue, c.loc,
                       who + " and camera '" + first_default->name + "' are both marked default; at most one may be");
        } else {
          first_default = &c;
        }
      }
      if (!(c.near_plane < c.far_plane)) {
        diags_.error(Code::InvalidValue, c.loc,
                     who + ": near (" + format_number(c.near_plane) + ") must be less than far (" +
                         format_number(c.far_plane) + ")");
      }
      if (!c.look_at) continue;
      const glm::vec3 view = *c.look_at - c.position;
      if (glm::dot(view, view) == 0.0f) {
        diags_.error(Code::InvalidValue, c.loc, who + ": look_at is the camera's own position, so it gives no direction");
      } else if (glm::dot(c.up, c.up) > 0.0f && glm::length(glm::cross(glm::normalize(view), glm::normalize(c.up))) < 1e-6f) {
        diags_.error(Code::InvalidValue, c.loc, who + ": up is parallel to the direction from position to look_at");
      }
    }
  }

  void materials() {
    const bool environment =
        scene_.sky.kind == SkyDesc::Kind::CubeFaces || scene_.sky.kind == SkyDesc::Kind::Equirect;
    for (const MaterialDesc& m : scene_.materials) {
      // What the model needs, from the catalogue.
      const shading::ModelSpec& spec = shading::model(m.shading);
      const std::string who = "material '" + m.name + "': shading " + std::string(spec.name);
      if ((spec.needs & shading::kNeedsDiffuseTexture) != 0 && m.diffuse_texture.empty()) {
        diags_.error(Code::InvalidValue, m.loc, who + " needs a diffuse_texture");
      }
      if ((spec.needs & shading::kNeedsEnvironment) != 0 && !environment) {
        diags_.error(Code::InvalidValue, m.loc,
                     who + " reflects the environment, but the sky has none (give sky: {environment: ...})");
      }
      int textures = 0;
      for (const ParamDesc& p : m.params) {
        if (p.type == pack::ParamType::Texture) ++textures;
      }
      if (m.shader) textures += static_cast<int>(std::count_if(m.shader->uniforms.begin(), m.shader->uniforms.end(),
                                                                [](const ParamDesc& u) { return u.type == pack::ParamType::Texture; }));
      custom_shader(m);
      if (textures > shading::kMaxParamTextures) {
        diags_.error(Code::InvalidValue, m.loc,
                     who + " has " + std::to_string(textures) + " textures besides diffuse_texture; a material may have at most " +
                         std::to_string(shading::kMaxParamTextures));
      }
    }
  }

  // shading: custom and its shader: come together; a uniform takes no name the program around
  // the shader already uses (docs/custom-shaders.md). The file itself is read and compiled by
  // the bake stage (compiler/glsl/custom_shader.h).
  void custom_shader(const MaterialDesc& m) {
    const std::string who = "material '" + m.name + "'";
    if (m.shading == pack::Shading::Custom && !m.shader) {
      diags_.error(Code::InvalidValue, m.loc,
                   who + ": shading custom needs shader: {file: ...}, the GLSL file defining vec3 shade(Surface s)");
    }
    if (!m.shader) return;
    if (m.shading != pack::Shading::Custom) {
      diags_.error(Code::InvalidValue, m.shader->loc,
                   who + ": shader is only used with shading: custom (this material shades with " +
                       std::string(shading::model(m.shading).name) + ")");
      return;
    }
    if (taken_.empty()) taken_ = taken_uniform_names();
    std::unordered_map<std::string, const ParamDesc*> generated;  // GLSL name -> the uniform declaring it
    for (const ParamDesc& u : m.shader->uniforms) {
      std::vector<std::string> names = {"u_" + u.name};
      if (u.type == pack::ParamType::Texture) {
        names.insert(names.end(), {"u_has_" + u.name, "u_" + u.name + "_uv0", "u_" + u.name + "_uv1", "sample_" + u.name});
      }
      for (const std::string& g : names) {
        if (std::binary_search(taken_.begin(), taken_.end(), g)) {
          diags_.error(Code::UniformName, u.loc,
                       who + ": shader uniform '" + u.name + "' would be " + g +
                           ", which the program around the shader already has; choose another name");
          break;
        }
        const auto [it, inserted] = generated.emplace(g, &u);
        if (!inserted && it->second != &u) {
          diags_.error(Code::UniformName, u.loc,
                       who + ": shader uniform '" + u.name + "' and '" + it->second->name + "' would both declare " + g);
          break;
        }
      }
    }
  }

  void animators() {
    for (const EntityDesc& e : scene_.entities) {
      for (std::size_t i = 0; i < e.animators.size(); ++i) {
        const AnimatorDesc& a = e.animators[i];
        if (a.kind == pack::AnimatorKind::Ballistic) ballistic(e, i, a);
        const bool drives_angle = a.kind == pack::AnimatorKind::Oscillate || a.kind == pack::AnimatorKind::Expression;
        if (!drives_angle || a.channel != pack::Channel::Rotate) continue;
        if (e.rotate.mode == pack::RotationMode::EulerXYZ) continue;
        diags_.error(Code::InvalidValue, a.loc,
                     "entity '" + e.name + "': " +
                         (a.kind == pack::AnimatorKind::Oscillate ? "oscillating" : "an expression driving") +
                         " rotate." + std::string(1, char('x' + a.component)) +
                         " needs the entity's rotate as Euler angles [x, y, z], not a quaternion");
      }
    }
  }

  // A bounce needs something pulling the entity back down to the ground; without it the
  // entity would leave and never rest, which the closed form per bounce cannot describe.
  void ballistic(const EntityDesc& e, std::size_t index, const AnimatorDesc& a) {
    if (!a.ground_height || a.acceleration.y < 0.0f) return;
    diags_.error(Code::InvalidValue, a.loc,
                 "entity '" + e.name + "', animator " + std::to_string(index + 1) + ": a ballistic ground (y = " +
                     format_number(*a.ground_height) + ") needs a downward acceleration (acceleration[1] < 0), found " +
                     format_number(a.acceleration.y));
  }

  void files() {
    const PathPolicy policy = policy_for_scene(scene_.file);
    auto resolve = [&](const std::string& ref, const SourceLoc& at, const std::string& what) {
      resolve_file(policy, scene_.root, ref, at, what, diags_);
    };
    for (const ModelDesc& m : scene_.models) {
      if (!m.primitive) resolve(m.file, m.file_loc, "model '" + m.name + "'");
    }
    for (const TextureDesc& t : scene_.textures) resolve(t.file, t.file_loc, "texture '" + t.name + "'");
    for (const MaterialDesc& m : scene_.materials) {
      if (m.shader && m.shading == pack::Shading::Custom) {
        resolve(m.shader->file, m.shader->file_loc, "material '" + m.name + "': shader");
      }
    }
    if (scene_.sky.kind == SkyDesc::Kind::CubeFaces) {
      static constexpr std::string_view kFaces[6] = {"px", "nx", "py", "ny", "pz", "nz"};
      for (std::size_t i = 0; i < 6; ++i) {
        resolve(scene_.sky.faces[i], scene_.sky.face_locs[i], "sky face '" + std::string(kFaces[i]) + "'");
      }
    } else if (scene_.sky.kind == SkyDesc::Kind::Equirect) {
      resolve(scene_.sky.equirect, scene_.sky.equirect_loc, "sky environment");
    }
  }

  const SceneDesc& scene_;
  Diagnostics& diags_;
  std::vector<std::string> taken_;  // taken_uniform_names(), once a material needs them
  const std::vector<ParamDesc> no_uniforms_;
  std::size_t suggestions_left_ = 100;
};

}  // namespace

void check_scene(const SceneDesc& scene, Diagnostics& diags) {
  try {
    Checker(scene, diags).run();
  } catch (const std::bad_alloc&) {
    diags.error(Code::SceneLimit, {scene.file.string(), 0, 0}, "not enough memory to check the scene");
  } catch (const std::exception& e) {
    diags.error(Code::Internal, {scene.file.string(), 0, 0}, std::string("checking the scene failed: ") + e.what());
  }
}

}  // namespace diorama
