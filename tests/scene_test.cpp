// The scene front end: load, schema, parse and check, against the scenes in
// tests/data/scenes and scenes written to temporary folders at run time.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>  // reads the schema file itself

#include "compiler/scene/scene_stages.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;

const fs::path kScenes = fs::path(DIORAMA_SOURCE_DIR) / "tests" / "data" / "scenes";

struct Result {
  std::optional<SceneDesc> scene;
  Diagnostics diags;
};

Result validate(const fs::path& file, const SceneLimits& limits = {}) {
  Result r;
  r.scene = load_and_validate(file, limits, r.diags);
  return r;
}

std::vector<Diagnostic> errors(const Diagnostics& diags) {
  std::vector<Diagnostic> out;
  for (const Diagnostic& d : diags.items()) {
    if (d.severity == Severity::Error) out.push_back(d);
  }
  return out;
}

std::string dump(const Diagnostics& diags) {
  std::string out;
  for (const Diagnostic& d : diags.items()) out += "  " + format(d) + "\n";
  return out;
}

::testing::AssertionResult is_diag(const Diagnostic& d, Code code, int line, int column, std::string_view text) {
  if (d.code == code && d.loc.line == line && d.loc.column == column &&
      d.message.find(text) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "got " << format(d) << "\nwanted " << info(code).id << " at " << line
                                       << ":" << column << " containing \"" << text << "\"";
}

// The only error of a scene, with its code, place and wording.
void expect_one(const fs::path& file, Code code, int line, int column, std::string_view text) {
  const Result r = validate(file);
  EXPECT_FALSE(r.scene);
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 1u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], code, line, column, text));
  EXPECT_EQ(e[0].loc.file, file.string());
}

std::string str(const glm::vec3& v) {
  std::ostringstream s;
  s << "[" << v.x << ", " << v.y << ", " << v.z << "]";
  return s.str();
}

#define EXPECT_VEC(a, ...) EXPECT_TRUE((a) == glm::vec3(__VA_ARGS__)) << #a << " is " << str(a)

class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "diorama-scene-test-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path write(const fs::path& name, std::string_view text) const {
    const fs::path p = path_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  fs::path path_;
};

// ---------------------------------------------------------------------------------------------
// Valid scenes

void expect_same_rotation(const Rotation& a, const Rotation& b) {
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_TRUE(a.euler_degrees == b.euler_degrees);
  EXPECT_TRUE(a.quaternion == b.quaternion);
}

// Everything but the places in the file, which differ between the YAML and the JSON.
void expect_same_scene(const SceneDesc& a, const SceneDesc& b) {
  EXPECT_EQ(a.root, b.root);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.frame_rate, b.frame_rate);
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    const CameraDesc &x = a.cameras[i], &y = b.cameras[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_TRUE(x.position == y.position && x.up == y.up && x.look_at == y.look_at);
    EXPECT_EQ(x.rotation.has_value(), y.rotation.has_value());
    if (x.rotation && y.rotation) expect_same_rotation(*x.rotation, *y.rotation);
    EXPECT_TRUE(x.yfov_degrees == y.yfov_degrees && x.near_plane == y.near_plane && x.far_plane == y.far_plane);
    EXPECT_EQ(x.is_default, y.is_default);
  }
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    const LightDesc &x = a.lights[i], &y = b.lights[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_TRUE(x.color == y.color && x.intensity == y.intensity && x.position == y.position &&
                x.direction == y.direction && x.attenuation == y.attenuation);
  }
  EXPECT_TRUE(a.ambient.top == b.ambient.top && a.ambient.bottom == b.ambient.bottom);
  EXPECT_EQ(a.sky.kind, b.sky.kind);
  EXPECT_TRUE(a.sky.color == b.sky.color && a.sky.top == b.sky.top && a.sky.bottom == b.sky.bottom);
  EXPECT_EQ(a.sky.faces, b.sky.faces);
  EXPECT_EQ(a.sky.equirect, b.sky.equirect);
  ASSERT_EQ(a.models.size(), b.models.size());
  for (std::size_t i = 0; i < a.models.size(); ++i) {
    const ModelDesc &x = a.models[i], &y = b.models[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.file, y.file);
    ASSERT_EQ(x.primitive.has_value(), y.primitive.has_value());
    if (x.primitive) {
      EXPECT_EQ(x.primitive->kind, y.primitive->kind);
      EXPECT_TRUE(x.primitive->size == y.primitive->size && x.primitive->radius == y.primitive->radius &&
                  x.primitive->height == y.primitive->height &&
                  x.primitive->major_radius == y.primitive->major_radius &&
                  x.primitive->minor_radius == y.primitive->minor_radius);
      EXPECT_EQ(x.primitive->segments, y.primitive->segments);
      EXPECT_EQ(x.primitive->rings, y.primitive->rings);
    }
    EXPECT_EQ(x.options.scale, y.options.scale);
    EXPECT_EQ(x.options.up, y.options.up);
    EXPECT_EQ(x.options.recompute_normals, y.options.recompute_normals);
  }
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (std::size_t i = 0; i < a.textures.size(); ++i) {
    const TextureDesc &x = a.textures[i], &y = b.textures[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.file, y.file);
    EXPECT_EQ(x.color_space, y.color_space);
    EXPECT_TRUE(x.wrap_s == y.wrap_s && x.wrap_t == y.wrap_t);
    EXPECT_TRUE(x.min_filter == y.min_filter && x.mag_filter == y.mag_filter);
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (std::size_t i = 0; i < a.materials.size(); ++i) {
    const MaterialDesc &x = a.materials[i], &y = b.materials[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.shading, y.shading);
    EXPECT_EQ(x.diffuse_texture, y.diffuse_texture);
    EXPECT_TRUE(x.diffuse == y.diffuse && x.specular == y.specular && x.shininess == y.shininess &&
                x.reflectivity == y.reflectivity);
  }
  ASSERT_EQ(a.entities.size(), b.entities.size());
  for (std::size_t i = 0; i < a.entities.size(); ++i) {
    const EntityDesc &x = a.entities[i], &y = b.entities[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.model, y.model);
    EXPECT_EQ(x.material, y.material);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_TRUE(x.translate == y.translate && x.scale == y.scale);
    expect_same_rotation(x.rotate, y.rotate);
    ASSERT_EQ(x.animators.size(), y.animators.size());
    for (std::size_t j = 0; j < x.animators.size(); ++j) {
      const AnimatorDesc &p = x.animators[j], &q = y.animators[j];
      EXPECT_EQ(p.kind, q.kind);
      EXPECT_EQ(p.channel, q.channel);
      EXPECT_EQ(p.component, q.component);
      EXPECT_TRUE(p.amplitude == q.amplitude && p.frequency == q.frequency && p.phase_degrees == q.phase_degrees &&
                  p.offset == q.offset && p.axis == q.axis && p.degrees_per_second == q.degrees_per_second);
      EXPECT_EQ(p.mode, q.mode);
      ASSERT_EQ(p.keys.size(), q.keys.size());
      for (std::size_t k = 0; k < p.keys.size(); ++k) {
        EXPECT_EQ(p.keys[k].time, q.keys[k].time);
        EXPECT_TRUE(p.keys[k].translate == q.keys[k].translate && p.keys[k].scale == q.keys[k].scale);
        ASSERT_EQ(p.keys[k].rotate.has_value(), q.keys[k].rotate.has_value());
        if (p.keys[k].rotate) expect_same_rotation(*p.keys[k].rotate, *q.keys[k].rotate);
      }
    }
  }
}

