// The schema stage: the scene tree against schemas/scene.schema.json, with every violation
// explained in the author's terms at the offending node.
//
// valijson does the validating, reading the tree through the adapter of
// yaml_valijson_adapter.h, which types plain scalars the way parse_scene reads them. valijson's
// messages are generic ("Value type not permitted by 'type' constraint."), so each error is
// re-explained from the schema itself, found by walking it along the error's path.
#include <algorithm>
#include <charconv>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include "compiler/scene/scene_stages.h"
#include "compiler/scene/yaml_scalar.h"
#include "compiler/scene/yaml_valijson_adapter.h"
#include "scene_schema_text.h"

#if !VALIJSON_USE_EXCEPTIONS
#error "valijson must report errors by exception (VALIJSON_USE_EXCEPTIONS=1), not by abort()"
#endif

namespace diorama {
namespace {

using yaml_valijson::Kind;
using yaml_valijson::kind_of;
using yaml_valijson::SceneAdapter;

// ---------------------------------------------------------------------------------------------
// Walking the schema alongside the document.

// "No such node": an undefined handle.
yaml::Node absent() { return yaml::Node(); }

yaml::Node member(const yaml::Node& map, std::string_view key) {
  if (!map.IsMap()) return absent();
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (it->first.Scalar() == key) return it->second;
  }
  return absent();
}

std::vector<std::string> strings(const yaml::Node& seq) {
  std::vector<std::string> out;
  if (seq.IsSequence()) {
    for (const yaml::Node& item : seq) out.push_back(item.Scalar());
  }
  return out;
}

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

struct Step {
  std::string key;  // a mapping key, or empty with index >= 0
  long index = -1;
};

std::string label(const std::vector<Step>& path) {
  if (path.empty()) return "top level";
  std::string out;
  for (const Step& s : path) {
    if (s.index >= 0) {
      out += '[' + std::to_string(s.index) + ']';
    } else {
      if (!out.empty()) out += '.';
      out += key_in_path(s.key);
    }
  }
  return out;
}

// "in entity 'ball'": how an author names the mapping holding a key.
std::string where(const std::vector<Step>& path) {
  static constexpr std::pair<std::string_view, std::string_view> kCollections[] = {
      {"cameras", "camera"},    {"lights", "light"},       {"models", "model"},
      {"textures", "texture"},  {"materials", "material"}, {"entities", "entity"}};
  if (path.empty()) return "at the top level";
  if (path.size() == 2 && path[1].index < 0) {
    for (const auto& [plural, singular] : kCollections) {
      if (path[0].key == plural) return "in " + std::string(singular) + " '" + path[1].key + "'";
    }
  }
  return "in " + label(path);
}

std::string quoted_list(const std::vector<std::string>& names, std::string_view last_joiner) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? std::string(last_joiner) : ", ";
    out += "'" + names[i] + "'";
  }
  return out;
}

