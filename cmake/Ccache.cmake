# Use ccache when it is installed. PCH-using compiles are cached only with these settings
# (ccache otherwise marks them uncacheable).
find_program(SCAT_CCACHE ccache)
if(SCAT_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env
      "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
      ${SCAT_CCACHE})
  message(STATUS "ccache: ${SCAT_CCACHE}")
endif()
