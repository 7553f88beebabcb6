# Writes one header holding every GLSL file under ROOT (*.glsl, *.vert, *.frag, paths relative
# to ROOT, sorted) as a table of {name, text}, so the compiler and the player carry the exact
# sources they assemble programs from and never look for files at run time.
file(GLOB_RECURSE FILES RELATIVE ${ROOT} ${ROOT}/*.glsl ${ROOT}/*.vert ${ROOT}/*.frag)
list(SORT FILES)
set(body "")
foreach(name ${FILES})
  file(READ "${ROOT}/${name}" text)
  string(FIND "${text}" ")DIORAMA_GLSL\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${ROOT}/${name} contains the raw-string delimiter")
  endif()
  string(APPEND body "    {\"${name}\", R\"DIORAMA_GLSL(${text})DIORAMA_GLSL\"},\n")
endforeach()
file(WRITE "${OUTPUT}.tmp" "// Generated from shading/glsl/ by cmake/embed_glsl.cmake; do not edit.\n#pragma once\n#include <string_view>\nnamespace diorama::shading::embedded {\nstruct GlslFile {\n  std::string_view name;\n  std::string_view text;\n};\ninline constexpr GlslFile kGlslFiles[] = {\n${body}};\n}\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