std::string plain_list(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string found(const yaml::Node& n) {
  switch (kind_of(n)) {
    case Kind::Null: return "nothing";
    case Kind::Bool: return "a boolean";
    case Kind::Integer:
    case Kind::Float: return "a number";
    case Kind::String: return "a string";
    case Kind::Map: return "a mapping";
    case Kind::Sequence:
      if (n.size() == 0) return "an empty array";
      return "an array of " + std::to_string(n.size()) + (n.size() == 1 ? " item" : " items");
  }
  return "a value";
}

class SchemaNav {
 public:
  explicit SchemaNav(std::shared_ptr<const yaml::Tree> tree) : tree_(std::move(tree)), root_(tree_->root) {}
  const yaml::Node& root() const { return root_; }

  // Follows local references ("#/definitions/name"); the schema is ours, so no other kind.
  yaml::Node deref(yaml::Node s) const {
    for (int hops = 0; hops < 16 && s.IsMap(); ++hops) {
      const yaml::Node ref = member(s, "$ref");
      if (!ref.IsScalar()) break;
      const std::string_view prefix = "#/definitions/";
      if (ref.Scalar().rfind(prefix, 0) != 0) break;
      s.reset(member(member(root_, "definitions"), ref.Scalar().substr(prefix.size())));
    }
    return s;
  }

  // The oneOf branch whose type is the node's; every oneOf in the schema is of that shape or
  // only about which keys are present (no "type" in the branches), where nothing is chosen.
  yaml::Node choose(const yaml::Node& schema, const yaml::Node& node) const {
    const yaml::Node s = deref(schema);
    for (const yaml::Node& branch : member(s, "oneOf")) {
      const yaml::Node b = deref(branch);
      if (type_matches(member(b, "type"), node)) return b;
    }
    return s;
  }

  // True when the schema's oneOf branches are told apart by type and none takes this node.
  bool no_branch_takes(const yaml::Node& schema, const yaml::Node& node) const {
    const yaml::Node one_of = member(schema, "oneOf");
    if (!one_of.IsSequence()) return false;
    for (const yaml::Node& branch : one_of) {
      const yaml::Node b = deref(branch);
      if (!member(b, "type").IsDefined() || type_matches(member(b, "type"), node)) return false;
    }
    return true;
  }

  yaml::Node child(const yaml::Node& schema, const yaml::Node& node, const Step& step) const {
    return child_of_chosen(choose(schema, node), step);
  }

  // As child(), given the parent's schema already passed through choose().
  static yaml::Node child_of_chosen(const yaml::Node& s, const Step& step) {
    if (step.index >= 0) return member(s, "items");
    const yaml::Node p = member(member(s, "properties"), step.key);
    if (p.IsDefined()) return p;
    const yaml::Node extra = member(s, "additionalProperties");
    return extra.IsMap() ? extra : absent();
  }

  // Named collections (cameras, entities, ...) take any key; E0105 handles duplicates there.
  static bool is_collection(const yaml::Node& s) { return member(s, "additionalProperties").IsMap(); }

  std::string expected(const yaml::Node& schema) const {
    const yaml::Node s = deref(schema);
    // The root's title names the format, not a kind of value.
    if (member(s, "title").IsScalar() && !s.is(root_)) return member(s, "title").Scalar();
    if (member(s, "enum").IsSequence()) return "one of " + plain_list(strings(member(s, "enum")));
    const std::string type = member(s, "type").Scalar();
    if (type == "number") return "a number";
    if (type == "integer") return "a whole number";
    if (type == "string") return "a string";
    if (type == "boolean") return "true or false";
    if (type == "object") return "a mapping";
    if (type == "array") return "an array";
    std::vector<std::string> options;
    for (const yaml::Node& branch : member(s, "oneOf")) options.push_back(expected(branch));
    if (!options.empty()) return plain_list(options);
    return "something else";
  }

 private:
  static bool type_matches(const yaml::Node& type, const yaml::Node& node) {
    if (!type.IsScalar()) return false;
    const std::string& t = type.Scalar();
    const Kind k = kind_of(node);
    if (t == "object") return k == Kind::Map;
    if (t == "array") return k == Kind::Sequence;
    if (t == "number") return k == Kind::Integer || k == Kind::Float;
    if (t == "integer") return k == Kind::Integer;
    if (t == "string") return k == Kind::String;
    if (t == "boolean") return k == Kind::Bool;
    return t == "null" && k == Kind::Null;
  }

  std::shared_ptr<const yaml::Tree> tree_;
  yaml::Node root_;
};

// ---------------------------------------------------------------------------------------------
// Explaining errors.

struct Pending {
  SourceLoc loc;
  std::string message;
  std::optional<std::pair<SourceLoc, std::string>> note;
  // E0102 for shape; E0109 for a value out of the schema's range, which leaves the tree usable.
  Code code = Code::SceneSchema;
};

struct Located {
  yaml::Node node = absent();
  yaml::Node key = absent();  // the key naming `node` in its mapping, when it has one
  yaml::Node schema = absent();
  std::vector<Step> path;
  bool ok = false;
};

class Explainer {
 public:
  Explainer(const SceneSource& source, const SchemaNav& nav) : source_(source), nav_(nav) {}

  // Beyond this many problems the first ones are what the author needs; explaining each
  // costs a walk from the root, so millions of them (a huge array of strings) would not end.
  static constexpr std::size_t kMaxPending = 100;

  std::vector<Pending>& pending() { return pending_; }
  bool full() const { return pending_.size() >= kMaxPending; }

  SourceLoc loc_of(const yaml::Node& n) const { return mark_loc(source_.path, n.Mark()); }
  // An empty value's mark is wherever the parser found out it was empty, often the next line.
  SourceLoc value_loc(const Located& at) const {
    if (kind_of(at.node) == Kind::Null && at.key.IsDefined()) return loc_of(at.key);
    return loc_of(at.node);
  }
  SourceLoc owner_loc(const Located& at) const { return loc_of(at.key.IsDefined() ? at.key : at.node); }

  void add(SourceLoc loc, std::string message, std::optional<std::pair<SourceLoc, std::string>> note = {},
           Code code = Code::SceneSchema) {
    if (full()) return set_truncated();
    pending_.push_back({std::move(loc), std::move(message), std::move(note), code});
  }
  bool truncated() const { return truncated_; }
  void set_truncated() { truncated_ = true; }

  // Before valijson: keys must be names, and a mapping of fixed keys may not repeat one.
  // Returns false when the tree has something the validator cannot be shown.
  bool prewalk(const yaml::Node& node, const yaml::Node& schema, std::vector<Step>& path) {
    if (path.size() > 256) return true;  // load_scene bounds depth; this only keeps us finite
    bool ok = true;
    if (node.IsMap()) {
      const yaml::Node s = nav_.choose(schema, node);
      const bool fixed = !SchemaNav::is_collection(s);
      const yaml::Node properties = member(s, "properties");
      const yaml::Node extra = member(s, "additionalProperties");
      std::unordered_map<std::string, yaml::Node> seen;  // first key of each name, in fixed mappings
      for (auto it = node.begin(); it != node.end(); ++it) {
        if (!it->first.IsScalar()) {
          // JSON's ",," reaches here too: YAML reads the gap as an empty (null) key.
          add(loc_of(it->first), (it->first.IsNull() ? std::string("an empty key ")
                                                     : "a key must be a name, found " + found(it->first) + " ") +
                                     where(path));
          ok = false;
          continue;
        }
        const std::string key = it->first.Scalar();
        if (fixed) {
          const auto [first, inserted] = seen.emplace(key, it->first);
          if (!inserted) {
            add(loc_of(it->first), "duplicate key '" + key + "' " + where(path),
                std::make_pair(loc_of(first->second), "'" + key + "' was first given here"));
            continue;
          }
        }
        yaml::Node child = member(properties, key);
        if (!child.IsDefined() && extra.IsMap()) child.reset(extra);
        path.push_back({key, -1});
        ok = prewalk(it->second, child, path) && ok;
        path.pop_back();
      }
    } else if (node.IsSequence()) {
      const yaml::Node items = member(nav_.choose(schema, node), "items");
      long index = 0;
      for (const yaml::Node& item : node) {
        path.push_back({"", index++});
        ok = prewalk(item, items, path) && ok;
        path.pop_back();
      }
    }
    return ok;
  }

  // valijson names nodes "<root>", "[key]", "[index]"; find that node, its key and its schema.
  Located locate(const std::vector<std::string>& context) const {
    Located at;
    at.node.reset(source_.root);
    at.schema.reset(nav_.root());
    for (std::size_t i = 1; i < context.size(); ++i) {
      std::string step = context[i];
      if (step.size() >= 2 && step.front() == '[' && step.back() == ']') step = step.substr(1, step.size() - 2);
      if (at.node.IsMap()) {
        yaml::Node key = absent(), value = absent();
        for (auto it = at.node.begin(); it != at.node.end(); ++it) {
          if (it->first.Scalar() == step) {
            key.reset(it->first);
            value.reset(it->second);
            break;
          }
        }
        if (!key.IsDefined()) return at;
        at.path.push_back({step, -1});
        at.schema.reset(nav_.child(at.schema, at.node, at.path.back()));
        at.node.reset(value);
        at.key.reset(key);
      } else if (at.node.IsSequence()) {
        long index = -1;
        const auto [end, ec] = std::from_chars(step.data(), step.data() + step.size(), index);
        if (ec != std::errc() || end != step.data() + step.size() || index < 0 ||
            static_cast<std::size_t>(index) >= at.node.size()) {
          return at;
        }
        at.path.push_back({"", index});
        at.schema.reset(nav_.child(at.schema, at.node, at.path.back()));
        const yaml::Node& seq = at.node;  // const: indexing a non-const node may insert
        at.node.reset(seq[static_cast<std::size_t>(index)]);
        at.key.reset(absent());
      } else {
        return at;
      }
    }
    at.schema.reset(nav_.deref(at.schema));
    at.ok = true;
    return at;
  }

  void explain(const valijson::ValidationResults::Error& error) {
    const Located at = locate(error.context);
    const std::string& d = error.description;
    auto starts = [&](std::string_view prefix) { return d.rfind(prefix, 0) == 0; };
    if (!at.ok) {
      add(loc_of(source_.root), "the scene does not match the schema: " + d);
      return;
    }
    const std::string name = label(at.path);
    const yaml::Node chosen = nav_.choose(at.schema, at.node);
    if (starts("Value type not permitted")) {
      // With a oneOf, the branches not of the node's type each report a type error here.
      if (member(at.schema, "oneOf").IsDefined() && !nav_.no_branch_takes(at.schema, at.node)) return;
      add(value_loc(at), name + ": expected " + nav_.expected(at.schema) + ", found " + found(at.node));
    } else if (starts("Object contains a property that could not be validated")) {
      unknown_keys(at, chosen);
    } else if (starts("Failed to match against any enum values")) {
      const std::vector<std::string> allowed = strings(member(chosen, "enum"));
      // Enum failures from a dependency's condition land on the condition's node; judge the
      // value against its own schema only.
      if (kind_of(at.node) != Kind::String || contains(allowed, at.node.Scalar())) return;
      const std::string guess = closest_match(at.node.Scalar(), allowed);
      add(value_loc(at), name + ": '" + at.node.Scalar() + "' is not one of " + plain_list(allowed) +
                             (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
    } else if (starts("Missing required property '")) {
      const std::string key = d.substr(27, d.find('\'', 27) - 27);
      if (!contains(strings(member(chosen, "required")), key)) return;  // a oneOf or dependency
      for (const std::string& unknown : unknown_key_names(at.node, chosen)) {
        if (closest_match(unknown, {key}) == key) return;  // the unknown key's "did you mean" says it
      }
      add(owner_loc(at), name + ": missing required key '" + key + "'");
    } else if (starts("Array should contain no")) {
      add(value_loc(at), name + ": expected " + nav_.expected(at.schema) + ", found " + found(at.node));
    } else if (starts("Object should have no")) {
      exactly_one(at, strings_of_keys(member(chosen, "properties")));
    } else if (starts("Failed to validate against any child schemas allowed by oneOf") ||
               starts("Failed to validate against exactly one child schema")) {
      const std::vector<std::string> keys = branch_keys(at.schema);
      if (!keys.empty()) exactly_one(at, keys);
    } else if (starts("Target should not validate against schema specified in 'not'") &&
               member(member(chosen, "not"), "const").IsScalar()) {
      // {"not": {"const": 0}}: a value that is out of range (a uv scale of 0), not a wrong shape.
      add(value_loc(at), name + ": must not be " + member(member(chosen, "not"), "const").Scalar(), {},
          Code::InvalidValue);
    } else if (starts("Target should not validate against schema specified in 'not'")) {
      const std::vector<std::string> keys = strings(member(member(chosen, "not"), "required"));
      add(owner_loc(at), name + ": give either " + quoted_list(keys, " or ") + ", not both");
    } else if (starts("Failed to validate against dependent schema") || starts("Missing dependency")) {
      dependencies(at, chosen);
    } else if (starts("Expected number greater than") || starts("Expected number less than")) {
      out_of_range(at, d);
    } else if (starts("String should be no fewer than") || starts("String should be no more than")) {
      const bool empty = kind_of(at.node) == Kind::String && at.node.Scalar().empty();
      add(value_loc(at), name + ": " + (empty ? std::string("must not be empty") : d), {}, Code::InvalidValue);
    } else if (!starts("Failed to validate")) {
      add(value_loc(at), name + ": " + d);  // a constraint this file has no wording for
    }
    // Other "Failed to validate ..." errors only summarise the errors of their children.
  }

 private:
  static std::vector<std::string> strings_of_keys(const yaml::Node& map) {
    std::vector<std::string> out;
    if (map.IsMap()) {
      for (auto it = map.begin(); it != map.end(); ++it) out.push_back(it->first.Scalar());
    }
    return out;
  }

  std::vector<std::string> unknown_key_names(const yaml::Node& node, const yaml::Node& schema) const {
    std::vector<std::string> out;
    if (!node.IsMap() || SchemaNav::is_collection(schema)) return out;
    const std::vector<std::string> known = strings_of_keys(member(schema, "properties"));
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!contains(known, it->first.Scalar())) out.push_back(it->first.Scalar());
    }
    return out;
  }

  // A number outside the schema's bounds: the shape is right, so it is an E0109, and the
  // stages after the schema (which word most ranges in the author's terms) still run. The
  // bound is read from valijson's message, which names the one that failed (a conditional
  // bound, such as a torus's rings, is not the property's own).
  void out_of_range(const Located& at, const std::string& d) {
    static constexpr std::pair<std::string_view, std::string_view> kWords[] = {
        {"Expected number greater than or equal to ", "at least "},
        {"Expected number greater than ", "greater than "},
        {"Expected number less than or equal to ", "at most "},
        {"Expected number less than ", "less than "},
    };
    for (const auto& [prefix, words] : kWords) {
      if (d.rfind(prefix, 0) != 0) continue;
      const std::string number = d.substr(prefix.size());
      double bound = 0.0;
      const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), bound);
      const std::string shown = ec == std::errc() ? format_number(static_cast<float>(bound)) : number;
      add(value_loc(at), label(at.path) + ": must be " + std::string(words) + shown + ", found " + at.node.Scalar(), {},
          Code::InvalidValue);
      return;
    }
  }

  // valijson names only the first unknown key of a mapping; name them all.
  void unknown_keys(const Located& at, const yaml::Node& schema) {
    const std::vector<std::string> known = strings_of_keys(member(schema, "properties"));
    for (auto it = at.node.begin(); it != at.node.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (contains(known, key)) continue;
      if (full()) return set_truncated();
      const std::string guess = closest_match(key, known);
      add(loc_of(it->first), "unknown key '" + key + "' " + where(at.path) +
                                 (guess.empty() ? "; expected one of " + plain_list(known)
                                                : " (did you mean '" + guess + "'?)"));
    }
  }

  // The keys of a oneOf whose branches each require one key ("file" or "primitive").
  std::vector<std::string> branch_keys(const yaml::Node& schema) const {
    std::vector<std::string> keys;
    for (const yaml::Node& branch : member(schema, "oneOf")) {
      const std::vector<std::string> required = strings(member(branch, "required"));
      if (required.size() != 1 || member(branch, "type").IsDefined()) return {};
      keys.push_back(required[0]);
    }
    return keys;
  }

  void exactly_one(const Located& at, const std::vector<std::string>& keys) {
    std::vector<std::string> given;
    for (const std::string& k : keys) {
      if (member(at.node, k).IsDefined()) given.push_back(k);
    }
    add(owner_loc(at), label(at.path) + ": expected exactly one of " + quoted_list(keys, " or ") + ", found " +
                           (given.empty() ? std::string("none") : quoted_list(given, " and ")));
  }

  // Dependencies in the schema are of two shapes: a key needing another key, and a key
  // allowed only when a property (the light's or primitive's type) has certain values.
  void dependencies(const Located& at, const yaml::Node& schema) {
    const yaml::Node deps = member(schema, "dependencies");
    for (auto it = at.node.begin(); it != at.node.end(); ++it) {
      const std::string key = it->first.Scalar();
      const yaml::Node dep = member(deps, key);
      if (!dep.IsDefined()) continue;
      const std::string name = label(at.path) + "." + key;
      const std::vector<std::string> needs = dep.IsSequence() ? strings(dep) : strings(member(dep, "required"));
      for (const std::string& n : needs) {
        if (!member(at.node, n).IsDefined()) add(loc_of(it->first), name + ": only allowed together with '" + n + "'");
      }
      const yaml::Node props = member(dep, "properties");
      for (auto p = props.begin(); p != props.end(); ++p) {
        const std::string prop = p->first.Scalar();
        const yaml::Node value = member(at.node, prop);
        const std::vector<std::string> allowed = strings(member(p->second, "enum"));
        const std::vector<std::string> valid =
            strings(member(nav_.deref(member(member(schema, "properties"), prop)), "enum"));
        // An invalid value is reported as such; saying what it should be for this key is noise.
        if (kind_of(value) != Kind::String || !contains(valid, value.Scalar()) || contains(allowed, value.Scalar())) {
          continue;
        }
        add(loc_of(it->first), name + ": only allowed when '" + prop + "' is " + quoted_list(allowed, " or ") +
                                   " (here it is '" + value.Scalar() + "')");
      }
    }
  }

  const SceneSource& source_;
  const SchemaNav& nav_;
  std::vector<Pending> pending_;
  bool truncated_ = false;
};

