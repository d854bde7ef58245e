# One GoogleTest binary per area: tests/<folder>/<area>/*.cc -> test_<folder>_<area>.
# Areas named `slow` (tests/<folder>/slow/) are labelled `slow` and left out of the default
# run; everything else is labelled `unit`.
# tests/test_main.cc: the shared main() (the binaries' malloc policy, then GoogleTest).
add_library(scat_test_main STATIC test_main.cc)
target_link_libraries(scat_test_main PRIVATE scat_core GTest::gtest)
scat_apply_conventions(scat_test_main)

file(GLOB SCAT_TEST_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*/*.cc)
set(SCAT_TEST_AREAS)
foreach(src ${SCAT_TEST_SOURCES})
  get_filename_component(area ${src} DIRECTORY)
  list(APPEND SCAT_TEST_AREAS ${area})
endforeach()
list(REMOVE_DUPLICATES SCAT_TEST_AREAS)
foreach(area ${SCAT_TEST_AREAS})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cc)
  string(REPLACE "/" "_" name "test_${area}")
  set(labels unit)
  if(area MATCHES "/slow$")
    set(labels slow)
  endif()
  # tests/<folder>/... also link the folder's library scat_<folder> when there is one.
  string(REGEX REPLACE "/.*$" "" folder ${area})
  set(libs)
  if(TARGET scat_${folder} AND NOT folder STREQUAL "core")
    set(libs scat_${folder})
  endif()
  # The same robustness request through every door: the server's and the offline evaluator's.
  if(area STREQUAL "server/sweep")
    list(APPEND libs scat_trainer)
  endif()
  scat_test(${name} ${srcs} LABELS ${labels} LIBS ${libs})
endforeach()
