// The schema and the compiler agree on every range. The test walks schemas/scene.schema.json,
// finds every place a number (or an array's length, or a string's length) can be written, and
// for each builds a scene with the value at each bound, just inside and just outside it (and
// -1, 0 and 1 where there is no bound, so that a check the compiler makes and the schema does
// not say is found too). Every scene goes through the compiler's front end (load_and_validate)
// and through an independent JSON Schema validator (Python's jsonschema, draft 7) run now; the
// two must accept and refuse the same values. The walk is generic: a key added to the schema is
// probed without changing this file.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "compiler/scene/scene_stages.h"
#include "test_util.h"

namespace diorama {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using testing::TempDir;

const fs::path kSchemaFile = fs::path(DIORAMA_SOURCE_DIR) / "schemas" / "scene.schema.json";
constexpr const char* kProbe = "@@PROBE@@";
constexpr const char* kPathFile = "probe.png";  // every generated path names this file

// What is defined by name elsewhere in the base scene, for the keys that refer to it.
// (An expression's `value` is a formula; "t" is the simplest one.)
const std::map<std::string, std::string> kNames = {
    {"model", "m"}, {"material", "mat"}, {"diffuse_texture", "t"}, {"parent", "p"}, {"to", "p"}, {"value", "t"}};

json base_scene() {
  return json::parse(R"({
    "models": {"m": {"primitive": {"type": "cube"}}},
    "textures": {"t": {"file": "probe.png"}},
    "materials": {"mat": {}},
    "entities": {"p": {"model": "m"}}
  })");
}

// One place a value is written: the scene with the value there, and what the schema says of it.
struct Site {
  json doc;                 // a schema-valid scene with a valid value at `at`
  json::json_pointer at;
  json schema;              // the value's own schema, $refs resolved
  std::string label;        // the schema path, for messages
};

class Walker {
 public:
  explicit Walker(json root) : root_(std::move(root)) {}

  std::vector<Site> sites() {
    json doc = base_scene();
    walk(root_, doc, json::json_pointer(), "#");
    return std::move(sites_);
  }

 private:
  json deref(json s) const {
    for (int hops = 0; hops < 16 && s.is_object() && s.contains("$ref"); ++hops) {
      const std::string ref = s["$ref"];
      const std::string prefix = "#/definitions/";
      if (ref.rfind(prefix, 0) != 0) break;
      json target = root_["definitions"][ref.substr(prefix.size())];
      for (auto& [k, v] : s.items()) {
        if (k != "$ref" && !target.contains(k)) target[k] = v;  // a description beside a $ref
      }
      s = target;
    }
    return s;
  }

  static json prop(const json& s, const std::string& k) {
    return s.contains("properties") && s["properties"].contains(k) ? s["properties"][k] : json::object();
  }

  static std::string type_of(const json& s) { return s.is_object() && s.contains("type") && s["type"].is_string() ? s["type"].get<std::string>() : ""; }

  // A small valid value for `schema`, written as the key `key` (for names) and the n-th item.
  json minimal(const json& schema_in, const std::string& key, int n) const {
    const json s = deref(schema_in);
    if (s.contains("oneOf")) {
      for (const json& b : s["oneOf"]) {
        const json branch = deref(b);
        if (!type_of(branch).empty()) return minimal(branch, key, n);
      }
    }
    const std::string type = type_of(s);
    if (s.contains("enum")) return s["enum"][0];
    if (type == "object") {
      json out = json::object();
      if (s.contains("required")) {
        for (const json& r : s["required"]) out[r.get<std::string>()] = minimal(prop(s, r), r, 0);
      }
      // oneOf branches that only require a key (a model's file or primitive): the first.
      if (s.contains("oneOf")) {
        bool any = false;
        for (const json& b : s["oneOf"]) {
          if (b.contains("required")) any = any || out.contains(b["required"][0].get<std::string>());
        }
        const json first = s["oneOf"][0];
        if (!any && first.contains("required") && type_of(first).empty()) {
          const std::string k = first["required"][0];
          out[k] = minimal(prop(s, k), k, 0);
        }
      }
      if (out.empty() && s.value("minProperties", 0) > 0) {
        const auto first = s["properties"].items().begin();
        out[first.key()] = minimal(first.value(), first.key(), 0);
      }
      std::vector<std::string> keys;
      for (const auto& [k, v] : out.items()) keys.push_back(k);
      for (const std::string& k : keys) satisfy_dependencies(s, out, k);
      return out;
    }
    if (type == "array") {
      json out = json::array();
      const int count = s.value("minItems", 0);
      for (int i = 0; i < count; ++i) out.push_back(minimal(s["items"], key, i));
      return out;
    }
    if (type == "number" || type == "integer") {
      double v = n + 1;
      if (s.contains("minimum")) v = std::max(v, s["minimum"].get<double>());
      if (s.contains("exclusiveMinimum")) v = std::max(v, s["exclusiveMinimum"].get<double>() + 1);
      return type == "integer" ? json(static_cast<long>(v)) : json(v);
    }
    if (type == "boolean") return false;
    if (type == "string") {
      if (kNames.count(key)) return kNames.at(key);
      if (s.contains("minLength")) return kPathFile;
      return "probe";
    }
    return nullptr;
  }

