// The GLSL front-end check (compiler/glsl/glsl_check.h): programs assembled the way the compiler
// assembles a custom shader's, with the author's code between `#line 1 1` and `#line N 0`, and
// every error expected at the author's own line and column.
#include <gtest/gtest.h>

#include <string>
#include <string_view>

#include "compiler/glsl/glsl_check.h"

namespace diorama {
namespace {

constexpr std::string_view kVertex =
    "#version 330 core\n"
    "layout(location = 0) in vec3 a_position;\n"
    "layout(location = 1) in vec3 a_normal;\n"
    "out vec3 v_normal;\n"
    "void main() {\n"
    "  v_normal = a_normal;\n"
    "  gl_Position = vec4(a_position, 1.0);\n"
    "}\n";

constexpr std::string_view kRequired[] = {"vec3 shade(Surface s)"};

// A fragment program around `author`, as program_source.h lays one out: generated code, the
// author's file from line 1 of source string 1, then generated code again from line 9 of
// string 0. `prototype` declares the required function before the author's code.
std::string fragment(std::string_view author, bool prototype = true) {
  std::string s =
      "#version 330 core\n"
      "in vec3 v_normal;\n"
      "out vec4 frag_color;\n"
      "uniform vec3 u_light_dir;\n"
      "struct Surface { vec3 normal; vec3 albedo; };\n";
  if (prototype) s += "vec3 shade(Surface s);\n";
  s += "#line 1 1\n";
  s += author;
  if (!author.empty() && author.back() != '\n') s += '\n';
  s += "#line 9 0\n"
       "void main() {\n"
       "  Surface s;\n"
       "  s.normal = normalize(v_normal);\n"
       "  s.albedo = vec3(0.8);\n"
       "  frag_color = vec4(shade(s), 1.0);\n"
       "}\n";
  return s;
}

class GlslCheck : public ::testing::Test {
 protected:
  GlslCheckResult check(std::string_view author, bool prototype = true) {
    return check_glsl_program(front_end_, kVertex, fragment(author, prototype), kRequired);
  }
  // The one error `r` holds, or a failure naming all of them.
  static GlslError only_error(const GlslCheckResult& r) {
    std::string all;
    for (const GlslError& e : r.errors) all += std::to_string(e.line) + ":" + std::to_string(e.column) + " " + e.message + "\n";
    EXPECT_EQ(r.errors.size(), 1u) << all << r.log;
    return r.errors.empty() ? GlslError{0, 0, "(none)"} : r.errors.front();
  }

 private:
  GlslFrontEnd front_end_;
};

TEST_F(GlslCheck, ValidProgramPasses) {
  const GlslCheckResult r = check(
      "uniform float width;\n"
      "vec3 shade(Surface s) {\n"
      "  float band = step(0.5, fract(s.normal.x / width));\n"
      "  return s.albedo * band * max(dot(s.normal, u_light_dir), 0.0);\n"
      "}\n");
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].message) << r.log;
  EXPECT_TRUE(r.errors.empty());
}

TEST_F(GlslCheck, SyntaxErrorAtTheAuthorsLineAndToken) {
  const GlslError e = only_error(check(
      "vec3 shade(Surface s) {\n"
      "  vec3 c = s.albedo * 2.0);\n"
      "  return c;\n"
      "}\n"));
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 26);  // the stray ')'
  EXPECT_NE(e.message.find("syntax error"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("')'"), std::string::npos) << "token names read as written: " << e.message;
}

