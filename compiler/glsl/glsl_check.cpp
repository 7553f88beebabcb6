// glslang does the GLSL work; this file only drives it as the player's driver will see the
// program and turns glslang's info log, which names source strings and generated lines, into
// errors at the author's file. The log format relied on is glslang's own:
//   "ERROR: <string>:<line>: '<token>' : <message>"   a compile error
//   "ERROR: Linking <stage> stage: <message>"          a link error, details on indented lines
#include "compiler/glsl/glsl_check.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace diorama {
namespace {

// Far above any program the compiler assembles (the author's file has its own, smaller cap);
// it keeps every length an int, as glslang takes them.
constexpr std::size_t kMaxStageText = std::size_t{16} << 20;

// glslang counts errors as "compilation terminated" and "N compilation errors" lines too.
bool is_summary(std::string_view message) {
  return message.starts_with("compilation terminated") ||
         message.find("compilation errors") != std::string_view::npos;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return lines;
}

bool is_ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

bool is_identifier(std::string_view s) {
  return !s.empty() && !std::isdigit(static_cast<unsigned char>(s.front())) &&
         std::all_of(s.begin(), s.end(), is_ident_char);
}

// 1-based column of `token` on `line`: a whole word for identifiers, else the first occurrence;
// 0 when it is not there.
int find_token(std::string_view line, std::string_view token) {
  if (token.empty()) return 0;
  for (std::size_t at = line.find(token); at != std::string_view::npos; at = line.find(token, at + 1)) {
    if (!is_identifier(token)) return static_cast<int>(at) + 1;
    const bool starts = at == 0 || !is_ident_char(line[at - 1]);
    const std::size_t after = at + token.size();
    const bool ends = after == line.size() || !is_ident_char(line[after]);
    if (starts && ends) return static_cast<int>(at) + 1;
  }
  return 0;
}

// A "#line" directive: the words after '#', or nullopt-like empty when the line is not one.
std::vector<std::string_view> line_directive(std::string_view line) {
  line = trim(line);
  if (!line.starts_with('#')) return {};
  line = trim(line.substr(1));
  if (!line.starts_with("line") || (line.size() > 4 && is_ident_char(line[4]))) return {};
  std::vector<std::string_view> words;
  line.remove_prefix(4);
  while (!(line = trim(line)).empty()) {
    const auto end = std::find_if(line.begin(), line.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); });
    const auto n = static_cast<std::size_t>(end - line.begin());
    words.push_back(line.substr(0, n));
    line.remove_prefix(n);
  }
  words.insert(words.begin(), "line");
  return words;
}

// The author's lines of one stage's text, by author line number, found from the markers.
struct AuthorText {
  std::map<int, std::string_view> lines;
  std::vector<int> stray_line_directives;  // author lines holding a #line of their own
  std::string_view line(int n) const {
    const auto it = lines.find(n);
    return it == lines.end() ? std::string_view{} : it->second;
  }
};

AuthorText author_text(std::string_view stage_text) {
  AuthorText out;
  bool inside = false;
  int n = 0;
  for (std::string_view line : split_lines(stage_text)) {
    const std::vector<std::string_view> d = line_directive(line);
    if (d.size() == 3 && d[1] == "1" && d[2] == "1") {
      inside = true;
      n = 1;
      continue;
    }
    if (!inside) continue;
    if (d.size() == 3 && d[2] == "0") {
      inside = false;
      continue;
    }
    if (!d.empty()) out.stray_line_directives.push_back(n);
    out.lines[n++] = line;
  }
  return out;
}

// The first author line and column where identifier `name` appears, or {0, 0}.
std::pair<int, int> first_use(const AuthorText& author, std::string_view name) {
  for (const auto& [n, text] : author.lines)
    if (const int col = find_token(text, name); col > 0) return {n, col};
  return {0, 0};
}

