# Clients: scat_clients (the C++ client library: no LibTorch, no core; vehicle software links
# it alone), build/bin/scat-client, and the Python package in python/ (stubs generated into
# ${CMAKE_BINARY_DIR}/python by proto/).
file(GLOB_RECURSE SCAT_CLIENT_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cc)
add_library(scat_clients STATIC ${SCAT_CLIENT_SRCS})
target_link_libraries(scat_clients PUBLIC scat_proto gRPC::grpc++)
# A sanitizer build's client archives need the sanitizer runtime in whatever links them,
# the installed package's users included (exported with the target).
if(SCAT_SANITIZE)
  target_link_options(scat_clients INTERFACE -fsanitize=${SCAT_SANITIZE})
endif()
target_include_directories(scat_clients PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:include/scatdepth_client>)
target_compile_options(scat_clients PRIVATE ${SCAT_WARNINGS})

add_executable(scat-client ${CMAKE_CURRENT_SOURCE_DIR}/client_main.cc)
target_link_libraries(scat-client PRIVATE scat_clients CLI11::CLI11)
target_compile_options(scat-client PRIVATE ${SCAT_WARNINGS})

# The Python client as a wheel (clients/python/pyproject.toml) with the generated stubs inside:
# staged into <build>/python_pkg, built offline with Debian's pip/setuptools/wheel into
# <build>/python_dist. Tested by tests/clients/e2e (installed into a fresh virtual environment).
find_program(SCAT_PYTHON3_CLIENT python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SCAT_PYTHON3_CLIENT AND TARGET scat_proto_python)
  set(pkg ${CMAKE_BINARY_DIR}/python_pkg)
  set(wheel ${CMAKE_BINARY_DIR}/python_dist/scatdepth_client-${PROJECT_VERSION}-py3-none-any.whl)
  file(GLOB SCAT_PY_CLIENT_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/scatdepth_client/*.py)
  add_custom_command(
    OUTPUT ${wheel}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${pkg} ${CMAKE_BINARY_DIR}/python_dist
    COMMAND ${CMAKE_COMMAND} -E make_directory ${pkg}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/python/pyproject.toml ${pkg}/
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/python/scatdepth_client ${pkg}/scatdepth_client
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_BINARY_DIR}/python/scatdepth ${pkg}/scatdepth
    COMMAND ${SCAT_PYTHON3_CLIENT} -m pip wheel --quiet --no-deps --no-index --no-build-isolation
            -w ${CMAKE_BINARY_DIR}/python_dist ${pkg}
    DEPENDS scat_proto_python ${SCAT_PY_CLIENT_SRCS} ${CMAKE_CURRENT_SOURCE_DIR}/python/pyproject.toml
    COMMENT "Python client wheel"
    VERBATIM)
  add_custom_target(scat_python_wheel ALL DEPENDS ${wheel})
endif()

# The C++ client, installable: `cmake --install <build> --component client [--prefix P]` puts
# libscat_clients.a + libscat_proto.a, the client header and the generated message/stub
# headers under P/include/scatdepth_client/, a CMake package (find_package(scatdepth_client
# CONFIG) -> scatdepth::client, with a version file) and a pkg-config file. Tested by
# tests/clients/install (an out-of-tree program built against the installed copy both ways).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(CMAKE_INSTALL_INCLUDEDIR include)  # the targets' INSTALL_INTERFACE says include/scatdepth_client
set(SCAT_CLIENT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/scatdepth_client)
set_target_properties(scat_clients PROPERTIES EXPORT_NAME client)
set_target_properties(scat_proto PROPERTIES EXPORT_NAME proto)
install(TARGETS scat_clients scat_proto EXPORT scatdepth_clientTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT client)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/cpp/depth_client.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scatdepth_client/clients/cpp COMPONENT client)
install(DIRECTORY ${CMAKE_BINARY_DIR}/proto_gen/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scatdepth_client
        COMPONENT client FILES_MATCHING PATTERN "*.pb.h")
install(EXPORT scatdepth_clientTargets NAMESPACE scatdepth:: DESTINATION ${SCAT_CLIENT_CMAKE_DIR} COMPONENT client)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/scatdepth_clientConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/scatdepth_clientConfig.cmake
                              INSTALL_DESTINATION ${SCAT_CLIENT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/scatdepth_clientConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/scatdepth_clientConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/scatdepth_clientConfigVersion.cmake
        DESTINATION ${SCAT_CLIENT_CMAKE_DIR} COMPONENT client)
# pkg-config: the prefix is fixed at configure time (CMAKE_INSTALL_PREFIX); `pkg-config
# --define-prefix` relocates it to wherever the .pc file was installed.
set(SCAT_CLIENT_EXTRA_LIBS "")
if(SCAT_SANITIZE)
  set(SCAT_CLIENT_EXTRA_LIBS "-fsanitize=${SCAT_SANITIZE}")  # as the exported target's link options
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/scatdepth_client.pc.in ${CMAKE_CURRENT_BINARY_DIR}/scatdepth_client.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/scatdepth_client.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT client)
