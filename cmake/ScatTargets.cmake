# Conventions shared by every scatdepth target.
#
#  - Warnings as errors on our own code only (third-party headers are SYSTEM).
#  - One precompiled header (torch/torch.h and OpenCV core), built once with the core library
#    and reused by every other target: a LibTorch TU costs ~40 s without it, a few s with it.

set(SCAT_WARNINGS -Wall -Wextra -Werror)

# scat_apply_conventions(<target>): flags common to all our targets.
function(scat_apply_conventions target)
  target_compile_options(${target} PRIVATE ${SCAT_WARNINGS})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  if(NOT target STREQUAL "scat_core")
    target_precompile_headers(${target} REUSE_FROM scat_core)
  endif()
endfunction()

# scat_binary(<name> <sources...> [LIBS l...]): a tool linked against the core library (and
# LIBS), in build/bin.
function(scat_binary name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE scat_core CLI11::CLI11 ${B_LIBS})
  scat_apply_conventions(${name})
endfunction()

# scat_component(<folder-dir> <library> [LIBS l...]): the usual shape of a top-level folder.
# Every .cc below the folder that is not a *_main.cc joins the static library <library>
# (linked PUBLIC to scat_core and LIBS); every <name>_main.cc directly in the folder becomes
# build/bin/scat-<name> linked against <library>.
function(scat_component dir library)
  cmake_parse_arguments(C "" "" "LIBS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*.cc)
  list(FILTER srcs EXCLUDE REGEX "_main\\.cc$")
  if(srcs)
    add_library(${library} STATIC ${srcs})
    target_link_libraries(${library} PUBLIC scat_core ${C_LIBS})
    scat_apply_conventions(${library})
  else()  # a folder that has only command lines so far
    add_library(${library} INTERFACE)
    target_link_libraries(${library} INTERFACE scat_core ${C_LIBS})
  endif()
  scat_mains(${dir} LIBS ${library})
endfunction()

# scat_mains(<dir> [LIBS l...] [EXCLUDE name_main.cc...]): each <dir>/<name>_main.cc becomes
# build/bin/scat-<name> (but those in EXCLUDE, which the folder builds itself).
function(scat_mains dir)
  cmake_parse_arguments(M "" "" "LIBS;EXCLUDE" ${ARGN})
  file(GLOB mains CONFIGURE_DEPENDS ${dir}/*_main.cc)
  foreach(skip ${M_EXCLUDE})
    list(REMOVE_ITEM mains ${dir}/${skip})
  endforeach()
  foreach(main ${mains})
    get_filename_component(stem ${main} NAME_WE)
    string(REGEX REPLACE "_main$" "" stem ${stem})
    string(REPLACE "_" "-" name "scat-${stem}")
    scat_binary(${name} ${main} LIBS ${M_LIBS})
  endforeach()
endfunction()

# scat_test(<name> <sources...> [LABELS l...] [LIBS l...]): one GoogleTest binary, one ctest
# entry. One entry per binary rather than per TEST: every process start loads LibTorch (~2 s).
function(scat_test name)
  cmake_parse_arguments(T "" "" "LABELS;DEPENDS;LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE scat_core ${T_LIBS} GTest::gtest scat_test_main)
  scat_apply_conventions(${name})
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "SCAT_BIN_DIR=${CMAKE_BINARY_DIR}/bin;SCAT_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
  if(T_DEPENDS)
    add_dependencies(${name} ${T_DEPENDS})
  endif()
endfunction()