std::string name_of(std::string_view signature) {
  const std::size_t paren = signature.find('(');
  std::string_view head = trim(signature.substr(0, paren));
  std::size_t start = head.size();
  while (start > 0 && is_ident_char(head[start - 1])) --start;
  return std::string(head.substr(start));
}

// glslang's token names in syntax errors, as the author wrote them.
constexpr std::pair<std::string_view, std::string_view> kTokenNames[] = {
    {"RIGHT_BRACE", "}"},  {"LEFT_BRACE", "{"},     {"RIGHT_PAREN", ")"}, {"LEFT_PAREN", "("},
    {"RIGHT_BRACKET", "]"}, {"LEFT_BRACKET", "["}, {"SEMICOLON", ";"},   {"COMMA", ","},
    {"DOT", "."},          {"EQUAL", "="},          {"COLON", ":"},       {"PLUS", "+"},
    {"DASH", "-"},         {"STAR", "*"},           {"SLASH", "/"},       {"QUESTION", "?"}};

std::string replace_all(std::string s, std::string_view from, std::string_view to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

// glslang's wording made readable: its qualifiers on temporaries and its grammar's token names
// ("unexpected RIGHT_BRACE") are not what the author wrote.
std::string tidy(std::string_view message) {
  std::string s(trim(message));
  s = replace_all(std::move(s), "' temp ", "'");
  s = replace_all(std::move(s), "' const ", "'const ");
  s = replace_all(std::move(s), "  ", " ");
  for (const auto& [name, text] : kTokenNames)
    s = replace_all(std::move(s), std::string(name) + ",", "'" + std::string(text) + "',");
  for (const auto& [name, text] : kTokenNames) {
    const std::string word(name);
    std::size_t at = s.find(word);
    while (at != std::string::npos) {
      const std::size_t after = at + word.size();
      const bool whole = (at == 0 || !is_ident_char(s[at - 1])) && (after == s.size() || !is_ident_char(s[after]));
      if (whole) {
        s.replace(at, word.size(), "'" + std::string(text) + "'");
        at = s.find(word, at + text.size() + 2);
      } else {
        at = s.find(word, after);
      }
    }
  }
  return s;
}

// The token to look for on the author's line: the quoted one, else the one a syntax error
// says it did not expect.
std::string column_token(std::string_view token, std::string_view message) {
  if (token == "assign") return "=";
  if (!token.empty()) return std::string(token);
  constexpr std::string_view kUnexpected = "unexpected ";
  const std::size_t at = message.find(kUnexpected);
  if (at == std::string_view::npos) return {};
  std::string_view word = message.substr(at + kUnexpected.size());
  word = word.substr(0, word.find_first_of(", "));
  for (const auto& [name, text] : kTokenNames)
    if (word == name) return std::string(text);
  return {};
}

struct LogEntry {
  bool located = false;
  int string = 0;
  int line = 0;
  std::string token;
  std::string message;
};

bool parse_int(std::string_view s, int& out) {
  if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  out = 0;
  for (char c : s) out = out * 10 + (c - '0');
  return true;
}

// The ERROR entries of one info log, with a link error's indented detail lines joined to it.
std::vector<LogEntry> parse_log(std::string_view log) {
  std::vector<LogEntry> out;
  for (std::string_view line : split_lines(log)) {
    if (!line.empty() && std::isspace(static_cast<unsigned char>(line.front()))) {
      if (!out.empty() && !trim(line).empty()) out.back().message += " " + std::string(trim(line));
      continue;
    }
    constexpr std::string_view kError = "ERROR: ";
    if (!line.starts_with(kError)) continue;
    std::string_view rest = line.substr(kError.size());
    LogEntry e;
    const std::size_t c1 = rest.find(':');
    const std::size_t c2 = c1 == std::string_view::npos ? c1 : rest.find(':', c1 + 1);
    if (c2 != std::string_view::npos && parse_int(rest.substr(0, c1), e.string) &&
        parse_int(rest.substr(c1 + 1, c2 - c1 - 1), e.line)) {
      e.located = true;
      rest = trim(rest.substr(c2 + 1));
      const std::size_t close = rest.starts_with('\'') ? rest.find("' : ", 1) : std::string_view::npos;
      if (close != std::string_view::npos) {
        e.token = std::string(rest.substr(1, close - 1));
        rest = rest.substr(close + 4);
      }
    }
    e.message = std::string(trim(rest));
    if (is_summary(e.message)) continue;
    out.push_back(std::move(e));
  }
  return out;
}

class Mapper {
 public:
  Mapper(std::span<const std::string_view> required, std::vector<GlslError>& errors)
      : required_(required), errors_(errors) {}

  void compile_errors(std::string_view log, const AuthorText& author) {
    for (const LogEntry& e : parse_log(log)) {
      if (e.located && e.string == 1) {
        author_error(e, author);
      } else if (e.located) {
        generated_error(e, author);
      } else {
        internal("the program this shader is part of does not compile (a compiler bug, please report it): " +
                 tidy(e.message));
      }
    }
  }

  // A link error names its stage, and so whose author text a function name is looked up in.
  void link_errors(std::string_view log, const AuthorText& vertex, const AuthorText& fragment) {
    constexpr std::string_view kNoBody = "No function definition (body) found:";
    for (const LogEntry& e : parse_log(log)) {
      const std::size_t at = e.message.find(kNoBody);
      if (at != std::string::npos) {
        std::string_view called = trim(std::string_view(e.message).substr(at + kNoBody.size()));
        const std::string name(called.substr(0, called.find('(')));
        if (missing_required(name)) continue;
        const AuthorText& author = e.message.starts_with("Linking vertex") ? vertex : fragment;
        if (const auto [line, col] = first_use(author, name); line > 0) {
          add(line, col, "function '" + name + "' is declared and called but never defined");
          continue;
        }
      }
      internal("the program this shader is part of does not link: " + tidy(e.message));
    }
  }

 private:
  void author_error(const LogEntry& e, const AuthorText& author) {
    const int line = std::max(e.line, 1);
    const int col = find_token(author.line(line), column_token(e.token, e.message));
    const std::string token = e.token == "assign" ? "=" : e.token;
    add(line, std::max(col, 1), token.empty() ? tidy(e.message) : "'" + token + "': " + tidy(e.message), true);
  }

  // An error in generated code: a required function the author did not define, a name of the
  // author's that clashes with ours, or else our own bug.
  void generated_error(const LogEntry& e, const AuthorText& author) {
    const std::string quoted = e.token.empty() ? tidy(e.message) : "'" + e.token + "': " + tidy(e.message);
    if (!e.token.empty() && is_identifier(e.token)) {
      if (missing_required(e.token)) return;
      if (const auto [line, col] = first_use(author, e.token); line > 0) {
        add(line, col, "'" + e.token + "' clashes with a name the program around this shader uses (" + quoted + ")");
        return;
      }
    }
    internal("the program this shader is part of does not compile at generated line " + std::to_string(e.line) +
             " (a compiler bug, please report it): " + quoted);
  }

  // Our own bug: one error says so, since what follows the first is usually its echo.
  void internal(std::string message) {
    if (internal_reported_) return;
    internal_reported_ = true;
    const std::size_t before = errors_.size();
    add(1, 1, std::move(message));
    if (errors_.size() > before) internal_index_ = before;
  }

  bool missing_required(std::string_view name) {
    for (std::string_view signature : required_) {
      if (name_of(signature) != name) continue;
      add(1, 1, "the required function '" + std::string(trim(signature)) +
                    "' is not defined (check its name, return type and parameters)");
      return true;
    }
    return false;
  }

  // glslang goes on after an error and reports what follows from it, on the same line (an
  // undeclared name, then the operator that cannot take it, then the assignment): the first
  // error of a line is the one to fix.
  void add(int line, int column, std::string message, bool first_of_line = false) {
    const bool seen = std::any_of(errors_.begin(), errors_.end(), [&](const GlslError& x) {
      return x.line == line && (first_of_line || (x.column == column && x.message == message));
    });
    if (!seen) errors_.push_back({line, column, std::move(message)});
  }

 public:
  // Errors in generated code that follow one of the author's are its echo (a missing shade()
  // leaves main's use of its result untyped), not a second problem: once the author has an
  // error, ours are dropped.
  void drop_echoes() {
    if (internal_index_ && errors_.size() > 1) errors_.erase(errors_.begin() + static_cast<std::ptrdiff_t>(*internal_index_));
    internal_index_.reset();
  }

 private:

  std::span<const std::string_view> required_;
  std::vector<GlslError>& errors_;
  bool internal_reported_ = false;
  std::optional<std::size_t> internal_index_;  // where internal()'s error is in errors_
};

struct Stage {
  EShLanguage language;
  std::string_view name;
  std::string_view text;
};

}  // namespace

