// The load stage: scene file bytes to a YAML tree, refusing what would make the parser or
// the later stages misbehave: files that are not regular or too large, nesting deep enough
// to exhaust a parser's recursion, and alias graphs that are cyclic or expand enormously.
// A .json file must be strict JSON; it is checked by a JSON parser first and only then read
// as YAML. libfyaml builds the tree (scene_tree.h, a mark on every node) that the later stages
// work on, in one pass; a file it refuses is read again by yaml-cpp, whose messages and places
// the syntax and alias diagnostics keep.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "common/extension.h"
#include "compiler/base/paths.h"
#include "compiler/scene/scene_stages.h"
#include "compiler/scene/scene_tree.h"

namespace diorama {
namespace {

struct DeepSpot {
  int line = 0;  // 1-based
  int column = 0;
};

// Estimates nesting from the text alone, before yaml-cpp recurses into it. Flow nesting
// ([ and {) is counted exactly; block nesting is counted by the columns at which block
// sequences ("- ") and mappings ("key:") start, which can only undercount (an unindented
// sequence under a key shares its column), and the exact check after parsing catches those.
class NestingScanner {
 public:
  explicit NestingScanner(std::size_t max_depth) : max_depth_(max_depth) {}

  std::optional<DeepSpot> scan(std::string_view text) {
    int line_no = 0;
    std::size_t pos = 0;
    while (pos <= text.size() && !spot_) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      std::string_view line = text.substr(pos, end - pos);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      ++line_no;
      scan_line(line, line_no);
      if (end == text.size()) break;
      pos = end + 1;
    }
    return spot_;
  }

 private:
  void check(int line_no, std::size_t col) {
    if (!spot_ && indents_.size() + flow_ > max_depth_) spot_ = DeepSpot{line_no, static_cast<int>(col) + 1};
  }

  void open_block(std::size_t col, int line_no) {
    if (indents_.empty() || indents_.back() < col) {
      indents_.push_back(col);
      check(line_no, col);
    }
  }

  static bool blank_after(std::string_view line, std::size_t i) {
    return i >= line.size() || line[i] == ' ' || line[i] == '\t';
  }

  void scan_line(std::string_view line, int line_no) {
    std::size_t i = 0;
    bool value_start = true;  // a flow collection, quote or block scalar may begin here
    std::size_t content_col = 0;
    if (quote_ == 0 && flow_ == 0) {
      while (i < line.size() && line[i] == ' ') ++i;
      const bool blank = i == line.size() || line[i] == '#';
      if (block_scalar_indent_ >= 0) {
        if (blank || static_cast<long>(i) > block_scalar_indent_) return;
        block_scalar_indent_ = -1;
      }
      if (blank || (i == 0 && line[0] == '%')) return;  // blank, comment, directive
      if (i == 0 && (line.rfind("---", 0) == 0 || line.rfind("...", 0) == 0) && blank_after(line, 3)) {
        indents_.clear();  // a new document
        i = 3;
      }
      while (!indents_.empty() && indents_.back() > i) indents_.pop_back();
      // Block indicators: each "- " or "? " opens a collection at its column.
      while (i < line.size() && (line[i] == '-' || line[i] == '?') && blank_after(line, i + 1)) {
        open_block(i, line_no);
        ++i;
        while (i < line.size() && line[i] == ' ') ++i;
      }
      content_col = i;
    }
    for (; i < line.size() && !spot_; ++i) {
      const char c = line[i];
      if (quote_ == '"') {
        if (c == '\\') ++i;
        else if (c == '"') quote_ = 0;
        continue;
      }
      if (quote_ == '\'') {
        if (c == '\'' && i + 1 < line.size() && line[i + 1] == '\'') ++i;
        else if (c == '\'') quote_ = 0;
        continue;
      }
      if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) return;
      if (c == ' ' || c == '\t') continue;
      if ((c == '"' || c == '\'') && (value_start || flow_ > 0)) {
        quote_ = c;
        continue;
      }
      if ((c == '[' || c == '{') && (value_start || flow_ > 0)) {
        ++flow_;
        check(line_no, i);
        continue;
      }
      if ((c == ']' || c == '}') && flow_ > 0) {
        --flow_;
        continue;
      }
      if (flow_ > 0) {
        value_start = c == ',' || c == ':';
        continue;
      }
      if (c == ':' && blank_after(line, i + 1)) {
        open_block(content_col, line_no);  // "key:" opens (or continues) a mapping
        value_start = true;
        continue;
      }
      if ((c == '|' || c == '>') && value_start) {
        block_scalar_indent_ = static_cast<long>(indents_.empty() ? 0 : indents_.back());
        return;
      }
      value_start = false;
    }
  }

