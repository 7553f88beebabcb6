#include "compiler/base/diagnostics.h"

#include <algorithm>
#include <array>
#include <charconv>

namespace diorama {
namespace {

constexpr CodeInfo kCodes[] = {
#define DIORAMA_X(id, str, cat, summary) {Code::id, str, Category::cat, summary},
    DIORAMA_DIAGNOSTICS(DIORAMA_X)
#undef DIORAMA_X
};

}  // namespace

const CodeInfo& info(Code code) { return kCodes[static_cast<std::size_t>(code)]; }

std::vector<CodeInfo> all_codes() { return {std::begin(kCodes), std::end(kCodes)}; }

void Diagnostics::error(Code code, SourceLoc loc, std::string message) {
  items_.push_back({Severity::Error, code, std::move(loc), std::move(message)});
  ++error_count_;
}

void Diagnostics::warning(Code code, SourceLoc loc, std::string message) {
  items_.push_back({Severity::Warning, code, std::move(loc), std::move(message)});
}

void Diagnostics::note(SourceLoc loc, std::string message) {
  const Code code = items_.empty() ? Code::Internal : items_.back().code;
  items_.push_back({Severity::Note, code, std::move(loc), std::move(message)});
}

void Diagnostics::append(const Diagnostics& other) {
  items_.insert(items_.end(), other.items_.begin(), other.items_.end());
  error_count_ += other.error_count_;
}

bool Diagnostics::contains(Code code) const {
  return std::any_of(items_.begin(), items_.end(), [&](const Diagnostic& d) {
    return d.code == code && d.severity != Severity::Note;
  });
}

Category Diagnostics::worst_category() const {
  Category worst = Category::Input;
  for (const Diagnostic& d : items_) {
    if (d.severity != Severity::Error) continue;
    const Category c = info(d.code).category;
    if (c == Category::Internal) return c;
    if (c == Category::Io) worst = c;
  }
  return worst;
}

std::string format(const Diagnostic& d) {
  std::string out = d.loc.file.empty() ? std::string("<input>") : d.loc.file;
  if (d.loc.line > 0) {
    out += ':' + std::to_string(d.loc.line);
    if (d.loc.column > 0) out += ':' + std::to_string(d.loc.column);
  }
  switch (d.severity) {
    case Severity::Error: out += ": error["; break;
    case Severity::Warning: out += ": warning["; break;
    case Severity::Note: out += ": note: "; break;
  }
  if (d.severity != Severity::Note) {
    out += info(d.code).id;
    out += "]: ";
  }
  out += d.message;
  return out;
}

std::string format_number(float v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string closest_match(std::string_view name, const std::vector<std::string>& candidates) {
  // A typo changes a few characters; beyond a third of the name it is a different name.
  const std::size_t limit = std::max<std::size_t>(1, name.size() / 3);
  std::string best;
  std::size_t best_distance = limit + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(name, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

}  // namespace diorama