GlslFrontEnd::GlslFrontEnd() { glslang::InitializeProcess(); }
GlslFrontEnd::~GlslFrontEnd() { glslang::FinalizeProcess(); }

GlslCheckResult check_glsl_program(const GlslFrontEnd& /*front_end*/, std::string_view vertex,
                                   std::string_view fragment, std::span<const std::string_view> required) {
  GlslCheckResult result;
  Mapper mapper(required, result.errors);
  const Stage stages[] = {{EShLangVertex, "vertex", vertex}, {EShLangFragment, "fragment", fragment}};

  // The shaders outlive the program, as glslang requires.
  std::vector<std::unique_ptr<glslang::TShader>> shaders;
  std::vector<AuthorText> authors;
  bool compiled = true;
  for (const Stage& stage : stages) {
    AuthorText author = author_text(stage.text);
    for (int n : author.stray_line_directives)
      result.errors.push_back({n, 1, "#line is not allowed in a custom shader: the compiler uses it to "
                                       "report errors at your file's lines"});
    if (stage.text.size() > kMaxStageText) {
      result.errors.push_back({1, 1, std::string("the ") + std::string(stage.name) + " program is too long to check"});
      return result;
    }
    auto shader = std::make_unique<glslang::TShader>(stage.language);
    const char* text = stage.text.data();
    const int length = static_cast<int>(stage.text.size());
    shader->setStringsWithLengths(&text, &length, 1);
    // No client API and no target: plain GLSL as an OpenGL driver compiles it, without the
    // GL_ARB_gl_spirv rules (explicit locations) that EShClientOpenGL would add.
    shader->setEnvInput(glslang::EShSourceGlsl, stage.language, glslang::EShClientNone, 0);
    const bool ok = shader->parse(GetDefaultResources(), 330, ECoreProfile, false, false, EShMsgDefault);
    const std::string_view log = shader->getInfoLog();
    if (!log.empty()) result.log += std::string(stage.name) + " stage:\n" + std::string(log);
    if (!ok) {
      compiled = false;
      const std::size_t before = result.errors.size();
      mapper.compile_errors(log, author);
      if (result.errors.size() == before)
        result.errors.push_back({1, 1, std::string("the ") + std::string(stage.name) +
                                           " program does not compile, and glslang said why in no form we know"});
    }
    shaders.push_back(std::move(shader));
    authors.push_back(std::move(author));
  }
  mapper.drop_echoes();
  if (!compiled || !result.errors.empty()) return result;

  glslang::TProgram program;
  for (const auto& shader : shaders) program.addShader(shader.get());
  if (!program.link(EShMsgDefault)) {
    const std::string_view log = program.getInfoLog();
    result.log += "link:\n" + std::string(log);
    const std::size_t before = result.errors.size();
    mapper.link_errors(log, authors[0], authors[1]);
    if (result.errors.size() == before)
      result.errors.push_back({1, 1, "the program does not link, and glslang said why in no form we know"});
  }
  mapper.drop_echoes();
  return result;
}

}  // namespace diorama