  std::size_t max_depth_;
  std::optional<DeepSpot> spot_;
  std::vector<std::size_t> indents_;  // columns of the open block collections
  std::size_t flow_ = 0;
  char quote_ = 0;                    // a quoted scalar may span lines
  long block_scalar_indent_ = -1;     // inside a block scalar: lines indented more than this
};

std::size_t saturating_add(std::size_t a, std::size_t b) {
  return a > std::numeric_limits<std::size_t>::max() - b ? std::numeric_limits<std::size_t>::max() : a + b;
}

// Where each document of a stream starts, and how far parsing got. yaml-cpp's LoadAll never
// returns on some malformed input (a ',' at the top level: each "document" is empty and
// consumes nothing, so it collects empty documents until memory runs out); counting with the
// event parser lets us stop at the first document that makes no progress.
//
// It also measures what aliases add, before any tree is built. Aliases share nodes, so a small
// file can describe an exponentially large tree ("billion laughs") and every later stage walks
// the expanded tree; but values written out in the file cost only what the file's size allows,
// so only values reached through an alias count against the limit. An anchored node's size is
// known when it ends, and an alias adds that whole size; an alias to a node still open is a cycle.
class DocumentCounter : public YAML::EventHandler {
 public:
  explicit DocumentCounter(std::size_t max_alias_values) : max_alias_values_(max_alias_values) {}

  std::vector<YAML::Mark> starts;
  int furthest = -1;                 // the largest character offset any event was at
  std::size_t alias_values = 0;      // values reached through aliases (saturating)
  std::optional<YAML::Mark> too_many;  // the alias that took alias_values past the limit
  std::optional<YAML::Mark> cycle;     // the first alias to a collection that contains it

  void OnDocumentStart(const YAML::Mark& mark) override {
    starts.push_back(mark);
    seen(mark);
    sizes_.clear();  // anchors are per document
    open_.clear();
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    seen(mark);
    if (std::any_of(open_.begin(), open_.end(), [&](const Open& o) { return o.anchor == anchor; })) {
      if (!cycle) cycle = mark;
      return;
    }
    const auto size = sizes_.find(anchor);
    const std::size_t n = size == sizes_.end() ? 1 : size->second;
    alias_values = saturating_add(alias_values, n);
    if (alias_values > max_alias_values_ && !too_many) too_many = mark;
    add(n);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    leaf(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    std::size_t values;  // the collection itself and everything in it, aliases expanded
  };

  void seen(const YAML::Mark& mark) { furthest = std::max(furthest, mark.pos); }
  void add(std::size_t n) {
    if (!open_.empty()) open_.back().values = saturating_add(open_.back().values, n);
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    seen(mark);
    if (anchor != YAML::NullAnchor) sizes_[anchor] = 1;
    add(1);
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    seen(mark);
    open_.push_back({anchor, 1});
  }
  void close() {
    if (open_.empty()) return;
    const Open o = open_.back();
    open_.pop_back();
    if (o.anchor != YAML::NullAnchor) sizes_[o.anchor] = o.values;
    add(o.values);
  }

  std::size_t max_alias_values_;
  std::vector<Open> open_;
  std::unordered_map<YAML::anchor_t, std::size_t> sizes_;  // expanded size of each closed anchor
};

// ---------------------------------------------------------------------------------------------
// Strict JSON.

bool is_json_file(const std::filesystem::path& file) {
  return lowercase_extension(file) == ".json";
}

// Accepts everything and keeps the first error: only whether the text is JSON matters here.
class JsonAcceptor : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::size_t position = 0;  // from the parser: how many bytes it had read at the error
  int id = 0;                // nlohmann's exception id: 101 syntax, 406 number overflow
  std::string what;

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t pos, const std::string&, const nlohmann::detail::exception& ex) override {
    position = pos;
    id = ex.id;
    what = ex.what();
    return false;
  }
};

