# The bake stage: the validated scene and its imported models into pack records.
add_library(diorama_bake STATIC bake.cpp bake_tangents.cpp bake_motion.cpp bake_scene.cpp)
target_link_libraries(diorama_bake
  PUBLIC diorama_scene diorama_import diorama_pack diorama_cache
  PRIVATE diorama_warnings PkgConfig::XXHASH)
