// Expressions: the parser (compiler/scene/expression_parse.h) against std:: maths, its precedence,
// every error with its code and byte offset, its limits and constant folding; the bytecode
// verifier and evaluator (pack/expression.h) on hand-assembled code, valid and damaged.
#include "compiler/scene/expression_parse.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "pack/expression.h"

namespace diorama {
namespace {

using pack::ExprOp;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<double> kTimes = {-2.5, -1.0, -0.3, 0.0, 0.7, 1.3, 2.0, 10.0, 1000.25};

std::string describe(const ExpressionError& e) {
  return std::string(info(e.code).id) + " at " + std::to_string(e.offset) + ": " + e.message;
}

// The code for `text`, which must parse and verify.
std::vector<std::uint8_t> compile(const std::string& text) {
  const auto r = parse_expression(text);
  if (!r) {
    ADD_FAILURE() << "'" << text << "' did not parse: " << describe(r.error());
    return {};
  }
  std::string why;
  EXPECT_TRUE(pack::verify_expression(r->code, why)) << "'" << text << "': " << why;
  return r->code;
}

double eval(const std::string& text, double t) {
  const auto code = compile(text);
  return code.empty() ? kNaN : pack::evaluate_expression(code, t);
}

// Expects `text` to be refused with `code` at byte `offset`, the message containing `words`.
void expect_error(const std::string& text, Code code, std::size_t offset, const std::string& words = "") {
  const auto r = parse_expression(text);
  ASSERT_FALSE(r) << "'" << text << "' parsed";
  EXPECT_EQ(info(r.error().code).id, info(code).id) << "'" << text << "': " << describe(r.error());
  EXPECT_EQ(r.error().offset, offset) << "'" << text << "': " << describe(r.error());
  EXPECT_NE(r.error().message.find(words), std::string::npos)
      << "'" << text << "': message '" << r.error().message << "' lacks '" << words << "'";
}

// Hand-assembled bytecode.
struct Asm {
  std::vector<std::uint8_t> code;
  Asm& op(ExprOp o) {
    code.push_back(static_cast<std::uint8_t>(o));
    return *this;
  }
  Asm& k(float v) {
    op(ExprOp::Const);
    const auto bits = std::bit_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) code.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    return *this;
  }
  Asm& raw(std::uint8_t b) {
    code.push_back(b);
    return *this;
  }
};

bool verifies(const std::vector<std::uint8_t>& code, std::string* why_out = nullptr) {
  std::string why;
  const bool ok = pack::verify_expression(code, why);
  if (why_out) *why_out = why;
  if (!ok) {
    EXPECT_FALSE(why.empty()) << "a refusal says why";
  }
  return ok;
}

// ---------------------------------------------------------------------------------------------
// Functions and constants against std::

double glsl_mod(double a, double b) { return a - b * std::floor(a / b); }

TEST(ExpressionParse, EveryFunctionMatchesStdMath) {
  struct Case {
    const char* text;
    std::function<double(double)> expected;
  };
  const std::vector<Case> cases = {
      {"t", [](double t) { return t; }},
      {"sin(t)", [](double t) { return std::sin(t); }},
      {"cos(t)", [](double t) { return std::cos(t); }},
      {"tan(t)", [](double t) { return std::tan(t); }},
      {"asin(t / 2048)", [](double t) { return std::asin(t / 2048); }},
      {"acos(t / 2048)", [](double t) { return std::acos(t / 2048); }},
      {"atan(t)", [](double t) { return std::atan(t); }},
      {"atan2(t, -2)", [](double t) { return std::atan2(t, -2.0); }},
      {"abs(t)", [](double t) { return std::abs(t); }},
      {"sign(t)", [](double t) { return t > 0 ? 1.0 : t < 0 ? -1.0 : 0.0; }},
      {"min(t, 0.5)", [](double t) { return std::min(t, 0.5); }},
      {"max(t, 0.5)", [](double t) { return std::max(t, 0.5); }},
      {"clamp(t, -1, 1.5)", [](double t) { return std::clamp(t, -1.0, 1.5); }},
      {"mix(2, 6, t)", [](double t) { return 2 * (1 - t) + 6 * t; }},
      {"step(0.7, t)", [](double t) { return t < 0.7f ? 0.0 : 1.0; }},
      {"smoothstep(-1, 2, t)",
       [](double t) {
         const double x = std::clamp((t + 1) / 3, 0.0, 1.0);
         return x * x * (3 - 2 * x);
       }},
      {"floor(t)", [](double t) { return std::floor(t); }},
      {"ceil(t)", [](double t) { return std::ceil(t); }},
      {"fract(t)", [](double t) { return t - std::floor(t); }},
      {"mod(t, 0.75)", [](double t) { return glsl_mod(t, 0.75); }},
      {"t % 0.75", [](double t) { return glsl_mod(t, 0.75); }},
      {"pow(abs(t), 1.5)", [](double t) { return std::pow(std::abs(t), 1.5); }},
      {"pow(t, 3)", [](double t) { return std::pow(t, 3.0); }},
      {"sqrt(abs(t))", [](double t) { return std::sqrt(std::abs(t)); }},
      {"exp(t / 100)", [](double t) { return std::exp(t / 100); }},
      {"log(abs(t) + 1)", [](double t) { return std::log(std::abs(t) + 1); }},
      {"0.5 * abs(cos(2 * t)) + 1", [](double t) { return 0.5 * std::abs(std::cos(2 * t)) + 1; }},
  };
  for (const Case& c : cases) {
    for (double t : kTimes) {
      EXPECT_DOUBLE_EQ(eval(c.text, t), c.expected(t)) << c.text << " at t = " << t;
    }
  }
}

TEST(ExpressionParse, ConstantsAreStoredAsBinary32) {
  EXPECT_EQ(eval("pi", 0), double(std::numbers::pi_v<float>));
  EXPECT_EQ(eval("tau", 0), double(float(2 * std::numbers::pi)));
  EXPECT_EQ(eval("0.1", 0), double(0.1f));
  EXPECT_EQ(eval("pi * t", 2), double(std::numbers::pi_v<float>) * 2);
}

TEST(ExpressionParse, NumberForms) {
  EXPECT_EQ(eval("12", 0), 12);
  EXPECT_EQ(eval("1.5", 0), 1.5);
  EXPECT_EQ(eval(".5", 0), 0.5);
  EXPECT_EQ(eval("5.", 0), 5);
  EXPECT_EQ(eval("1e3", 0), 1000);
  EXPECT_EQ(eval("2.5E-1", 0), 0.25);
  EXPECT_EQ(eval("1e+2", 0), 100);
  EXPECT_EQ(eval("  \t t\n ", 3), 3);  // spaces, tabs and newlines between tokens
}

TEST(ExpressionParse, GlslSemantics) {
  EXPECT_EQ(eval("mod(-1, 3)", 0), 2);
  EXPECT_EQ(eval("-7 % 3", 0), 2);  // floored, like GLSL mod and Python's %
  EXPECT_EQ(eval("fract(-0.25)", 0), 0.75);
  EXPECT_EQ(eval("sign(-3)", 0), -1);
  EXPECT_EQ(eval("sign(0)", 0), 0);
  EXPECT_EQ(eval("step(1, 1)", 0), 1);  // x >= edge
  EXPECT_EQ(eval("step(1, 0.5)", 0), 0);
  EXPECT_EQ(eval("smoothstep(0, 1, 0.5)", 0), 0.5);
  EXPECT_EQ(eval("smoothstep(0, 1, -1)", 0), 0);
  EXPECT_EQ(eval("smoothstep(0, 1, 2)", 0), 1);
  EXPECT_EQ(eval("smoothstep(1, 0, 0.25)", 0), 1 - 0.25 * 0.25 * (3 - 2 * 0.25));  // reversed edges
  EXPECT_EQ(eval("smoothstep(1, 1, t)", 1), 1);    // equal edges: a step at the edge
  EXPECT_EQ(eval("smoothstep(1, 1, t)", 0.5), 0);
  EXPECT_EQ(eval("clamp(5, 0, 1)", 0), 1);
  EXPECT_EQ(eval("mix(2, 4, 0.25)", 0), 2.5);
  EXPECT_EQ(eval("atan2(1, 0)", 0), double(float(std::numbers::pi / 2)));
}

TEST(ExpressionParse, NaNPropagatesThroughEveryFunction) {
  for (const char* text : {"min(t, 1)", "max(t, 1)", "min(1, t)", "max(1, t)", "step(0, t)", "step(t, 0)",
                           "sign(t)", "clamp(t, 0, 1)", "clamp(0.5, t, 1)", "clamp(0.5, 0, t)",
                           "smoothstep(0, 1, t)", "smoothstep(t, t, 1)", "mix(0, 1, t)", "abs(t)", "floor(t)",
                           "fract(t)", "mod(t, 2)", "mod(2, t)"}) {
    EXPECT_TRUE(std::isnan(eval(text, kNaN))) << text;
  }
}

// ---------------------------------------------------------------------------------------------
// Precedence and associativity

TEST(ExpressionParse, Precedence) {
  EXPECT_EQ(eval("1 + 2 * 3", 0), 7);
  EXPECT_EQ(eval("(1 + 2) * 3", 0), 9);
  EXPECT_EQ(eval("t + 2 * t", 3), 9);
  EXPECT_EQ(eval("-2 ^ 2", 0), -4);  // the power binds tighter than the sign
  EXPECT_EQ(eval("-t ^ 2", 3), -9);
  EXPECT_EQ(eval("2 ^ -1", 0), 0.5);  // an exponent may carry a sign
  EXPECT_EQ(eval("2 * -t", 3), -6);
  EXPECT_EQ(eval("t - -t", 3), 6);
  EXPECT_EQ(eval("+t", 3), 3);
  EXPECT_EQ(eval("2 ** 3", 0), 8);
  EXPECT_EQ(eval("2 * t ^ 2", 3), 18);
  EXPECT_EQ(eval("t % 4 * 2", 7), 6);  // % is as tight as * and /, left to right
}

TEST(ExpressionParse, Associativity) {
  EXPECT_EQ(eval("10 - 4 - 3", 0), 3);
  EXPECT_EQ(eval("t - t - t", 5), -5);
  EXPECT_EQ(eval("64 / 4 / 2", 0), 8);
  EXPECT_EQ(eval("t / 4 / 2", 64), 8);
  EXPECT_EQ(eval("2 ^ 3 ^ 2", 0), 512);  // right to left
  EXPECT_EQ(eval("t ^ 2 ^ 3", 2), 256);
  EXPECT_EQ(eval("t ** 2 ** 3", 2), 256);
  EXPECT_EQ(eval("17 % 10 % 4", 0), 3);
}

// ---------------------------------------------------------------------------------------------
// Errors, each with its code and the byte it points at

TEST(ExpressionErrors, Syntax) {
  const Code s = Code::ExpressionSyntax;
  expect_error("", s, 0, "empty");
  expect_error("   ", s, 3, "empty");
  expect_error("t +", s, 3, "found end of expression");
  expect_error("* t", s, 0, "found '*'");
  expect_error("()", s, 1, "found ')'");
  expect_error("min(1,)", s, 6, "found ')'");
  expect_error("min(,1)", s, 4, "found ','");
  expect_error("cos(2 * t", s, 9, "expected ')' after the arguments of cos, found end of expression");
  expect_error("(t + 1", s, 6, "expected ')'");
  expect_error("(t + 1 2", s, 7, "expected ')'");
  expect_error("t + 1)", s, 5, "unmatched ')'");
  expect_error("2 t", s, 2, "expected an operator");
  expect_error("1,2", s, 1, "found ','");
  expect_error("t $", s, 2, "unexpected character '$'");
  expect_error("t \xC3\x97 2", s, 2, "0xC3");
  expect_error(std::string("t\0", 2), s, 1, "0x00");
  expect_error("1.2.3", s, 3, "expected an operator");
  expect_error("1e", s, 0, "exponent");
  expect_error("1e+", s, 0, "exponent");
  expect_error("1e39", s, 0, "too large");
  expect_error("t ^", s, 3, "found end of expression");
  expect_error("t * * t", s, 4, "found '*'");
}

TEST(ExpressionErrors, NamesWithSuggestions) {
  const Code s = Code::ExpressionSyntax;
  expect_error("sinn(t)", s, 0, "unknown function 'sinn' (did you mean 'sin'?)");
  expect_error("2 * smoothstp(0, 1, t)", s, 4, "did you mean 'smoothstep'?");
  expect_error("2 * x", s, 4, "unknown name 'x'");
  expect_error("tauu * t", s, 0, "did you mean 'tau'?");
  expect_error("Pi", s, 0, "did you mean 'pi'?");
  expect_error("T", s, 0, "did you mean 't'?");
  expect_error("sin", s, 0, "sin is a function");
  expect_error("1 + sin * t", s, 4, "sin is a function");
  expect_error("pi(2)", s, 0, "pi is a constant");
  expect_error("t(2)", s, 0, "not a function");
  expect_error("qqqqqqq(t)", s, 0, "unknown function 'qqqqqqq'");
}

TEST(ExpressionErrors, ArgumentCounts) {
  const Code s = Code::ExpressionSyntax;
  expect_error("atan2(t)", s, 0, "atan2 takes 2 arguments, found 1");
  expect_error("sin(t, 2)", s, 0, "sin takes 1 argument, found 2");
  expect_error("sin()", s, 0, "sin takes 1 argument, found 0");
  expect_error("1 + clamp(t, 0)", s, 4, "clamp takes 3 arguments, found 2");
  expect_error("mix(1, 2, 3, 4)", s, 0, "mix takes 3 arguments, found 4");
  expect_error("atan(t, 1)", s, 0, "atan2");  // points the way to the two-argument form
}

TEST(ExpressionErrors, Limits) {
  const Code l = Code::ExpressionLimit;
  // Length: exactly the limit parses, one more byte does not.
  std::string text = "t";
  while (text.size() + 2 <= kMaxExpressionText) text += "+t";
  while (text.size() < kMaxExpressionText) text += " ";
  ASSERT_EQ(text.size(), kMaxExpressionText);
  EXPECT_TRUE(parse_expression(text));
  expect_error(text + " ", l, 0, "1024");
  // Nesting: 32 levels of each kind parse, the 33rd is refused where it opens.
  const auto nest = [](const std::string& open, std::size_t n, const std::string& inner, const std::string& close) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) s += open;
    s += inner;
    for (std::size_t i = 0; i < n; ++i) s += close;
    return s;
  };
  EXPECT_TRUE(parse_expression(nest("(", 32, "t", ")")));
  expect_error(nest("(", 33, "t", ")"), l, 32, "nests more than 32 levels");
  EXPECT_TRUE(parse_expression(nest("-", 32, "t", "")));
  expect_error(nest("-", 33, "t", ""), l, 32, "nests more than 32 levels");
  EXPECT_TRUE(parse_expression(nest("sin(", 32, "t", ")")));
  expect_error(nest("sin(", 33, "t", ")"), l, 128, "nests more than 32 levels");
  EXPECT_TRUE(parse_expression(nest("t^", 32, "t", "")));
  expect_error(nest("t^", 33, "t", ""), l, 65, "nests more than 32 levels");
  // Far deeper than the limit, within the length: refused at the 33rd level, no deep recursion.
  expect_error(std::string(1000, '('), l, 32, "nests");
  expect_error(std::string(1000, '-') + "t", l, 32, "nests");
  // The evaluation stack: each clamp around a clamp's third argument holds two more values.
  // 31 clamps need 63 values, 32 need 65, more than pack::kMaxExpressionStack.
  EXPECT_TRUE(parse_expression(nest("clamp(t, t, ", 30, "clamp(t, t, t)", ")")));
  expect_error(nest("clamp(t, t, ", 31, "clamp(t, t, t)", ")"), l, 0, "64 values");
  // A text of any length or content is answered without reading past it.
  expect_error(std::string(100000, '('), l, 0, "long");
}

