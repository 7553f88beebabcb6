# The compiler: stages of free functions over the plain structs of scene.h and import.h.

set(schema_header ${CMAKE_CURRENT_BINARY_DIR}/generated/scene_schema_text.h)
add_custom_command(
  OUTPUT ${schema_header}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/schemas/scene.schema.json
          -DOUTPUT=${schema_header} -DNAME=kSceneSchema -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/schemas/scene.schema.json ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the scene schema")

# Diagnostics and file access: used by every stage.
add_library(diorama_base STATIC diagnostics.cpp paths.cpp)
target_include_directories(diorama_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(diorama_base PUBLIC diorama_common PRIVATE diorama_warnings)

add_library(diorama_image STATIC image.cpp image_pcx.cpp image_bmp_tga.cpp ibl.cpp)
target_link_libraries(diorama_image PUBLIC diorama_base PRIVATE diorama_warnings diorama_png diorama_jpeg PkgConfig::STB)

add_library(diorama_import STATIC
  import.cpp import_gltf.cpp gltf_validate.cpp gltf_validate_mesh.cpp gltf_validate_nodes.cpp
  gltf_resources.cpp gltf_extract.cpp gltf_motion.cpp model_transform.cpp import_mesh.cpp mesh_formats.cpp mesh_format_ply.cpp obj_materials.cpp primitives.cpp mesh_util.cpp tangents.cpp
  import_md2.cpp import_md3.cpp quake_common.cpp md3_animation_cfg.cpp)
target_link_libraries(diorama_import
  PUBLIC diorama_base diorama_image glm::glm
  PRIVATE diorama_warnings TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::OPENMESH)
# OpenMesh's PropertyT<T>::push_back() default-constructs VectorT without initialising it,
# which GCC 12 reports as -Wmaybe-uninitialized once it is inlined into our code at -O2 and
# above. It is OpenMesh's code (the value is overwritten right after), so the warning is
# silenced for the one file that instantiates OpenMesh's mesh, and nowhere else.
set_source_files_properties(import_mesh.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)

# Formulas of t for expression animators, parsed into the pack's bytecode (expression_parse.h).
add_library(diorama_expression STATIC expression_parse.cpp)
target_link_libraries(diorama_expression PUBLIC diorama_base diorama_pack PRIVATE diorama_warnings)

# Custom shaders: the file's checks, the programs around it, and the GLSL front-end check
# (glslang, as desktop GLSL 3.30 for OpenGL).
add_library(diorama_glsl STATIC glsl_check.cpp custom_shader.cpp)
target_link_libraries(diorama_glsl
  PUBLIC diorama_base diorama_shading glm::glm
  PRIVATE diorama_warnings glslang::glslang glslang::glslang-default-resource-limits utf8cpp)
# Debian builds glslang without RTTI, so UBSan's vptr check, which needs the typeinfo of
# glslang's polymorphic TShader and TProgram, cannot link against it; the rest of UBSan stays on.
if(DIORAMA_SANITIZE)
  set_source_files_properties(glsl_check.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()

add_library(diorama_scene STATIC
  scene_load.cpp scene_schema.cpp scene_parse.cpp scene_check.cpp model_scene.cpp texgen.cpp
  yaml_scalar.cpp yaml_valijson_adapter.cpp
  ${schema_header})
target_include_directories(diorama_scene PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(diorama_scene
  PUBLIC diorama_base diorama_expression diorama_shading diorama_glsl glm::glm yaml-cpp
  PRIVATE diorama_warnings valijson nlohmann_json::nlohmann_json)

add_library(diorama_compiler STATIC compile.cpp bake.cpp bake_tangents.cpp bake_motion.cpp bake_scene.cpp pack_info.cpp)
target_link_libraries(diorama_compiler
  PUBLIC diorama_scene diorama_import diorama_pack
  PRIVATE diorama_warnings PkgConfig::XXHASH nlohmann_json::nlohmann_json)

add_executable(diorama-compile main.cpp)
target_link_libraries(diorama-compile PRIVATE diorama_compiler diorama_warnings)
