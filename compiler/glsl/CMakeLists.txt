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
