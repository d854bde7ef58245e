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
