// The import cache's entry reader (compiler/cache/cache_entry.h): a cache folder is input the
// compiler did not write this run, so every entry must come back as a model, images or a
// reason, never a crash, a huge allocation or a model whose indices point outside it.
//
// Almost every mutation breaks the payload hash, which open_entry checks first, so the bytes
// after the header are also parsed directly as both payload kinds: that is what lets the
// fuzzer reach the model and mip-chain readers.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "compiler/cache/cache_entry.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace diorama::cache;
  const std::span<const std::uint8_t> bytes(data, size);
  // The key as the header gives it, so a well-formed entry opens.
  constexpr std::size_t kKeyAt = 16, kVersionSizeAt = 56, kFixed = 64;
  Key key{};
  if (size >= kKeyAt + key.size()) std::memcpy(key.data(), data + kKeyAt, key.size());
  for (const EntryKind kind : {EntryKind::Model, EntryKind::Images}) {
    const auto opened = open_entry(bytes, kind, key);
    if (const auto* payload = std::get_if<std::span<const std::uint8_t>>(&opened)) {
      if (kind == EntryKind::Model) (void)read_model_entry(*payload);
      else (void)read_images_entry(*payload);
    }
  }
  std::span<const std::uint8_t> payload = bytes;
  if (size >= kFixed) {
    std::uint64_t version_size = 0;
    std::memcpy(&version_size, data + kVersionSizeAt, sizeof version_size);
    if (version_size <= size - kFixed) payload = bytes.subspan(kFixed + static_cast<std::size_t>(version_size));
  }
  (void)read_model_entry(payload);
  (void)read_images_entry(payload);
  return 0;
}
