# The compiler: stages of free functions over plain structs, one library per folder
# (base, image, import, glsl, scene, bake, pack_info), run in order by compile.cpp.
add_subdirectory(base)
add_subdirectory(image)
add_subdirectory(import)
add_subdirectory(glsl)
add_subdirectory(scene)
add_subdirectory(cache)
add_subdirectory(bake)
add_subdirectory(pack_info)
add_subdirectory(outputs)

add_library(diorama_compiler STATIC compile.cpp)
target_link_libraries(diorama_compiler
  PUBLIC diorama_bake diorama_pack_info diorama_outputs
  PRIVATE diorama_warnings)

add_executable(diorama-compile main.cpp)
target_link_libraries(diorama-compile PRIVATE diorama_compiler diorama_warnings)
set_target_properties(diorama-compile PROPERTIES EXPORT_NAME compile)  # Diorama::compile
install(TARGETS diorama-compile EXPORT DioramaTargets RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