TEST(ExpressionErrors, Constants) {
  const Code c = Code::ExpressionConstant;
  expect_error("t / 0", c, 2, "division by a constant zero");
  expect_error("t / (1 - 1)", c, 2, "division by a constant zero");
  expect_error("1 / 0", c, 2, "division by a constant zero");
  expect_error("t / -0", c, 2, "division by a constant zero");
  expect_error("mod(t, 0)", c, 0, "mod by a constant zero");
  expect_error("t % (2 - 2)", c, 2, "mod by a constant zero");
  expect_error("log(0)", c, 0, "never finite");
  expect_error("sqrt(-1)", c, 0, "never finite");
  expect_error("0 * log(0)", c, 0, "never finite");
  expect_error("1e30 * 1e30 * 1e30 * 1e30 * 1e30 * 1e30 * 1e30 * 1e30 * 1e30 * 1e30 * 1e30", c, 0, "never finite");
  // Constant in part only: allowed, and evaluation decides at each t (the non-finite rule).
  EXPECT_TRUE(std::isinf(eval("log(0) + t", 1)));
  EXPECT_EQ(eval("1 / t", 4), 0.25);
  // Finite in double, though not as a float: kept as code, not folded.
  EXPECT_EQ(eval("1e30 * 1e30", 0), double(1e30f) * double(1e30f));
}

