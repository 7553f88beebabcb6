// The shading catalogue is the one list of models and parameters: the schema must agree with
// it, and every model must assemble into a program with its own GLSL.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "shading/catalogue.h"
#include "shading/program_source.h"

namespace diorama {
namespace {

YAML::Node material_schema() {
  return YAML::LoadFile(std::string(DIORAMA_SOURCE_DIR) + "/schemas/scene.schema.json")["definitions"]["material"];
}

TEST(ShadingCatalogue, ListsEveryModelInPackOrderWithItsGlsl) {
  ASSERT_EQ(shading::models().size(), pack::kShadingCount);
  std::set<std::string> names;
  for (std::size_t k = 0; k < shading::models().size(); ++k) {
    const shading::ModelSpec& m = shading::models()[k];
    EXPECT_EQ(static_cast<std::size_t>(m.id), k);
    EXPECT_TRUE(names.insert(std::string(m.name)).second) << "duplicate name " << m.name;
    EXPECT_EQ(shading::find_model(m.name), &m);
    if (m.id == pack::Shading::Custom) continue;
    EXPECT_FALSE(shading::glsl_file(m.glsl).empty()) << m.name << ": no embedded " << m.glsl;
  }
  EXPECT_EQ(shading::find_model("phong_environmnet"), nullptr);
}

TEST(ShadingCatalogue, SchemaEnumIsTheCatalogue) {
  const YAML::Node e = material_schema()["properties"]["shading"]["enum"];
  ASSERT_TRUE(e.IsSequence());
  ASSERT_EQ(e.size(), shading::models().size());
  for (std::size_t k = 0; k < e.size(); ++k) EXPECT_EQ(e[k].Scalar(), shading::models()[k].name);
}

// Every parameter a model takes is a material property of the schema, of the same type, its
// range at least as wide as the model's (the compiler checks the model's own range), and its
// default in the description.
TEST(ShadingCatalogue, SchemaHasEveryParameterWithItsTypeRangeAndDefault) {
  const YAML::Node props = material_schema()["properties"];
  const auto check = [&](const shading::ModelSpec* m, const shading::ParamSpec& p) {
    SCOPED_TRACE((m ? std::string(m->name) : std::string("common")) + "." + std::string(p.name));
    const YAML::Node s = props[std::string(p.name)];
    ASSERT_TRUE(s.IsMap()) << "not in the schema's material properties";
    const std::string description = s["description"].as<std::string>("");
    switch (p.type) {
      case pack::ParamType::Float:
        EXPECT_EQ(s["type"].as<std::string>(""), "number");
        if (p.storage == shading::Storage::Block) {
          EXPECT_LE(s["minimum"].as<float>(), p.minimum);
          if (std::isfinite(p.maximum)) {
            EXPECT_GE(s["maximum"].as<float>(), p.maximum);
          }
        }
        break;
      case pack::ParamType::Color:
        EXPECT_EQ(s["$ref"].as<std::string>(""), "#/definitions/color");
        break;
      case pack::ParamType::Texture:
        if (p.storage == shading::Storage::Block) {
          EXPECT_EQ(s["$ref"].as<std::string>(""), "#/definitions/texture_param");
        }
        break;
      case pack::ParamType::Choice: {
        const YAML::Node e = s["enum"];
        ASSERT_EQ(e.size(), p.choices.size());
        for (std::size_t k = 0; k < e.size(); ++k) EXPECT_EQ(e[k].Scalar(), p.choices[k]);
        break;
      }
      default:
        break;
    }
    if (p.storage == shading::Storage::Block && p.type != pack::ParamType::Texture) {
      EXPECT_NE(description.find("Default: "), std::string::npos) << description;
    }
  };
  for (const shading::ModelSpec& m : shading::models()) {
    for (const shading::ParamSpec& p : m.params) check(&m, p);
  }
  for (const shading::ParamSpec& p : shading::common_params()) check(nullptr, p);
}

// A model's program holds its own file and its parameters' uniforms, and nothing selects
// features by comparing model numbers.
TEST(ShadingCatalogue, EveryModelAssemblesWithItsFileAndUniforms) {
  for (const shading::ModelSpec& m : shading::models()) {
    if (m.id == pack::Shading::Custom) continue;
    SCOPED_TRACE(std::string(m.name));
    shading::ProgramKey key;
    key.shading = m.id;
    const shading::ProgramText t = shading::assemble(key);
    EXPECT_TRUE(t.vertex.starts_with("#version 330 core\n"));
    EXPECT_TRUE(t.fragment.starts_with("#version 330 core\n"));
    EXPECT_NE(t.fragment.find(std::string(shading::glsl_file(m.glsl))), std::string::npos);
    EXPECT_NE(t.fragment.find("#define MAX_LIGHTS 16\n"), std::string::npos);
    EXPECT_EQ(t.fragment.find("SHADING >="), std::string::npos);
    for (const shading::ParamSpec& p : m.params) {
      if (p.storage != shading::Storage::Block) continue;
      EXPECT_NE(t.fragment.find(" u_" + std::string(p.name) + ";"), std::string::npos) << p.name;
    }
  }
}

TEST(ShadingCatalogue, CustomShaderIsSourceStringOneFromLineOne) {
  const shading::UniformDecl uniforms[] = {{"stripe_width", pack::ParamType::Float}};
  const shading::CustomShader custom{"stripes.glsl", "vec3 shade(Surface s) { return vec3(u_stripe_width); }\n",
                                     uniforms};
  shading::ProgramKey key;
  key.shading = pack::Shading::Custom;
  const shading::ProgramText t = shading::assemble(key, &custom);
  const std::size_t at = t.fragment.find("#line 1 1\nvec3 shade(Surface s)");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(t.fragment.find("uniform float u_stripe_width;"), std::string::npos);
  EXPECT_LT(t.fragment.find("uniform float u_stripe_width;"), at);
  EXPECT_NE(t.fragment.find("#line 1 0", at), std::string::npos) << "generated code after it is string 0";
}

}  // namespace
}  // namespace diorama
