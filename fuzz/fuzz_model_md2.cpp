// The model importer on a .md2 file (see fuzz_model.h): header, counts and offsets, frames,
// triangles and skin names; a skin it names is looked for in the scratch folder.
#include "fuzz/fuzz_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  diorama::fuzz::import_model_bytes(data, size, "model.md2");
  return 0;
}