  // Keys that a key needs beside it (dependencies: a required key, or a type it needs).
  void satisfy_dependencies(const json& object_schema, json& object, const std::string& key) const {
    if (!object_schema.contains("dependencies") || !object_schema["dependencies"].contains(key)) return;
    const json dep = object_schema["dependencies"][key];
    const json required = dep.is_array() ? dep : dep.value("required", json::array());
    for (const json& r : required) {
      const std::string k = r;
      if (!object.contains(k)) object[k] = minimal(prop(object_schema, k), k, 0);
    }
    if (dep.is_object() && dep.contains("properties")) {
      for (const auto& [k, v] : dep["properties"].items()) {
        if (v.contains("enum")) object[k] = v["enum"][0];
      }
    }
  }

  void add_site(const json& s, const json& doc, const json::json_pointer& at, const std::string& label) {
    sites_.push_back({doc, at, s, label});
  }

  // `doc` holds a valid value for `schema_in` at `at`.
  void walk(const json& schema_in, const json& doc, const json::json_pointer& at, const std::string& label) {
    if (label.size() > 2000) return;  // the schema has no recursion; this only keeps us finite
    const json s = deref(schema_in);
    const std::string type = type_of(s);
    if (type == "number" || type == "integer") add_site(s, doc, at, label);
    if (type == "array" && (s.contains("minItems") || s.contains("maxItems"))) add_site(s, doc, at, label);
    if (type == "string" && (s.contains("minLength") || s.contains("maxLength"))) add_site(s, doc, at, label);
    if (s.contains("oneOf")) {
      for (std::size_t i = 0; i < s["oneOf"].size(); ++i) {
        const json branch = deref(s["oneOf"][i]);
        if (type_of(branch).empty()) continue;  // a condition on keys, walked with the properties
        json d = doc;
        d[at] = minimal(branch, at.empty() ? "" : at.back(), 0);
        walk(branch, d, at, label + "/oneOf/" + std::to_string(i));
      }
    }
    if (type == "object") {
      if (s.contains("properties")) walk_properties(s, s["properties"], doc, at, label + "/properties", json(), false);
      if (s.contains("then") && s["then"].contains("properties")) {
        walk_properties(s, s["then"]["properties"], doc, at, label + "/then/properties", s.value("if", json()), true);
      }
      if (s.contains("additionalProperties") && s["additionalProperties"].is_object()) {
        json d = doc;
        if (!d[at].contains("probe")) d[at]["probe"] = minimal(s["additionalProperties"], "probe", 0);
        walk(s["additionalProperties"], d, at / "probe", label + "/additionalProperties");
      }
    }
    if (type == "array" && s.contains("items")) {
      json d = doc;
      if (d[at].empty()) d[at].push_back(minimal(s["items"], "", 0));
      walk(s["items"], d, at / 0, label + "/items");
    }
  }