TEST(SceneValid, YamlAndJsonGiveTheSameScene) {
  const Result yaml = validate(kScenes / "valid" / "showcase.yaml");
  const Result json = validate(kScenes / "valid" / "showcase.json");
  ASSERT_TRUE(yaml.scene) << dump(yaml.diags);
  ASSERT_TRUE(json.scene) << dump(json.diags);
  EXPECT_TRUE(yaml.diags.items().empty());
  expect_same_scene(*yaml.scene, *json.scene);
}

TEST(SceneValid, ShowcaseValues) {
  const Result r = validate(kScenes / "valid" / "showcase.yaml");
  ASSERT_TRUE(r.scene) << dump(r.diags);
  const SceneDesc& s = *r.scene;
  EXPECT_EQ(s.name, "Showcase");
  EXPECT_EQ(s.duration, 8.0f);
  EXPECT_EQ(s.frame_rate, 60.0f);
  EXPECT_EQ(s.root, (kScenes / "valid").lexically_normal());

  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_FALSE(s.cameras[0].is_default);  // closeup says default: true
  EXPECT_TRUE(s.cameras[1].is_default);
  ASSERT_TRUE(s.cameras[0].look_at);
  EXPECT_VEC(*s.cameras[0].look_at, 0, 0.5f, 0);
  EXPECT_EQ(s.cameras[0].yfov_degrees, 45.0f);
  EXPECT_EQ(s.cameras[0].near_plane, 0.05f);
  ASSERT_TRUE(s.cameras[1].rotation);
  EXPECT_EQ(s.cameras[1].rotation->mode, pack::RotationMode::Quaternion);
  EXPECT_NEAR(s.cameras[1].rotation->quaternion.y, 0.2588190451f, 1e-6f);
  EXPECT_EQ(s.cameras[0].loc.line, 8);
  EXPECT_EQ(s.cameras[0].loc.column, 3);

  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].kind, pack::LightKind::Directional);
  EXPECT_NEAR(glm::length(s.lights[0].direction), 1.0f, 1e-6f);  // normalised
  EXPECT_VEC(s.lights[1].attenuation, 1, 0.1f, 0.05f);

  EXPECT_EQ(s.sky.kind, SkyDesc::Kind::CubeFaces);
  EXPECT_EQ(s.sky.faces[3], "assets/sky_ny.png");
  EXPECT_EQ(s.sky.face_locs[3].line, 42);
  EXPECT_EQ(s.sky.face_locs[3].column, 11);

  ASSERT_EQ(s.models.size(), 4u);
  EXPECT_EQ(s.models[0].primitive->kind, PrimitiveDesc::Kind::Sphere);
  EXPECT_EQ(s.models[0].primitive->segments, 48);
  EXPECT_EQ(s.models[3].file, "assets/tetra.obj");
  EXPECT_EQ(s.models[3].options.up, ImportOptions::UpAxis::Z);
  EXPECT_TRUE(s.models[3].options.recompute_normals);

  // wrap and filter set both axes; wrap_t and mag_filter win wherever they are written.
  EXPECT_EQ(s.textures[0].wrap_s, pack::Wrap::MirroredRepeat);
  EXPECT_EQ(s.textures[0].wrap_t, pack::Wrap::ClampToEdge);
  EXPECT_EQ(s.textures[0].min_filter, pack::Filter::Nearest);
  EXPECT_EQ(s.textures[0].mag_filter, pack::Filter::Linear);
  EXPECT_EQ(s.textures[1].color_space, pack::ColorSpace::Linear);

  EXPECT_EQ(s.materials[0].shading, pack::Shading::PhongHemisphereTexture);
  EXPECT_EQ(s.materials[1].shading, pack::Shading::PhongEnvironment);
  EXPECT_EQ(s.materials[1].reflectivity, 0.8f);
  EXPECT_EQ(s.materials[2].shading, pack::Shading::Lambert);

  ASSERT_EQ(s.entities.size(), 4u);  // file order
  EXPECT_EQ(s.entities[0].name, "ground");
  EXPECT_EQ(s.entities[3].name, "tetra");
  const EntityDesc& ball = s.entities[1];
  ASSERT_EQ(ball.animators.size(), 2u);
  EXPECT_EQ(ball.animators[0].channel, pack::Channel::Translate);
  EXPECT_EQ(ball.animators[0].component, 1);
  EXPECT_EQ(ball.animators[0].offset, 1.0f);  // the entity's own translate.y
  EXPECT_EQ(ball.animators[0].phase_degrees, 90.0f);
  EXPECT_EQ(ball.animators[1].channel, pack::Channel::Rotate);
  EXPECT_EQ(ball.animators[1].component, 2);
  EXPECT_EQ(ball.animators[1].offset, 5.0f);
  EXPECT_EQ(s.entities[2].parent, "ball");
  EXPECT_VEC(s.entities[2].scale, 1.5f, 1.5f, 1.5f);
  const EntityDesc& tetra = s.entities[3];
  EXPECT_EQ(tetra.rotate.mode, pack::RotationMode::Quaternion);
  EXPECT_TRUE(tetra.rotate.quaternion == glm::quat(1, 0, 0, 0));  // [0, 0, 0, 2] normalised
  const AnimatorDesc& path = tetra.animators[0];
  EXPECT_EQ(path.kind, pack::AnimatorKind::Path);
  EXPECT_EQ(path.mode, pack::PathMode::PingPong);
  ASSERT_EQ(path.keys.size(), 3u);
  EXPECT_EQ(path.keys[1].time, 2.5f);
  EXPECT_FALSE(path.keys[0].rotate);
  EXPECT_EQ(path.keys[1].rotate->mode, pack::RotationMode::EulerXYZ);
  EXPECT_VEC(*path.keys[1].scale, 2, 2, 2);
  EXPECT_FALSE(path.keys[2].translate);
}

