# The shading catalogue and the GLSL programs built from it. Both the compiler (which checks
# materials and custom shaders against it) and the player (which compiles the programs) link
# it; it knows nothing of GL or of either program.

# Every file under glsl/, embedded as one table (glob with CONFIGURE_DEPENDS: a new model file
# is picked up without editing this list).
file(GLOB_RECURSE glsl_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/glsl
     ${CMAKE_CURRENT_SOURCE_DIR}/glsl/*.glsl ${CMAKE_CURRENT_SOURCE_DIR}/glsl/*.vert
     ${CMAKE_CURRENT_SOURCE_DIR}/glsl/*.frag)
list(SORT glsl_files)
set(glsl_inputs)
foreach(f ${glsl_files})
  list(APPEND glsl_inputs ${CMAKE_CURRENT_SOURCE_DIR}/glsl/${f})
endforeach()
set(glsl_header ${CMAKE_CURRENT_BINARY_DIR}/generated/shading/glsl_files.h)
add_custom_command(
  OUTPUT ${glsl_header}
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/glsl -DOUTPUT=${glsl_header}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_glsl.cmake
  DEPENDS ${glsl_inputs} ${PROJECT_SOURCE_DIR}/cmake/embed_glsl.cmake
  COMMENT "Embedding the GLSL sources"
  VERBATIM)

add_library(diorama_shading STATIC catalogue.cpp program_source.cpp ${glsl_header})
target_include_directories(diorama_shading PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(diorama_shading PUBLIC diorama_pack PRIVATE diorama_warnings)

# The analytic models' formulas once more in double precision on the CPU (no GL), for the tests
# that hold the GLSL to them (tests/brdf_reference_test.cpp, tests/brdf_render_test.cpp).
add_library(diorama_brdf_reference STATIC brdf_reference.cpp)
target_include_directories(diorama_brdf_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(diorama_brdf_reference PUBLIC glm::glm PRIVATE diorama_warnings)