struct JsonError {
  std::size_t offset;  // byte offset of the character the message is about
  std::string message;
};

bool is_word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool is_number_char(char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E'; }

// Where the token ending at `last` starts: the parser reports the last byte it read.
std::size_t token_start(std::string_view text, std::size_t last) {
  if (text[last] == '"') {
    for (std::size_t i = last; i-- > 0;) {
      std::size_t slashes = 0;
      while (i >= slashes + 1 && text[i - slashes - 1] == '\\') ++slashes;
      if (text[i] == '"' && slashes % 2 == 0) return i;
    }
    return last;
  }
  std::size_t i = last;
  while (i > 0 && (is_word_char(text[i - 1]) || is_number_char(text[i - 1]))) --i;
  return i;
}

// nlohmann's message without its prefix (which counts columns its own way) or its echo of
// everything it read, e.g. "syntax error while parsing object key - unexpected '}'; expected
// string literal".
std::string json_reason(const std::string& what) {
  std::string reason = what;
  const std::size_t syntax = reason.find("syntax error");
  if (syntax != std::string::npos) reason.erase(0, syntax);
  const std::size_t last_read = reason.find("; last read: ");
  if (last_read != std::string::npos) {
    const std::size_t expected = reason.find("; expected", last_read);
    reason.erase(last_read, expected == std::string::npos ? std::string::npos : expected - last_read);
  }
  return reason;
}

JsonError explain_json_error(std::string_view text, const JsonAcceptor& sax) {
  const std::string reason = json_reason(sax.what);
  if (text.empty()) return {0, "unexpected end of input; a JSON scene is one object"};
  if (sax.position == 0 || sax.position > text.size()) return {text.size(), reason};
  std::size_t last = sax.position - 1;
  const char c = text[last];
  if (c == '/' || c == '#') return {last, "comments are not allowed in JSON"};
  if (c == '\'') return {last, "JSON strings and keys are written in double quotes, not single quotes"};
  if (c == '}' || c == ']') {
    std::size_t before = last;
    while (before > 0 && std::isspace(static_cast<unsigned char>(text[before - 1]))) --before;
    if (before > 0 && text[before - 1] == ',') {
      return {before - 1, std::string("a trailing comma before '") + c + "' is not allowed in JSON"};
    }
  }
  if (reason.find("invalid literal") != std::string::npos) {
    if (!is_word_char(c) && last > 0 && is_word_char(text[last - 1])) --last;
    last = token_start(text, last);
    if (reason.find("object key") != std::string::npos && is_word_char(text[last])) {
      return {last, "JSON keys are strings in double quotes"};
    }
    return {last, reason};
  }
  if (reason.find("unexpected") != std::string::npos && reason.find("end of input") == std::string::npos &&
      (text[last] == '"' || is_word_char(text[last]))) {
    last = token_start(text, last);
  }
  return {last, reason};
}

// The first way `text` is not JSON (RFC 8259), or nothing. A number too large for a double is
// JSON: the parse stage reports it (E0108) at its place, so it is blanked and parsing goes on.
std::optional<JsonError> strict_json_error(std::string_view text) {
  std::string blanked;
  std::string_view view = text;
  // Each round blanks one number, so there are at most as many rounds as numbers.
  for (std::size_t round = 0;; ++round) {
    JsonAcceptor sax;
    if (nlohmann::json::sax_parse(view, &sax, nlohmann::json::input_format_t::json, true, false)) return std::nullopt;
    if (sax.id != 406 || sax.position == 0 || sax.position > view.size() || round > text.size()) {
      return explain_json_error(view, sax);
    }
    if (blanked.empty()) blanked.assign(text);
    std::size_t i = sax.position;
    while (i > 0 && is_number_char(blanked[i - 1])) --i;
    if (i >= sax.position) return explain_json_error(view, sax);  // not at a number after all
    blanked[i] = '0';
    for (std::size_t j = i + 1; j < sax.position; ++j) blanked[j] = ' ';
    view = blanked;
  }
}

// yaml-cpp's columns count bytes from the start of the line, and so do these.
SourceLoc loc_at(const std::filesystem::path& file, std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  const std::size_t line_start = offset == 0 ? 0 : text.rfind('\n', offset - 1);
  const std::size_t start = line_start == std::string_view::npos || offset == 0 ? 0 : line_start + 1;
  const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(start), '\n');
  return {file.string(), static_cast<int>(line), static_cast<int>(offset - start) + 1};
}