// docs/scene-format.md: "if none does, the first camera is the default".
TEST(SceneValid, FirstCameraIsTheDefaultWhenNoneSaysSo) {
  const TempDir dir;
  const Result r = validate(dir.write("two.yaml", "cameras:\n  front: {position: [0, 1, 5]}\n  back: {position: [0, 1, -5]}\n"
                                                  "  side: {position: [5, 1, 0]}\n"));
  ASSERT_TRUE(r.scene) << dump(r.diags);
  ASSERT_EQ(r.scene->cameras.size(), 3u);
  EXPECT_EQ(r.scene->cameras[0].name, "front");
  EXPECT_TRUE(r.scene->cameras[0].is_default);
  EXPECT_FALSE(r.scene->cameras[1].is_default);
  EXPECT_FALSE(r.scene->cameras[2].is_default);
}

TEST(SceneValid, Defaults) {
  const Result r = validate(kScenes / "valid" / "minimal.yaml");
  ASSERT_TRUE(r.scene) << dump(r.diags);
  const SceneDesc& s = *r.scene;
  EXPECT_EQ(s.name, "minimal");  // the file's stem
  EXPECT_EQ(s.duration, 10.0f);
  EXPECT_EQ(s.frame_rate, 30.0f);
  ASSERT_EQ(s.cameras.size(), 1u);
  const CameraDesc& c = s.cameras[0];
  EXPECT_TRUE(c.is_default);  // the first camera when none says so
  EXPECT_VEC(c.position, 0, 1, 5);
  EXPECT_VEC(c.up, 0, 1, 0);
  EXPECT_FALSE(c.look_at);
  EXPECT_FALSE(c.rotation);
  EXPECT_EQ(c.yfov_degrees, 50.0f);
  EXPECT_EQ(c.near_plane, 0.1f);
  EXPECT_EQ(c.far_plane, 1000.0f);
  EXPECT_VEC(s.lights[0].color, 1, 1, 1);
  EXPECT_EQ(s.lights[0].intensity, 1.0f);
  EXPECT_VEC(s.lights[0].position, 0, 0, 0);
  EXPECT_VEC(s.lights[0].attenuation, 1, 0, 0);
  EXPECT_VEC(s.lights[1].direction, 0, -1, 0);
  EXPECT_VEC(s.ambient.top, 0.2f, 0.2f, 0.2f);
  EXPECT_VEC(s.ambient.bottom, 0.05f, 0.05f, 0.05f);
  EXPECT_EQ(s.sky.kind, SkyDesc::Kind::Color);
  EXPECT_VEC(s.sky.color, 0, 0, 0);
  const PrimitiveDesc& p = *s.models[0].primitive;
  EXPECT_EQ(p.kind, PrimitiveDesc::Kind::Cube);
  EXPECT_EQ(p.size, 1.0f);
  EXPECT_EQ(s.models[0].options.scale, 1.0f);
  EXPECT_EQ(s.models[0].options.up, ImportOptions::UpAxis::Y);
  const TextureDesc& t = s.textures[0];
  EXPECT_EQ(t.color_space, pack::ColorSpace::Srgb);
  EXPECT_TRUE(t.wrap_s == pack::Wrap::Repeat && t.wrap_t == pack::Wrap::Repeat);
  EXPECT_TRUE(t.min_filter == pack::Filter::Linear && t.mag_filter == pack::Filter::Linear);
  const MaterialDesc& m = s.materials[0];
  EXPECT_EQ(m.name, "plain");  // the texture's name too: names are per kind
  EXPECT_EQ(m.shading, pack::Shading::Lambert);
  EXPECT_VEC(m.diffuse, 0.8f, 0.8f, 0.8f);
  EXPECT_VEC(m.specular, 0, 0, 0);
  EXPECT_EQ(m.shininess, 32.0f);
  EXPECT_EQ(m.reflectivity, 0.0f);
  const EntityDesc& box = s.entities[0];
  EXPECT_TRUE(box.material.empty() && box.parent.empty());
  EXPECT_VEC(box.translate, 0, 0, 0);
  EXPECT_VEC(box.scale, 1, 1, 1);
  EXPECT_EQ(box.rotate.mode, pack::RotationMode::EulerXYZ);
  EXPECT_VEC(box.rotate.euler_degrees, 0, 0, 0);
  const std::vector<AnimatorDesc>& a = s.entities[1].animators;
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].amplitude, 1.0f);
  EXPECT_EQ(a[0].frequency, 1.0f);
  EXPECT_EQ(a[0].phase_degrees, 0.0f);
  EXPECT_EQ(a[0].offset, 2.0f);  // translate.y of the entity
  EXPECT_EQ(a[1].kind, pack::AnimatorKind::Spin);
  EXPECT_VEC(a[1].axis, 0, 1, 0);
  EXPECT_EQ(a[1].degrees_per_second, 90.0f);
  EXPECT_EQ(a[2].mode, pack::PathMode::Loop);
  ASSERT_EQ(a[2].keys.size(), 1u);
  EXPECT_FALSE(a[2].keys[0].translate || a[2].keys[0].rotate || a[2].keys[0].scale);
}

TEST(SceneValid, NoCameraIsAllowedAndRootIsAbsolute) {
  const TempDir dir;
  dir.write("s.yaml", "models: {cube: {primitive: {type: cube}}}\nentities: {box: {model: cube}}\n");
  // A relative path still gives an absolute root: the compiler may change folders later.
  const fs::path relative = fs::relative(dir.path() / "s.yaml", fs::current_path());
  const Result r = validate(relative);
  ASSERT_TRUE(r.scene) << dump(r.diags);
  EXPECT_TRUE(r.scene->cameras.empty());
  EXPECT_EQ(r.scene->file, relative);
  EXPECT_TRUE(r.scene->root.is_absolute());
  EXPECT_EQ(fs::canonical(r.scene->root), fs::canonical(dir.path()));
}

