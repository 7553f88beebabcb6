// Expression bytecode: the verifier the pack reader runs and the evaluator the player runs.
// Both walk the code once; the evaluator re-checks what it relies on, so even code that was
// never verified cannot make it read outside the code or its fixed stack.
#include "pack/expression.h"

#include <array>
#include <bit>
#include <cmath>
#include <limits>

namespace diorama::pack {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// How many values an opcode pops; every opcode pushes one.
constexpr std::size_t operand_count(ExprOp op) {
  switch (op) {
    case ExprOp::Const: case ExprOp::Time: return 0;
    case ExprOp::Add: case ExprOp::Sub: case ExprOp::Mul: case ExprOp::Div: case ExprOp::Pow:
    case ExprOp::Mod: case ExprOp::Min: case ExprOp::Max: case ExprOp::Atan2: case ExprOp::Step:
      return 2;
    case ExprOp::Clamp: case ExprOp::Mix: case ExprOp::Smoothstep: return 3;
    default: return 1;
  }
}

// The Const operand at code[i + 1 .. i + 4]; the caller has checked it is there.
float constant_at(std::span<const std::uint8_t> code, std::size_t i) {
  const std::uint32_t bits = std::uint32_t(code[i + 1]) | std::uint32_t(code[i + 2]) << 8 |
                             std::uint32_t(code[i + 3]) << 16 | std::uint32_t(code[i + 4]) << 24;
  return std::bit_cast<float>(bits);
}

// NaN in, NaN out: GLSL leaves these undefined for NaN, and a NaN that turned into a plain
// number would hide a formula's non-finite value from the animator's rule.
double nan_or(double a, double b, double value) { return std::isnan(a) || std::isnan(b) ? kNaN : value; }

double glsl_min(double a, double b) { return nan_or(a, b, b < a ? b : a); }
double glsl_max(double a, double b) { return nan_or(a, b, a < b ? b : a); }

double glsl_smoothstep(double e0, double e1, double x) {
  if (std::isnan(e0) || std::isnan(e1) || std::isnan(x)) return kNaN;
  if (e0 == e1) return x < e0 ? 0.0 : 1.0;  // GLSL leaves it undefined; a step is what it tends to
  const double u = glsl_min(glsl_max((x - e0) / (e1 - e0), 0.0), 1.0);
  return u * u * (3.0 - 2.0 * u);
}

double apply(ExprOp op, double a, double b, double c) {
  switch (op) {
    case ExprOp::Add: return a + b;
    case ExprOp::Sub: return a - b;
    case ExprOp::Mul: return a * b;
    case ExprOp::Div: return a / b;
    case ExprOp::Pow: return std::pow(a, b);
    case ExprOp::Mod: return a - b * std::floor(a / b);
    case ExprOp::Min: return glsl_min(a, b);
    case ExprOp::Max: return glsl_max(a, b);
    case ExprOp::Atan2: return std::atan2(a, b);
    case ExprOp::Step: return nan_or(a, b, b < a ? 0.0 : 1.0);
    case ExprOp::Neg: return -a;
    case ExprOp::Sin: return std::sin(a);
    case ExprOp::Cos: return std::cos(a);
    case ExprOp::Tan: return std::tan(a);
    case ExprOp::Asin: return std::asin(a);
    case ExprOp::Acos: return std::acos(a);
    case ExprOp::Atan: return std::atan(a);
    case ExprOp::Abs: return std::abs(a);
    case ExprOp::Sign: return a > 0.0 ? 1.0 : a < 0.0 ? -1.0 : a;  // 0, -0 and NaN stay
    case ExprOp::Floor: return std::floor(a);
    case ExprOp::Ceil: return std::ceil(a);
    case ExprOp::Fract: return a - std::floor(a);
    case ExprOp::Sqrt: return std::sqrt(a);
    case ExprOp::Exp: return std::exp(a);
    case ExprOp::Log: return std::log(a);
    case ExprOp::Clamp: return glsl_min(glsl_max(a, b), c);
    case ExprOp::Mix: return a * (1.0 - c) + b * c;
    case ExprOp::Smoothstep: return glsl_smoothstep(a, b, c);
    case ExprOp::Const: case ExprOp::Time: break;
  }
  return kNaN;
}

}  // namespace

bool verify_expression(std::span<const std::uint8_t> code, std::string& why) {
  if (code.empty() || code.size() > kMaxExpressionBytes) {
    why = "expression code is " + std::to_string(code.size()) + " bytes, not 1 to " +
          std::to_string(kMaxExpressionBytes);
    return false;
  }
  std::size_t depth = 0;
  for (std::size_t i = 0; i < code.size(); ++i) {
    const std::string at = " at byte " + std::to_string(i);
    if (code[i] >= kExprOpCount) {
      why = "unknown expression opcode " + std::to_string(code[i]) + at;
      return false;
    }
    const auto op = static_cast<ExprOp>(code[i]);
    if (op == ExprOp::Const) {
      if (code.size() - i < 5) {
        why = "expression constant cut short" + at;
        return false;
      }
      if (!std::isfinite(constant_at(code, i))) {
        why = "expression constant is not finite" + at;
        return false;
      }
      i += 4;
    }
    const std::size_t operands = operand_count(op);
    if (depth < operands) {
      why = "expression operator needs " + std::to_string(operands) + " values, finds " + std::to_string(depth) + at;
      return false;
    }
    depth = depth - operands + 1;
    if (depth > kMaxExpressionStack) {
      why = "expression holds more than " + std::to_string(kMaxExpressionStack) + " values" + at;
      return false;
    }
  }
  if (depth != 1) {
    why = "expression code leaves " + std::to_string(depth) + " values, not 1";
    return false;
  }
  return true;
}

double evaluate_expression(std::span<const std::uint8_t> code, double t) {
  std::array<double, kMaxExpressionStack> stack{};
  std::size_t depth = 0;
  if (code.size() > kMaxExpressionBytes) return kNaN;
  for (std::size_t i = 0; i < code.size(); ++i) {
    if (code[i] >= kExprOpCount) return kNaN;
    const auto op = static_cast<ExprOp>(code[i]);
    double value = 0.0;
    if (op == ExprOp::Const) {
      if (code.size() - i < 5) return kNaN;
      value = constant_at(code, i);
      i += 4;
    } else if (op == ExprOp::Time) {
      value = t;
    } else {
      const std::size_t n = operand_count(op);
      if (depth < n) return kNaN;
      depth -= n;
      const double a = stack[depth];
      const double b = n > 1 ? stack[depth + 1] : 0.0;
      const double c = n > 2 ? stack[depth + 2] : 0.0;
      value = apply(op, a, b, c);
    }
    if (depth == stack.size()) return kNaN;
    stack[depth++] = value;
  }
  return depth == 1 ? stack[0] : kNaN;
}

}  // namespace diorama::pack