// The text yaml-cpp reads for a JSON file, every node at the same line and column as in the
// file. The two languages agree on valid JSON but for one thing: yaml-cpp decodes each \u
// escape alone and refuses the two halves of a UTF-16 surrogate pair, so a pair is rewritten
// as YAML's \U escape of the same character, and the two bytes saved are put back as spaces
// after the string's closing quote.
std::string yaml_text_for_json(std::string_view json) {
  const auto hex4 = [&](std::size_t at) -> long {
    if (at + 4 > json.size()) return -1;
    long v = 0;
    for (std::size_t i = at; i < at + 4; ++i) {
      const char h = json[i];
      const int d = h >= '0' && h <= '9' ? h - '0' : h >= 'a' && h <= 'f' ? h - 'a' + 10 : h >= 'A' && h <= 'F' ? h - 'A' + 10 : -1;
      if (d < 0) return -1;
      v = v * 16 + d;
    }
    return v;
  };
  std::string out;
  out.reserve(json.size());
  bool in_string = false;
  std::size_t pad = 0;
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string && c == '\\' && i + 1 < json.size()) {
      const long hi = json[i + 1] == 'u' ? hex4(i + 2) : -1;
      const long lo = hi >= 0xD800 && hi <= 0xDBFF && i + 7 < json.size() && json[i + 6] == '\\' && json[i + 7] == 'u'
                          ? hex4(i + 8)
                          : -1;
      if (lo >= 0xDC00 && lo <= 0xDFFF) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "\\U%08lX", 0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00));
        out += buf;
        pad += 2;
        i += 11;
        continue;
      }
      out += c;
      out += json[++i];
      continue;
    }
    out += c;
    if (c == '"') {
      if (in_string) out.append(pad, ' ');
      pad = 0;
      in_string = !in_string;
    }
  }
  return out;
}

// JSON objects may not repeat a key (RFC 8259 leaves it undefined; we refuse it). The JSON
// parser keeps no places, so the tree yaml-cpp built, which keeps every pair, is searched.
void duplicate_keys(const std::filesystem::path& file, const yaml::Node& node, Diagnostics& diags, std::size_t& left) {
  if (node.IsMap()) {
    std::unordered_map<std::string, yaml::Mark> seen;
    for (auto it = node.begin(); it != node.end() && left > 0; ++it) {
      const auto [first, inserted] = seen.emplace(it->first.Scalar(), it->first.Mark());
      if (!inserted) {
        --left;
        diags.error(Code::SceneSyntax, mark_loc(file, it->first.Mark()),
                    "not valid JSON: the key '" + it->first.Scalar() + "' appears twice in one object");
        diags.note(mark_loc(file, first->second), "'" + it->first.Scalar() + "' was first given here");
      }
      duplicate_keys(file, it->second, diags, left);
    }
  } else if (node.IsSequence()) {
    for (auto it = node.begin(); it != node.end() && left > 0; ++it) duplicate_keys(file, *it, diags, left);
  }
}

// The exact check on the parsed tree, aliases expanded: depth, and cycles (again).
class GraphCheck {
 public:
  GraphCheck(const std::filesystem::path& file, std::size_t max_depth, Diagnostics& diags)
      : file_(file), max_depth_(max_depth), diags_(diags) {}

