#include "common/progress.h"

namespace diorama {

ProgressLine::ProgressLine(bool enabled, Clock clock, Sink sink, std::chrono::milliseconds delay)
    : enabled_(enabled), clock_(std::move(clock)), sink_(std::move(sink)), delay_(delay) {
  if (enabled_) start_ = clock_();
}

ProgressLine::~ProgressLine() { clear(); }

std::string ProgressLine::text(std::string_view stage, std::size_t done, std::size_t total) {
  std::string t(stage);
  if (total > 0) t += " " + std::to_string(done) + "/" + std::to_string(total) + (total == 1 ? " model" : " models");
  return t + "\u2026";
}

void ProgressLine::update(std::string_view stage, std::size_t done, std::size_t total) {
  if (!enabled_ || clock_() - start_ < delay_) return;
  std::string t = text(stage, done, total);
  if (drawn_ && t == last_) return;
  // "\r" back to the line's start, then the text, then erase what a longer earlier text left.
  sink_("\r" + t + "\x1b[K");
  drawn_ = true;
  last_ = std::move(t);
}

void ProgressLine::clear() {
  if (!drawn_) return;
  sink_("\r\x1b[K");
  drawn_ = false;
  last_.clear();
}

ProgressLine::Sink file_sink(std::FILE* f) {
  return [f](std::string_view s) {
    std::fwrite(s.data(), 1, s.size(), f);
    std::fflush(f);
  };
}

}  // namespace diorama
