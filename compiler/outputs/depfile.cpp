#include "compiler/outputs/depfile.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <variant>

#include "common/atomic_write.h"

namespace diorama {

namespace fs = std::filesystem;

std::optional<std::string> escape_make_path(std::string_view path) {
  std::string out;
  out.reserve(path.size() + 8);
  std::size_t backslashes = 0;  // how many backslashes end `out` so far
  for (const char c : path) {
    switch (c) {
      case '\n':
      case '\r':
      case '\0':
        return std::nullopt;
      case ' ':
      case '\t':
        out.append(backslashes + 1, '\\');
        break;
      case '#':
      case ':':
        out += '\\';
        break;
      case '$':
        out += '$';
        break;
      default:
        break;
    }
    out += c;
    backslashes = c == '\\' ? backslashes + 1 : 0;
  }
  return out;
}

std::optional<std::string> depfile_text(const fs::path& target, std::span<const fs::path> prerequisites,
                                        fs::path* unwritable) {
  const auto fail = [&](const fs::path& p) -> std::optional<std::string> {
    if (unwritable) *unwritable = p;
    return std::nullopt;
  };
  const auto t = escape_make_path(target.native());
  if (!t) return fail(target);
  std::string text = *t + ":";
  std::vector<std::string_view> seen;
  for (const fs::path& p : prerequisites) {
    if (std::find(seen.begin(), seen.end(), p.native()) != seen.end()) continue;
    seen.push_back(p.native());
    const auto e = escape_make_path(p.native());
    if (!e) return fail(p);
    text += " \\\n  " + *e;
  }
  text += "\n";
  return text;
}

namespace {

using Pending = std::unique_ptr<PendingFile>;

// A temporary for `target` holding `bytes`, or nullptr after reporting `code`.
Pending prepare(const fs::path& target, std::span<const std::uint8_t> bytes, FileSystemCalls& calls, Code code,
                std::string_view consequence, Diagnostics& diags) {
  auto created = PendingFile::create(target, calls);
  if (!created) {
    diags.error(code, {target.string(), 0, 0}, created.error() + std::string(consequence));
    return nullptr;
  }
  Pending file = std::move(*created);
  if (auto written = file->write(bytes); !written) {
    diags.error(code, {target.string(), 0, 0}, written.error() + std::string(consequence));
    return nullptr;
  }
  return file;
}

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace

bool write_pack_and_depfile(const fs::path& pack, std::span<const std::uint8_t> bytes, const fs::path& depfile,
                            const InputFiles& inputs, Diagnostics& diags) {
  FileSystemCalls calls;
  if (depfile.empty()) {
    if (auto written = write_file_atomically(pack, bytes, calls); !written) {
      diags.error(Code::OutputWrite, {pack.string(), 0, 0}, written.error());
      return false;
    }
    return true;
  }

  constexpr std::string_view kPackNotWritten = "; the pack was not written either";
  if (!check_output_is_not_input(depfile, inputs, diags)) return false;
  {
    std::error_code ec1, ec2;
    if (fs::equivalent(depfile, pack, ec1) || fs::weakly_canonical(depfile, ec1) == fs::weakly_canonical(pack, ec2)) {
      diags.error(Code::OutputIsInput, {depfile.string(), 0, 0},
                  "the depfile and the pack are the same file; nothing was written (choose another -MF path)");
      return false;
    }
  }
  std::vector<fs::path> prerequisites;
  for (const InputFiles::File& f : inputs.files()) prerequisites.push_back(f.path);
  fs::path bad;
  const auto text = depfile_text(pack, prerequisites, &bad);
  if (!text) {
    diags.error(Code::DepfileWrite, {depfile.string(), 0, 0},
                "'" + bad.string() + "' holds a newline or NUL, which a depfile cannot express" +
                    std::string(kPackNotWritten));
    return false;
  }
  {
    std::error_code ec;
    if (fs::is_directory(depfile, ec)) {
      diags.error(Code::DepfileWrite, {depfile.string(), 0, 0}, "is a directory" + std::string(kPackNotWritten));
      return false;
    }
  }

  Pending pack_file = prepare(pack, bytes, calls, Code::OutputWrite, "", diags);
  if (!pack_file) return false;
  Pending dep_file = prepare(depfile, bytes_of(*text), calls, Code::DepfileWrite, kPackNotWritten, diags);
  if (!dep_file) return false;  // both temporaries are discarded; neither target changed
  // Flushing the pack now leaves its commit little that can fail once the depfile is renamed.
  if (calls.fsync(pack_file->fd()) != 0) {
    diags.error(Code::OutputWrite, {pack.string(), 0, 0}, std::string("cannot flush: ") + std::strerror(errno));
    return false;
  }
  if (auto committed = dep_file->commit(); !committed) {
    diags.error(Code::DepfileWrite, {depfile.string(), 0, 0}, committed.error() + std::string(kPackNotWritten));
    return false;
  }
  if (auto committed = pack_file->commit(); !committed) {
    diags.error(Code::OutputWrite, {pack.string(), 0, 0}, committed.error());
    return false;
  }
  return true;
}

}  // namespace diorama
