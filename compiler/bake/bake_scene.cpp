// The scene half of baking: cameras, lights, sky colours, entities and their animators, and
// the names only an imported model can resolve (clips, tags, joints, a model's cameras).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string_view>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "compiler/bake/bake_internal.h"

namespace diorama::bake_detail {
namespace {

std::array<float, 3> arr(const glm::vec3& v) { return {v.x, v.y, v.z}; }
std::array<float, 4> arr(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }

glm::vec3 safe_normalize(const glm::vec3& v, const glm::vec3& fallback) {
  const float len = glm::length(v);
  return len > 1e-12f ? v / len : fallback;
}

// World-from-camera rotation for a camera at `eye` looking at `target`; the camera looks
// down its -z axis with +y as close to `up` as the view direction allows.
glm::quat look_rotation(const glm::vec3& eye, const glm::vec3& target, const glm::vec3& up) {
  // In double: the squared length of a float offset near float's limit would overflow.
  const glm::vec3 forward = glm::vec3(glm::dvec3(target) - glm::dvec3(eye) == glm::dvec3(0.0)
                                          ? glm::dvec3(0, 0, -1)
                                          : glm::normalize(glm::dvec3(target) - glm::dvec3(eye)));
  glm::vec3 u = safe_normalize(up, {0, 1, 0});
  // Looking straight along `up` leaves the roll undefined: pick another up (validation
  // warns about nothing here because a top-down camera is a reasonable thing to ask for).
  if (std::abs(glm::dot(forward, u)) > 0.9999f) u = std::abs(forward.z) < 0.9f ? glm::vec3(0, 0, -1) : glm::vec3(1, 0, 0);
  const glm::vec3 right = glm::normalize(glm::cross(forward, u));
  const glm::vec3 cam_up = glm::cross(right, forward);
  const glm::mat3 basis(right, cam_up, -forward);  // columns: camera x, y, z in world space
  return glm::normalize(glm::quat_cast(basis));
}

// Places `c` to look along `f.view_direction` at the centre of `b`, far enough back that the
// box's bounding sphere fills the vertical field of view `f.margin` times over. Done in double:
// a model may legally span most of float's range, where the float distance would overflow to
// infinity and the camera to NaN; the result is clamped to what a float camera can hold.
void frame_bounds(const Bounds& b, const CameraFraming& f, CameraDesc& c) {
  const glm::dvec3 lo = b.empty ? glm::dvec3(-1.0) : glm::dvec3(b.min);
  const glm::dvec3 hi = b.empty ? glm::dvec3(1.0) : glm::dvec3(b.max);
  const glm::dvec3 centre = (lo + hi) * 0.5;
  const double radius = std::max(0.5 * glm::length(hi - lo), 1e-3);
  const double half_fov = glm::radians(static_cast<double>(c.yfov_degrees)) * 0.5;
  constexpr double kLimit = 1e37;  // well inside float range, with room for near/far sums
  const double distance = std::min(radius / std::sin(half_fov) * static_cast<double>(f.margin), kLimit);
  const glm::dvec3 view = glm::dvec3(f.view_direction);
  const glm::dvec3 back = glm::dot(view, view) > 0.0 ? -glm::normalize(view) : glm::dvec3(0.0, 0.0, 1.0);
  const glm::dvec3 eye = glm::clamp(centre + back * distance, glm::dvec3(-kLimit), glm::dvec3(kLimit));
  c.position = glm::vec3(eye);
  c.look_at = glm::vec3(centre);
  c.rotation.reset();
  c.near_plane = static_cast<float>(std::max(distance - radius * 2.0, distance * 0.01));
  c.far_plane = static_cast<float>(std::min(distance + radius * 4.0, 3.0 * kLimit));
}

// Entities in an order where every parent precedes its children, otherwise keeping file
// order (the reader requires parent < child; validation has already refused cycles).
std::vector<std::size_t> parent_first_order(const SceneDesc& scene) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < scene.entities.size(); ++i) index.emplace(scene.entities[i].name, i);
  std::vector<std::size_t> order;
  std::vector<int> state(scene.entities.size(), 0);  // 0 new, 1 on the stack, 2 placed
  for (std::size_t start = 0; start < scene.entities.size(); ++start) {
    std::vector<std::size_t> chain;
    for (std::size_t i = start; state[i] == 0;) {
      state[i] = 1;
      chain.push_back(i);
      const auto p = scene.entities[i].parent.empty() ? index.end() : index.find(scene.entities[i].parent);
      if (p == index.end()) break;
      i = p->second;
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      state[*it] = 2;
      order.push_back(*it);
    }
  }
  return order;
}