void emit(std::vector<Pending>& pending, Diagnostics& diags) {
  std::stable_sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) {
    return std::tie(a.loc.line, a.loc.column) < std::tie(b.loc.line, b.loc.column);
  });
  std::set<std::tuple<int, int, std::string>> done;
  for (Pending& p : pending) {
    if (!done.emplace(p.loc.line, p.loc.column, p.message).second) continue;
    diags.error(p.code, std::move(p.loc), std::move(p.message));
    if (p.note) diags.note(std::move(p.note->first), std::move(p.note->second));
  }
}

}  // namespace

bool check_schema(const SceneSource& source, Diagnostics& diags) {
  const SourceLoc at_file{source.path.string(), 0, 0};
  try {
    yaml::BuildFailure failure;
    const std::optional<std::shared_ptr<const yaml::Tree>> schema_tree =
        yaml::build_tree(embedded::kSceneSchema, std::numeric_limits<std::size_t>::max(), failure);
    if (!schema_tree) {
      diags.error(Code::Internal, at_file,
                  "the built-in scene schema is not valid JSON (line " + std::to_string(failure.at.line + 1) + ")");
      return false;
    }
    const SchemaNav nav(*schema_tree);
    valijson::Schema schema;
    try {
      valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
      parser.populateSchema(SceneAdapter(nav.root()), schema);
    } catch (const std::exception& e) {
      diags.error(Code::Internal, at_file, std::string("the built-in scene schema is invalid: ") + e.what());
      return false;
    }

    Explainer explainer(source, nav);
    std::vector<Step> path;
    const bool can_validate = explainer.prewalk(source.root, nav.root(), path);
    bool valid = true;
    valijson::ValidationResults results;
    if (can_validate) {
      valijson::Validator validator(valijson::Validator::kStrongTypes);
      valid = validator.validate(schema, SceneAdapter(source.root), &results);
      for (const valijson::ValidationResults::Error& error : results) {
        if (explainer.full()) {
          explainer.set_truncated();
          break;
        }
        explainer.explain(error);
      }
    }
    if (!valid && explainer.pending().empty()) {
      // Never call a scene valid that valijson refused, even if no error could be explained.
      const std::string first = results.numErrors() > 0 ? results.begin()->description : "unknown reason";
      explainer.add(explainer.loc_of(source.root), "the scene does not match the schema: " + first);
    }
    const bool ok = std::none_of(explainer.pending().begin(), explainer.pending().end(),
                                 [](const Pending& p) { return p.code == Code::SceneSchema; });
    if (explainer.truncated()) {
      explainer.pending().push_back({explainer.loc_of(source.root),
                                     "too many schema errors; the first " +
                                         std::to_string(Explainer::kMaxPending) + " are shown",
                                     {}});
    }
    emit(explainer.pending(), diags);
    return ok;
  } catch (const std::bad_alloc&) {
    diags.error(Code::SceneLimit, at_file, "not enough memory to check the scene against its schema");
  } catch (const std::exception& e) {
    diags.error(Code::Internal, at_file, std::string("checking the scene against its schema failed: ") + e.what());
  }
  return false;
}

}  // namespace diorama
