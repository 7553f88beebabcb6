// common/cli.h: the one flag parser of the three programs, its --help text and its typed
// value parsers.
#include <gtest/gtest.h>

#include <limits>

#include "common/cli.h"

namespace diorama::cli {
namespace {

struct Flags {
  std::string output;
  bool json = false;
  bool help = false;
  std::uint64_t size = 0;
  std::vector<std::string> includes;
  std::vector<std::string> inputs;
  unsigned jobs = 0;
  std::string depfile;
  bool md = false;
};

Parser make(Flags& f, Parser::Settings settings = {}) {
  Parser p(settings);
  p.add({.names = {"-o", "--output"}, .value = "PACK", .expects = "a file name", .help = "the pack to write",
         .handler = store(f.output, "a file name")});
  p.add({.names = {"--json"}, .help = "print JSON", .handler = set_true(f.json)});
  p.add({.names = {"--cache-max-size"}, .value = "SIZE", .help = "the cap", .group = "cache",
         .handler = store_parsed(f.size, parse_size)});
  p.add({.names = {"-I", "--include"}, .value = "DIR", .help = "a folder to search", .repeatable = true,
         .handler = [&f](std::string_view v) -> Status {
           f.includes.emplace_back(v);
           return Ok{};
         }});
  p.add({.names = {"-j", "--jobs"}, .value = "N", .help = "threads",
         .handler = [&f](std::string_view v) -> Status {
           auto n = parse_unsigned(v, 0, 64);
           if (!n) return n.error();
           f.jobs = static_cast<unsigned>(*n);
           return Ok{};
         }});
  p.add({.names = {"-MD"}, .help = "depfile", .handler = set_true(f.md)});
  p.add({.names = {"-MF"}, .value = "FILE", .help = "depfile name", .handler = store(f.depfile)});
  p.add({.names = {"-h", "--help"}, .help = "print this help", .stops = true, .handler = set_true(f.help)});
  p.positional([&f](std::string_view v) -> Status {
    f.inputs.emplace_back(v);
    return Ok{};
  });
  return p;
}

TEST(CliParser, ValuesInEverySpelling) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"-o", "a.pack"}, {"--output", "a.pack"}, {"--output=a.pack"}}) {
    Flags f;
    ASSERT_TRUE(make(f).parse(args)) << args[0];
    EXPECT_EQ(f.output, "a.pack") << args[0];
  }
}

TEST(CliParser, ValueMayStartWithDashAndEqualsMayBeEmpty) {
  Flags f;
  const auto r = make(f).parse({"-o", "-x.pack", "--json"});
  ASSERT_TRUE(r);
  EXPECT_EQ(f.output, "-x.pack");
  EXPECT_TRUE(f.json);
  Flags g;
  const auto e = make(g).parse({"--output="});
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().kind, ErrorKind::BadValue);
  EXPECT_EQ(e.error().message, "expected a file name, got ''");
}

TEST(CliParser, PositionalsAndDoubleDash) {
  Flags f;
  ASSERT_TRUE(make(f).parse({"scene.yaml", "-", "--", "--json", "-o"}));
  EXPECT_EQ(f.inputs, (std::vector<std::string>{"scene.yaml", "-", "--json", "-o"}));
  EXPECT_FALSE(f.json);
  EXPECT_TRUE(f.output.empty());
}