pack::AnimatorRecord bake_animator(const AnimatorDesc& a, pack::PackContents& out) {
  pack::AnimatorRecord r{};
  r.kind = static_cast<std::uint32_t>(a.kind);
  r.channel = static_cast<std::uint32_t>(a.channel);
  r.component = static_cast<std::uint32_t>(a.component);
  r.path_mode = static_cast<std::uint32_t>(a.mode);
  r.amplitude = a.amplitude;
  r.frequency = a.frequency;
  r.phase_radians = static_cast<float>(a.phase_degrees * std::numbers::pi / 180.0);
  r.offset = a.offset;
  r.axis = arr(safe_normalize(a.axis, {0, 1, 0}));
  r.degrees_per_second = a.degrees_per_second;
  r.track_first = {pack::kNone, pack::kNone, pack::kNone};
  r.track_count = {0, 0, 0};
  r.interpolation = static_cast<std::uint32_t>(a.interpolation);
  r.orient = static_cast<std::uint32_t>(a.orient);
  r.expression_offset = 0;
  r.expression_size = 0;
  r.velocity = arr(a.velocity);
  r.start = a.start;
  r.acceleration = arr(a.acceleration);
  r.ground = a.ground_height ? 1u : 0u;
  r.ground_height = a.ground_height.value_or(0.0f);
  r.restitution = a.restitution;
  r.max_bounces = static_cast<std::uint32_t>(std::max(a.max_bounces, 0));
  if (a.kind == pack::AnimatorKind::Expression) {
    r.expression_offset = static_cast<std::uint32_t>(out.expression_data.size());
    r.expression_size = static_cast<std::uint32_t>(a.expression_code.size());
    out.expression_data.insert(out.expression_data.end(), a.expression_code.begin(), a.expression_code.end());
  }
  if (a.kind != pack::AnimatorKind::Path) return r;

  // One contiguous track per channel; keyframes that omit a channel simply do not add to it.
  for (std::uint32_t channel = 0; channel < 3; ++channel) {
    const auto first = static_cast<std::uint32_t>(out.keyframes.size());
    glm::quat previous{1, 0, 0, 0};
    for (const KeyframeDesc& k : a.keys) {
      pack::KeyframeRecord key{};
      key.time = k.time;
      key.easing = static_cast<std::uint32_t>(k.easing);
      if (channel == 0 && k.translate) {
        key.value = {k.translate->x, k.translate->y, k.translate->z, 0.0f};
        key.handle_in = arr(k.handle_in);
        key.handle_out = arr(k.handle_out);
      } else if (channel == 2 && k.scale) {
        key.value = {k.scale->x, k.scale->y, k.scale->z, 0.0f};
      } else if (channel == 1 && k.rotate) {
        glm::quat q = glm::normalize(to_quat(*k.rotate));
        // q and -q are the same rotation; keep neighbours in one hemisphere so slerp takes
        // the short way round.
        if (out.keyframes.size() > first && glm::dot(q, previous) < 0.0f) q = -q;
        previous = q;
        key.value = arr(q);
      } else {
        continue;
      }
      out.keyframes.push_back(key);
    }
    const auto count = static_cast<std::uint32_t>(out.keyframes.size()) - first;
    if (count > 0) {
      r.track_first[channel] = first;
      r.track_count[channel] = count;
    }
  }
  return r;
}

constexpr std::size_t kListedNames = 8;  // in "the clips are: ..." when nothing is close

// The index of `name` among the names of records [first, first + count), each with a `name`.
template <class R>
std::optional<std::uint32_t> find_named(const std::vector<R>& records, std::uint32_t first, std::uint32_t count,
                                        const pack::PackContents& out, std::string_view name,
                                        std::vector<std::string>& names) {
  names.clear();
  for (std::uint32_t i = first; i < first + count && i < records.size(); ++i) {
    const std::string_view n = std::string_view(out.strings).substr(records[i].name.offset, records[i].name.length);
    if (n == name) return i;
    names.emplace_back(n);
  }
  return std::nullopt;
}

// "(did you mean 'run'?)" or "; model 'hero' has the clips 'stand', 'run', ...", as the check
// stage words its unknown names (`lead` is "model 'hero' has the clips").
std::string suggest(std::string_view name, const std::vector<std::string>& known, const std::string& lead) {
  const std::string guess = closest_match(name, known);
  if (!guess.empty()) return " (did you mean '" + guess + "'?)";
  std::string s = "; " + lead + " ";
  for (std::size_t i = 0; i < known.size() && i < kListedNames; ++i) s += (i > 0 ? ", '" : "'") + known[i] + "'";
  if (known.size() > kListedNames) s += ", ...";
  return s;
}