  // DocumentCounter has bounded what aliases add, so this walk is as long as the file allows.
  bool walk(const yaml::Node& node) {
    if (!node.IsMap() && !node.IsSequence()) return true;
    for (const yaml::Node& a : ancestors_) {
      if (a.is(node)) {
        diags_.error(Code::SceneLimit, mark_loc(file_, node.Mark()),
                     "a YAML alias refers to a mapping or sequence that contains it");
        return false;
      }
    }
    if (ancestors_.size() + 1 > max_depth_) {
      diags_.error(Code::SceneLimit, mark_loc(file_, node.Mark()),
                   "the scene is nested more than " + std::to_string(max_depth_) + " levels deep");
      return false;
    }
    ancestors_.push_back(node);
    bool ok = true;
    if (node.IsMap()) {
      for (auto it = node.begin(); it != node.end() && ok; ++it) ok = walk(it->first) && walk(it->second);
    } else {
      for (auto it = node.begin(); it != node.end() && ok; ++it) ok = walk(*it);
    }
    ancestors_.pop_back();
    return ok;
  }

 private:
  const std::filesystem::path& file_;
  std::size_t max_depth_;
  Diagnostics& diags_;
  std::vector<yaml::Node> ancestors_;
};

// yaml-cpp's reading of a text libfyaml refused: its diagnostic, or (yaml-cpp being more
// lenient here and there) the one document it found, checked for what DocumentCounter checks.
SourceLoc cpp_mark_loc(const std::filesystem::path& file, const YAML::Mark& mark) {
  return mark_loc(file, yaml::Mark{mark.pos, mark.line, mark.column});
}

std::optional<YAML::Node> load_with_yaml_cpp(const std::filesystem::path& file, const std::string& text,
                                             const char* language, const SceneLimits& limits, Diagnostics& diags) {
  YAML::Node root;
  try {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    DocumentCounter counter(limits.max_alias_values);
    for (int before = -1; parser.HandleNextDocument(counter); before = counter.furthest) {
      if (counter.furthest <= before) {
        const YAML::Mark& at = counter.starts.back();
        // Marks count characters, not bytes; name the character only where the two agree.
        const std::size_t pos = static_cast<std::size_t>(std::max(at.pos, 0));
        const bool ascii = pos < text.size() && std::all_of(text.begin(), text.begin() + static_cast<long>(pos) + 1,
                                                            [](char c) { return (c & 0x80) == 0; });
        diags.error(Code::SceneSyntax, cpp_mark_loc(file, at),
                    std::string("not valid ") + language + ": unexpected " +
                        (ascii ? "'" + text.substr(pos, 1) + "'" : std::string("text")) + " at the top level");
        return std::nullopt;
      }
      if (counter.cycle) {
        diags.error(Code::SceneLimit, cpp_mark_loc(file, *counter.cycle),
                    "a YAML alias refers to a mapping or sequence that contains it");
        return std::nullopt;
      }
      if (counter.too_many) {
        diags.error(Code::SceneLimit, cpp_mark_loc(file, *counter.too_many),
                    "the scene expands to more than " + std::to_string(limits.max_alias_values) +
                        " values through YAML aliases (each alias counts every value it repeats)");
        return std::nullopt;
      }
    }
    if (counter.starts.size() > 1) {
      diags.error(Code::SceneSyntax, cpp_mark_loc(file, counter.starts[1]),
                  "the scene file holds " + std::to_string(counter.starts.size()) +
                      " YAML documents; a scene is a single document");
      return std::nullopt;
    }
    std::istringstream again(text);
    root.reset(YAML::Load(again));  // the one document, now known to end
  } catch (const YAML::DeepRecursion& e) {
    diags.error(Code::SceneLimit, cpp_mark_loc(file, e.mark), "the scene is nested too deeply for the YAML parser");
    return std::nullopt;
  } catch (const YAML::Exception& e) {
    diags.error(Code::SceneSyntax, cpp_mark_loc(file, e.mark), std::string("not valid ") + language + ": " + e.msg);
    return std::nullopt;
  }
  return root;
}

