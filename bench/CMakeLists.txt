# Benchmarks measure, tests check: each bench/<x>_bench.cc becomes build/bin/bench-<x>
# (underscores as dashes). They print measurements and ratios against a baseline measured in
# the same run; none of them is run by ctest. They may use the trainer's library.
file(GLOB SCAT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${SCAT_BENCH_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_bench$" "" stem ${stem})
  string(REPLACE "_" "-" name "bench-${stem}")
  scat_binary(${name} ${src})
  if(name STREQUAL "bench-serve")
    # It runs the server in process: the server's library, not the trainer's.
    target_link_libraries(${name} PRIVATE benchmark::benchmark scat_server)
  else()
    target_link_libraries(${name} PRIVATE benchmark::benchmark scat_trainer)
  endif()
endforeach()
