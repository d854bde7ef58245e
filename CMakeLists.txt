cmake_minimum_required(VERSION 3.22)
project(scatdepth VERSION 0.1.0 LANGUAGES CXX)

# Release unless asked otherwise: LibTorch code is 10-50x slower at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SCAT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SCAT_BUILD_BENCH "Build the benchmarks in bench/" ON)

# Sanitizers for every target of ours (the Debian libraries stay uninstrumented):
# address,undefined or thread; scripts/test.sh sets it from SCAT_SANITIZE (docs/reliability.md).
set(SCAT_SANITIZE "" CACHE STRING "sanitizers, e.g. address,undefined or thread (empty: none)")
if(SCAT_SANITIZE)
  # -O1 (after the build type's -O3, so it wins): sanitizer builds compile twice as fast and
  # GCC's flow warnings, which the instrumentation makes misfire at -O2 and above
  # (-Wmaybe-uninitialized inside libstdc++'s <regex>), stay quiet; the rest of -Werror holds.
  add_compile_options(-fsanitize=${SCAT_SANITIZE} -fno-omit-frame-pointer -g -O1 -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=${SCAT_SANITIZE})
  if(SCAT_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

include(cmake/Ccache.cmake)
include(cmake/Dependencies.cmake)
include(cmake/ScatTargets.cmake)

add_compile_definitions(SCAT_VERSION="${PROJECT_VERSION}")

add_subdirectory(core)
add_subdirectory(tools)
add_subdirectory(trainer)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(clients)
if(SCAT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SCAT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(deploy)
endif()
