# diorama_add_pack(TARGET scene.yaml [OUTPUT file.pack] [CACHE_DIR dir | NO_CACHE] [OPTIONS ...])
#
# Compiles `scene.yaml` (relative to the current source folder) into a pack (OUTPUT, relative to
# the current binary folder; default <scene name>.pack there) with Diorama::compile, and adds
# TARGET, built by default, that depends on it. The compiler's -MD depfile tells the build
# tool every file the pack was made from (models, glTF buffers and images, MTL files, textures,
# shaders, sky images), so the pack is rebuilt when any of them changes, and only then.
# OPTIONS are passed to diorama-compile as they are (e.g. --werror). The import cache lives in
# the build tree (CACHE_DIR, default ${CMAKE_BINARY_DIR}/diorama-cache), never in the user's
# home folder, so a build is self-contained; NO_CACHE turns it off. The pack's path is the
# target's DIORAMA_PACK property.
#
# DEPFILE in add_custom_command works with every generator from CMake 3.21 on (Ninja from
# 3.7, the Makefile generators from 3.20, Xcode and Visual Studio from 3.21); policy CMP0116,
# NEW from 3.20, lets the Ninja generators rewrite the depfile's paths for Ninja.
cmake_minimum_required(VERSION 3.21)

function(diorama_add_pack target scene)
  cmake_parse_arguments(PARSE_ARGV 2 DAP "NO_CACHE" "OUTPUT;CACHE_DIR" "OPTIONS")
  if(DAP_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "diorama_add_pack(${target}): unexpected arguments: ${DAP_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT TARGET Diorama::compile)
    message(FATAL_ERROR "diorama_add_pack(${target}): Diorama::compile is not defined; find_package(Diorama) first")
  endif()
  cmake_path(ABSOLUTE_PATH scene BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" NORMALIZE OUTPUT_VARIABLE scene_path)
  if(DAP_OUTPUT)
    cmake_path(ABSOLUTE_PATH DAP_OUTPUT BASE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}" NORMALIZE OUTPUT_VARIABLE pack)
  else()
    cmake_path(GET scene_path STEM stem)
    set(pack "${CMAKE_CURRENT_BINARY_DIR}/${stem}.pack")
  endif()
  set(depfile "${pack}.d")
  if(DAP_NO_CACHE)
    set(cache_args --no-cache)
  elseif(DAP_CACHE_DIR)
    cmake_path(ABSOLUTE_PATH DAP_CACHE_DIR BASE_DIRECTORY "${CMAKE_BINARY_DIR}" NORMALIZE OUTPUT_VARIABLE cache_dir)
    set(cache_args --cache-dir "${cache_dir}")
  else()
    set(cache_args --cache-dir "${CMAKE_BINARY_DIR}/diorama-cache")
  endif()
  cmake_path(GET pack PARENT_PATH pack_dir)
  cmake_path(RELATIVE_PATH pack BASE_DIRECTORY "${CMAKE_BINARY_DIR}" OUTPUT_VARIABLE pack_shown)
  add_custom_command(
    OUTPUT "${pack}"
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${pack_dir}"
    COMMAND Diorama::compile "${scene_path}" -o "${pack}" -MD -MF "${depfile}" ${cache_args} -q ${DAP_OPTIONS}
    MAIN_DEPENDENCY "${scene_path}"
    DEPENDS Diorama::compile
    DEPFILE "${depfile}"
    COMMENT "Compiling the Diorama pack ${pack_shown}"
    VERBATIM)
  add_custom_target(${target} ALL DEPENDS "${pack}")
  set_target_properties(${target} PROPERTIES DIORAMA_PACK "${pack}")
endfunction()
