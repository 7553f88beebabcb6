# The pack format: the only code the compiler and the player share.
add_library(diorama_pack STATIC pack_writer.cpp pack_reader.cpp pack_verify.cpp pack_streams.cpp expression.cpp)
target_include_directories(diorama_pack PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(diorama_pack PRIVATE diorama_warnings PkgConfig::XXHASH)
