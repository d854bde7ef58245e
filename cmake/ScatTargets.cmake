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

# scat_binary(<name> <sources...>): a tool linked against the core library, in build/bin.
function(scat_binary name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE scat_core CLI11::CLI11)
  scat_apply_conventions(${name})
endfunction()

# scat_test(<name> <sources...> [LABELS l...]): one GoogleTest binary, one ctest entry.
# One entry per binary rather than per TEST: every process start loads LibTorch (~2 s).
function(scat_test name)
  cmake_parse_arguments(T "" "" "LABELS;DEPENDS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE scat_core GTest::gtest GTest::gtest_main)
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