// ---------------------------------------------------------------------------------------------
// Constant folding

TEST(ExpressionParse, FoldsConstantSubexpressions) {
  EXPECT_EQ(compile("1 + 2"), Asm().k(3).code);
  EXPECT_EQ(compile("2 * pi * t"), Asm().k(float(2 * double(std::numbers::pi_v<float>))).op(ExprOp::Time).op(ExprOp::Mul).code);
  EXPECT_EQ(compile("t * (2 + 3)"), Asm().op(ExprOp::Time).k(5).op(ExprOp::Mul).code);
  EXPECT_EQ(compile("sin(0)"), Asm().k(0).code);
  EXPECT_EQ(compile("-(1)"), Asm().k(-1).code);
  EXPECT_EQ(compile("clamp(t, 0, 2 - 1)"), Asm().op(ExprOp::Time).k(0).k(1).op(ExprOp::Clamp).code);
  // Not foldable: its constant part is not finite.
  EXPECT_EQ(compile("log(0) + t"), Asm().k(0).op(ExprOp::Log).op(ExprOp::Time).op(ExprOp::Add).code);
  // Every operator's code.
  EXPECT_EQ(compile("-t"), Asm().op(ExprOp::Time).op(ExprOp::Neg).code);
  EXPECT_EQ(compile("t - t / t"),
            Asm().op(ExprOp::Time).op(ExprOp::Time).op(ExprOp::Time).op(ExprOp::Div).op(ExprOp::Sub).code);
  EXPECT_EQ(compile("t ^ t % t"),
            Asm().op(ExprOp::Time).op(ExprOp::Time).op(ExprOp::Pow).op(ExprOp::Time).op(ExprOp::Mod).code);
  EXPECT_EQ(compile("smoothstep(t, 1, 2)"), Asm().op(ExprOp::Time).k(1).k(2).op(ExprOp::Smoothstep).code);
}

