# Diagnostics and file access: used by every stage.
add_library(diorama_base STATIC diagnostics.cpp diagnostic_format.cpp paths.cpp)
target_include_directories(diorama_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(diorama_base PUBLIC diorama_common PRIVATE diorama_warnings PkgConfig::XXHASH nlohmann_json::nlohmann_json)