TEST_F(GlslCheck, TypeErrorAtTheAuthorsLine) {
  const GlslError e = only_error(check(
      "vec3 shade(Surface s) {\n"
      "\n"
      "  float f = s.albedo;\n"
      "  return vec3(f);\n"
      "}\n"));
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 11);  // the '=' of the initialiser
  EXPECT_NE(e.message.find("cannot convert"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("'float'"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, AssignmentTypeErrorPointsAtTheOperator) {
  const GlslError e = only_error(check(
      "vec3 shade(Surface s) {\n"
      "  float f;\n"
      "  f  =  s.albedo;\n"
      "  return vec3(f);\n"
      "}\n"));
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 6);
  EXPECT_EQ(e.message.find("assign"), std::string::npos) << "glslang's operator name: " << e.message;
}

TEST_F(GlslCheck, UndeclaredUniformAtItsUse) {
  const GlslError e = only_error(check(
      "uniform float width;\n"
      "vec3 shade(Surface s) {\n"
      "  return s.albedo * tint * width;\n"
      "}\n"));
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 21);
  EXPECT_NE(e.message.find("'tint'"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("undeclared identifier"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, TokenColumnIsAWholeWord) {
  // 'tin' first appears inside 'tint'; the column must be the identifier itself.
  const GlslError e = only_error(check(
      "uniform vec3 tint;\n"
      "vec3 shade(Surface s) {\n"
      "  return tint * s.albedo * tin;\n"
      "}\n"));
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 28);
}

TEST_F(GlslCheck, MissingFunctionNamesItsSignature) {
  // With the prototype the generated code declares, glslang finds the call unresolved at link.
  const GlslError e = only_error(check("vec3 shade_it(Surface s) { return s.albedo; }\n"));
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 1);
  EXPECT_NE(e.message.find("'vec3 shade(Surface s)'"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("not defined"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, MissingFunctionWithoutAPrototype) {
  // Without one, the error is in generated code (string 0): still the author's missing function.
  const GlslError e = only_error(check("vec3 shade_it(Surface s) { return s.albedo; }\n", false));
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 1);
  EXPECT_NE(e.message.find("'vec3 shade(Surface s)'"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, WrongParametersAreAMissingFunction) {
  const GlslError e = only_error(check("vec3 shade(vec3 n) { return n; }\n"));
  EXPECT_NE(e.message.find("'vec3 shade(Surface s)'"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, WhatFollowsFromAnErrorOnItsLineIsNotReportedAgain) {
  // glslang reports the undeclared name, then the ?: that cannot take it, then the '='.
  const GlslError e = only_error(check(
      "vec3 shade(Surface s) {\n"
      "  vec3 c = s.normal.x > 0.0 ? s.albedo : tint;\n"
      "  return c;\n"
      "}\n"));
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 42);
  EXPECT_NE(e.message.find("'tint'"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, GeneratedCodesEchoOfAMissingFunctionIsDropped) {
  // main stores shade()'s result: with no shade(), glslang also refuses that assignment in
  // generated code, which is not a second problem.
  GlslFrontEnd fe;
  std::string frag = fragment("vec3 shade_it(Surface s) { return s.albedo; }\n", false);
  frag.replace(frag.find("  frag_color = vec4(shade(s), 1.0);"), 34, "  vec3 L = shade(s);\n  frag_color = vec4(L, 1.0);");
  const GlslCheckResult r = check_glsl_program(fe, kVertex, frag, kRequired);
  const GlslError e = only_error(r);
  EXPECT_NE(e.message.find("'vec3 shade(Surface s)'"), std::string::npos) << e.message;
  EXPECT_NE(r.log.find("cannot convert"), std::string::npos) << "the echo this test is about: " << r.log;
}

TEST_F(GlslCheck, AuthorsOwnUndefinedFunctionAtItsDeclaration) {
  const GlslError e = only_error(check(
      "float helper(float x);\n"
      "vec3 shade(Surface s) {\n"
      "  return s.albedo * helper(s.normal.x);\n"
      "}\n"));
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 7);
  EXPECT_NE(e.message.find("'helper'"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, RedefiningAGeneratedNameIsTheAuthorsLine) {
  const GlslError e = only_error(check(
      "vec3 shade(Surface s) { return s.albedo; }\n"
      "uniform vec3 u_light_dir;\n"));
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 14);
  EXPECT_NE(e.message.find("redefinition"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, AuthorsNameDefinedAgainByLaterGeneratedCodeIsAClash) {
  // Generated code after the author's block defines a helper the author also defined: glslang
  // reports it in string 0, yet the fix is the author's, at the author's definition.
  GlslFrontEnd fe;
  std::string frag = fragment(
      "vec3 tonemap(vec3 c) { return c * 0.5; }\n"
      "vec3 shade(Surface s) { return tonemap(s.albedo); }\n");
  frag.replace(frag.find("#line 9 0\n"), 10, "#line 9 0\nvec3 tonemap(vec3 c) { return c; }\n");
  const GlslError e = only_error(check_glsl_program(fe, kVertex, frag, kRequired));
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 6);
  EXPECT_NE(e.message.find("'tonemap' clashes"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, GeneratedCodeErrorIsReportedAsOurBug) {
  GlslFrontEnd fe;
  std::string frag = fragment("vec3 shade(Surface s) { return s.albedo; }\n");
  frag.replace(frag.find("vec3(0.8);"), 10, "vec3(0.8;");
  const GlslError e = only_error(check_glsl_program(fe, kVertex, frag, kRequired));
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 1);
  EXPECT_NE(e.message.find("compiler bug"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("generated line 12"), std::string::npos) << e.message;
}

TEST_F(GlslCheck, LineDirectiveInTheAuthorsFileIsRefused) {
  const GlslCheckResult r = check(
      "vec3 shade(Surface s) {\n"
      "#line 40\n"
      "  return s.albedo;\n"
      "}\n");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors[0].line, 2);
  EXPECT_NE(r.errors[0].message.find("#line"), std::string::npos) << r.errors[0].message;
}

TEST_F(GlslCheck, VertexStageIsCheckedToo) {
  GlslFrontEnd fe;
  std::string vert(kVertex);
  vert.replace(vert.find("a_normal;\n  gl"), 9, "a_normals;");
  const GlslCheckResult r =
      check_glsl_program(fe, vert, fragment("vec3 shade(Surface s) { return s.albedo; }\n"), kRequired);
  const GlslError e = only_error(r);
  EXPECT_NE(e.message.find("compiler bug"), std::string::npos) << e.message;
  EXPECT_NE(r.log.find("vertex"), std::string::npos) << r.log;
}

TEST_F(GlslCheck, VersionIsDesktop330Core) {
  // GLSL 4.x and ES-only features are errors, as they would be on a 3.3 core driver.
  const GlslError e = only_error(check(
      "vec3 shade(Surface s) {\n"
      "  return vec3(fma(s.albedo.x, 2.0, 1.0));\n"
      "}\n"));
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 15);
}

TEST_F(GlslCheck, GarbageNeverCrashes) {
  for (std::string_view text : {std::string_view("\0\0\0", 3), std::string_view("#if\n"), std::string_view("}}}}"),
                                std::string_view("/* unterminated"), std::string_view("#line 1 1\n#line 2 0\n")}) {
    const GlslCheckResult r = check(text);
    EXPECT_FALSE(r.ok());
    for (const GlslError& e : r.errors) {
      EXPECT_GE(e.line, 1);
      EXPECT_GE(e.column, 1);
      EXPECT_FALSE(e.message.empty());
    }
  }
}

}  // namespace
}  // namespace diorama