TEST(ExpressionParse, SameTextSameBytes) {
  const std::string text = "0.5 * abs(cos(2 * t)) + smoothstep(0, tau, mod(t, 7)) - atan2(t, 3) ^ 2";
  EXPECT_EQ(compile(text), compile(text));
  EXPECT_FALSE(compile(text).empty());
}

// Every prefix of valid formulas, and a deterministic stream of random token soups, either
// parse into code the verifier accepts or fail with an expression code pointing inside the text.
void check_any(const std::string& text) {
  const auto r = parse_expression(text);
  if (r) {
    std::string why;
    EXPECT_TRUE(pack::verify_expression(r->code, why)) << "'" << text << "': " << why;
    for (double t : {0.0, 1.5, -3.0, 1e9}) (void)pack::evaluate_expression(r->code, t);
  } else {
    const Code c = r.error().code;
    EXPECT_TRUE(c == Code::ExpressionSyntax || c == Code::ExpressionLimit || c == Code::ExpressionConstant)
        << "'" << text << "': " << describe(r.error());
    EXPECT_LE(r.error().offset, text.size()) << "'" << text << "'";
    EXPECT_FALSE(r.error().message.empty()) << "'" << text << "'";
  }
}

TEST(ExpressionParse, EveryPrefixParsesOrFailsCleanly) {
  for (const std::string text :
       {"0.5 * abs(cos(2 * t)) + 1", "clamp(mix(t, -t, 0.5), -1e3, 2.5E+2) % 3", "smoothstep(0, tau, mod(t, 7))",
        "-(-t) ^ -2 ** 3 / atan2(t, pi)", "max(min(t, 1), step(0.5, fract(t * 3.25)))"}) {
    for (std::size_t n = 0; n <= text.size(); ++n) check_any(text.substr(0, n));
  }
}