// The example in docs/scene-format.md, in both of its languages.
TEST(SceneValid, DocumentedExampleIsValidInYamlAndJson) {
  std::ifstream in(fs::path(DIORAMA_SOURCE_DIR) / "docs" / "scene-format.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t example = doc.find("\n## Example");
  ASSERT_NE(example, std::string::npos);
  auto block = [&](const std::string& fence) {
    const std::size_t start = doc.find(fence, example);
    const std::size_t end = doc.find("\n```", start + fence.size());
    return start == std::string::npos || end == std::string::npos ? std::string()
                                                                   : doc.substr(start + fence.size(), end - start - fence.size());
  };
  const TempDir dir;
  dir.write("textures/wood.png", "x");
  const Result yaml = validate(dir.write("example.yaml", block("```yaml\n")));
  const Result json = validate(dir.write("example.json", block("```json\n")));
  ASSERT_TRUE(yaml.scene) << dump(yaml.diags);
  ASSERT_TRUE(json.scene) << dump(json.diags);
  EXPECT_EQ(yaml.scene->entities.size(), 2u);
  expect_same_scene(*yaml.scene, *json.scene);
}

// The schema's shading list and the catalogue agree, and cover every pack::Shading. (custom
// needs its shader file as well; tests/custom_shader_test.cpp parses it.)
TEST(SceneValid, EveryShadingInTheSchemaParses) {
  const YAML::Node schema = YAML::LoadFile((fs::path(DIORAMA_SOURCE_DIR) / "schemas" / "scene.schema.json").string());
  const YAML::Node names = schema["definitions"]["material"]["properties"]["shading"]["enum"];
  ASSERT_EQ(names.size(), pack::kShadingCount);
  std::set<pack::Shading> seen;
  for (const YAML::Node& name : names) {
    if (name.Scalar() == "custom") {
      seen.insert(pack::Shading::Custom);
      continue;
    }
    const TempDir dir;
    dir.write("env.png", "x");
    const fs::path scene = dir.write("s.yaml", "sky: {environment: {equirect: env.png}}\ntextures: {t: {file: env.png}}\n"
                                               "materials: {m: {shading: " + name.Scalar() + ", diffuse_texture: t}}\n");
    const Result r = validate(scene);
    ASSERT_TRUE(r.scene) << name.Scalar() << "\n" << dump(r.diags);
    seen.insert(r.scene->materials[0].shading);
  }
  EXPECT_EQ(seen.size(), pack::kShadingCount);
}

// Editors show descriptions, and typos are caught only where unknown keys are refused.
void check_schema_node(const YAML::Node& s, const std::string& where) {
  if (!s.IsMap()) return;
  if (s["properties"]) {
    const YAML::Node extra = s["additionalProperties"];
    EXPECT_TRUE(extra && extra.IsScalar() && extra.Scalar() == "false") << where << " accepts unknown keys";
    for (auto it = s["properties"].begin(); it != s["properties"].end(); ++it) {
      EXPECT_TRUE(it->second["description"]) << where << "." << it->first.Scalar() << " has no description";
    }
  }
  for (auto it = s.begin(); it != s.end(); ++it) {
    const std::string& k = it->first.Scalar();
    if (k == "dependencies" || k == "if" || k == "then" || k == "else") continue;  // conditions, not declarations
    const YAML::Node child = it->second;  // a copy: `it->` yields a temporary
    if (child.IsMap()) check_schema_node(child, where + "/" + it->first.Scalar());
    if (child.IsSequence()) {
      for (const YAML::Node& item : child) check_schema_node(item, where + "/" + it->first.Scalar());
    }
  }
}

TEST(SceneSchema, EveryPropertyIsDescribedAndClosed) {
  const YAML::Node schema = YAML::LoadFile((fs::path(DIORAMA_SOURCE_DIR) / "schemas" / "scene.schema.json").string());
  check_schema_node(schema, "#");
}

// ---------------------------------------------------------------------------------------------
// Load: E0100, E0101, E0103

// A scene that is not there is bad input like a missing texture (E0200, exit 1), not an I/O
// failure (E0100, exit 3, for a scene that exists but cannot be read).
TEST(SceneLoad, MissingSceneIsE0200AndADirectoryE0203) {
  const TempDir dir;
  const fs::path missing = dir.path() / "nope.yaml";
  expect_one(missing, Code::FileNotFound, 0, 0, "the scene file does not exist");
  expect_one(dir.path(), Code::NotRegularFile, 0, 0, "directory");
}

TEST(SceneLoad, E0101Syntax) {
  expect_one(kScenes / "invalid" / "e0101_syntax.yaml", Code::SceneSyntax, 5, 42, "illegal flow end");
  // The missing ',' before "translate": the JSON parser names the string it did not expect.
  expect_one(kScenes / "invalid" / "e0101_syntax.json", Code::SceneSyntax, 3, 41,
             "not valid JSON: syntax error while parsing object - unexpected string literal; expected '}'");
}

// A .json scene is JSON, not YAML that happens to look like it: each of these parses as YAML.
TEST(SceneLoad, E0101JsonIsStrict) {
  const TempDir dir;
  expect_one(dir.write("comma.json", "{\n  \"scene\": {\"name\": \"x\",}\n}\n"), Code::SceneSyntax, 2, 24,
             "not valid JSON: a trailing comma before '}' is not allowed in JSON");
  expect_one(dir.write("comma2.json", "{\"entities\": {},\n \"models\": {\"m\": {\"primitive\": {\"type\": \"cube\"}}},\n}"),
             Code::SceneSyntax, 2, 50, "trailing comma before '}'");
  expect_one(dir.write("array.json", "{\"cameras\": {\"c\": {\"position\": [0, 1, 5, ]}}}"), Code::SceneSyntax, 1,
             40, "trailing comma before ']'");
  expect_one(dir.write("comment.json", "// a comment\n{\"scene\": {\"name\": \"x\"}}\n"), Code::SceneSyntax, 1, 1,
             "comments are not allowed in JSON");
  expect_one(dir.write("comment2.json", "{\"scene\": {\"name\": \"x\"} /* why */}\n"), Code::SceneSyntax, 1, 25,
             "comments are not allowed in JSON");
  expect_one(dir.write("hash.json", "{\n  # yaml comment\n  \"scene\": {}\n}\n"), Code::SceneSyntax, 2, 3,
             "comments are not allowed in JSON");
  expect_one(dir.write("single.json", "{\"scene\": {'name': \"x\"}}"), Code::SceneSyntax, 1, 12,
             "double quotes, not single quotes");
  expect_one(dir.write("bare.json", "{\n  \"scene\": {\n    name: \"x\"\n  }\n}"), Code::SceneSyntax, 3, 5,
             "JSON keys are strings in double quotes");
  expect_one(dir.write("literal.json", "{\"scene\": {\"name\": yes}}"), Code::SceneSyntax, 1, 20, "invalid literal");
  expect_one(dir.write("yaml.json", "scene: {name: x}\n"), Code::SceneSyntax, 1, 1, "invalid literal");
  expect_one(dir.write("alias.json", "{\"a\": &x [1], \"b\": *x}"), Code::SceneSyntax, 1, 7, "invalid literal");
  expect_one(dir.write("two.json", "{\"scene\": {}}\n{\"scene\": {}}\n"), Code::SceneSyntax, 2, 1, "expected end of input");
  expect_one(dir.write("open.json", "{\"scene\": {\"name\": \"x\"}\n"), Code::SceneSyntax, 2, 1,
             "unexpected end of input");
  expect_one(dir.write("tab.json", "{\"scene\": {\"name\": \"a\tb\"}}"), Code::SceneSyntax, 1, 22,
             "control character U+0009");
  expect_one(dir.write("empty.json", " \n"), Code::SceneSyntax, 0, 0, "empty");
  // Columns count bytes, as yaml-cpp's marks (and so every later diagnostic) do: 'é' is two.
  expect_one(dir.write("utf8.json", "{\"scene\": {\"name\": \"\xc3\xa9\",}}"), Code::SceneSyntax, 1, 24,
             "trailing comma");
}

TEST(SceneLoad, E0101JsonDuplicateKeys) {
  const TempDir dir;
  const fs::path file = dir.write("dup.json", "{\n  \"scene\": {\"name\": \"a\"},\n  \"scene\": {\"name\": \"b\"}\n}\n");
  expect_one(file, Code::SceneSyntax, 3, 3, "the key 'scene' appears twice in one object");
  Diagnostics diags;
  EXPECT_FALSE(load_scene(file, {}, diags));
  ASSERT_EQ(diags.items().size(), 2u) << dump(diags);
  EXPECT_EQ(diags.items()[1].severity, Severity::Note);
  EXPECT_EQ(diags.items()[1].loc.line, 2);
  EXPECT_EQ(diags.items()[1].loc.column, 3);
  // In a named collection too (in YAML that is E0105, two things with one name), and a key
  // written with an escape is the same key.
  expect_one(dir.write("dup2.json", "{\"models\": {\"m\": {\"primitive\": {\"type\": \"cube\"}}, \"\\u006d\": {}}}"),
             Code::SceneSyntax, 1, 51, "the key 'm' appears twice");
}

// Where JSON and YAML read the same text differently, the JSON meaning wins, and every node
// keeps its column (later diagnostics point at the right place).
TEST(SceneLoad, JsonCornerCasesReadAsJson) {
  const TempDir dir;
  // A UTF-16 surrogate pair (yaml-cpp alone refuses it) and an escaped '/'.
  const std::string text =
      "{\"scene\": {\"name\": \"\\ud83d\\ude00 a\\/b\", \"duration\": -1},\n"
      "\"cameras\":{\"c\":{\"fov\":200,\"near\":1e400}}}";
  const fs::path file = dir.write("corner.json", text);
  const Result r = validate(file);
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 3u) << dump(r.diags);
  const int duration_col = static_cast<int>(text.find("-1")) + 1;
  EXPECT_TRUE(is_diag(e[0], Code::InvalidValue, 1, duration_col, "scene.duration: must be greater than 0"));
  const std::size_t line2 = text.find('\n') + 1;
  EXPECT_TRUE(is_diag(e[1], Code::InvalidValue, 2, static_cast<int>(text.find("200") - line2) + 1, "field of view"));
  // A number too large for a double is JSON; it is E0108 at its place, like in YAML.
  EXPECT_TRUE(is_diag(e[2], Code::NonFinite, 2, static_cast<int>(text.find("1e400") - line2) + 1, "1e400"));
  Diagnostics diags;
  const std::optional<SceneSource> source = load_scene(file, {}, diags);
  ASSERT_TRUE(source) << dump(diags);
  EXPECT_EQ(source->root["scene"]["name"].Scalar(), "\xf0\x9f\x98\x80 a/b");
  EXPECT_EQ(source->root["cameras"]["c"]["fov"].Mark().column + 1, static_cast<int>(text.find("200") - line2) + 1);

  // Several numbers past a double, one after another: each is E0108 at its place.
  const std::string huge = "{\"cameras\": {\"c\": {\"position\": [1e400, -1E999, 2]}}}";
  const Result h = validate(dir.write("huge.json", huge));
  ASSERT_EQ(errors(h.diags).size(), 2u) << dump(h.diags);
  EXPECT_TRUE(is_diag(errors(h.diags)[0], Code::NonFinite, 1, static_cast<int>(huge.find("1e400")) + 1, "1e400"));
  EXPECT_TRUE(is_diag(errors(h.diags)[1], Code::NonFinite, 1, static_cast<int>(huge.find("-1E999")) + 1, "-1E999"));

  // A byte order mark is not a column: the same places as without it, in JSON and in YAML.
  expect_one(dir.write("bom.json", "\xEF\xBB\xBF{\"scene\": {\"name\": \"x\",}}"), Code::SceneSyntax, 1, 23,
             "trailing comma");
  expect_one(dir.write("bom2.json", "\xEF\xBB\xBF{\"scene\": {\"duration\": -1}}"), Code::InvalidValue, 1, 24,
             "scene.duration");
  expect_one(dir.write("bom.yaml", "\xEF\xBB\xBFscene: {duration: -1}"), Code::InvalidValue, 1, 19, "scene.duration");

  // Compact JSON, tabs, CRLF, and a string that YAML would read as a boolean.
  const Result ok = validate(dir.write("compact.json", "{\r\n\t\"scene\":{\"name\":\"yes\",\"duration\":2}\r\n}"));
  ASSERT_TRUE(ok.scene) << dump(ok.diags);
  EXPECT_EQ(ok.scene->name, "yes");
  EXPECT_EQ(ok.scene->duration, 2.0f);
}

