// --report FILE.json: what one compile read, wrote, spent its time on and said, for CI to keep
// beside the pack. The schema is documented in docs/cli.md ("The compile report"); its
// "report_version" changes only when a field changes meaning or goes away.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "compiler/base/diagnostics.h"
#include "compiler/compile.h"

namespace diorama {

inline constexpr int kReportVersion = 1;

// What only the caller knows: the run's outcome and what it wrote.
struct ReportRun {
  std::string_view tool_version;
  int exit_status = 0;                  // what the program exits with
  std::span<const std::uint8_t> pack;   // the written pack's bytes; empty when none was written
};

// The report as JSON text (UTF-8; bytes of paths or messages that are not are replaced by
// U+FFFD), deterministic for the same compile but for the stage timings.
std::string report_json(const CompileOptions& options, const CompileReport& report, const Diagnostics& diags,
                        const ReportRun& run);

// Writes `text` to `path` atomically. Refuses (E0502) a path that is one of the compile's
// inputs, its pack or its depfile; any other failure is E0504. Nothing half-written either way.
bool write_report(const std::filesystem::path& path, std::string_view text, const CompileOptions& options,
                  const CompileReport& report, Diagnostics& diags);

}  // namespace diorama
