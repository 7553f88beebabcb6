// The model importer on a .md3 file (see fuzz_model.h): header, counts and offsets, frames,
// surfaces, tags and shader names; a skin it names is looked for in the scratch folder.
#include "fuzz/fuzz_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  diorama::fuzz::import_model_bytes(data, size, "model.md3");
  return 0;
}
