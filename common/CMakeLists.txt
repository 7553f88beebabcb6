# Small file utilities shared by the compiler, the player and the diff tool.
add_library(diorama_common STATIC atomic_write.cpp interrupt.cpp read_file.cpp)
target_include_directories(diorama_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(diorama_common PRIVATE diorama_warnings)
