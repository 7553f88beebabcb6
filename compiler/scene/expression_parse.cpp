// Parsing an author's formula of t into the pack's bytecode (pack/expression.h).
//
// A recursive-descent parser that emits postfix code as it goes: the operands of an operator
// are parsed, and so emitted, before it, which is exactly postfix order, so there is no tree to
// build or walk. Each parsed piece is a Fragment, a slice of the output plus what folding and
// the limits need to know about it; when every operand of an operator is a single constant, the
// slice is replaced by the folded constant. Only nesting recurses, and nesting is bounded by
// kMaxExpressionDepth, so no input can exhaust the stack.
#include "compiler/scene/expression_parse.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include "pack/expression.h"

namespace diorama {
namespace {

using pack::ExprOp;

struct Function {
  std::string_view name;
  ExprOp op;
  std::size_t arity;
};

// Order matters only for "did you mean": on a tie the earlier name is suggested.
constexpr std::array<Function, 23> kFunctions = {{
    {"sin", ExprOp::Sin, 1},     {"cos", ExprOp::Cos, 1},     {"tan", ExprOp::Tan, 1},
    {"asin", ExprOp::Asin, 1},   {"acos", ExprOp::Acos, 1},   {"atan", ExprOp::Atan, 1},
    {"atan2", ExprOp::Atan2, 2}, {"abs", ExprOp::Abs, 1},     {"sign", ExprOp::Sign, 1},
    {"min", ExprOp::Min, 2},     {"max", ExprOp::Max, 2},     {"clamp", ExprOp::Clamp, 3},
    {"mix", ExprOp::Mix, 3},     {"step", ExprOp::Step, 2},   {"smoothstep", ExprOp::Smoothstep, 3},
    {"floor", ExprOp::Floor, 1}, {"ceil", ExprOp::Ceil, 1},   {"fract", ExprOp::Fract, 1},
    {"mod", ExprOp::Mod, 2},     {"pow", ExprOp::Pow, 2},     {"sqrt", ExprOp::Sqrt, 1},
    {"exp", ExprOp::Exp, 1},     {"log", ExprOp::Log, 1},
}};

struct Constant {
  std::string_view name;
  float value;
};
constexpr std::array<Constant, 2> kConstants = {{
    {"pi", float(std::numbers::pi)},
    {"tau", float(2.0 * std::numbers::pi)},
}};

const Function* find_function(std::string_view name) {
  for (const Function& f : kFunctions) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

const Constant* find_constant(std::string_view name) {
  for (const Constant& c : kConstants) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_name_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_name_char(char c) { return is_name_start(c) || is_digit(c); }
bool is_operator_char(char c) {
  return c == '+' || c == '-' || c == '*' || c == '/' || c == '%' || c == '^' || c == '(' || c == ')' || c == ',';
}

std::string format_value(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v < 0 ? "-infinity" : "infinity";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

// A parsed piece of the formula: out[start, end of output) computes it.
struct Fragment {
  std::size_t start = 0;
  std::size_t need = 1;        // stack values its evaluation holds at most
  bool uses_time = false;
  std::optional<float> value;  // set when the slice is one Const: the folded value
};

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  Result<CompiledExpression, ExpressionError> run() {
    if (text_.size() > kMaxExpressionText) {
      return ExpressionError{Code::ExpressionLimit, 0,
                             "the expression is " + std::to_string(text_.size()) + " bytes long, more than the limit of " +
                                 std::to_string(kMaxExpressionText)};
    }
    skip_spaces();
    if (pos_ == text_.size()) return ExpressionError{Code::ExpressionSyntax, pos_, "the expression is empty"};
    const Fragment whole = parse_sum();
    if (!error_) {
      skip_spaces();
      if (pos_ < text_.size()) {
        if (text_[pos_] == ')') {
          fail(Code::ExpressionSyntax, pos_, "unmatched ')'");
        } else {
          unexpected("expected an operator or the end of the expression");
        }
      }
    }
    if (!error_ && !whole.uses_time && !whole.value) {
      // Constant, yet not folded: some part of it is not finite as a float. Only its value can
      // say whether it is ever finite; a t-free formula has the same value at every time.
      const double v = pack::evaluate_expression(out_, 0.0);
      if (!std::isfinite(v)) {
        fail(Code::ExpressionConstant, 0,
             "the expression is constant and never finite: its value is " + format_value(v));
      }
    }
    if (!error_ && out_.size() > pack::kMaxExpressionBytes) {
      fail(Code::ExpressionLimit, 0,
           "the expression compiles to " + std::to_string(out_.size()) + " bytes of code, more than the limit of " +
               std::to_string(pack::kMaxExpressionBytes));
    }
    if (error_) return *error_;
    return CompiledExpression{std::move(out_)};
  }

 private:
  // ---- errors

  void fail(Code code, std::size_t offset, std::string message) {
    if (!error_) error_ = ExpressionError{code, offset, std::move(message)};
  }

  // What is at pos_, as an error message names it.
  std::string describe_here() const {
    if (pos_ >= text_.size()) return "end of expression";
    const char c = text_[pos_];
    std::size_t end = pos_ + 1;
    if (is_digit(c) || c == '.') {
      while (end < text_.size() && (is_digit(text_[end]) || text_[end] == '.')) ++end;
    } else if (is_name_start(c)) {
      while (end < text_.size() && is_name_char(text_[end])) ++end;
    } else if (c == '*' && end < text_.size() && text_[end] == '*') {
      ++end;
    }
    return "'" + std::string(text_.substr(pos_, end - pos_)) + "'";
  }

  // A character no token starts with gets its own message; anything else "<expected>, found X".
  void unexpected(const std::string& expected) {
    const char c = pos_ < text_.size() ? text_[pos_] : ' ';
    if (pos_ < text_.size() && !is_space(c) && !is_digit(c) && c != '.' && !is_name_start(c) && !is_operator_char(c)) {
      const auto byte = static_cast<unsigned char>(c);
      if (byte >= 0x21 && byte < 0x7F) {
        fail(Code::ExpressionSyntax, pos_, std::string("unexpected character '") + c + "'");
      } else {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", unsigned(byte));
        fail(Code::ExpressionSyntax, pos_,
             std::string("unexpected byte ") + hex + " (formulas are ASCII: numbers, t, pi, tau, functions, + - * / % ^ ( ) ,)");
      }
      return;
    }
    // "2t", "2(t + 1)", "(t)(t)": an operand where an operator belongs is most often a missing '*'.
    const bool operand = pos_ < text_.size() && (is_digit(c) || is_name_start(c) || c == '(');
    const bool after_operand = expected.starts_with("expected an operator") || expected.starts_with("expected ')'") ||
                               expected.starts_with("expected ','");
    fail(Code::ExpressionSyntax, pos_,
         expected + ", found " + describe_here() + (operand && after_operand ? " (to multiply, write '*')" : ""));
  }

  // ---- nesting

  bool enter(std::size_t offset) {
    if (depth_ >= kMaxExpressionDepth) {
      fail(Code::ExpressionLimit, offset,
           "the expression nests more than " + std::to_string(kMaxExpressionDepth) +
               " levels (each parenthesis, function call, sign and power is one)");
      return false;
    }
    ++depth_;
    return true;
  }
  void leave() { --depth_; }

  // ---- output

  Fragment emit_const(float v) {
    Fragment f;
    f.start = out_.size();
    f.value = v;
    out_.push_back(static_cast<std::uint8_t>(ExprOp::Const));
    const auto bits = std::bit_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    return f;
  }

  Fragment emit_time() {
    Fragment f;
    f.start = out_.size();
    f.uses_time = true;
    out_.push_back(static_cast<std::uint8_t>(ExprOp::Time));
    return f;
  }

  // `op` applied to `args`, whose code is already in out_ one after the other. `offset` is
  // the operator's or function's place, where errors about it point.
  Fragment combine(ExprOp op, std::span<const Fragment> args, std::size_t offset) {
    if ((op == ExprOp::Div || op == ExprOp::Mod) && args[1].value && *args[1].value == 0.0f) {
      fail(Code::ExpressionConstant, offset,
           std::string(op == ExprOp::Div ? "division" : "mod") + " by a constant zero");
      return {};
    }
    Fragment f;
    f.start = args[0].start;
    f.need = 0;
    bool all_constant = true;
    for (std::size_t i = 0; i < args.size(); ++i) {
      f.need = std::max(f.need, i + args[i].need);
      f.uses_time = f.uses_time || args[i].uses_time;
      all_constant = all_constant && args[i].value.has_value();
    }
    out_.push_back(static_cast<std::uint8_t>(op));
    if (all_constant) {
      // Folded by the player's own evaluator, so a folded constant is what the player would
      // have computed, then rounded to the float the code stores. A value that is not a
      // finite float stays as code: the constant could not be stored.
      const double v = pack::evaluate_expression(std::span(out_).subspan(f.start), 0.0);
      if (std::isfinite(float(v))) {
        out_.resize(f.start);
        return emit_const(float(v));
      }
    }
    if (f.need > pack::kMaxExpressionStack) {
      fail(Code::ExpressionLimit, offset,
           "the expression needs more than " + std::to_string(pack::kMaxExpressionStack) +
               " values at once to evaluate; split the deepest arguments into simpler terms");
    }
    return f;
  }

  // ---- lexing

  void skip_spaces() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }

  // At pos_ (skipped), is the next token `s`?
  bool at(std::string_view s) {
    skip_spaces();
    return text_.substr(pos_, s.size()) == s;
  }

  // A number literal at pos_: digits with an optional fraction and exponent.
  std::optional<float> lex_number() {
    const std::size_t start = pos_;
    std::size_t p = pos_;
    while (p < text_.size() && is_digit(text_[p])) ++p;
    if (p < text_.size() && text_[p] == '.') {
      ++p;
      while (p < text_.size() && is_digit(text_[p])) ++p;
    }
    const std::size_t mantissa_end = p;
    long long exponent = 0;  // saturated: only its sign and size past the float range matter
    if (p < text_.size() && (text_[p] == 'e' || text_[p] == 'E')) {
      ++p;
      bool negative = false;
      if (p < text_.size() && (text_[p] == '+' || text_[p] == '-')) negative = text_[p++] == '-';
      if (p == text_.size() || !is_digit(text_[p])) {
        fail(Code::ExpressionSyntax, start,
             "the exponent of '" + std::string(text_.substr(start, p - start)) + "' has no digits");
        return std::nullopt;
      }
      while (p < text_.size() && is_digit(text_[p])) {
        exponent = std::min(exponent * 10 + (text_[p] - '0'), 1000000LL);
        ++p;
      }
      if (negative) exponent = -exponent;
    }
    pos_ = p;
    const std::string_view literal = text_.substr(start, p - start);
    // Decimal magnitude of the first significant digit (the n of d * 10^n), so that from_chars
    // is only asked for numbers within double's range: 1024 bytes of digits and an exponent
    // could leave it.
    std::size_t integer_digits = 0;
    while (start + integer_digits < mantissa_end && is_digit(text_[start + integer_digits])) ++integer_digits;
    std::optional<long long> magnitude;
    for (std::size_t i = 0; i < integer_digits && !magnitude; ++i) {
      if (text_[start + i] != '0') magnitude = static_cast<long long>(integer_digits - i) - 1;
    }
    for (std::size_t i = start + integer_digits + 1; i < mantissa_end && !magnitude; ++i) {
      if (text_[i] != '0') magnitude = -static_cast<long long>(i - (start + integer_digits));
    }
    if (!magnitude) return 0.0f;  // every digit is 0
    *magnitude += exponent;
    if (*magnitude > 38) {
      fail(Code::ExpressionSyntax, start,
           "the number '" + std::string(literal) + "' is too large for a 32-bit float (at most 3.4028235e38)");
      return std::nullopt;
    }
    if (*magnitude < -60) return 0.0f;  // below the smallest float: 0, as a float would round it
    double value = 0.0;
    const auto [end, ec] = std::from_chars(literal.data(), literal.data() + literal.size(), value);
    if (ec != std::errc() || end != literal.data() + literal.size() || !std::isfinite(float(value))) {
      fail(Code::ExpressionSyntax, start,
           "the number '" + std::string(literal) + "' is too large for a 32-bit float (at most 3.4028235e38)");
      return std::nullopt;
    }
    return float(value);
  }

  // ---- grammar (docs/scene-format.md, "Expressions")

  // sum := product (('+' | '-') product)*
  Fragment parse_sum() {
    Fragment left = parse_product();
    while (!error_) {
      skip_spaces();
      if (pos_ == text_.size() || (text_[pos_] != '+' && text_[pos_] != '-')) break;
      const std::size_t offset = pos_;
      const ExprOp op = text_[pos_++] == '+' ? ExprOp::Add : ExprOp::Sub;
      const Fragment right = parse_product();
      if (error_) break;
      const std::array args = {left, right};
      left = combine(op, args, offset);
    }
    return left;
  }

  // product := unary (('*' | '/' | '%') unary)*
  Fragment parse_product() {
    Fragment left = parse_unary();
    while (!error_) {
      skip_spaces();
      if (pos_ == text_.size()) break;
      const char c = text_[pos_];
      const bool power = c == '*' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*';
      if ((c != '*' && c != '/' && c != '%') || power) break;
      const std::size_t offset = pos_++;
      const ExprOp op = c == '*' ? ExprOp::Mul : c == '/' ? ExprOp::Div : ExprOp::Mod;
      const Fragment right = parse_unary();
      if (error_) break;
      const std::array args = {left, right};
      left = combine(op, args, offset);
    }
    return left;
  }

  // unary := ('+' | '-') unary | power
  Fragment parse_unary() {
    skip_spaces();
    if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) {
      const std::size_t offset = pos_;
      const bool negate = text_[pos_] == '-';
      if (!enter(offset)) return {};
      ++pos_;
      const Fragment operand = parse_unary();
      leave();
      if (error_ || !negate) return operand;
      const std::array args = {operand};
      return combine(ExprOp::Neg, args, offset);
    }
    return parse_power();
  }

  // power := primary (('^' | '**') unary)?   -- right to left: 2^3^2 is 2^(3^2)
  Fragment parse_power() {
    const Fragment base = parse_primary();
    if (error_) return base;
    skip_spaces();
    std::size_t length = 0;
    if (at("^")) {
      length = 1;
    } else if (at("**")) {
      length = 2;
    } else {
      return base;
    }
    const std::size_t offset = pos_;
    if (!enter(offset)) return {};
    pos_ += length;
    const Fragment exponent = parse_unary();
    leave();
    if (error_) return {};
    const std::array args = {base, exponent};
    return combine(ExprOp::Pow, args, offset);
  }

  // primary := number | name | name '(' (sum (',' sum)*)? ')' | '(' sum ')'
  Fragment parse_primary() {
    skip_spaces();
    if (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (is_digit(c) || (c == '.' && pos_ + 1 < text_.size() && is_digit(text_[pos_ + 1]))) {
        const auto v = lex_number();
        return v ? emit_const(*v) : Fragment{};
      }
      if (is_name_start(c)) return parse_name();
      if (c == '(') {
        const std::size_t offset = pos_;
        if (!enter(offset)) return {};
        ++pos_;
        const Fragment inner = parse_sum();
        leave();
        if (error_) return {};
        if (!at(")")) {
          unexpected("expected ')' to close '('");
          return {};
        }
        ++pos_;
        return inner;
      }
    }
    unexpected("expected a number, t, pi, tau, a function call or '('");
    return {};
  }

  std::vector<std::string> names(bool functions_only) const {
    std::vector<std::string> all;
    if (!functions_only) {
      all.emplace_back("t");
      for (const Constant& c : kConstants) all.emplace_back(c.name);
    }
    for (const Function& f : kFunctions) all.emplace_back(f.name);
    return all;
  }

  static std::string suggestion(const std::string& match) {
    return match.empty() ? "" : " (did you mean '" + match + "'?)";
  }

  Fragment parse_name() {
    const std::size_t offset = pos_;
    while (pos_ < text_.size() && is_name_char(text_[pos_])) ++pos_;
    const std::string name(text_.substr(offset, pos_ - offset));
    const bool call = at("(");
    const Function* function = find_function(name);
    const Constant* constant = find_constant(name);
    if (!call) {
      if (name == "t") return emit_time();
      if (constant) return emit_const(constant->value);
      if (function) {
        fail(Code::ExpressionSyntax, offset, name + " is a function: call it as " + name + "(...)");
      } else {
        fail(Code::ExpressionSyntax, offset,
             "unknown name '" + name + "'" + suggestion(closest_match(name, names(false))) +
                 "; the names are t, pi, tau and the functions");
      }
      return {};
    }
    if (!function) {
      if (name == "t") {
        fail(Code::ExpressionSyntax, offset, "t is the time in seconds, not a function");
      } else if (constant) {
        fail(Code::ExpressionSyntax, offset, name + " is a constant, not a function");
      } else {
        fail(Code::ExpressionSyntax, offset,
             "unknown function '" + name + "'" + suggestion(closest_match(name, names(true))));
      }
      return {};
    }
    if (!enter(offset)) return {};
    ++pos_;  // '('
    std::vector<Fragment> args;
    if (at(")")) {
      ++pos_;
    } else {
      while (!error_) {
        args.push_back(parse_sum());
        if (error_) break;
        if (at(",")) {
          ++pos_;
          continue;
        }
        if (at(")")) {
          ++pos_;
          break;
        }
        unexpected(function->arity == 1 ? "expected ')' after the arguments of " + name
                                        : "expected ',' or ')' after an argument of " + name);
      }
    }
    leave();
    if (error_) return {};
    if (args.size() != function->arity) {
      std::string message = name + " takes " + std::to_string(function->arity) +
                            (function->arity == 1 ? " argument" : " arguments") + ", found " +
                            std::to_string(args.size());
      if (function->op == ExprOp::Atan && args.size() == 2) message += " (for two, use atan2(y, x))";
      fail(Code::ExpressionSyntax, offset, message);
      return {};
    }
    return combine(function->op, args, offset);
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t depth_ = 0;
  std::vector<std::uint8_t> out_;
  std::optional<ExpressionError> error_;
};

}  // namespace

Result<CompiledExpression, ExpressionError> parse_expression(std::string_view text) {
  return Parser(text).run();
}

}  // namespace diorama