TEST(ExpressionParse, RandomTokenSoupsParseOrFailCleanly) {
  const std::vector<std::string> tokens = {"t", "pi", "tau", "1", "0", "2.5", "1e3", "+", "-", "*", "/", "%", "^",
                                           "**", "(", ")", ",", " ", "sin(", "atan2(", "clamp(", "mod(", "log(",
                                           "x", "e", ".", "\xff"};
  std::mt19937 rng(8);  // fixed seed: the same soups every run
  for (int i = 0; i < 20000; ++i) {
    std::string text;
    const int n = int(rng() % 24);
    for (int j = 0; j < n; ++j) text += tokens[rng() % tokens.size()];
    check_any(text);
  }
}

// ---------------------------------------------------------------------------------------------
// The verifier and the evaluator on hand-assembled code

TEST(ExpressionVerify, AcceptsWellFormedCode) {
  EXPECT_TRUE(verifies(Asm().op(ExprOp::Time).code));
  EXPECT_TRUE(verifies(Asm().k(1).op(ExprOp::Time).op(ExprOp::Add).code));
  EXPECT_TRUE(verifies(Asm().k(1).k(2).k(3).op(ExprOp::Mix).code));
  for (std::uint8_t op = 0; op < pack::kExprOpCount; ++op) {  // every opcode, with enough operands
    Asm a;
    a.op(ExprOp::Time).op(ExprOp::Time).op(ExprOp::Time);
    if (op == std::uint8_t(ExprOp::Const)) {
      a.k(1);
    } else {
      a.raw(op);
    }
    const int results = op <= 1 ? 4 : op <= 11 ? 2 : op <= 26 ? 3 : 1;
    for (int i = 1; i < results; ++i) a.op(ExprOp::Add);
    EXPECT_TRUE(verifies(a.code)) << "opcode " << int(op);
  }
}

