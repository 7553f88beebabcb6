# Writes a header holding the text of INPUT as a C++ string constant named NAME, so the
# binaries carry their data (the scene schema) instead of looking for it at run time.
file(READ "${INPUT}" text)
string(FIND "${text}" ")DIORAMA_EMBED\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter")
endif()
file(WRITE "${OUTPUT}.tmp" "// Generated from ${INPUT} by cmake/embed_text.cmake; do not edit.\n#pragma once\nnamespace diorama::embedded {\ninline constexpr char ${NAME}[] = R\"DIORAMA_EMBED(${text})DIORAMA_EMBED\";\n}\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
