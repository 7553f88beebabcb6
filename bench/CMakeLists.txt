# Benchmarks: programs and scripts that measure, never run by ctest.

# raw-gl-floor: the showcase drawn by straight-line GL with the player's shaders, the floor the
# player's frame times are compared with (bench/player_bench.sh).
find_package(OpenGL REQUIRED COMPONENTS EGL)  # imported targets are per directory

# It assembles its programs with the shading library, as the player does, so it shares no code
# with the renderer but compiles byte-identical sources.
add_executable(raw-gl-floor raw_gl_floor.cpp)
target_link_libraries(raw-gl-floor PRIVATE
  diorama_shading diorama_pack diorama_pose diorama_glad diorama_common OpenGL::EGL glm::glm PkgConfig::STB diorama_warnings)

# render-bench: N animated cubes drawn instanced, one draw per cube, and as one static mesh of
# the same triangles, side by side in one process (bench/render_bench.cpp).
add_executable(render-bench render_bench.cpp)
target_link_libraries(render-bench PRIVATE diorama_render diorama_pack glm::glm diorama_warnings)

# pose-bench: one frame of posing, 100,000 rigid animated entities and 1,000 skinned characters,
# on one core, with Google Benchmark (Debian libbenchmark-dev).
find_package(benchmark REQUIRED)
add_executable(pose-bench pose_bench.cpp)
target_link_libraries(pose-bench PRIVATE diorama_pose benchmark::benchmark diorama_warnings)
