# Every third-party package comes from Debian (scripts/setup.sh installs them).
find_package(Torch REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
# The server and clients (proto/, server/, clients/); core/ links none of these.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
# gRPC's re2 comes from pkg-config with -pthread (-D_REENTRANT) in its compile flags; the
# shared precompiled header is built without it and would be refused. Linking keeps -pthread.
if(TARGET re2::re2)
  set_property(TARGET re2::re2 PROPERTY INTERFACE_COMPILE_OPTIONS "")
endif()
if(SCAT_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(SCAT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