TEST(ExpressionVerify, RefusesDamagedCode) {
  std::string why;
  EXPECT_FALSE(verifies({}, &why));
  // A constant cut short.
  auto truncated = Asm().k(1).code;
  for (std::size_t n = 1; n < truncated.size(); ++n) {
    EXPECT_FALSE(verifies({truncated.begin(), truncated.begin() + std::ptrdiff_t(n)}, &why)) << n;
    EXPECT_NE(why.find("byte 0"), std::string::npos) << why;
  }
  // Unknown opcodes.
  EXPECT_FALSE(verifies(Asm().raw(pack::kExprOpCount).code, &why));
  EXPECT_NE(why.find("30"), std::string::npos) << why;
  EXPECT_FALSE(verifies(Asm().op(ExprOp::Time).raw(255).code, &why));
  EXPECT_NE(why.find("byte 1"), std::string::npos) << why;
  // Non-finite constants.
  EXPECT_FALSE(verifies(Asm().k(std::numeric_limits<float>::quiet_NaN()).code));
  EXPECT_FALSE(verifies(Asm().k(std::numeric_limits<float>::infinity()).code));
  // Stack underflow: an operator without its operands.
  EXPECT_FALSE(verifies(Asm().op(ExprOp::Add).code));
  EXPECT_FALSE(verifies(Asm().op(ExprOp::Time).op(ExprOp::Add).code, &why));
  EXPECT_NE(why.find("byte 1"), std::string::npos) << why;
  EXPECT_FALSE(verifies(Asm().op(ExprOp::Neg).code));
  EXPECT_FALSE(verifies(Asm().op(ExprOp::Time).op(ExprOp::Time).op(ExprOp::Clamp).code));
  // Leftover values, or none.
  EXPECT_FALSE(verifies(Asm().op(ExprOp::Time).op(ExprOp::Time).code, &why));
  EXPECT_NE(why.find("2 values"), std::string::npos) << why;
  // Stack overflow: kMaxExpressionStack values at once pass, one more does not.
  Asm deep, deeper;
  for (std::size_t i = 0; i < pack::kMaxExpressionStack; ++i) deep.op(ExprOp::Time);
  for (std::size_t i = 1; i < pack::kMaxExpressionStack; ++i) deep.op(ExprOp::Add);
  EXPECT_TRUE(verifies(deep.code));
  for (std::size_t i = 0; i <= pack::kMaxExpressionStack; ++i) deeper.op(ExprOp::Time);
  for (std::size_t i = 0; i < pack::kMaxExpressionStack; ++i) deeper.op(ExprOp::Add);
  EXPECT_FALSE(verifies(deeper.code));
  // Size: kMaxExpressionBytes bytes pass, one more does not.
  Asm big;
  big.op(ExprOp::Time);
  while (big.code.size() < pack::kMaxExpressionBytes) big.op(ExprOp::Neg);
  EXPECT_TRUE(verifies(big.code));
  big.op(ExprOp::Neg);
  EXPECT_FALSE(verifies(big.code));
}

