// --diagnostics-format json and sarif (compiler/base/diagnostic_format.h): GCC's JSON shape and
// what SARIF 2.1.0 requires of a log, checked property by property (Debian packages no SARIF
// schema for valijson to check against).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "compiler/base/diagnostic_format.h"

namespace diorama {
namespace {

using nlohmann::json;

Diagnostics sample() {
  Diagnostics d;
  d.error(Code::DuplicateName, {"scenes/a b.yaml", 7, 3}, "entity 'x' is defined twice");
  d.note({"scenes/a b.yaml", 4, 3}, "first defined here");
  d.warning(Code::ZeroScale, {"/abs/s.yaml", 9, 0}, "scale has a zero");
  d.error(Code::FileRead, {"tex.png", 0, 0}, "cannot read");
  d.error(Code::DuplicateName, {"", 0, 0}, "no place");
  return d;
}

TEST(DiagnosticFormat, ParsesTheThreeNames) {
  EXPECT_EQ(parse_diagnostics_format("text"), DiagnosticsFormat::Text);
  EXPECT_EQ(parse_diagnostics_format("json"), DiagnosticsFormat::Json);
  EXPECT_EQ(parse_diagnostics_format("sarif"), DiagnosticsFormat::Sarif);
  EXPECT_FALSE(parse_diagnostics_format("JSON"));
  EXPECT_FALSE(parse_diagnostics_format(""));
}

TEST(DiagnosticFormat, JsonIsGccsShapeWithNotesAsChildren) {
  const json j = json::parse(format_json(sample().items()));
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 4u);  // the note is a child of the error before it
  const json& e = j[0];
  EXPECT_EQ(e["kind"], "error");
  EXPECT_EQ(e["message"], "entity 'x' is defined twice");
  EXPECT_EQ(e["code"], "E0105");
  EXPECT_EQ(e["column-origin"], 1);
  ASSERT_EQ(e["locations"].size(), 1u);
  EXPECT_EQ(e["locations"][0]["caret"], (json{{"file", "scenes/a b.yaml"}, {"line", 7}, {"column", 3}}));
  ASSERT_EQ(e["children"].size(), 1u);
  EXPECT_EQ(e["children"][0]["kind"], "note");
  EXPECT_EQ(e["children"][0]["message"], "first defined here");
  EXPECT_EQ(e["children"][0]["locations"][0]["caret"]["line"], 4);
  EXPECT_EQ(j[1]["kind"], "warning");
  EXPECT_EQ(j[1]["code"], "W0121");
  EXPECT_EQ(j[1]["locations"][0]["caret"], (json{{"file", "/abs/s.yaml"}, {"line", 9}}));  // column unknown
  EXPECT_EQ(j[2]["locations"][0]["caret"], (json{{"file", "tex.png"}}));                  // line unknown
  EXPECT_TRUE(j[3]["locations"].empty());
}

TEST(DiagnosticFormat, JsonOfNothingIsAnEmptyArrayAndALoneNoteStandsAlone) {
  EXPECT_EQ(json::parse(format_json({})), json::array());
  Diagnostics d;
  d.note({"a.yaml", 1, 1}, "alone");
  const json j = json::parse(format_json(d.items()));
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["kind"], "note");
}

TEST(DiagnosticFormat, BytesThatAreNotUtf8DoNotBreakTheJson) {
  Diagnostics d;
  d.error(Code::FileRead, {"bad\xff.png", 0, 0}, "cannot read 'bad\xff.png'");
  const json j = json::parse(format_json(d.items()));
  EXPECT_EQ(j[0]["locations"][0]["caret"]["file"], "bad\xEF\xBF\xBD.png");
  EXPECT_NO_THROW(json::parse(format_sarif(d.items(), {"t", "1", {}})));
}

TEST(DiagnosticFormat, PathUriPercentEncodes) {
  EXPECT_EQ(path_uri("scenes/a b.yaml"), "scenes/a%20b.yaml");
  EXPECT_EQ(path_uri("/x/a#b%c?.png"), "file:///x/a%23b%25c%3F.png");
  EXPECT_EQ(path_uri("d/\xc3\xa9.png"), "d/%C3%A9.png");
  EXPECT_EQ(path_uri("a_b-c.d~e"), "a_b-c.d~e");
}