TEST(SceneLoad, E0101EmptyAndSeveralDocuments) {
  const TempDir dir;
  expect_one(dir.write("empty.yaml", ""), Code::SceneSyntax, 0, 0, "empty");
  expect_one(dir.write("comment.yaml", "# only a comment\n"), Code::SceneSyntax, 0, 0, "empty");
  expect_one(dir.write("two.yaml", "scene: {name: a}\n---\nscene: {name: b}\n"), Code::SceneSyntax, 2, 1,
             "2 YAML documents");
}

// yaml-cpp's LoadAll collects empty documents forever on this input, until memory runs out.
TEST(SceneLoad, E0101StrayCommaEndsInsteadOfExhaustingMemory) {
  const TempDir dir;
  expect_one(dir.write("comma.yaml", ",# a comment\nscene: {name: x}\n"), Code::SceneSyntax, 1, 1,
             "unexpected ','");
}

TEST(SceneLoad, E0103DeepFlowNesting) {
  const TempDir dir;
  const std::size_t n = 100000;  // far past any recursion limit: the scan must refuse it unparsed
  const fs::path file = dir.write("deep.yaml", "a: " + std::string(n, '[') + std::string(n, ']') + "\n");
  // The root mapping is level 1 and the first [ level 2, so the 64th [ (column 67) is level 65.
  expect_one(file, Code::SceneLimit, 1, 67, "nested more than 64 levels deep");
}

