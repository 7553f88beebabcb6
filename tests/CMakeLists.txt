include(GoogleTest)

# Tests read shared third-party assets from ../shared/assets (next to the checkout, as in CI)
# and the project's own data from tests/data.
set(DIORAMA_SHARED_ASSETS "${PROJECT_SOURCE_DIR}/../shared/assets" CACHE PATH "Third-party test assets")
get_filename_component(DIORAMA_SHARED_ASSETS "${DIORAMA_SHARED_ASSETS}" ABSOLUTE)

function(diorama_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE diorama_warnings GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    DIORAMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DIORAMA_SHARED_ASSETS="${DIORAMA_SHARED_ASSETS}"
    DIORAMA_COMPILE_EXE="$<TARGET_FILE:diorama-compile>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endfunction()

diorama_test(pack_test pack_roundtrip_test.cpp pack_reader_test.cpp)
target_link_libraries(pack_test PRIVATE diorama_pack PkgConfig::XXHASH)

diorama_test(base_test diagnostics_test.cpp paths_test.cpp)
target_link_libraries(base_test PRIVATE diorama_base)

diorama_test(image_test image_test.cpp)
target_link_libraries(image_test PRIVATE diorama_image PkgConfig::STB)

diorama_test(import_test mesh_import_test.cpp gltf_import_test.cpp gltf_corpus_test.cpp primitives_test.cpp)
target_link_libraries(import_test PRIVATE diorama_import nlohmann_json::nlohmann_json)

diorama_test(scene_test scene_test.cpp yaml_scalar_test.cpp)
target_link_libraries(scene_test PRIVATE diorama_scene)

diorama_test(compile_test compile_test.cpp cli_test.cpp)
target_link_libraries(compile_test PRIVATE diorama_compiler nlohmann_json::nlohmann_json)
add_dependencies(compile_test diorama-compile)
