// Helpers shared by the fuzz targets: a per-process scratch folder for the parsers that read
// files (the scene loader, the model importers), removed when the process exits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <unistd.h>

namespace diorama::fuzz {

// A folder of its own for this process, so that parallel fuzzers (libFuzzer -jobs, ctest -j)
// never read each other's half-written inputs.
class ScratchDir {
 public:
  ScratchDir() {
    std::error_code ec;
    path_ = std::filesystem::temp_directory_path(ec) / ("diorama-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path_, ec);
    path_ = std::filesystem::canonical(path_, ec);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

  // Replaces `name` in the folder with the bytes; returns its path (empty when it could not be
  // written, which the caller treats as nothing to test).
  std::filesystem::path write(const std::string& name, const std::uint8_t* data, std::size_t size) const {
    const std::filesystem::path file = path_ / name;
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (size > 0) out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) return {};
    return file;
  }

 private:
  std::filesystem::path path_;
};

// One per process; constructed on first use, its destructor runs at exit. Const: nothing in it
// changes after construction (the files inside it do).
inline const ScratchDir& scratch() {
  static const ScratchDir dir;
  return dir;
}

}  // namespace diorama::fuzz
