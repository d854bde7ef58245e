# Command-line tools: each <name>_main.cc becomes build/bin/<name-with-dashes>.
scat_mains(${CMAKE_CURRENT_SOURCE_DIR})