  void walk_properties(const json& object_schema, const json& properties, const json& doc, const json::json_pointer& at,
                       const std::string& label, const json& condition, bool conditional) {
    for (const auto& [k, v] : properties.items()) {
      json d = doc;
      json& object = d[at];
      // "exactly one of" mappings (a sky, an animator) and oneOf-by-key (a model's file or
      // primitive): the probed key replaces the others.
      if (object_schema.value("maxProperties", -1) == 1) object = json::object();
      if (object_schema.contains("oneOf")) {
        for (const json& b : object_schema["oneOf"]) {
          if (!b.contains("required") || !type_of(b).empty()) continue;
          const std::string other = b["required"][0];
          if (other != k && std::any_of(object_schema["oneOf"].begin(), object_schema["oneOf"].end(), [&](const json& c) {
                return c.contains("required") && c["required"][0] == k;
              })) {
            object.erase(other);
          }
        }
      }
      const json own = prop(object_schema, k).empty() ? v : prop(object_schema, k);
      if (!object.contains(k)) object[k] = minimal(own, k, 0);
      satisfy_dependencies(object_schema, object, k);
      // A conditional bound (if/then) holds when the keys the condition names have its values.
      if (condition.is_object() && condition.contains("properties")) {
        for (const auto& [ck, cv] : condition["properties"].items()) {
          if (cv.contains("const")) object[ck] = cv["const"];
        }
      }
      json merged = deref(own);
      if (conditional) {
        for (const auto& [ck, cv] : v.items()) merged[ck] = cv;  // then's bound on top of the key's own
      }
      walk(merged, d, at / k, label + "/" + k);
    }
  }

  json root_;
  std::vector<Site> sites_;
};

// A value to try at a site, as JSON text, and what it is.
struct Probe {
  std::string text;
  std::string what;  // "at minimum 0", "just outside exclusiveMaximum 180", ...
  bool inside;       // by the bound it was made from; unbounded probes are not judged here
  bool judged;
};