TEST(SceneLoad, E0103DeepBlockNesting) {
  const TempDir dir;
  std::string text;
  for (int i = 0; i < 80; ++i) text += std::string(i, ' ') + "k" + std::to_string(i) + ":\n";
  // Line 65 opens the 65th mapping, at its indentation plus one.
  expect_one(dir.write("deep.yaml", text), Code::SceneLimit, 65, 65, "nested more than 64 levels deep");
}

TEST(SceneLoad, E0103DepthLimitIsAParameter) {
  Diagnostics diags;
  SceneLimits limits;
  limits.max_depth = 3;
  EXPECT_FALSE(load_scene(kScenes / "valid" / "showcase.yaml", limits, diags));
  ASSERT_EQ(errors(diags).size(), 1u) << dump(diags);
  EXPECT_TRUE(is_diag(errors(diags)[0], Code::SceneLimit, 9, 15, "more than 3 levels"));  // position: [
}

TEST(SceneLoad, E0103Oversize) {
  Diagnostics diags;
  SceneLimits limits;
  limits.max_file_bytes = 100;
  EXPECT_FALSE(load_scene(kScenes / "valid" / "showcase.yaml", limits, diags));
  ASSERT_EQ(errors(diags).size(), 1u) << dump(diags);
  EXPECT_TRUE(is_diag(errors(diags)[0], Code::SceneLimit, 0, 0, "limit of 100"));
}

TEST(SceneLoad, E0103AliasBombAndCycle) {
  const TempDir dir;
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'g'; ++c) {
    const std::string prev(1, char(c - 1));
    bomb += std::string(1, c) + ": &" + c + " [";
    for (int i = 0; i < 10; ++i) bomb += (i ? ", *" : "*") + prev;
    bomb += "]\n";
  }
  // a..e hold 11, 111, ... 111111 values; the aliases before f repeat 123440 of them, and the
  // 9th *e in f (line 6, column 40) takes the count past 1048576.
  expect_one(dir.write("bomb.yaml", bomb), Code::SceneLimit, 6, 40, "more than 1048576 values through YAML aliases");
  expect_one(dir.write("cycle.yaml", "a: &x [1, *x]\n"), Code::SceneLimit, 1, 11, "contains it");
}

// The limit is on what aliases add, not on the size of the scene: each alias counts every
// value of the node it repeats, nested aliases included, and values written out count nothing.
TEST(SceneLoad, E0103AliasLimitCountsOnlyValuesReachedThroughAliases) {
  const TempDir dir;
  // *a repeats 4 values (the sequence and its 3 items); b is 1 + 4 + 4 = 9 values, so *b adds
  // 9: 17 values through aliases in all.
  const fs::path file = dir.write("alias.yaml", "a: &a [1, 2, 3]\nb: &b [*a, *a]\nc: *b\n");
  for (const std::size_t limit : {16u, 17u}) {
    Diagnostics diags;
    SceneLimits limits;
    limits.max_alias_values = limit;
    const bool loaded = load_scene(file, limits, diags).has_value();
    EXPECT_EQ(loaded, limit == 17u) << "limit " << limit << "\n" << dump(diags);
    if (!loaded) {
      ASSERT_EQ(errors(diags).size(), 1u) << dump(diags);
      EXPECT_TRUE(is_diag(errors(diags)[0], Code::SceneLimit, 3, 4, "more than 16 values through YAML aliases"));
    }
  }
  // Far more values than the limit, none through an alias: loads, validates and parses.
  std::string big = "models: {m: {primitive: {type: cube}}}\nentities:\n";
  for (int i = 0; i < 2000; ++i) {
    big += "  e" + std::to_string(i) + ": {model: m, translate: [" + std::to_string(i) + ", 0, 0]}\n";
  }
  SceneLimits limits;
  limits.max_alias_values = 10;
  Diagnostics diags;
  const std::optional<SceneDesc> scene = load_and_validate(dir.write("big.yaml", big), limits, diags);
  ASSERT_TRUE(scene) << dump(diags);
  EXPECT_EQ(scene->entities.size(), 2000u);
}

// ---------------------------------------------------------------------------------------------
// Schema: E0102

TEST(SceneSchema, E0102WrongType) {
  expect_one(kScenes / "invalid" / "e0102_wrong_type.yaml", Code::SceneSchema, 7, 16,
             "entities.ball.translate: expected an array of 3 numbers, found a string");
  expect_one(kScenes / "invalid" / "e0102_wrong_type.json", Code::SceneSchema, 4, 44,
             "entities.ball.translate: expected an array of 3 numbers, found a string");
}

TEST(SceneSchema, E0102UnknownKeyWithSuggestion) {
  expect_one(kScenes / "invalid" / "e0102_unknown_key.yaml", Code::SceneSchema, 7, 5,
             "unknown key 'trnaslate' in entity 'ball' (did you mean 'translate'?)");
}

TEST(SceneSchema, E0102BadEnumValue) {
  expect_one(kScenes / "invalid" / "e0102_bad_enum.yaml", Code::SceneSchema, 3, 20,
             "materials.shiny.shading: 'phonng' is not one of lambert, phong, phong_hemisphere_texture, "
             "phong_environment, unlit, blinn_phong, toon, cook_torrance, ward, ashikhmin_shirley, pbr, custom "
             "(did you mean 'phong'?)");
}

