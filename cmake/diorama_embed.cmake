# diorama_embed_shaders(OUT_VAR PREFIX file...): one header per player shader under
# player/shaders/, generated into this directory's generated/ folder as PREFIX<name>_<ext>.h
# holding `kShader_<name>_<ext>` (see embed_text.cmake). OUT_VAR receives the header paths, to
# list as sources of the target that includes them.
function(diorama_embed_shaders out_var prefix)
  set(headers)
  foreach(shader ${ARGN})
    string(REPLACE "." "_" shader_id ${shader})
    set(input ${PROJECT_SOURCE_DIR}/player/shaders/${shader})
    set(header ${CMAKE_CURRENT_BINARY_DIR}/generated/${prefix}${shader_id}.h)
    add_custom_command(
      OUTPUT ${header}
      COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${header} -DNAME=kShader_${shader_id}
              -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
      DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
      COMMENT "Embedding shader ${shader}")
    list(APPEND headers ${header})
  endforeach()
  set(${out_var} ${headers} PARENT_SCOPE)
endfunction()