std::string number_text(double v, bool integer) {
  if (integer && std::trunc(v) == v) return std::to_string(static_cast<long long>(v));
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

// True when `v` is within every bound `s` gives under the names given (minimum, exclusive
// minimum, maximum, exclusive maximum): what the probe is expected to be, by the schema's text.
bool within(const json& s, double v, const char* min, const char* xmin, const char* max, const char* xmax) {
  if (min && s.contains(min) && !(v >= s[min].get<double>())) return false;
  if (xmin && s.contains(xmin) && !(v > s[xmin].get<double>())) return false;
  if (max && s.contains(max) && !(v <= s[max].get<double>())) return false;
  if (xmax && s.contains(xmax) && !(v < s[xmax].get<double>())) return false;
  return true;
}

std::vector<Probe> probes(const Site& site) {
  const json& s = site.schema;
  const std::string type = s.value("type", "");
  std::vector<Probe> out;
  auto push = [&](std::string text, std::string what, bool inside, bool judged) {
    for (const Probe& p : out) {
      if (p.text == text) return;  // at one bound and just inside another
    }
    out.push_back({std::move(text), std::move(what), inside, judged});
  };
  if (type == "number" || type == "integer") {
    const bool integer = type == "integer";
    const double d = integer ? 1.0 : 1.0 / 1024.0;  // exact in binary, and in a 32-bit float near the bounds
    bool bounded = false;
    for (const char* key : {"minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"}) {
      if (!s.contains(key)) continue;
      bounded = true;
      const double b = s[key].get<double>();
      const std::string name = std::string(key) + " " + number_text(b, integer);
      for (const auto& [v, what] : {std::pair{b, "at "}, std::pair{b - d, "below "}, std::pair{b + d, "above "}}) {
        push(number_text(v, integer), what + name,
             within(s, v, "minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"), true);
      }
    }
    if (!bounded) {
      for (const char* v : {"-1", "0", "1"}) push(v, std::string("unbounded ") + v, true, false);
    }
    if (integer) push("3.5", "not a whole number", false, true);
    return out;
  }
  if (type == "array") {
    const json items = site.doc[site.at].empty() ? json(1) : site.doc[site.at][0];
    auto array_of = [&](long n) {
      json a = json::array();
      for (long i = 0; i < n; ++i) {
        json item = items;
        if (item.is_number()) item = i + 1;                               // distinct, non-zero
        if (item.is_object() && item.contains("time")) item["time"] = i;  // keyframes in order
        a.push_back(item);
      }
      return a.dump();
    };
    for (const char* key : {"minItems", "maxItems"}) {
      if (!s.contains(key)) continue;
      const long b = s[key].get<long>();
      for (const auto& [n, what] : {std::pair{b, "at "}, std::pair{b - 1, "below "}, std::pair{b + 1, "above "}}) {
        if (n < 0) continue;
        push(array_of(n), what + std::string(key) + " " + std::to_string(b),
             within(s, static_cast<double>(n), "minItems", nullptr, "maxItems", nullptr), true);
      }
    }
    return out;
  }
  if (type == "string") {
    for (const char* key : {"minLength", "maxLength"}) {
      if (!s.contains(key)) continue;
      const long b = s[key].get<long>();
      for (const auto& [n, what] : {std::pair{b, "at "}, std::pair{b - 1, "below "}, std::pair{b + 1, "above "}}) {
        if (n < 0) continue;
        push(json(std::string(static_cast<std::size_t>(n), 'a')).dump(), what + std::string(key) + " " + std::to_string(b),
             within(s, static_cast<double>(n), "minLength", nullptr, "maxLength", nullptr), true);
      }
    }
  }
  return out;
}

struct Place {
  int line = 0;
  int column = 0;
};

// The line and column (bytes, as the compiler counts) of byte `offset` in `text`.
Place place_of(const std::string& text, std::size_t offset) {
  Place p{1, 1};
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

struct Case {
  std::string label;
  std::string what;
  std::string text;          // the scene
  Place value;               // where the probed value is
  std::optional<Place> array;  // the array it is an item of, if it is one
  bool inside = false;
  bool judged = false;
};

std::vector<Case> build_cases(const std::vector<Site>& sites) {
  std::vector<Case> cases;
  for (const Site& site : sites) {
    json doc = site.doc;
    doc[site.at] = kProbe;
    const std::string pattern = doc.dump(2);
    const std::string marker = std::string("\"") + kProbe + "\"";
    const std::size_t at = pattern.find(marker);
    if (at == std::string::npos) continue;
    std::optional<Place> array;
    if (!site.at.empty() && site.doc[site.at.parent_pointer()].is_array()) {
      int depth = 0;
      for (std::size_t i = at; i-- > 0;) {
        if (pattern[i] == ']') ++depth;
        if (pattern[i] == '[' && depth-- == 0) {
          array = place_of(pattern, i);
          break;
        }
      }
    }
    for (const Probe& p : probes(site)) {
      Case c;
      c.label = site.label;
      c.what = p.what;
      c.text = pattern.substr(0, at) + p.text + pattern.substr(at + marker.size());
      c.value = place_of(pattern, at);
      c.array = array;
      c.inside = p.inside;
      c.judged = p.judged;
      cases.push_back(std::move(c));
    }
  }
  return cases;
}

// Runs Python's jsonschema (draft 7) over the scenes; true for each one it accepts.
std::vector<bool> python_verdicts(const TempDir& tmp, std::size_t count, std::string& error) {
  const fs::path script = tmp.write("validate.py",
                                    "import json, sys\n"
                                    "from jsonschema import Draft7Validator\n"
                                    "schema = json.load(open(sys.argv[1]))\n"
                                    "Draft7Validator.check_schema(schema)\n"
                                    "v = Draft7Validator(schema)\n"
                                    "for i in range(int(sys.argv[3])):\n"
                                    "    doc = json.load(open('%s/case_%d.json' % (sys.argv[2], i)))\n"
                                    "    print('valid' if v.is_valid(doc) else 'invalid')\n");
  const std::string cmd = "'" DIORAMA_PYTHON3 "' '" + script.string() + "' '" + kSchemaFile.string() + "' '" + tmp.path().string() +
                          "' " + std::to_string(count) + " 2>'" + (tmp / "python.err").string() + "'";
  std::vector<bool> out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) {
    error = "cannot run " DIORAMA_PYTHON3;
    return out;
  }
  char line[64];
  while (std::fgets(line, sizeof line, p)) out.push_back(std::string(line) == "valid\n");
  const int status = ::pclose(p);
  if (status != 0 || out.size() != count) {
    const auto err = testing::read_bytes(tmp / "python.err");
    error = DIORAMA_PYTHON3 " with jsonschema failed (install python3-jsonschema: scripts/setup.sh): " +
            std::string(err.begin(), err.end());
  }
  return out;
}

TEST(SchemaRanges, CompilerAndJsonSchemaAgreeAtEveryBound) {
  std::ifstream in(kSchemaFile);
  ASSERT_TRUE(in) << kSchemaFile;
  const json schema = json::parse(in);
  const std::vector<Site> sites = Walker(schema).sites();
  const std::vector<Case> cases = build_cases(sites);

  // The walk must find the ranges this test was written with, and every bound in the schema.
  std::size_t bounded = 0;
  std::string labels;
  for (const Case& c : cases) {
    if (c.judged) ++bounded;
    labels += c.label + " ";
  }
  for (const char* known : {"cameras/additionalProperties/properties/fov", "scene/properties/duration",
                            "primitive/properties/segments", "primitive/then/properties/rings", "ambient/properties/top/items",
                            "path/properties/keys", "materials/additionalProperties/properties/reflectivity"}) {
    EXPECT_NE(labels.find(known), std::string::npos) << "the walk did not reach " << known;
  }
  const std::string schema_text = schema.dump();
  std::size_t bounds_in_schema = 0;
  for (const char* key : {"\"minimum\"", "\"exclusiveMinimum\"", "\"maximum\"", "\"exclusiveMaximum\"", "\"minLength\"",
                          "\"maxLength\""}) {
    for (std::size_t at = schema_text.find(key); at != std::string::npos; at = schema_text.find(key, at + 1)) ++bounds_in_schema;
  }
  EXPECT_GE(bounded, 3 * bounds_in_schema) << "some bound in the schema was not probed";

  const TempDir tmp;
  tmp.write(kPathFile, "");
  tmp.write("a", "");   // paths of length 1 and 2, for minLength probes
  tmp.write("aa", "");
  for (std::size_t i = 0; i < cases.size(); ++i) tmp.write("case_" + std::to_string(i) + ".json", cases[i].text);
  std::string error;
  const std::vector<bool> schema_ok = python_verdicts(tmp, cases.size(), error);
  ASSERT_TRUE(error.empty()) << error;

  std::size_t disagreements = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const fs::path file = tmp / ("case_" + std::to_string(i) + ".json");
    Diagnostics diags;
    (void)load_and_validate(file, {}, diags);
    // The compiler refuses the value when it reports an error where the value is (or at the
    // array holding it: a colour is judged whole). Errors elsewhere are about other things (a
    // torus's radii, near < far) that the schema does not claim to check. So are names that
    // resolve to nothing (a probe string as a camera name) and formulas that do not parse (a
    // probe string as an expression): the schema checks neither.
    bool compiler_ok = true;
    std::string said;
    for (const Diagnostic& d : diags.items()) {
      if (d.severity != Severity::Error) continue;
      if (d.code == Code::UnknownReference || d.code == Code::ExpressionSyntax || d.code == Code::ExpressionLimit ||
          d.code == Code::ExpressionConstant) {
        said += "    (not a range) " + format(d) + "\n";
        continue;
      }
      const bool here = (d.loc.line == c.value.line && d.loc.column == c.value.column) ||
                        (c.array && d.loc.line == c.array->line && d.loc.column == c.array->column);
      if (here) compiler_ok = false;
      said += "    " + format(d) + "\n";
    }
    if (c.judged && c.inside) {
      EXPECT_TRUE(schema_ok[i]) << c.label << " " << c.what << ": the test built a scene the schema refuses\n" << c.text;
    }
    if (c.judged && !c.inside) {
      EXPECT_FALSE(schema_ok[i]) << c.label << " " << c.what << ": the schema accepts it";
    }
    if (compiler_ok != schema_ok[i]) {
      ++disagreements;
      ADD_FAILURE() << c.label << " " << c.what << ": the schema " << (schema_ok[i] ? "accepts" : "refuses")
                    << " it, the compiler " << (compiler_ok ? "accepts" : "refuses") << " it (value at "
                    << c.value.line << ":" << c.value.column << ")\n"
                    << said << c.text;
    }
  }
  EXPECT_EQ(disagreements, 0u) << "of " << cases.size() << " cases";
  std::printf("probed %zu values at %zu places (%zu against bounds)\n", cases.size(), sites.size(), bounded);
}

}  // namespace
}  // namespace diorama
