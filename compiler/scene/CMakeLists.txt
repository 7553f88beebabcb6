# The load and validate stages: the scene file (YAML or JSON) against the schema, into the
# plain structs of scene.h; expressions of t into the pack's bytecode.
set(schema_header ${CMAKE_CURRENT_BINARY_DIR}/generated/scene_schema_text.h)
add_custom_command(
  OUTPUT ${schema_header}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/schemas/scene.schema.json
          -DOUTPUT=${schema_header} -DNAME=kSceneSchema -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/schemas/scene.schema.json ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the scene schema")

add_library(diorama_expression STATIC expression_parse.cpp)
target_link_libraries(diorama_expression PUBLIC diorama_base diorama_pack PRIVATE diorama_warnings)

# libfyaml reads scene files (YAML 1.2, a mark on every node, fast enough for 100,000-entity
# scenes); yaml-cpp, only for the files libfyaml refuses, says why in the words it always has.
pkg_check_modules(FYAML REQUIRED IMPORTED_TARGET libfyaml)

add_library(diorama_scene STATIC
  scene_load.cpp scene_schema.cpp scene_parse.cpp scene_check.cpp model_scene.cpp texgen.cpp
  scene_tree.cpp yaml_scalar.cpp yaml_valijson_adapter.cpp
  ${schema_header})
target_include_directories(diorama_scene PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(diorama_scene
  PUBLIC diorama_base diorama_expression diorama_shading diorama_glsl glm::glm yaml-cpp
  PRIVATE diorama_warnings valijson nlohmann_json::nlohmann_json PkgConfig::FYAML)
