// Replays the committed seed corpus through every fuzz target, then a deterministic, bounded
// mutation pass over each seed, so that the parsers' robustness is checked by every ctest run,
// with GCC too, without libFuzzer. A crash, an abort, an uncaught exception or a sanitizer
// report (in a DIORAMA_SANITIZE build) fails the run; inputs the parsers refuse are the point.
//
//   fuzz_replay [--mutations N] [--verbose] CORPUS_DIR
//       every target on CORPUS_DIR/<target>/*, and N mutants of each file (default 200).
//       Each target needs a corpus folder and each folder a target, so neither can be forgotten.
//   fuzz_replay --run TARGET FILE...
//       the files as they are, through one target (a reproducer, or a libFuzzer crash file).
//   fuzz_replay --mutant TARGET SEED_FILE INDEX OUT_FILE
//       writes mutant INDEX of SEED_FILE for TARGET, as the mutation pass made it.
//
// A crash prints nothing of its own; rerun with --verbose, whose last line names the target,
// seed and mutant index, then --mutant writes that input. Mutant k of a seed depends only on the
// target's name, the seed file's name and k, so it is the same on every machine and every run.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz/targets.h"

#define DIORAMA_DECLARE_TARGET(name) extern "C" int name(const std::uint8_t* data, std::size_t size);
DIORAMA_FUZZ_TARGETS(DIORAMA_DECLARE_TARGET)
#undef DIORAMA_DECLARE_TARGET

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;
using Entry = int (*)(const std::uint8_t*, std::size_t);

std::map<std::string, Entry> registry() {
  std::map<std::string, Entry> targets;
#define DIORAMA_REGISTER_TARGET(name) targets.emplace(#name, &name);
  DIORAMA_FUZZ_TARGETS(DIORAMA_REGISTER_TARGET)
#undef DIORAMA_REGISTER_TARGET
  return targets;
}

bool read_bytes(const fs::path& path, Bytes& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

bool write_bytes(const fs::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  return static_cast<bool>(out);
}

// FNV-1a: a fixed hash (std::hash may differ between library versions).
std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Mutant `index` of `seed`: one to four edits of the kinds libFuzzer starts with. std::mt19937_64's
// output is fixed by the standard; the distributions are not, so only its raw output is used.
Bytes mutate(const Bytes& seed, const std::string& target, const std::string& seed_name, std::uint64_t index) {
  std::mt19937_64 rng(fnv1a(target + "/" + seed_name) ^ (index * 0x9E3779B97F4A7C15ull));
  const auto below = [&rng](std::size_t n) { return n == 0 ? std::size_t{0} : static_cast<std::size_t>(rng() % n); };
  static constexpr std::uint8_t kInteresting[] = {0x00, 0x01, 0x7F, 0x80, 0xFF, '\n', '"', '[', '{', ':', '-', '9'};
  Bytes b = seed;
  const std::size_t edits = 1 + below(4);
  for (std::size_t e = 0; e < edits; ++e) {
    switch (below(8)) {
      case 0:  // flip one bit
        if (!b.empty()) b[below(b.size())] ^= static_cast<std::uint8_t>(1u << below(8));
        break;
      case 1:  // a random byte
        if (!b.empty()) b[below(b.size())] = static_cast<std::uint8_t>(rng());
        break;
      case 2:  // an interesting byte
        if (!b.empty()) b[below(b.size())] = kInteresting[below(std::size(kInteresting))];
        break;
      case 3:  // truncate
        b.resize(below(b.size() + 1));
        break;
      case 4: {  // insert a few random bytes
        const std::size_t at = below(b.size() + 1), n = 1 + below(8);
        Bytes ins(n);
        for (std::uint8_t& x : ins) x = static_cast<std::uint8_t>(rng());
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), ins.begin(), ins.end());
        break;
      }
      case 5: {  // erase a range
        if (b.empty()) break;
        const std::size_t at = below(b.size()), n = 1 + below(std::min<std::size_t>(b.size() - at, 64));
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + n));
        break;
      }
      case 6: {  // duplicate a range in place (repeated structure: nesting, chunks, records)
        if (b.empty() || b.size() > (1u << 20)) break;
        const std::size_t at = below(b.size()), n = 1 + below(std::min<std::size_t>(b.size() - at, 64));
        const Bytes copy(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + n));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), copy.begin(), copy.end());
        break;
      }
      default: {  // overwrite 4 bytes with a little-endian boundary value (sizes, counts, offsets)
        if (b.size() < 4) break;
        static constexpr std::uint32_t kValues[] = {0u, 1u, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu, 0xFFFFu, 0x10000u};
        const std::uint32_t v = kValues[below(std::size(kValues))];
        const std::size_t at = below(b.size() - 3);
        for (int k = 0; k < 4; ++k) b[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
        break;
      }
    }
  }
  return b;
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

