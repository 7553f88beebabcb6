// The expression parser (compiler/scene/expression_parse.h), fed the text of an `expression`
// animator's formula: every input must parse into code the pack verifier accepts, which then
// evaluates without crashing, or come back as an E0110-E0112 error pointing inside the text.
// A broken promise aborts, so libFuzzer and the replay test report it.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "compiler/scene/expression_parse.h"
#include "pack/expression.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto result = diorama::parse_expression(text);
  if (!result) {
    const diorama::ExpressionError& e = result.error();
    const bool expression_code = e.code == diorama::Code::ExpressionSyntax ||
                                 e.code == diorama::Code::ExpressionLimit ||
                                 e.code == diorama::Code::ExpressionConstant;
    if (!expression_code || e.offset > size || e.message.empty()) std::abort();
    return 0;
  }
  std::string why;
  if (!diorama::pack::verify_expression(result->code, why)) std::abort();
  for (const double t : {0.0, 0.5, -1.0, 1e9, -1e-300}) (void)diorama::pack::evaluate_expression(result->code, t);
  return 0;
}
