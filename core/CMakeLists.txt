# The core library: models, geometry, losses, checkpoints, image I/O, estimator, option tables.
# No gRPC or protobuf here. Every .cc under core/ joins it.
file(GLOB_RECURSE SCAT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(scat_core STATIC ${SCAT_CORE_SOURCES})
target_link_libraries(scat_core PUBLIC
  torch ${OpenCV_LIBS} nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
  OpenSSL::Crypto Threads::Threads yaml-cpp)
target_include_directories(scat_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_include_directories(scat_core PUBLIC ${PROJECT_SOURCE_DIR})
target_precompile_headers(scat_core PRIVATE
  <torch/torch.h> <opencv2/core.hpp> <nlohmann/json.hpp> <spdlog/spdlog.h>
  <string> <vector> <memory> <map>)
scat_apply_conventions(scat_core)

# The fused photometric kernel promises the whole-tensor form's values to the bit: no fused
# multiply-adds there, whatever -march a user builds with (no-trapping-math only lets the
# vectoriser select values under a condition; it changes no result).
set_source_files_properties(loss/photometric_kernel.cc model/max_pool.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math")
