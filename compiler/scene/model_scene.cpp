#include <system_error>

#include "compiler/scene/scene_stages.h"

namespace diorama {

SceneDesc scene_for_model(const std::filesystem::path& model_file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  SceneDesc s;
  s.file = model_file;
  s.root = fs::absolute(model_file, ec).parent_path();
  s.name = model_file.stem().string();
  s.duration = 10.0f;  // unless the model has clips: then one cycle of the first (bake_scene_records)
  s.frame_rate = 30.0f;
  s.play_first_clip = true;

  const SourceLoc at{model_file.string(), 0, 0};
  ModelDesc m;
  m.name = s.name;
  m.loc = at;
  m.file = model_file.filename().string();
  m.file_loc = at;
  s.models.push_back(m);

  EntityDesc e;
  e.name = s.name;
  e.loc = at;
  e.model = s.name;
  e.model_loc = at;
  s.entities.push_back(e);

  // Placed by the bake stage once the model's bounds are known.
  CameraDesc c;
  c.name = "default";
  c.loc = at;
  c.frame_bounds = true;
  c.is_default = true;
  s.cameras.push_back(c);

  // A key light from above, front and left, the usual three-quarter studio look.
  LightDesc key;
  key.name = "key";
  key.loc = at;
  key.kind = pack::LightKind::Directional;
  key.direction = glm::normalize(glm::vec3(0.5f, -1.0f, -0.7f));
  key.color = glm::vec3(1.0f);
  key.intensity = 1.0f;
  s.lights.push_back(key);

  s.ambient.top = glm::vec3(0.25f);
  s.ambient.bottom = glm::vec3(0.08f);
  s.sky.kind = SkyDesc::Kind::Gradient;
  s.sky.top = glm::vec3(0.45f, 0.5f, 0.55f);
  s.sky.bottom = glm::vec3(0.12f, 0.12f, 0.13f);
  return s;
}

}  // namespace diorama