// A clip of model `m` by name, or an E0104 at the name.
std::uint32_t resolve_clip(const ClipPlayDesc& c, const EntityDesc& e, const ModelDesc& model,
                           const pack::ModelRecord& m, const pack::PackContents& out, Diagnostics& diags) {
  std::vector<std::string> names;
  if (const auto i = find_named(out.clips, m.first_clip, m.clip_count, out, c.clip, names)) return *i;
  const std::string who = "entity '" + e.name + "' plays clip '" + c.clip + "'";
  if (names.empty()) {
    diags.error(Code::UnknownReference, c.loc, who + ", but model '" + model.name + "' has no animation clips");
  } else {
    diags.error(Code::UnknownReference, c.loc,
                who + ", which model '" + model.name + "' does not have" +
                    suggest(c.clip, names, "model '" + model.name + "' has the clips"));
  }
  return pack::kNone;
}

// The tag or node an attachment follows, of the model of the entity attached to.
std::uint32_t resolve_attach(const AttachDesc& a, const EntityDesc& e, const ModelDesc& model,
                             const pack::ModelRecord& m, const pack::PackContents& out, Diagnostics& diags) {
  const bool tag = a.kind == pack::AttachKind::Tag;
  std::vector<std::string> names;
  const std::optional<std::uint32_t> found =
      tag ? find_named(out.tags, m.first_tag, m.tag_count, out, a.target, names)
          : find_named(out.nodes, m.first_node, m.node_count, out, a.target, names);
  if (found) return *found;
  const std::string kind = tag ? "tag" : "joint";
  const std::string who = "entity '" + e.name + "' attaches to " + kind + " '" + a.target + "' of entity '" + a.to + "'";
  if (names.empty()) {
    diags.error(Code::UnknownReference, a.target_loc,
                who + ", but its model '" + model.name + "' has no " + (tag ? "tags" : "joints or nodes") +
                    (tag ? " (tags come from MD3 files)" : ""));
  } else {
    diags.error(Code::UnknownReference, a.target_loc,
                who + ", which its model '" + model.name + "' does not have" +
                    suggest(a.target, names, "it has the " + std::string(tag ? "tags" : "joints and nodes")));
  }
  return pack::kNone;
}

// The entity's clip playback. A model compiled alone (scene.play_first_clip) plays its first
// clip in a loop; an entity without `animation` otherwise stays in the bind pose.
void play_clips(const SceneDesc& scene, const EntityDesc& e, std::size_t m, const pack::PackContents& out,
                pack::EntityRecord& r, Diagnostics& diags) {
  r.clip = pack::kNone;
  r.clip_speed = 1.0f;
  r.clip_mode = static_cast<std::uint32_t>(pack::PathMode::Loop);
  r.clip_start = 0.0f;
  r.fade_clip = pack::kNone;
  r.fade_start = 0.0f;
  r.fade_duration = 0.0f;
  r.fade_speed = 1.0f;
  r.fade_mode = static_cast<std::uint32_t>(pack::PathMode::Loop);
  if (m >= scene.models.size()) return;
  const pack::ModelRecord& model = out.models.at(m);
  if (!e.animation) {
    if (scene.play_first_clip && model.clip_count > 0) r.clip = model.first_clip;
    return;
  }
  r.clip = resolve_clip(*e.animation, e, scene.models[m], model, out, diags);
  r.clip_speed = e.animation->speed;
  r.clip_mode = static_cast<std::uint32_t>(e.animation->mode);
  r.clip_start = e.animation->start;
  if (!e.fade) return;
  r.fade_clip = resolve_clip(*e.fade, e, scene.models[m], model, out, diags);
  r.fade_start = e.fade->start;
  r.fade_duration = e.fade_duration;
  r.fade_speed = e.fade->speed;
  r.fade_mode = static_cast<std::uint32_t>(e.fade->mode);
}

// scene.camera names the default: a scene camera (parse_scene has marked it) or a model's
// MODEL/CAMERA, which only now can be found.
void choose_camera(const SceneDesc& scene, std::size_t own, std::vector<CameraDesc>& cameras, Diagnostics& diags) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].name == scene.camera) {
      for (CameraDesc& c : cameras) c.is_default = false;
      cameras[i].is_default = true;
      return;
    }
    if (i >= own) names.push_back(cameras[i].name);
  }
  const std::string model = scene.camera.substr(0, scene.camera.find('/'));
  diags.error(Code::UnknownReference, scene.camera_loc,
              "scene.camera is '" + scene.camera + "', which is not a camera of the scene or of model '" + model + "'" +
                  (names.empty() ? std::string("; the models define no cameras")
                                 : suggest(scene.camera, names, "the models' cameras are")));
}

}  // namespace

