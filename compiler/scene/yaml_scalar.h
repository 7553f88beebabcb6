// How the scene stages read the text of a plain YAML (or JSON) scalar. The schema stage
// (scene_schema.cpp) types scalars with these functions and the parse stage (scene_parse.cpp)
// reads values with them; both must agree, or a value the schema accepted as a number could
// fail to parse as one (or the reverse), so each rule lives here once.
//
// The rules are YAML 1.2's core schema narrowed to what a scene needs: booleans are
// true/false only (not YAML 1.1's yes/no/on/off, so `up_axis: y` stays a string), numbers
// are JSON's decimal syntax plus YAML's .inf and .nan. Whether a scalar is plain (unquoted,
// untagged) is the caller's to decide; these functions see only its text.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace diorama {

// "true", "True", "TRUE" and the same spellings of false; nullopt for any other text.
std::optional<bool> bool_value(std::string_view s);

// An optional sign and decimal digits only: the scalars the schema's "integer" accepts.
bool is_integer_text(std::string_view s);

// A decimal number (optional sign, digits, fraction, exponent) or ±.inf / .nan in YAML's
// three spellings; nullopt for anything else, including hex, "inf", "nan" and trailing text.
// A number too large for a double is ±infinity, so callers report it as non-finite; one too
// small to represent reads as the nearest double (0 or a denormal), as JSON parsers do.
std::optional<double> number_value(std::string_view s);

// A mapping key as diagnostics write it in a node path ("entities.ball.animators[0]"): bare
// when it is a plain name (letters, digits, '_' and '-'), else in single quotes. Both stages
// name nodes this way so their messages point at the same place in the same words.
std::string key_in_path(const std::string& key);

// Where a scalar's node starts, as yaml-cpp's mark gives it (all 0-based; pos in bytes).
struct ScalarStart {
  int pos = -1;
  int line = -1;
  int column = -1;
};

// A place in the text, 0-based line and column (bytes from the start of the line, as
// yaml-cpp counts them).
struct ScalarPlace {
  int line = 0;
  int column = 0;
};

// Where byte `offset` of a scalar's value (`value`, as the parser decoded it) was written in
// `text`, the scene text the parser read: past the opening quote, double-quoted escapes
// (\t, \x41, \u00e9, an escaped line break), single-quoted '' and folded line breaks, and for
// block scalars the header line. An offset inside an escape is the escape's backslash; one at
// the end of the value is just after it (a quoted scalar's closing quote). Without the text
// (empty, or the mark outside it) the value is taken to start at the mark, one column later
// when it is not `plain`, on one line. Linear in the scalar's length.
ScalarPlace place_in_scalar(std::string_view text, ScalarStart start, bool plain, std::string_view value,
                            std::size_t offset);

}  // namespace diorama