TEST(SceneSchema, E0102EveryShapeOfErrorOnceInFileOrder) {
  const Result r = validate(kScenes / "invalid" / "e0102_shapes.yaml");
  EXPECT_FALSE(r.scene);
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 11u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], Code::SceneSchema, 2, 33, "scene.duration: expected a number, found a string"));
  EXPECT_TRUE(is_diag(e[1], Code::SceneSchema, 4, 3, "cameras.main: give either 'look_at' or 'rotation', not both"));
  EXPECT_TRUE(is_diag(e[2], Code::SceneSchema, 4, 61, "position: expected an array of 3 numbers, found an array of 2 items"));
  EXPECT_TRUE(is_diag(e[3], Code::SceneSchema, 6, 28, "lights.sun.position: only allowed when 'type' is 'point'"));
  EXPECT_TRUE(is_diag(e[4], Code::SceneSchema, 7, 1, "sky: expected exactly one of 'color', 'gradient' or 'environment', found 'color' and 'gradient'"));
  EXPECT_TRUE(is_diag(e[5], Code::SceneSchema, 11, 3, "models.nothing: expected exactly one of 'file' or 'primitive', found none"));
  EXPECT_TRUE(is_diag(e[6], Code::SceneSchema, 12, 34, "primitive.radius: only allowed when 'type' is 'sphere' or 'cylinder' (here it is 'cube')"));
  EXPECT_TRUE(is_diag(e[7], Code::SceneSchema, 16, 13, "entities.box.rotate: expected Euler angles [x, y, z] in degrees or {quaternion: [x, y, z, w]}, found a string"));
  EXPECT_TRUE(is_diag(e[8], Code::SceneSchema, 18, 9, "animators[0]: expected exactly one of 'oscillate', 'spin', 'path', 'expression' or 'ballistic', found none"));
  EXPECT_TRUE(is_diag(e[9], Code::SceneSchema, 19, 9, "found 'spin' and 'path'"));
  // An entity needs no model (a pivot), but a material needs one to apply to.
  EXPECT_TRUE(is_diag(e[10], Code::SceneSchema, 21, 10, "entities.lost.material: only allowed together with 'model'"));
}

TEST(SceneSchema, E0102KeysMustBeNamesAndUnique) {
  const TempDir dir;
  expect_one(dir.write("key.yaml", "? [1, 2]\n: x\n"), Code::SceneSchema, 1, 3, "a key must be a name");
  const fs::path dup = dir.write("dup.yaml", "scene:\n  name: a\n  name: b\n");
  expect_one(dup, Code::SceneSchema, 3, 3, "duplicate key 'name' in scene");
}

// Explaining an error walks from the root; a huge array of wrong items must still end soon.
TEST(SceneSchema, ManyErrorsAreCapped) {
  const TempDir dir;
  std::string text = "entities:\n  a:\n    model: m\n    translate: [x";
  for (int i = 1; i < 50000; ++i) text += ", x";
  const Result r = validate(dir.write("many.yaml", text + "]\n"));
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_GE(e.size(), 100u);
  EXPECT_LE(e.size(), 110u);
  EXPECT_TRUE(is_diag(e[0], Code::SceneSchema, 1, 1, "too many schema errors; the first 100 are shown"));
  EXPECT_TRUE(is_diag(e[1], Code::SceneSchema, 4, 17, "translate[0]: expected a number, found a string"));
  EXPECT_TRUE(is_diag(e[2], Code::SceneSchema, 4, 20, "translate[1]: expected a number, found a string"));
}

TEST(SceneSchema, DeterministicAndLeavesTheTreeAlone) {
  Diagnostics load;
  const std::optional<SceneSource> source = load_scene(kScenes / "invalid" / "e0102_shapes.yaml", {}, load);
  ASSERT_TRUE(source);
  const std::string before = yaml::dump(source->root);
  Diagnostics first, second;
  EXPECT_FALSE(check_schema(*source, first));
  EXPECT_FALSE(check_schema(*source, second));
  EXPECT_EQ(dump(first), dump(second));
  EXPECT_EQ(yaml::dump(source->root), before);
}

// ---------------------------------------------------------------------------------------------
// Check: E0104 .. E0109

TEST(SceneCheck, E0104UnknownReferenceWithSuggestion) {
  expect_one(kScenes / "invalid" / "e0104_unknown_model.yaml", Code::UnknownReference, 5, 17,
             "entity 'ball' uses model 'sphere1', which is not defined (did you mean 'sphere'?)");
}

TEST(SceneCheck, E0105DuplicateNameWithNote) {
  const Result r = validate(kScenes / "invalid" / "e0105_duplicate.yaml");
  ASSERT_EQ(errors(r.diags).size(), 1u) << dump(r.diags);
  ASSERT_EQ(r.diags.items().size(), 2u);
  EXPECT_TRUE(is_diag(r.diags.items()[0], Code::DuplicateName, 6, 3, "entity 'box' is defined more than once"));
  const Diagnostic& note = r.diags.items()[1];
  EXPECT_EQ(note.severity, Severity::Note);
  EXPECT_EQ(note.loc.line, 5);
  EXPECT_EQ(note.loc.column, 3);
}

TEST(SceneCheck, E0106EachCycleOnce) {
  const Result r = validate(kScenes / "invalid" / "e0106_cycle.yaml");
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 2u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], Code::ParentCycle, 6, 28, "entity parents form a cycle: 'a' → 'b' → 'a'"));
  EXPECT_TRUE(is_diag(e[1], Code::ParentCycle, 8, 28, "entity 'c' is its own parent"));
}

TEST(SceneCheck, E0107KeyframeOrder) {
  expect_one(kScenes / "invalid" / "e0107_keyframes.yaml", Code::KeyframeOrder, 12, 22,
             "keyframe 3 is at 1.5 s, not after the keyframe before it at 2 s");
}

TEST(SceneParse, E0108NonFinite) {
  const Result r = validate(kScenes / "invalid" / "e0108_non_finite.yaml");
  EXPECT_FALSE(r.scene);
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 2u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], Code::NonFinite, 3, 15, "cameras.main.fov: '.inf' is not a finite number"));
  EXPECT_TRUE(is_diag(e[1], Code::NonFinite, 7, 37, "entities.box.translate[1]: '.nan' is not a finite number"));
}

