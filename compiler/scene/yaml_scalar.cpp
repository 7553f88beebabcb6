#include "compiler/scene/yaml_scalar.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>

namespace diorama {

std::optional<bool> bool_value(std::string_view s) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

bool is_integer_text(std::string_view s) {
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// from_chars alone would also take "inf", "nan" and "1e" prefixes of garbage, hence the
// checks around it.
std::optional<double> number_value(std::string_view s) {
  bool negative = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    negative = s[0] == '-';
    s.remove_prefix(1);
  }
  if (s == ".inf" || s == ".Inf" || s == ".INF") {
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (s.empty() || !((s[0] >= '0' && s[0] <= '9') || s[0] == '.')) return std::nullopt;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (end != s.data() + s.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) {
    // from_chars says only "out of range", for 1e400 and 1e-400 alike. strtod tells them
    // apart (HUGE_VAL versus a value at most DBL_MIN); the text is already known to be a
    // plain decimal number, and the process never changes the C locale, so it parses alike.
    const double v = std::strtod(std::string(s).c_str(), nullptr);
    value = std::abs(v) >= 1.0 ? std::numeric_limits<double>::infinity() : v;
  } else if (ec != std::errc()) {
    return std::nullopt;
  }
  return negative ? -value : value;
}

std::string key_in_path(const std::string& key) {
  const bool plain = !key.empty() && std::all_of(key.begin(), key.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-';
  });
  return plain ? key : "'" + key + "'";
}

namespace {

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

int hex_value(std::string_view s) {
  int v = 0;
  for (const char c : s) {
    const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0 || v > 0x10FFFF) return -1;
    v = v * 16 + d;
  }
  return v;
}

// Bytes of the UTF-8 encoding of a code point.
std::size_t utf8_length(int cp) { return cp < 0x80 ? 1 : cp < 0x800 ? 2 : cp < 0x10000 ? 3 : 4; }

// Raw characters and decoded bytes of the double-quoted escape at text[i] == '\\'.
std::pair<std::size_t, std::size_t> escape_size(std::string_view text, std::size_t i) {
  if (i + 1 >= text.size()) return {1, 0};
  const auto hex = [&](std::size_t digits) -> std::pair<std::size_t, std::size_t> {
    const int cp = i + 2 + digits <= text.size() ? hex_value(text.substr(i + 2, digits)) : -1;
    return {2 + digits, cp < 0 ? 1 : utf8_length(cp)};
  };
  switch (text[i + 1]) {
    case 'x': return hex(2);
    case 'u': return hex(4);
    case 'U': return hex(8);
    case 'N': case '_': return {2, 2};  // U+0085, U+00A0
    case 'L': case 'P': return {2, 3};  // U+2028, U+2029
    default: return {2, 1};
  }
}

}  // namespace

ScalarPlace place_in_scalar(std::string_view text, ScalarStart start, bool plain, std::string_view value,
                            std::size_t offset) {
  offset = std::min(offset, value.size());
  ScalarPlace at{std::max(start.line, 0), std::max(start.column, 0)};
  if (start.pos < 0 || static_cast<std::size_t>(start.pos) >= text.size()) {
    at.column += static_cast<int>(offset) + (plain ? 0 : 1);
    return at;
  }
  std::size_t i = static_cast<std::size_t>(start.pos);
  const auto advance = [&](std::size_t n) {
    for (; n > 0 && i < text.size(); --n, ++i) {
      if (text[i] == '\n') {
        ++at.line;
        at.column = 0;
      } else {
        ++at.column;
      }
    }
  };
  char style = 0;  // 0 plain, '"', '\'', or '|' / '>' for block scalars
  if (text[i] == '"' || text[i] == '\'') {
    style = text[i];
    advance(1);
  } else if (text[i] == '|' || text[i] == '>') {
    style = text[i];
    while (i < text.size() && text[i] != '\n') advance(1);  // the header: indicators, a comment
  }
  std::size_t v = 0;
  while (v < offset && i < text.size()) {
    const char c = text[i];
    if (style == '"' && c == '"') break;
    if (style == '\'' && c == '\'') {
      if (i + 1 >= text.size() || text[i + 1] != '\'') break;
      ++v;
      advance(2);
      continue;
    }
    if (style == '"' && c == '\\') {
      if (i + 1 < text.size() && (text[i + 1] == '\n' || text[i + 1] == '\r')) {
        // An escaped line break: it and the next line's indentation are no part of the value.
        advance(1);
        while (i < text.size() && (text[i] == '\r' || text[i] == '\n')) advance(1);
        while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) advance(1);
        continue;
      }
      const auto [raw, bytes] = escape_size(text, i);
      if (v + bytes > offset) break;
      v += bytes;
      advance(raw);
      continue;
    }
    if (blank(c)) {
      // A run of blanks holding a line break is folded (to a space, or to line breaks, or
      // nothing at a block scalar's start): the run maps to the blanks the value has here.
      std::size_t j = i;
      bool line_break = false;
      for (; j < text.size() && blank(text[j]); ++j) line_break = line_break || text[j] == '\n';
      if (line_break) {
        std::size_t w = v;
        while (w < value.size() && (value[w] == ' ' || value[w] == '\n')) ++w;
        if (w > offset) break;
        v = w;
        advance(j - i);
        continue;
      }
    }
    ++v;
    advance(1);
  }
  return at;
}

}  // namespace diorama
