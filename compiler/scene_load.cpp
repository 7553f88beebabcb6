// The load stage: scene file bytes to a YAML tree, refusing what would make the parser or
// the later stages misbehave: files that are not regular or too large, nesting deep enough
// to exhaust yaml-cpp's recursion, and alias graphs that are cyclic or expand enormously.
#include <algorithm>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include "compiler/paths.h"
#include "compiler/scene_stages.h"

namespace diorama {
namespace {

// Aliases share nodes, so a small file can describe an exponentially large tree ("billion
// laughs"); every later stage walks the expanded tree. A real scene has a few thousand values.
constexpr std::size_t kMaxExpandedValues = std::size_t{1} << 20;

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

// Where each document of a stream starts, and how far parsing got. yaml-cpp's LoadAll never
// returns on some malformed input (a ',' at the top level: each "document" is empty and
// consumes nothing, so it collects empty documents until memory runs out); counting with the
// event parser lets us stop at the first document that makes no progress.
class DocumentCounter : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  int furthest = -1;  // the largest character offset any event was at

  void OnDocumentStart(const YAML::Mark& mark) override {
    starts.push_back(mark);
    seen(mark);
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { seen(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { seen(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override {
    seen(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    seen(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    seen(mark);
  }
  void OnMapEnd() override {}

 private:
  void seen(const YAML::Mark& mark) { furthest = std::max(furthest, mark.pos); }
};

// The exact check on the parsed tree, aliases expanded.
class GraphCheck {
 public:
  GraphCheck(const std::filesystem::path& file, std::size_t max_depth, Diagnostics& diags)
      : file_(file), max_depth_(max_depth), diags_(diags) {}

  bool walk(const YAML::Node& node) {
    if (++values_ > kMaxExpandedValues) {
      diags_.error(Code::SceneLimit, mark_loc(file_, node.Mark()),
                   "the scene expands to more than " + std::to_string(kMaxExpandedValues) +
                       " values (through YAML aliases)");
      return false;
    }
    if (!node.IsMap() && !node.IsSequence()) return true;
    for (const YAML::Node& a : ancestors_) {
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
  std::vector<YAML::Node> ancestors_;
  std::size_t values_ = 0;
};

}  // namespace

SourceLoc mark_loc(const std::filesystem::path& file, const YAML::Mark& mark) {
  if (mark.line < 0) return {file.string(), 0, 0};
  return {file.string(), mark.line + 1, mark.column + 1};
}

std::optional<SceneSource> load_scene(const std::filesystem::path& file, const SceneLimits& limits,
                                      Diagnostics& diags) {
  const SourceLoc at_file{file.string(), 0, 0};
  try {
    // The scene file's own problems are scene codes: a missing scene is E0100, not the
    // E0200 of a missing texture, and its size cap is a scene limit.
    Diagnostics read_diags;
    const std::optional<std::vector<std::uint8_t>> bytes =
        read_input_file(file, limits.max_file_bytes, Code::SceneRead, read_diags);
    if (!bytes) {
      for (const Diagnostic& d : read_diags.items()) {
        if (d.severity == Severity::Note) {
          diags.note(d.loc, d.message);
        } else if (d.code == Code::FileTooLarge) {
          diags.error(Code::SceneLimit, d.loc, "the scene file is too large: " + d.message);
        } else {
          diags.error(Code::SceneRead, d.loc, "cannot read the scene file: " + d.message);
        }
      }
      if (!read_diags.has_errors()) diags.error(Code::SceneRead, at_file, "cannot read the scene file");
      return std::nullopt;
    }
    const std::string text(bytes->begin(), bytes->end());

    if (const std::optional<DeepSpot> deep = NestingScanner(limits.max_depth).scan(text)) {
      diags.error(Code::SceneLimit, {file.string(), deep->line, deep->column},
                  "the scene is nested more than " + std::to_string(limits.max_depth) + " levels deep");
      return std::nullopt;
    }

    YAML::Node root;
    try {
      std::istringstream stream(text);
      YAML::Parser parser(stream);
      DocumentCounter counter;
      for (int before = -1; parser.HandleNextDocument(counter); before = counter.furthest) {
        if (counter.furthest <= before) {
          const YAML::Mark& at = counter.starts.back();
          // Marks count characters, not bytes; name the character only where the two agree.
          const std::size_t pos = static_cast<std::size_t>(std::max(at.pos, 0));
          const bool ascii = pos < text.size() && std::all_of(text.begin(), text.begin() + static_cast<long>(pos) + 1,
                                                              [](char c) { return (c & 0x80) == 0; });
          diags.error(Code::SceneSyntax, mark_loc(file, at),
                      "not valid YAML or JSON: unexpected " +
                          (ascii ? "'" + text.substr(pos, 1) + "'" : std::string("text")) + " at the top level");
          return std::nullopt;
        }
      }
      if (counter.starts.size() > 1) {
        diags.error(Code::SceneSyntax, mark_loc(file, counter.starts[1]),
                    "the scene file holds " + std::to_string(counter.starts.size()) +
                        " YAML documents; a scene is a single document");
        return std::nullopt;
      }
      root.reset(YAML::Load(text));  // the one document, now known to end
    } catch (const YAML::DeepRecursion& e) {
      diags.error(Code::SceneLimit, mark_loc(file, e.mark), "the scene is nested too deeply for the YAML parser");
      return std::nullopt;
    } catch (const YAML::Exception& e) {
      diags.error(Code::SceneSyntax, mark_loc(file, e.mark), "not valid YAML or JSON: " + e.msg);
      return std::nullopt;
    }
    if (root.IsNull()) {
      diags.error(Code::SceneSyntax, at_file, "the scene file is empty");
      return std::nullopt;
    }
    if (!GraphCheck(file, limits.max_depth, diags).walk(root)) return std::nullopt;
    return SceneSource{file, root};
  } catch (const std::bad_alloc&) {
    diags.error(Code::SceneLimit, at_file, "not enough memory to load the scene");
  } catch (const std::exception& e) {
    diags.error(Code::Internal, at_file, std::string("loading the scene failed: ") + e.what());
  }
  return std::nullopt;
}

std::optional<SceneDesc> load_and_validate(const std::filesystem::path& file, const SceneLimits& limits,
                                           Diagnostics& diags) {
  const std::size_t errors_before = diags.error_count();
  std::optional<SceneSource> source = load_scene(file, limits, diags);
  if (!source || !check_schema(*source, diags)) return std::nullopt;
  std::optional<SceneDesc> scene = parse_scene(*source, diags);
  if (!scene) return std::nullopt;
  check_scene(*scene, diags);
  // parse_scene's range errors leave a usable scene for check_scene to look at, but the
  // caller gets a scene only if nothing at all was wrong with it.
  if (diags.error_count() != errors_before) return std::nullopt;
  return scene;
}

}  // namespace diorama