// A yaml-cpp tree as a scene tree, aliases expanded (DocumentCounter has bounded what they add
// and refused cycles; yaml-cpp's depth guard bounds the recursion).
yaml::Node convert(const YAML::Node& n, yaml::Tree& tree) {
  const yaml::NodeType type = n.IsMap()        ? yaml::NodeType::Map
                              : n.IsSequence() ? yaml::NodeType::Sequence
                              : n.IsScalar()   ? yaml::NodeType::Scalar
                                               : yaml::NodeType::Null;
  yaml::NodeData& d = tree.add(type);
  const YAML::Mark mark = n.Mark();
  d.mark = {mark.pos, mark.line, mark.column};
  d.tag = n.Tag().empty() ? "?" : n.Tag();
  if (type == yaml::NodeType::Scalar) d.text = n.Scalar();
  for (auto it = n.begin(); (type == yaml::NodeType::Map || type == yaml::NodeType::Sequence) && it != n.end(); ++it) {
    yaml::Item item;
    if (type == yaml::NodeType::Map) {
      item.first = convert(it->first, tree);
      item.second = convert(it->second, tree);
    } else {
      item.reset(convert(*it, tree));
    }
    d.items.push_back(item);
  }
  return yaml::Node(&d);
}

std::shared_ptr<const yaml::Tree> from_yaml_cpp(const YAML::Node& root) {
  auto tree = std::make_shared<yaml::Tree>();
  tree->root = convert(root, *tree);
  return tree;
}

}  // namespace

SourceLoc mark_loc(const std::filesystem::path& file, const yaml::Mark& mark) {
  if (mark.line < 0) return {file.string(), 0, 0};
  return {file.string(), mark.line + 1, mark.column + 1};
}

std::optional<SceneSource> load_scene(const std::filesystem::path& file, const SceneLimits& limits,
                                      Diagnostics& diags) {
  const SourceLoc at_file{file.string(), 0, 0};
  try {
    // The scene file's own problems are scene codes (its size cap is a scene limit, a read
    // failure E0100), except that a scene that is not there, or is not a file, is bad input
    // like any other named file (E0200, E0203) and not an I/O failure.
    Diagnostics read_diags;
    std::optional<std::vector<std::uint8_t>> bytes =
        read_input_file(file, limits.max_file_bytes, Code::SceneRead, read_diags);
    if (!bytes) {
      for (const Diagnostic& d : read_diags.items()) {
        if (d.severity == Severity::Note) {
          diags.note(d.loc, d.message);
        } else if (d.code == Code::FileNotFound) {
          diags.error(Code::FileNotFound, d.loc, "the scene file does not exist");
        } else if (d.code == Code::NotRegularFile) {
          diags.error(Code::NotRegularFile, d.loc, "the scene file " + d.message);
        } else if (d.code == Code::FileTooLarge) {
          diags.error(Code::SceneLimit, d.loc, "the scene file is too large: " + d.message);
        } else {
          diags.error(Code::SceneRead, d.loc, "cannot read the scene file: " + d.message);
        }
      }
      if (!read_diags.has_errors()) diags.error(Code::SceneRead, at_file, "cannot read the scene file");
      return std::nullopt;
    }
    std::string text(bytes->begin(), bytes->end());
    bytes.reset();  // a scene may be 16 MiB; every copy counts when the tree is built
    // A UTF-8 byte order mark is no character of line 1 to an editor. yaml-cpp skips it, but
    // the JSON parser's offsets count its three bytes, so it goes before either sees the text.
    if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
    const bool json = is_json_file(file);
    const char* const language = json ? "JSON" : "YAML";
    if (json) {
      if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
        diags.error(Code::SceneSyntax, at_file, "the scene file is empty");
        return std::nullopt;
      }
      if (const std::optional<JsonError> bad = strict_json_error(text)) {
        diags.error(Code::SceneSyntax, loc_at(file, text, bad->offset), "not valid JSON: " + bad->message);
        return std::nullopt;
      }
      text = yaml_text_for_json(text);
    }

    if (const std::optional<DeepSpot> deep = NestingScanner(limits.max_depth).scan(text)) {
      diags.error(Code::SceneLimit, {file.string(), deep->line, deep->column},
                  "the scene is nested more than " + std::to_string(limits.max_depth) + " levels deep");
      return std::nullopt;
    }

    // libfyaml reads a well-formed scene in one pass. What it refuses is read again by
    // yaml-cpp, whose messages and places every syntax and alias diagnostic has always given
    // (tests and the docs' examples quote them); a file yaml-cpp takes is then used as it read it.
    yaml::BuildFailure failure;
    std::optional<std::shared_ptr<const yaml::Tree>> tree = yaml::build_tree(text, limits.max_alias_values, failure);
    if (!tree) {
      std::optional<YAML::Node> root = load_with_yaml_cpp(file, text, language, limits, diags);
      if (!root) return std::nullopt;
      if (root->IsNull()) {
        diags.error(Code::SceneSyntax, at_file, "the scene file is empty");
        return std::nullopt;
      }
      tree = from_yaml_cpp(*root);
    }
    const yaml::Node root = (*tree)->root;
    if (root.IsNull()) {
      diags.error(Code::SceneSyntax, at_file, "the scene file is empty");
      return std::nullopt;
    }
    if (json) {
      std::size_t left = 100;  // reported duplicates; the first ones are what the author needs
      const std::size_t errors_before = diags.error_count();
      duplicate_keys(file, root, diags, left);
      if (diags.error_count() != errors_before) return std::nullopt;
    }
    if (!GraphCheck(file, limits.max_depth, diags).walk(root)) return std::nullopt;
    return SceneSource{file, *tree, root, std::move(text)};
  } catch (const std::bad_alloc&) {
    diags.error(Code::SceneLimit, at_file, "not enough memory to load the scene");
  } catch (const std::exception& e) {
    diags.error(Code::Internal, at_file, std::string("loading the scene failed: ") + e.what());
  }
  return std::nullopt;
}

