// One declarative command-line parser for diorama-compile, diorama-play and diorama-diff:
// each program lists its options once (spellings, value placeholder, help line, group, what
// to do with the value) and gets parsing, its errors and the option part of --help from the
// same table, so a flag's name is written exactly once.
//
// Contract:
//  - "--name VALUE" and "--name=VALUE" (long names only); "-o VALUE" for short spellings;
//    with Parser::Settings::attached_values also "-oVALUE" / "-MFdeps.d" (GCC's style).
//  - The argument after a flag that takes a value is its value even when it starts with
//    '-', so "--view-direction -1,0,0" works and "--time -1" is reported as a bad time.
//  - "--" ends the options: every later argument is positional. A lone "-" is positional.
//  - Arguments are handled in order and parsing stops at the first error, so an error earlier
//    on the line is reported before a later --help; an option marked `stops` (--help,
//    --version) ends parsing successfully as soon as it is read.
//  - An option given twice is an error unless it is `repeatable` or the parser's settings
//    allow repeats (then its handler runs each time, so the last value wins or values add up).
//  - Nothing is printed and nothing is thrown: every failure is a cli::Error value.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/result.h"

namespace diorama::cli {

enum class ErrorKind {
  UnknownOption,  // "--bogus"; the message suggests the nearest spelling when there is one
  MissingValue,   // "-o" at the end of the line
  UnexpectedValue,  // "--json=yes" on an option that takes none
  Repeated,       // an option that may appear once, twice
  BadValue,       // the option's handler refused the value (its message is kept)
  Positional,     // the positional handler refused an argument
};

struct Error {
  ErrorKind kind;
  std::string flag;     // the option as typed ("-o", "--output"), or the positional argument
  std::string message;  // one sentence for the person who typed it, without the program name
};

// The error as a tool prints it after its name: the message, prefixed with "FLAG: " when a
// handler refused the flag's value (handlers' messages do not repeat the flag).
std::string describe(const Error& e);

// What option and positional handlers return: Ok, or a sentence saying what was wrong.
using Status = diorama::Result<diorama::Ok, std::string>;
// Called with the option's value, or with "" for an option without one.
using Handler = std::function<Status(std::string_view value)>;

struct Option {
  // Every spelling, in the order --help shows them: {"-o", "--output"}. Long names start
  // with "--", short ones with a single '-'.
  std::vector<std::string> names = {};
  std::string value = {};    // the value's placeholder in --help ("PACK"); empty: takes no value
  std::string expects = {};  // what a missing value message asks for ("a file name"); "" = `value`
  std::string help = {};     // one paragraph; --help wraps it ('\n' forces a break)
  std::string group = {};    // the --help heading this option is listed under ("" = "options")
  bool repeatable = false;
  bool stops = false;   // parse() returns Ok as soon as this option is read
  Handler handler = {};
};

class Parser {
 public:
  struct Settings {
    bool allow_repeats = false;    // every option behaves as repeatable
    bool attached_values = false;  // a short option's value may follow it directly: -j4
    std::size_t help_width = 92;   // --help wraps at this column
    const char* noun = "option";   // "unknown option '--x'" (the player says "flag")
  };

  Parser() = default;
  explicit Parser(Settings settings) : settings_(settings) {}

  // Adds an option; its names must be new (a repeated name is a programming error the
  // parser's own tests catch: the first definition wins).
  Parser& add(Option option);
  // Called for each positional argument in order; without one, a positional is an error.
  Parser& positional(Handler handler);

  // `args` excludes the program name. `typed`, when given, receives each option read, as
  // typed ("-o" or "--output", without "=VALUE"), in order: what a rule between options names.
  diorama::Result<diorama::Ok, Error> parse(const std::vector<std::string>& args,
                                            std::vector<std::string>* typed = nullptr) const;
  // From main(): skips argv[0].
  diorama::Result<diorama::Ok, Error> parse(int argc, const char* const* argv) const;

  // The options part of --help: each group's heading, then one entry per option, in the
  // order they were added:  "  -o, --output PACK   the pack to write ...".
  std::string help() const;

  const std::vector<Option>& options() const { return options_; }

 private:
  const Option* find(std::string_view name) const;
  std::string suggest(std::string_view typed) const;

  Settings settings_;
  std::vector<Option> options_;
  Handler positional_;
};

// ---- handlers for the common cases -------------------------------------------------------

// Sets `target` to true (an option without a value).
Handler set_true(bool& target);
// Sets `target` to `value` (an option without a value).
template <class T>
Handler set_to(T& target, T value) {
  return [&target, value](std::string_view) -> Status {
    target = value;
    return diorama::Ok{};
  };
}
// Stores the value; an empty value is refused ("expected WHAT, got ''").
Handler store(std::string& target, std::string what = "a value");
// Parses the value with `parse` (a function returning Result<T, std::string>) into `target`.
template <class T, class Parse>
Handler store_parsed(T& target, Parse parse) {
  return [&target, parse](std::string_view text) -> Status {
    auto r = parse(text);
    if (!r) return r.error();
    target = std::move(*r);
    return diorama::Ok{};
  };
}

// ---- typed value parsers: the whole text or an error sentence ("expected ..., got 'x'") --

// A finite decimal: "2", "-1.5", ".5", "1e3". No '+', no spaces, no inf or nan, nothing out
// of double's range.
diorama::Result<double, std::string> parse_number(std::string_view text);
// parse_number, then min <= value <= max (either bound may be infinite), or min < value
// when `exclusive_min`.
diorama::Result<double, std::string> parse_number_in(std::string_view text, double min, double max,
                                                     bool exclusive_min = false);
// Decimal digits with an optional leading '-', min <= value <= max.
diorama::Result<std::int64_t, std::string> parse_int(std::string_view text, std::int64_t min, std::int64_t max);
// Decimal digits only (no sign), min <= value <= max.
diorama::Result<std::uint64_t, std::string> parse_unsigned(std::string_view text, std::uint64_t min,
                                                           std::uint64_t max);
// A byte count: digits with an optional binary suffix K, M, G, T (or KiB, MiB, GiB, TiB; any
// case; 1K = 1024): "512", "64M", "1GiB". Overflowing uint64 is an error.
diorama::Result<std::uint64_t, std::string> parse_size(std::string_view text);
// "WxH" (or "WXH") with each side an unsigned integer in [min, max].
diorama::Result<std::pair<std::uint64_t, std::uint64_t>, std::string> parse_wxh(std::string_view text,
                                                                               std::uint64_t min,
                                                                               std::uint64_t max);
// "X,Y,Z": three parse_number values.
diorama::Result<std::array<double, 3>, std::string> parse_xyz(std::string_view text);

// Edit distance (insert, delete, substitute: 1 each), for did-you-mean.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace diorama::cli
