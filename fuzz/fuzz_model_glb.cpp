// The model importer on a .glb file (see fuzz_model.h).
#include "fuzz/fuzz_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  diorama::fuzz::import_model_bytes(data, size, "model.glb");
  return 0;
}