// SARIF 2.1.0 (OASIS), section 3: the properties a log, run, tool, toolComponent,
// reportingDescriptor, result, message, location, artifactLocation and region require, and
// the values they may take.
TEST(DiagnosticFormat, SarifHasWhatTheSpecificationRequires) {
  const json log = json::parse(format_sarif(sample().items(), {"diorama-compile", "0.1.0", "/work/proj"}));
  EXPECT_EQ(log["version"], "2.1.0");  // 3.13.2: required, exactly "2.1.0"
  ASSERT_TRUE(log["$schema"].is_string());
  EXPECT_NE(log["$schema"].get<std::string>().find("sarif-schema-2.1.0"), std::string::npos);
  ASSERT_TRUE(log["runs"].is_array());  // 3.13.4: required
  ASSERT_EQ(log["runs"].size(), 1u);
  const json& run = log["runs"][0];
  const json& driver = run["tool"]["driver"];  // 3.14.6, 3.18.2: required
  EXPECT_EQ(driver["name"], "diorama-compile");  // 3.19.8: required
  EXPECT_EQ(driver["version"], "0.1.0");
  const json& rules = driver["rules"];
  ASSERT_TRUE(rules.is_array());
  std::vector<std::string> ids;
  for (const json& r : rules) {
    ASSERT_TRUE(r["id"].is_string());  // 3.49.3: required
    ids.push_back(r["id"]);
    EXPECT_FALSE(r["shortDescription"]["text"].get<std::string>().empty());  // 3.11.8: message needs text or id
    const std::string level = r["defaultConfiguration"]["level"];
    EXPECT_TRUE(level == "error" || level == "warning") << level;
  }
  EXPECT_EQ(ids, (std::vector<std::string>{"E0105", "W0121", "E0205"}));  // each code once, in order of use
  EXPECT_EQ(rules[1]["defaultConfiguration"]["level"], "warning");
  EXPECT_EQ(run["originalUriBaseIds"]["SRCROOT"]["uri"], "file:///work/proj/");  // 3.14.14: ends in '/'

  const json& results = run["results"];
  ASSERT_EQ(results.size(), 4u);  // notes are not results
  for (const json& r : results) {
    ASSERT_TRUE(r["message"]["text"].is_string());  // 3.27.11: required
    const std::string level = r["level"];             // 3.27.10: none, note, warning, error
    EXPECT_TRUE(level == "error" || level == "warning" || level == "note" || level == "none");
    ASSERT_TRUE(r["ruleIndex"].is_number_unsigned());
    EXPECT_EQ(rules[r["ruleIndex"].get<std::size_t>()]["id"], r["ruleId"]);
    for (const json& loc : r["locations"]) {
      const json& physical = loc["physicalLocation"];
      ASSERT_TRUE(physical["artifactLocation"]["uri"].is_string());  // 3.29.2: artifactLocation or address
      if (physical.contains("region")) {
        EXPECT_GE(physical["region"]["startLine"].get<int>(), 1);  // 3.30.5: >= 1
        if (physical["region"].contains("startColumn")) {
          EXPECT_GE(physical["region"]["startColumn"].get<int>(), 1);
        }
      }
    }
  }
  const json& first = results[0];
  EXPECT_EQ(first["ruleId"], "E0105");
  EXPECT_EQ(first["level"], "error");
  const json& where = first["locations"][0]["physicalLocation"];
  EXPECT_EQ(where["artifactLocation"]["uri"], "scenes/a%20b.yaml");
  EXPECT_EQ(where["artifactLocation"]["uriBaseId"], "SRCROOT");
  EXPECT_EQ(where["region"], (json{{"startLine", 7}, {"startColumn", 3}}));
  ASSERT_EQ(first["relatedLocations"].size(), 1u);
  EXPECT_EQ(first["relatedLocations"][0]["message"]["text"], "first defined here");
  EXPECT_EQ(first["relatedLocations"][0]["physicalLocation"]["region"]["startLine"], 4);
  const json& abs = results[1]["locations"][0]["physicalLocation"];
  EXPECT_EQ(abs["artifactLocation"]["uri"], "file:///abs/s.yaml");
  EXPECT_FALSE(abs["artifactLocation"].contains("uriBaseId"));
  EXPECT_EQ(abs["region"], (json{{"startLine", 9}}));
  EXPECT_FALSE(results[2]["locations"][0]["physicalLocation"].contains("region"));
  EXPECT_TRUE(results[3]["locations"].empty());
}

TEST(DiagnosticFormat, SarifOfACleanRunHasEmptyResults) {
  const json log = json::parse(format_sarif({}, {"diorama-compile", "1", {}}));
  EXPECT_EQ(log["runs"][0]["results"], json::array());
  EXPECT_EQ(log["runs"][0]["tool"]["driver"]["rules"], json::array());
  EXPECT_FALSE(log["runs"][0].contains("originalUriBaseIds"));
}

}  // namespace
}  // namespace diorama
