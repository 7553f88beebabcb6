// The compiler's half of `expression` animators: an author's formula of t, such as
// "0.5 * abs(cos(2 * t)) + 1", parsed into the pack's bytecode (pack/expression.h). The
// grammar, functions, limits and errors are documented in docs/scene-format.md
// ("Expressions"); this header states the contract the scene stages rely on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "compiler/base/diagnostics.h"

namespace diorama {

// Longest formula text accepted, in bytes (E0111 beyond it).
inline constexpr std::size_t kMaxExpressionText = 1024;
// Deepest nesting accepted (E0111 beyond it). Each parenthesised group, each function call's
// arguments, each unary sign's operand and each power's exponent is one level deeper than the
// text around it: "-(1 + sin(t ^ 2))" reaches level 4 at the 2.
inline constexpr std::size_t kMaxExpressionDepth = 32;

// Code that pack::verify_expression() accepts: at most pack::kMaxExpressionBytes bytes and
// pack::kMaxExpressionStack values on the stack (E0111 otherwise). Constant sub-expressions are
// folded, so "2 * pi * t" is one constant and t.
struct CompiledExpression {
  std::vector<std::uint8_t> code;
};

// Why a formula was refused. `code` is ExpressionSyntax (E0110), ExpressionLimit (E0111) or
// ExpressionConstant (E0112). `offset` is the byte offset in the text of what is wrong (the
// text's length for "found end of expression"), so a caller that knows the column of the
// text's first character reports column + offset (for a quoted YAML string, the column after
// the opening quote; the text must be the string's value, so offsets past an escape sequence
// count decoded bytes). `message` is one sentence without the location, e.g. "expected ')'
// after the arguments of cos, found end of expression" or "unknown function 'sinn' (did you
// mean 'sin'?)".
struct ExpressionError {
  Code code = Code::ExpressionSyntax;
  std::size_t offset = 0;
  std::string message;
};

// Parses `text` (any bytes: never throws, never reads outside it, recursion bounded by
// kMaxExpressionDepth) into bytecode, or says why not. Deterministic: the same text gives the
// same bytes.
Result<CompiledExpression, ExpressionError> parse_expression(std::string_view text);

}  // namespace diorama
