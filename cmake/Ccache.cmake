# Use ccache when it is installed. PCH-using compiles are cached only with this sloppiness
# (ccache otherwise marks them uncacheable); the base dir makes paths relative so that a fresh
# clone in another folder (CI) hits the entries of an earlier build.
find_program(SCAT_CCACHE ccache)
if(SCAT_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env
      "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
      "CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}" "CCACHE_NOHASHDIR=1"
      ${SCAT_CCACHE})
  message(STATUS "ccache: ${SCAT_CCACHE}")
endif()
