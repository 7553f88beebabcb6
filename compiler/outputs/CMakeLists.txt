# What a compile writes beside the pack for build systems and CI: the -MD depfile (written
# with the pack, both or neither) and the --report JSON.
add_library(diorama_outputs STATIC depfile.cpp report.cpp)
target_link_libraries(diorama_outputs
  PUBLIC diorama_bake
  PRIVATE diorama_warnings nlohmann_json::nlohmann_json)