TEST(ExpressionEvaluate, DamagedCodeGivesNaNWithoutReadingOutside) {
  // The evaluator's contract is for verified code; fed anything else it still stays inside the
  // bytes it is given (ASan watches this) and answers NaN.
  auto truncated = Asm().k(1).code;
  truncated.pop_back();
  for (const auto& code : {Asm().code, truncated, Asm().op(ExprOp::Add).code, Asm().raw(200).code,
                           Asm().op(ExprOp::Time).op(ExprOp::Time).code}) {
    EXPECT_TRUE(std::isnan(pack::evaluate_expression(code, 1.0))) << code.size() << " bytes";
  }
  Asm deeper;
  for (std::size_t i = 0; i <= pack::kMaxExpressionStack; ++i) deeper.op(ExprOp::Time);
  EXPECT_TRUE(std::isnan(pack::evaluate_expression(deeper.code, 1.0)));
}

TEST(ExpressionEvaluate, HandAssembledCode) {
  // (t + 2) * 3 in postfix, and atan2 / step / mod operand order.
  EXPECT_EQ(pack::evaluate_expression(Asm().op(ExprOp::Time).k(2).op(ExprOp::Add).k(3).op(ExprOp::Mul).code, 1), 9);
  EXPECT_EQ(pack::evaluate_expression(Asm().k(1).k(0).op(ExprOp::Atan2).code, 0), std::atan2(1.0, 0.0));
  EXPECT_EQ(pack::evaluate_expression(Asm().k(2).op(ExprOp::Time).op(ExprOp::Step).code, 1), 0);
  EXPECT_EQ(pack::evaluate_expression(Asm().op(ExprOp::Time).k(4).op(ExprOp::Mod).code, -1), 3);
  EXPECT_EQ(pack::evaluate_expression(Asm().op(ExprOp::Time).k(4).op(ExprOp::Sub).code, 1), -3);
  EXPECT_EQ(pack::evaluate_expression(Asm().op(ExprOp::Time).k(4).op(ExprOp::Div).code, 1), 0.25);
  EXPECT_EQ(pack::evaluate_expression(Asm().k(2).op(ExprOp::Time).op(ExprOp::Pow).code, 3), 8);
  EXPECT_EQ(pack::evaluate_expression(Asm().op(ExprOp::Time).k(0).k(1).op(ExprOp::Clamp).code, 3), 1);
}

}  // namespace
}  // namespace diorama
