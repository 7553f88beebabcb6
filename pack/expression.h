// Expression bytecode: how an `expression` animator's formula of t is stored in the pack
// (the Expressions blob) and evaluated by the player. The compiler parses the author's text
// (compiler/scene/expression_parse.h) into this code; the pack verifier checks it with
// verify_expression(); the player runs it with evaluate_expression(). Part of the pack
// contract: a change to an opcode's meaning is a major version change.
//
// The code is a postfix program over a stack of doubles: a sequence of one-byte opcodes, the
// Const opcode followed by its value as a little-endian IEEE-754 binary32 (4 bytes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace diorama::pack {

enum class ExprOp : std::uint8_t {
  Const = 0,  // push the float that follows
  Time = 1,   // push t (scene seconds)
  // binary: pop b, pop a, push f(a, b)
  Add = 2, Sub = 3, Mul = 4, Div = 5, Pow = 6, Mod = 7,  // Mod: a - b * floor(a / b), as GLSL
  Min = 8, Max = 9, Atan2 = 10, Step = 11,              // Atan2(y, x); Step(edge, x)
  // unary: pop a, push f(a)
  Neg = 12, Sin = 13, Cos = 14, Tan = 15, Asin = 16, Acos = 17, Atan = 18, Abs = 19,
  Sign = 20, Floor = 21, Ceil = 22, Fract = 23, Sqrt = 24, Exp = 25, Log = 26,
  // ternary: pop c, pop b, pop a, push f(a, b, c), as GLSL's
  Clamp = 27, Mix = 28, Smoothstep = 29,  // clamp(x, lo, hi); mix(a, b, f); smoothstep(e0, e1, x)
};
inline constexpr std::uint8_t kExprOpCount = 30;

inline constexpr std::size_t kMaxExpressionBytes = 4096;  // of code per animator
inline constexpr std::size_t kMaxExpressionStack = 64;    // values on the stack at once

// True when `code` is well formed: 1..kMaxExpressionBytes bytes, every opcode known, every
// constant complete and finite, the stack never below an operator's operands nor above
// kMaxExpressionStack, and exactly one value left at the end. Otherwise false, with `why`
// saying what and at which byte. Linear in the code's size.
bool verify_expression(std::span<const std::uint8_t> code, std::string& why);

// The value of verified code at time t, in double. May be NaN or infinite (the caller decides
// what a non-finite value does); never reads outside `code`, never throws.
double evaluate_expression(std::span<const std::uint8_t> code, double t);

}  // namespace diorama::pack