namespace {

void append(Diagnostics& to, const Diagnostic& d) {
  switch (d.severity) {
    case Severity::Error: to.error(d.code, d.loc, d.message); break;
    case Severity::Warning: to.warning(d.code, d.loc, d.message); break;
    case Severity::Note: to.note(d.loc, d.message); break;
  }
}

}  // namespace

std::optional<SceneDesc> load_and_validate(const std::filesystem::path& file, const SceneLimits& limits,
                                           Diagnostics& diags) {
  const std::size_t errors_before = diags.error_count();
  std::optional<SceneSource> source = load_scene(file, limits, diags);
  if (!source) return std::nullopt;
  Diagnostics schema;
  if (!check_schema(*source, schema)) {
    for (const Diagnostic& d : schema.items()) append(diags, d);
    return std::nullopt;
  }
  // The schema's ranges (E0109) are checked again by parse_scene, which words them in the
  // author's terms at the same place; the schema's wording is kept only where no later stage
  // said anything at that place, so the compiler never accepts what its own schema refuses.
  Diagnostics later;
  std::optional<SceneDesc> scene = parse_scene(*source, later);
  if (scene) check_scene(*scene, later);
  std::vector<std::pair<int, int>> reported;
  for (const Diagnostic& d : later.items()) {
    if (d.severity == Severity::Error) reported.emplace_back(d.loc.line, d.loc.column);
  }
  for (const Diagnostic& d : later.items()) append(diags, d);
  bool keep_notes = false;
  for (const Diagnostic& d : schema.items()) {
    if (d.severity != Severity::Note) {
      keep_notes = std::find(reported.begin(), reported.end(), std::make_pair(d.loc.line, d.loc.column)) ==
                   reported.end();
    }
    if (keep_notes) append(diags, d);
  }
  // parse_scene's range errors leave a usable scene for check_scene to look at, but the
  // caller gets a scene only if nothing at all was wrong with it.
  if (!scene || diags.error_count() != errors_before) return std::nullopt;
  return scene;
}

}  // namespace diorama
