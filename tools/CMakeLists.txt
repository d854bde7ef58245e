# Command-line tools: each <name>_main.cc becomes build/bin/<name-with-dashes>.
file(GLOB SCAT_TOOL_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_main.cc)
foreach(main ${SCAT_TOOL_MAINS})
  get_filename_component(stem ${main} NAME_WE)
  string(REGEX REPLACE "_main$" "" stem ${stem})
  string(REPLACE "_" "-" name "scat-${stem}")
  scat_binary(${name} ${main})
endforeach()
