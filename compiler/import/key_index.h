// Numbers distinct keys in the order they first appear. The mesh importers share vertices by
// key (position, normal, uv bits) over millions of corners, where std::unordered_map's node
// per key and its chained buckets were a large part of an import: this is one flat
// open-addressing table of numbers into a flat list of keys. Internal to diorama_import.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace diorama {

// Keys are N 32-bit words, compared bit for bit (so callers decide, say, whether -0 is +0).
template <std::size_t N>
class KeyIndex {
 public:
  using Key = std::array<std::uint32_t, N>;

  // The key's number, and whether it is new (numbers are 0, 1, 2, ... in order of insertion).
  std::pair<std::uint32_t, bool> insert(const Key& key) {
    // At most half full, so that a probe meets an empty slot soon.
    if (2 * (keys_.size() + 1) > slots_.size()) rehash(slots_.empty() ? 1024 : 2 * slots_.size());
    for (std::size_t i = hash(key) & mask_;; i = (i + 1) & mask_) {
      const std::uint32_t s = slots_[i];
      if (s == kEmpty) {
        slots_[i] = static_cast<std::uint32_t>(keys_.size());
        keys_.push_back(key);
        return {slots_[i], true};
      }
      if (equal(keys_[s], key)) return {s, false};
    }
  }
  std::size_t size() const { return keys_.size(); }
  // The key's number, or kMissing when it was never inserted.
  static constexpr std::uint32_t kMissing = 0xFFFFFFFFu;
  std::uint32_t find(const Key& key) const {
    if (slots_.empty()) return kMissing;
    for (std::size_t i = hash(key) & mask_;; i = (i + 1) & mask_) {
      const std::uint32_t s = slots_[i];
      if (s == kEmpty || equal(keys_[s], key)) return s;
    }
  }

  // Word by word: std::array's == compiles to a call to memcmp, which showed in profiles.
  static bool equal(const Key& a, const Key& b) {
    bool same = true;
    for (std::size_t i = 0; i < N; ++i) same &= a[i] == b[i];
    return same;
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;

  // Linear probing needs every key bit to reach the low bits the table uses: a multiply per
  // word, then MurmurHash3's finaliser.
  static std::uint64_t hash(const Key& key) {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (const std::uint32_t x : key) h = (h ^ x) * 0xFF51AFD7ED558CCDull;
    h ^= h >> 33;
    h *= 0xC4CEB9FE1A85EC53ull;
    h ^= h >> 33;
    return h;
  }

  void rehash(std::size_t capacity) {
    slots_.assign(capacity, kEmpty);
    mask_ = capacity - 1;
    for (std::size_t k = 0; k < keys_.size(); ++k) {
      std::size_t i = hash(keys_[k]) & mask_;
      while (slots_[i] != kEmpty) i = (i + 1) & mask_;
      slots_[i] = static_cast<std::uint32_t>(k);
    }
  }

  std::vector<std::uint32_t> slots_;  // kEmpty, or a number into keys_; a power of two long
  std::vector<Key> keys_;
  std::size_t mask_ = 0;
};

}  // namespace diorama
