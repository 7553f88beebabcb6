// A single self-overwriting progress line on a terminal ("import 3/12 models"), for
// diorama-compile. It draws only when the stream is a terminal (the caller says so: main()
// asks isatty), never when disabled (-q), and only once the work has run for `delay`, so a
// fast compile prints nothing. The clock is passed in, so a test checks the timing without
// sleeping. Not thread-safe: call it from one thread (compile() calls its progress callback
// from the compiling thread only).
#pragma once

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>

namespace diorama {

class ProgressLine {
 public:
  using Clock = std::function<std::chrono::steady_clock::time_point()>;
  // Receives the bytes to write (a line drawn with '\r' and cleared with "\r\x1b[K").
  using Sink = std::function<void(std::string_view)>;

  // `enabled`: stream is a terminal and not -q. The start time is read from `clock` now.
  ProgressLine(bool enabled, Clock clock, Sink sink,
               std::chrono::milliseconds delay = std::chrono::milliseconds(1000));
  // Clears the line if one is drawn, so nothing is left behind.
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Shows `stage` ("import") with done/total when total > 0 ("import 3/12 models"), once the
  // delay has passed; the same text is not redrawn.
  void update(std::string_view stage, std::size_t done, std::size_t total);
  // Removes the line (before diagnostics or the summary print); a later update draws again.
  void clear();

  // The text a given update shows, without control characters.
  static std::string text(std::string_view stage, std::size_t done, std::size_t total);

 private:
  bool enabled_;
  Clock clock_;
  Sink sink_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::milliseconds delay_;
  bool drawn_ = false;
  std::string last_;
};

// A sink writing to `f` and flushing it.
ProgressLine::Sink file_sink(std::FILE* f);

}  // namespace diorama
