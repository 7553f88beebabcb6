# Benchmarks: programs and scripts that measure, never run by ctest.

# raw-gl-floor: the showcase drawn by straight-line GL with the player's shaders, the floor the
# player's frame times are compared with (bench/player_bench.sh).
find_package(OpenGL REQUIRED COMPONENTS EGL)  # imported targets are per directory

# The same shader files the player embeds, embedded again into this directory's own headers so
# the floor shares no code with the renderer but compiles byte-identical sources.
set(floor_shader_headers)
foreach(shader mesh.vert shading.frag sky.vert sky.frag)
  string(REPLACE "." "_" shader_id ${shader})
  set(header ${CMAKE_CURRENT_BINARY_DIR}/generated/floor_shader_${shader_id}.h)
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/player/shaders/${shader}
            -DOUTPUT=${header} -DNAME=kShader_${shader_id} -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/player/shaders/${shader} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "Embedding shader ${shader} for raw-gl-floor")
  list(APPEND floor_shader_headers ${header})
endforeach()

add_executable(raw-gl-floor raw_gl_floor.cpp ${floor_shader_headers})
target_include_directories(raw-gl-floor PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(raw-gl-floor PRIVATE
  diorama_pack diorama_pose diorama_glad diorama_common OpenGL::EGL glm::glm PkgConfig::STB diorama_warnings)