TEST(SceneCheck, E0109CameraValues) {
  const Result r = validate(kScenes / "invalid" / "e0109_camera.yaml");
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 6u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], Code::InvalidValue, 3, 15, "fov: the vertical field of view must be between 0 and 180"));
  EXPECT_TRUE(is_diag(e[1], Code::InvalidValue, 3, 26, "cameras.wide.near: must be greater than 0, found 0"));
  EXPECT_TRUE(is_diag(e[2], Code::InvalidValue, 4, 3, "near (10) must be less than far (1)"));
  EXPECT_TRUE(is_diag(e[3], Code::InvalidValue, 5, 3, "camera 'blind' and camera 'inverted' are both marked default"));
  EXPECT_TRUE(is_diag(e[4], Code::InvalidValue, 5, 3, "look_at is the camera's own position"));
  EXPECT_TRUE(is_diag(e[5], Code::InvalidValue, 6, 3, "up is parallel"));
}

TEST(SceneCheck, E0109ZeroAxes) {
  const Result r = validate(kScenes / "invalid" / "e0109_zero_axis.yaml");
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 2u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], Code::InvalidValue, 3, 39, "lights.sun.direction: must not be [0, 0, 0]"));
  EXPECT_TRUE(is_diag(e[1], Code::InvalidValue, 10, 22, "spin.axis: must not be [0, 0, 0]"));
}

TEST(SceneCheck, E0109ShadingNeeds) {
  const Result r = validate(kScenes / "invalid" / "e0109_shading.yaml");
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 2u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], Code::InvalidValue, 4, 3, "shading phong_environment reflects the environment, but the sky has none"));
  EXPECT_TRUE(is_diag(e[1], Code::InvalidValue, 5, 3, "shading phong_hemisphere_texture needs a diffuse_texture"));
}

TEST(SceneCheck, E0109OscillateNeedsEulerRotation) {
  expect_one(kScenes / "invalid" / "e0109_oscillate_quaternion.yaml", Code::InvalidValue, 9, 9,
             "oscillating rotate.y needs the entity's rotate as Euler angles");
}

TEST(SceneCheck, AllProblemsInOneRun) {
  const Result r = validate(kScenes / "invalid" / "three_problems.yaml");
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 3u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], Code::UnknownReference, 5, 14, "did you mean 'cube'?"));
  EXPECT_TRUE(is_diag(e[1], Code::ParentCycle, 6, 28, "its own parent"));
  EXPECT_TRUE(is_diag(e[2], Code::KeyframeOrder, 10, 41, "keyframe 2 is at 1 s"));
}

// ---------------------------------------------------------------------------------------------
// Files: E0200 .. E0203, in a folder made for the test

TEST(SceneFiles, EveryReferencedFileIsResolved) {
  const TempDir dir;
  dir.write("outside.png", "x");
  dir.write("scene/good.png", "x");
  fs::create_directory(dir.path() / "scene" / "folder");
  fs::create_symlink(dir.path() / "outside.png", dir.path() / "scene" / "linked.png");
  ASSERT_EQ(::mkfifo((dir.path() / "scene" / "pipe.png").c_str(), 0600), 0);
  // Each file value starts at column 14.
  const fs::path scene = dir.write("scene/s.yaml",
                                   "textures:\n"
                                   "  t1: {file: missing.png}\n"
                                   "  t2: {file: ../outside.png}\n"
                                   "  t3: {file: /etc/hostname}\n"
                                   "  t4: {file: linked.png}\n"
                                   "  t5: {file: 'http://example.com/a.png'}\n"
                                   "  t6: {file: folder}\n"
                                   "  t7: {file: pipe.png}\n"
                                   "  t8: {file: good.png}\n"
                                   "models:\n"
                                   "  m1: {file: gone.obj}\n"
                                   "sky: {environment: {equirect: sky.png}}\n");
  const Result r = validate(scene);
  const std::vector<Diagnostic> e = errors(r.diags);
  ASSERT_EQ(e.size(), 9u) << dump(r.diags);
  EXPECT_TRUE(is_diag(e[0], Code::FileNotFound, 11, 14, "model 'm1'"));
  EXPECT_TRUE(is_diag(e[1], Code::FileNotFound, 2, 14, "texture 't1'"));
  EXPECT_TRUE(is_diag(e[2], Code::PathEscape, 3, 14, "leaves the scene's folder"));
  EXPECT_TRUE(is_diag(e[3], Code::PathEscape, 4, 14, "absolute path"));
  EXPECT_TRUE(is_diag(e[4], Code::PathEscape, 5, 14, "through a link"));
  EXPECT_TRUE(is_diag(e[5], Code::UriScheme, 6, 14, "http:"));
  EXPECT_TRUE(is_diag(e[6], Code::NotRegularFile, 7, 14, "directory"));
  EXPECT_TRUE(is_diag(e[7], Code::NotRegularFile, 8, 14, "FIFO"));
  EXPECT_TRUE(is_diag(e[8], Code::FileNotFound, 12, 31, "sky environment"));
}

TEST(SceneFiles, CubeFacesAreResolved) {
  const TempDir dir;
  for (const char* f : {"px", "nx", "py", "pz", "nz"}) dir.write(std::string(f) + ".png", "x");
  const fs::path scene = dir.write("s.yaml",
                                   "sky:\n  environment:\n    faces:\n"
                                   "      px: px.png\n      nx: nx.png\n      py: py.png\n"
                                   "      ny: ny.png\n      pz: pz.png\n      nz: nz.png\n");
  expect_one(scene, Code::FileNotFound, 7, 11, "sky face 'ny'");
}

// ---------------------------------------------------------------------------------------------
// Bad input of any kind ends in diagnostics, never a crash or a hang.

TEST(SceneRobustness, TruncatedAndMutatedScenes) {
  std::ifstream in(kScenes / "valid" / "showcase.yaml", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(text.size(), 1000u);
  const TempDir dir;
  fs::create_directory(dir.path() / "assets");
  for (const fs::directory_entry& f : fs::directory_iterator(kScenes / "valid" / "assets")) {
    fs::copy_file(f.path(), dir.path() / "assets" / f.path().filename());
  }
  std::mt19937 rng(1234);  // fixed: the same inputs every run
  const std::string noise = "[]{}:,-'\"#&*!|> \n\t0.e.nan~?";
  auto run = [&](const std::string& input) {
    const fs::path file = dir.write("s.yaml", input);
    Result r = validate(file);
    EXPECT_TRUE(r.scene.has_value() != r.diags.has_errors()) << input;
  };
  for (std::size_t cut = 0; cut < text.size(); cut += 13) run(text.substr(0, cut));
  for (int i = 0; i < 150; ++i) {
    std::string mutated = text;
    for (int j = 0; j < 3; ++j) mutated[rng() % mutated.size()] = noise[rng() % noise.size()];
    run(mutated);
  }
}

}  // namespace
}  // namespace diorama
