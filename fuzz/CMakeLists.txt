# Fuzz targets, one per parser entry point (see README.md). The list lives in targets.h.
#
# Always: fuzz_replay, which links every target (each entry point renamed to its target's
# name) and replays corpus/ plus a fixed mutation pass as the ctest test FuzzReplay.
# With clang and -DDIORAMA_FUZZ=ON -DDIORAMA_SANITIZE=ON: each target also as a libFuzzer
# binary (-fsanitize=fuzzer,address,undefined), and the libraries they reach instrumented
# for coverage; `cmake --build <dir> --target fuzz` builds them all.

option(DIORAMA_FUZZ "Build the libFuzzer binaries (clang only; needs DIORAMA_SANITIZE)" OFF)

file(READ ${CMAKE_CURRENT_SOURCE_DIR}/targets.h fuzz_header)
string(REGEX MATCHALL "X\\(fuzz_[a-z0-9_]+\\)" fuzz_entries "${fuzz_header}")
set(fuzz_targets "")
foreach(entry IN LISTS fuzz_entries)
  string(REGEX MATCH "fuzz_[a-z0-9_]+" name "${entry}")
  list(APPEND fuzz_targets ${name})
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS targets.h)

# What each target's parser lives in.
function(fuzz_target_libs name out)
  if(name MATCHES "^fuzz_pack")
    set(${out} diorama_pack PARENT_SCOPE)
  elseif(name MATCHES "^fuzz_scene")
    set(${out} diorama_scene PARENT_SCOPE)
  elseif(name MATCHES "^fuzz_png")
    set(${out} diorama_png PARENT_SCOPE)
  elseif(name MATCHES "^fuzz_jpeg")
    set(${out} diorama_jpeg PARENT_SCOPE)
  elseif(name MATCHES "^fuzz_diff")
    set(${out} diorama_diff PARENT_SCOPE)
  elseif(name MATCHES "^fuzz_expression")
    set(${out} diorama_expression PARENT_SCOPE)
  elseif(name MATCHES "^fuzz_model")
    set(${out} diorama_import PARENT_SCOPE)
  elseif(name MATCHES "^fuzz_cache")
    set(${out} diorama_cache PARENT_SCOPE)
  elseif(name MATCHES "^fuzz_image")
    set(${out} diorama_image PARENT_SCOPE)
  else()
    message(FATAL_ERROR "fuzz/CMakeLists.txt: no library for ${name}")
  endif()
endfunction()

add_executable(fuzz_replay fuzz_replay.cpp)
target_include_directories(fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_replay PRIVATE diorama_warnings)
foreach(name IN LISTS fuzz_targets)
  fuzz_target_libs(${name} libs)
  add_library(${name}_replay OBJECT ${name}.cpp)
  target_compile_definitions(${name}_replay PRIVATE LLVMFuzzerTestOneInput=${name})
  target_include_directories(${name}_replay PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name}_replay PUBLIC ${libs} PRIVATE diorama_warnings)
  target_link_libraries(fuzz_replay PRIVATE ${name}_replay)
endforeach()

if(DIORAMA_BUILD_TESTS)
  add_test(NAME FuzzReplay COMMAND fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
  set_tests_properties(FuzzReplay PROPERTIES TIMEOUT 120)
endif()

if(DIORAMA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(WARNING "DIORAMA_FUZZ needs clang (libFuzzer); only fuzz_replay is built")
  elseif(NOT DIORAMA_SANITIZE)
    message(FATAL_ERROR "DIORAMA_FUZZ needs DIORAMA_SANITIZE=ON: the libraries the fuzzers link are "
                        "built with AddressSanitizer, so every other program must be too")
  else()
    # Coverage feedback from the parsers themselves, not only from the small entry points.
    foreach(lib diorama_common diorama_png diorama_jpeg diorama_pack diorama_base diorama_image
                diorama_import diorama_scene diorama_diff diorama_expression)
      target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
    endforeach()
    add_custom_target(fuzz)
    foreach(name IN LISTS fuzz_targets)
      fuzz_target_libs(${name} libs)
      add_executable(${name} ${name}.cpp)
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
      target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
      target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
      target_link_libraries(${name} PRIVATE ${libs} diorama_warnings)
      add_dependencies(fuzz ${name})
    endforeach()
  endif()
endif()