glm::quat to_quat(const Rotation& r) {
  if (r.mode == pack::RotationMode::Quaternion) return glm::normalize(r.quaternion);
  const glm::vec3 rad = glm::radians(r.euler_degrees);
  // R = Rz * Ry * Rx: rotate about x first, then y, then z (all about the parent's axes).
  return glm::angleAxis(rad.z, glm::vec3(0, 0, 1)) * glm::angleAxis(rad.y, glm::vec3(0, 1, 0)) *
         glm::angleAxis(rad.x, glm::vec3(1, 0, 0));
}

glm::mat4 local_matrix(const EntityDesc& e) {
  return glm::translate(glm::mat4(1.0f), e.translate) * glm::mat4_cast(to_quat(e.rotate)) *
         glm::scale(glm::mat4(1.0f), e.scale);
}

void bake_scene_records(const SceneDesc& scene, const std::map<std::string, std::uint32_t>& material_index,
                        const std::vector<Bounds>& model_bounds, const std::vector<ImportedModel>& models,
                        pack::PackContents& out, pack::StringTable& strings, Diagnostics& diags) {
  std::map<std::string, std::size_t> model_index;
  for (std::size_t i = 0; i < scene.models.size(); ++i) model_index.emplace(scene.models[i].name, i);

  std::map<std::string, std::size_t> entity_desc;
  for (std::size_t i = 0; i < scene.entities.size(); ++i) entity_desc.emplace(scene.entities[i].name, i);

  // Entities, parents first; world matrices at t = 0 give the bounds a framing camera needs.
  const std::vector<std::size_t> order = parent_first_order(scene);
  std::map<std::string, std::uint32_t> entity_record;
  std::vector<glm::mat4> world(scene.entities.size(), glm::mat4(1.0f));
  Bounds scene_bounds;
  for (std::size_t i : order) {
    const EntityDesc& e = scene.entities[i];
    pack::EntityRecord r{};
    r.name = strings.add(e.name);
    r.parent = pack::kNone;
    glm::mat4 parent_world(1.0f);
    if (!e.parent.empty()) {
      r.parent = entity_record.at(e.parent);
      parent_world = world[r.parent];
    }
    // A pivot (no model) is drawn as nothing and adds nothing to the bounds.
    const std::size_t m = e.model.empty() ? scene.models.size() : model_index.at(e.model);
    r.model = e.model.empty() ? pack::kNone : static_cast<std::uint32_t>(m);
    r.material = e.material.empty() ? pack::kNone : material_index.at(e.material);
    r.rotation_mode = static_cast<std::uint32_t>(e.rotate.mode);
    r.translate = arr(e.translate);
    r.euler_degrees = arr(e.rotate.euler_degrees);
    r.rotation = arr(to_quat(e.rotate));
    r.scale = arr(e.scale);
    r.first_animator = static_cast<std::uint32_t>(out.animators.size());
    r.animator_count = static_cast<std::uint32_t>(e.animators.size());
    for (const AnimatorDesc& a : e.animators) out.animators.push_back(bake_animator(a, out));
    play_clips(scene, e, m, out, r, diags);
    r.shadow_flags = (e.cast_shadows ? 0u : pack::kEntityNoCastShadows) | (e.receive_shadows ? 0u : pack::kEntityNoReceiveShadows);
    r.attach_kind = static_cast<std::uint32_t>(pack::AttachKind::None);
    r.attach_index = pack::kNone;
    if (e.attach && e.attach->kind != pack::AttachKind::None) {
      // Validation made `to` the parent, gave it a model and refused cycles.
      const EntityDesc& to = scene.entities[entity_desc.at(e.attach->to)];
      const std::size_t tm = model_index.at(to.model);
      r.attach_kind = static_cast<std::uint32_t>(e.attach->kind);
      r.attach_index = resolve_attach(*e.attach, e, scene.models[tm], out.models.at(tm), out, diags);
    }

    const auto record = static_cast<std::uint32_t>(out.entities.size());
    entity_record.emplace(e.name, record);
    world[record] = parent_world * local_matrix(e);
    out.entities.push_back(r);

    if (e.model.empty()) continue;
    const Bounds& b = model_bounds[m];
    if (!b.empty) scene_bounds.add_transformed(world[record], b.min, b.max);
  }

  // Cameras. A scene without one (or a model compiled on its own) gets a camera that frames
  // everything, looking slightly down from the front, so any pack can be looked at.
  std::vector<CameraDesc> cameras = scene.cameras;
  if (cameras.empty()) {
    CameraDesc c;
    c.name = "default";
    c.frame_bounds = true;
    cameras.push_back(c);
  }
  // A model file's own cameras follow, as MODEL/CAMERA, where the file places them (the model's
  // coordinates are the world's: a model's camera does not follow an entity).
  const std::size_t own_cameras = cameras.size();
  for (std::size_t mi = 0; mi < scene.models.size() && mi < models.size(); ++mi) {
    for (const ImportedCamera& ic : models[mi].cameras) {
      CameraDesc c;
      c.name = scene.models[mi].name + "/" + ic.name;
      c.loc = scene.models[mi].loc;
      c.position = ic.position;
      c.rotation = Rotation{pack::RotationMode::Quaternion, glm::vec3(0.0f), ic.rotation};
      c.yfov_degrees = ic.yfov_degrees;
      c.near_plane = ic.near_plane;
      c.far_plane = ic.far_plane;
      cameras.push_back(c);
    }
  }
  if (!scene.camera.empty()) choose_camera(scene, own_cameras, cameras, diags);
  out.scene.default_camera = 0;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    CameraDesc c = cameras[i];
    if (c.frame_bounds) frame_bounds(scene_bounds, scene.framing, c);
    pack::CameraRecord r{};
    r.name = strings.add(c.name);
    r.position = arr(c.position);
    r.yfov_degrees = c.yfov_degrees;
    r.rotation = arr(c.look_at ? look_rotation(c.position, *c.look_at, c.up)
                               : (c.rotation ? to_quat(*c.rotation) : glm::quat(1, 0, 0, 0)));
    r.near_plane = c.near_plane;
    r.far_plane = c.far_plane;
    if (c.is_default) out.scene.default_camera = static_cast<std::uint32_t>(i);
    out.cameras.push_back(r);
  }

  for (const LightDesc& l : scene.lights) {
    pack::LightRecord r{};
    r.name = strings.add(l.name);
    r.kind = static_cast<std::uint32_t>(l.kind);
    r.intensity = l.intensity;
    r.color = arr(l.color);
    r.position = arr(l.position);
    r.direction = arr(safe_normalize(l.direction, {0, -1, 0}));
    r.attenuation = arr(l.attenuation);
    if (l.kind == pack::LightKind::Spot) {
      r.spot_inner_degrees = l.spot_inner_degrees;
      r.spot_outer_degrees = l.spot_outer_degrees;
    }
    // Without a map the settings stay zero, so a scene without shadows packs as before.
    if (l.shadow) {
      r.shadow = 1;
      r.shadow_resolution = l.shadow_resolution;
      r.shadow_bias = l.shadow_bias;
      r.shadow_slope_bias = l.shadow_slope_bias;
      r.shadow_softness = l.shadow_softness;
    }
    out.lights.push_back(r);
  }

  pack::SceneRecord& s = out.scene;
  s.name = strings.add(scene.name);
  s.duration = scene.duration;
  // A model compiled alone plays its first clip (play_clips); the scene lasts one cycle of it.
  if (scene.play_first_clip && !out.entities.empty() && out.entities.front().clip != pack::kNone &&
      out.clips.at(out.entities.front().clip).duration > 0.0f) {
    s.duration = out.clips[out.entities.front().clip].duration;
  }
  s.frame_rate = scene.frame_rate;
  s.ambient_top = arr(scene.ambient.top);
  s.ambient_bottom = arr(scene.ambient.bottom);
  switch (scene.sky.kind) {
    case SkyDesc::Kind::Color:
      s.sky_kind = static_cast<std::uint32_t>(pack::SkyKind::Color);
      s.sky_color = arr(scene.sky.color);
      break;
    case SkyDesc::Kind::Gradient:
      s.sky_kind = static_cast<std::uint32_t>(pack::SkyKind::Gradient);
      s.sky_top = arr(scene.sky.top);
      s.sky_bottom = arr(scene.sky.bottom);
      break;
    case SkyDesc::Kind::CubeFaces:
    case SkyDesc::Kind::Equirect:
      s.sky_kind = static_cast<std::uint32_t>(pack::SkyKind::Environment);
      break;
  }
}

}  // namespace diorama::bake_detail
