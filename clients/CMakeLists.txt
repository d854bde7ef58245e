# Clients: scat_clients (the C++ client library: no LibTorch, no core; vehicle software links
# it alone), build/bin/scat-client, and the Python package in python/ (stubs generated into
# ${CMAKE_BINARY_DIR}/python by proto/).
file(GLOB_RECURSE SCAT_CLIENT_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cc)
add_library(scat_clients STATIC ${SCAT_CLIENT_SRCS})
target_link_libraries(scat_clients PUBLIC scat_proto gRPC::grpc++)
target_include_directories(scat_clients PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(scat_clients PRIVATE ${SCAT_WARNINGS})

add_executable(scat-client ${CMAKE_CURRENT_SOURCE_DIR}/client_main.cc)
target_link_libraries(scat-client PRIVATE scat_clients CLI11::CLI11)
target_compile_options(scat-client PRIVATE ${SCAT_WARNINGS})
