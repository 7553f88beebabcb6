# --info: a verified pack's summary, as text or JSON; --diff: what changed between two packs.
add_library(diorama_pack_info STATIC pack_info.cpp pack_diff.cpp)
target_link_libraries(diorama_pack_info
  PUBLIC diorama_base diorama_pack
  PRIVATE diorama_warnings diorama_import diorama_shading nlohmann_json::nlohmann_json PkgConfig::XXHASH)