int usage() {
  std::fprintf(stderr,
               "usage: fuzz_replay [--mutations N] [--verbose] CORPUS_DIR\n"
               "       fuzz_replay --run TARGET FILE...\n"
               "       fuzz_replay --mutant TARGET SEED_FILE INDEX OUT_FILE\n");
  return 2;
}

// Slow single inputs are reported: a parser that takes seconds on a small file is a hang in
// waiting, even when this run's timeout is not reached.
constexpr double kSlowSeconds = 1.0;

int replay(const fs::path& corpus, std::uint64_t mutations, bool verbose) {
  const std::map<std::string, Entry> targets = registry();
  int problems = 0;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(corpus, ec))
    if (e.is_directory() && !targets.contains(e.path().filename().string())) {
      std::fprintf(stderr, "%s: corpus folder without a fuzz target\n", e.path().c_str());
      ++problems;
    }
  if (ec) {
    std::fprintf(stderr, "%s: %s\n", corpus.c_str(), ec.message().c_str());
    return 1;
  }
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  std::uint64_t total = 0;
  for (const auto& [name, entry] : targets) {
    const std::vector<fs::path> seeds = files_in(corpus / name);
    if (seeds.empty()) {
      std::fprintf(stderr, "%s: fuzz target without seeds in %s\n", name.c_str(), (corpus / name).c_str());
      ++problems;
      continue;
    }
    const Clock::time_point target_start = Clock::now();
    std::uint64_t runs = 0;
    for (const fs::path& seed_path : seeds) {
      Bytes seed;
      if (!read_bytes(seed_path, seed)) {
        std::fprintf(stderr, "%s: cannot read\n", seed_path.c_str());
        ++problems;
        continue;
      }
      const std::string seed_name = seed_path.filename().string();
      for (std::uint64_t k = 0; k <= mutations; ++k) {
        // Input 0 is the seed itself; 1..mutations are its mutants.
        const Bytes input = k == 0 ? seed : mutate(seed, name, seed_name, k);
        if (verbose) {
          std::printf("%s %s #%llu (%zu bytes)\n", name.c_str(), seed_path.c_str(), static_cast<unsigned long long>(k),
                      input.size());
          std::fflush(stdout);
        }
        const Clock::time_point t0 = Clock::now();
        entry(input.data(), input.size());
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        if (seconds > kSlowSeconds)
          std::fprintf(stderr, "slow: %s %s #%llu took %.2f s\n", name.c_str(), seed_path.c_str(),
                       static_cast<unsigned long long>(k), seconds);
        ++runs;
      }
    }
    total += runs;
    std::printf("%-18s %3zu seeds %6llu inputs %7.2f s\n", name.c_str(), seeds.size(),
                static_cast<unsigned long long>(runs),
                std::chrono::duration<double>(Clock::now() - target_start).count());
  }
  std::printf("%llu inputs through %zu targets in %.2f s\n", static_cast<unsigned long long>(total), targets.size(),
              std::chrono::duration<double>(Clock::now() - start).count());
  return problems == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const std::map<std::string, Entry> targets = registry();
  const auto find = [&targets](const std::string& name) -> Entry {
    const auto it = targets.find(name);
    if (it == targets.end()) std::fprintf(stderr, "no fuzz target '%s'\n", name.c_str());
    return it == targets.end() ? nullptr : it->second;
  };
  if (args.size() >= 3 && args[0] == "--run") {
    const Entry entry = find(args[1]);
    if (!entry) return 2;
    for (std::size_t i = 2; i < args.size(); ++i) {
      Bytes input;
      if (!read_bytes(args[i], input)) {
        std::fprintf(stderr, "%s: cannot read\n", args[i].c_str());
        return 1;
      }
      entry(input.data(), input.size());
      std::printf("%s: ok\n", args[i].c_str());
    }
    return 0;
  }
  if (args.size() == 5 && args[0] == "--mutant") {
    if (!find(args[1])) return 2;
    Bytes seed;
    if (!read_bytes(args[2], seed)) {
      std::fprintf(stderr, "%s: cannot read\n", args[2].c_str());
      return 1;
    }
    const std::uint64_t index = std::strtoull(args[3].c_str(), nullptr, 10);
    const Bytes input = index == 0 ? seed : mutate(seed, args[1], fs::path(args[2]).filename().string(), index);
    if (!write_bytes(args[4], input)) {
      std::fprintf(stderr, "%s: cannot write\n", args[4].c_str());
      return 1;
    }
    return 0;
  }
  std::uint64_t mutations = 200;
  bool verbose = false;
  std::string corpus;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--mutations" && i + 1 < args.size()) {
      mutations = std::strtoull(args[++i].c_str(), nullptr, 10);
    } else if (args[i] == "--verbose") {
      verbose = true;
    } else if (corpus.empty() && !args[i].starts_with("--")) {
      corpus = args[i];
    } else {
      return usage();
    }
  }
  if (corpus.empty()) return usage();
  return replay(corpus, mutations, verbose);
}