TEST(CliParser, UnknownOptionSuggestsTheNearestName) {
  Flags f;
  auto r = make(f).parse({"--jsno"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::UnknownOption);
  EXPECT_EQ(r.error().flag, "--jsno");
  EXPECT_EQ(r.error().message, "unknown option '--jsno'; did you mean '--json'?");
  // --flag=VALUE: the suggestion is for the name part.
  r = make(f).parse({"--outptu=x"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().flag, "--outptu");
  EXPECT_NE(r.error().message.find("did you mean '--output'?"), std::string::npos) << r.error().message;
  // Nothing near: no suggestion.
  r = make(f).parse({"--zzzzzzzzzz"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "unknown option '--zzzzzzzzzz'");
}

TEST(CliParser, MissingValueNamesWhatIsExpected) {
  Flags f;
  auto r = make(f).parse({"-o"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::MissingValue);
  EXPECT_EQ(r.error().message, "expected a file name after -o, got nothing");
  r = make(f).parse({"--cache-max-size"});  // no `expects`: the placeholder
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "expected SIZE after --cache-max-size, got nothing");
}

TEST(CliParser, BooleanTakesNoValue) {
  Flags f;
  const auto r = make(f).parse({"--json=yes"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::UnexpectedValue);
  EXPECT_EQ(r.error().message, "--json takes no value, got 'yes'");
  EXPECT_FALSE(f.json);
}

TEST(CliParser, RepeatsAreRefusedUnlessAllowed) {
  Flags f;
  auto r = make(f).parse({"-o", "a", "--output", "b"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::Repeated);
  EXPECT_EQ(r.error().flag, "--output");
  EXPECT_EQ(r.error().message, "--output was given more than once");
  Flags g;
  ASSERT_TRUE(make(g).parse({"-I", "a", "--include=b", "-I", "c"}));  // repeatable
  EXPECT_EQ(g.includes, (std::vector<std::string>{"a", "b", "c"}));
  Flags h;
  ASSERT_TRUE(make(h, {.allow_repeats = true}).parse({"-o", "a", "-o", "b"}));
  EXPECT_EQ(h.output, "b");  // the last wins
}

TEST(CliParser, StopOptionEndsParsingButEarlierErrorsCount) {
  Flags f;
  ASSERT_TRUE(make(f).parse({"--help", "--bogus"}));
  EXPECT_TRUE(f.help);
  Flags g;
  const auto r = make(g).parse({"--bogus", "--help"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::UnknownOption);
}

TEST(CliParser, BadValueKeepsTheHandlersMessage) {
  Flags f;
  const auto r = make(f).parse({"--jobs", "65"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::BadValue);
  EXPECT_EQ(r.error().flag, "--jobs");
  EXPECT_EQ(r.error().message, "expected a whole number from 0 to 64, got '65'");
  EXPECT_EQ(describe(r.error()), "--jobs: expected a whole number from 0 to 64, got '65'");
}

TEST(CliParser, AttachedShortValuesOnlyWhenAsked) {
  Flags f;
  ASSERT_TRUE(make(f, {.attached_values = true}).parse({"-j4", "-MFdeps.d", "-MD"}));
  EXPECT_EQ(f.jobs, 4u);
  EXPECT_EQ(f.depfile, "deps.d");
  EXPECT_TRUE(f.md);
  Flags g;
  const auto r = make(g).parse({"-j4"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::UnknownOption);
}

TEST(CliParser, PositionalWithoutHandlerIsAnError) {
  Parser p;
  const auto r = p.parse({"x"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::Positional);
  EXPECT_EQ(r.error().flag, "x");
}

TEST(CliParser, ArgvSkipsTheProgramName) {
  Flags f;
  const char* argv[] = {"prog", "--json", "in.yaml"};
  ASSERT_TRUE(make(f).parse(3, argv));
  EXPECT_TRUE(f.json);
  EXPECT_EQ(f.inputs, std::vector<std::string>{"in.yaml"});
}

TEST(CliParser, HelpListsEveryOptionByGroupAndWraps) {
  Flags f;
  Parser p({.help_width = 40});
  p.add({.names = {"-o", "--output"}, .value = "PACK",
         .help = "the pack to write, a long sentence that must wrap", .handler = store(f.output)});
  p.add({.names = {"--cache-max-size"}, .value = "SIZE", .help = "the cap", .group = "cache",
         .handler = store_parsed(f.size, parse_size)});
  p.add({.names = {"--json"}, .help = "print JSON", .handler = set_true(f.json)});
  EXPECT_EQ(p.help(),
            "options:\n"
            "  -o, --output PACK   the pack to write,\n"  // 40 columns: no line is longer
            "                      a long sentence\n"
            "                      that must wrap\n"
            "  --json              print JSON\n"
            "\n"
            "cache:\n"
            "  --cache-max-size SIZE\n"
            "                      the cap\n");
}

TEST(CliParser, ANameIsDefinedOnce) {
  Flags f;
  Parser p;
  p.add({.names = {"--json"}, .help = "first", .handler = set_true(f.json)});
  p.add({.names = {"-j", "--json"}, .help = "second", .handler = set_true(f.help)});
  EXPECT_EQ(p.options().size(), 1u);
  ASSERT_TRUE(p.parse({"--json"}));
  EXPECT_TRUE(f.json);
  EXPECT_FALSE(f.help);
}

TEST(CliValues, Numbers) {
  EXPECT_EQ(*parse_number("1.5"), 1.5);
  EXPECT_EQ(*parse_number("-2"), -2.0);
  EXPECT_EQ(*parse_number(".5"), 0.5);
  EXPECT_EQ(*parse_number("1e3"), 1000.0);
  for (const char* bad : {"", "+1", " 1", "1 ", "inf", "nan", "-inf", "1e999", "x", "1.5x", "-"})
    EXPECT_FALSE(parse_number(bad)) << bad;
  EXPECT_EQ(parse_number("x").error(), "expected a number such as 1.5, got 'x'");
  EXPECT_TRUE(parse_number_in("0.1", 0.0, 1.0, true));
  EXPECT_FALSE(parse_number_in("0", 0.0, 1.0, true));
  EXPECT_TRUE(parse_number_in("0", 0.0, 1.0));
  EXPECT_FALSE(parse_number_in("1.5", 0.0, 1.0));
  EXPECT_EQ(parse_number_in("0", 0.0, std::numeric_limits<double>::infinity(), true).error(),
            "expected a number greater than 0, got '0'");
}

TEST(CliValues, Integers) {
  EXPECT_EQ(*parse_int("-3", -5, 5), -3);
  EXPECT_FALSE(parse_int("6", -5, 5));
  EXPECT_FALSE(parse_int("+1", -5, 5));
  EXPECT_FALSE(parse_int("1.0", -5, 5));
  EXPECT_FALSE(parse_int("99999999999999999999", std::numeric_limits<std::int64_t>::min(),
                         std::numeric_limits<std::int64_t>::max()));
  EXPECT_EQ(*parse_unsigned("16", 1, 16), 16u);
  EXPECT_FALSE(parse_unsigned("0", 1, 16));
  EXPECT_FALSE(parse_unsigned("-1", 0, 16));
  EXPECT_FALSE(parse_unsigned("", 0, 16));
  EXPECT_EQ(*parse_unsigned("18446744073709551615", 0, std::numeric_limits<std::uint64_t>::max()),
            std::numeric_limits<std::uint64_t>::max());
  EXPECT_FALSE(parse_unsigned("18446744073709551616", 0, std::numeric_limits<std::uint64_t>::max()));
}

TEST(CliValues, Sizes) {
  EXPECT_EQ(*parse_size("512"), 512u);
  EXPECT_EQ(*parse_size("512B"), 512u);
  EXPECT_EQ(*parse_size("4K"), 4096u);
  EXPECT_EQ(*parse_size("4k"), 4096u);
  EXPECT_EQ(*parse_size("4KiB"), 4096u);
  EXPECT_EQ(*parse_size("64M"), 64ull << 20);
  EXPECT_EQ(*parse_size("64MiB"), 64ull << 20);
  EXPECT_EQ(*parse_size("1G"), 1ull << 30);
  EXPECT_EQ(*parse_size("1gib"), 1ull << 30);
  EXPECT_EQ(*parse_size("2T"), 2ull << 40);
  EXPECT_EQ(*parse_size("0"), 0u);
  for (const char* bad : {"", "G", "1.5G", "1 G", "-1", "1Q", "1GB2", "1KB", "16777216T"})
    EXPECT_FALSE(parse_size(bad)) << bad;
  EXPECT_EQ(*parse_size("16777215T"), 16777215ull << 40);
}

TEST(CliValues, WidthByHeightAndTriples) {
  const auto s = parse_wxh("1280x720", 1, 16384);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->first, 1280u);
  EXPECT_EQ(s->second, 720u);
  EXPECT_TRUE(parse_wxh("1X1", 1, 16384));
  for (const char* bad : {"1280", "x720", "1280x", "0x720", "16385x1", "12 80x720", "-1x5", "1x2x3"})
    EXPECT_FALSE(parse_wxh(bad, 1, 16384)) << bad;
  EXPECT_EQ(parse_wxh("0x720", 1, 16384).error(), "expected a width and a height from 1 to 16384, got '0x720'");
  const auto v = parse_xyz("-1,-0.5,2");
  ASSERT_TRUE(v);
  EXPECT_EQ((*v)[0], -1.0);
  EXPECT_EQ((*v)[1], -0.5);
  EXPECT_EQ((*v)[2], 2.0);
  for (const char* bad : {"1,2", "1,2,3,4", "1,,3", "a,b,c", "1,2,inf", ""}) EXPECT_FALSE(parse_xyz(bad)) << bad;
}

TEST(CliValues, EditDistance) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("--json", "--json"), 0u);
  EXPECT_EQ(edit_distance("--jsno", "--json"), 2u);
  EXPECT_EQ(edit_distance("--jso", "--json"), 1u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
}

}  // namespace
}  // namespace diorama::cli
