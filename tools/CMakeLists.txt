# Command-line tools: each <name>_main.cc becomes build/bin/<name-with-dashes>.
scat_mains(${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE corrupt_main.cc)

# scat-corrupt uses no LibTorch, and LibTorch's static initialisers cost about 0.3 s of CPU at
# every process start (a third of a 90-case run; issue "Speed": the whole process ≤ 1 s). It
# is compiled like every tool (scat_core's usage requirements and precompiled header, through
# an object library) but linked against scat_core's archive and the libraries it needs only;
# a LibTorch symbol reaching it would fail this link.
add_library(scat_corrupt_main OBJECT corrupt_main.cc)
target_link_libraries(scat_corrupt_main PRIVATE scat_core CLI11::CLI11)
scat_apply_conventions(scat_corrupt_main)
add_executable(scat-corrupt $<TARGET_OBJECTS:scat_corrupt_main>)
add_dependencies(scat-corrupt scat_core)
target_link_libraries(scat-corrupt PRIVATE $<TARGET_FILE:scat_core> ${OpenCV_LIBS} spdlog::spdlog fmt::fmt
                      OpenSSL::Crypto Threads::Threads yaml-cpp)
target_link_options(scat-corrupt PRIVATE -Wl,--as-needed)
