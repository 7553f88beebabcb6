# The import cache: imported models and mipmapped images kept across compiles (cache.h).
add_library(diorama_cache STATIC cache.cpp cache_entry.cpp)
target_link_libraries(diorama_cache
  PUBLIC diorama_import diorama_image diorama_base
  PRIVATE diorama_warnings PkgConfig::XXHASH)
# Part of every entry's key and header: a new compiler version never trusts an old entry.
target_compile_definitions(diorama_cache PRIVATE DIORAMA_PROJECT_VERSION="${PROJECT_VERSION}")
