# The service definition, compiled once: scat_proto (C++ messages + gRPC stubs) that the
# server and the clients link, and Python stubs for clients/python, both generated at build
# time into the build tree (${CMAKE_BINARY_DIR}/proto_gen and ${CMAKE_BINARY_DIR}/python).

set(SCAT_PROTO_FILES scatdepth/v1/depth_service.proto grpc/health/v1/health.proto)
set(SCAT_PROTO_GEN ${CMAKE_BINARY_DIR}/proto_gen)
set(SCAT_PYTHON_GEN ${CMAKE_BINARY_DIR}/python)
file(MAKE_DIRECTORY ${SCAT_PROTO_GEN} ${SCAT_PYTHON_GEN})

get_target_property(SCAT_GRPC_CPP_PLUGIN gRPC::grpc_cpp_plugin IMPORTED_LOCATION_NONE)
if(NOT SCAT_GRPC_CPP_PLUGIN)
  find_program(SCAT_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
endif()
find_program(SCAT_GRPC_PYTHON_PLUGIN grpc_python_plugin)

set(cc_srcs)
set(py_outs)
foreach(proto ${SCAT_PROTO_FILES})
  string(REGEX REPLACE "\\.proto$" "" stem ${proto})
  set(outs ${SCAT_PROTO_GEN}/${stem}.pb.cc ${SCAT_PROTO_GEN}/${stem}.pb.h
           ${SCAT_PROTO_GEN}/${stem}.grpc.pb.cc ${SCAT_PROTO_GEN}/${stem}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc
            --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
            --cpp_out=${SCAT_PROTO_GEN}
            --grpc_out=${SCAT_PROTO_GEN}
            --plugin=protoc-gen-grpc=${SCAT_GRPC_CPP_PLUGIN}
            ${proto}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${proto} protobuf::protoc
    COMMENT "protoc (C++) ${proto}"
    VERBATIM)
  list(APPEND cc_srcs ${SCAT_PROTO_GEN}/${stem}.pb.cc ${SCAT_PROTO_GEN}/${stem}.grpc.pb.cc)
  # Python: the service only (a generated `grpc` package would shadow grpcio's own).
  if(SCAT_GRPC_PYTHON_PLUGIN AND proto MATCHES "^scatdepth/")
    set(pyouts ${SCAT_PYTHON_GEN}/${stem}_pb2.py ${SCAT_PYTHON_GEN}/${stem}_pb2_grpc.py)
    add_custom_command(
      OUTPUT ${pyouts}
      COMMAND protobuf::protoc
              --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
              --python_out=${SCAT_PYTHON_GEN}
              --grpc_python_out=${SCAT_PYTHON_GEN}
              --plugin=protoc-gen-grpc_python=${SCAT_GRPC_PYTHON_PLUGIN}
              ${proto}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${proto} protobuf::protoc
      COMMENT "protoc (Python) ${proto}"
      VERBATIM)
    list(APPEND py_outs ${pyouts})
  endif()
endforeach()

# Generated code is not ours: no -Werror, its headers are SYSTEM for our targets.
add_library(scat_proto STATIC ${cc_srcs})
target_include_directories(scat_proto SYSTEM PUBLIC $<BUILD_INTERFACE:${SCAT_PROTO_GEN}>
                                                  $<INSTALL_INTERFACE:include/scatdepth_client>)
target_link_libraries(scat_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

if(py_outs)
  # Python packages need __init__.py files along the package path.
  add_custom_command(
    OUTPUT ${SCAT_PYTHON_GEN}/scatdepth/__init__.py ${SCAT_PYTHON_GEN}/scatdepth/v1/__init__.py
    COMMAND ${CMAKE_COMMAND} -E touch ${SCAT_PYTHON_GEN}/scatdepth/__init__.py
            ${SCAT_PYTHON_GEN}/scatdepth/v1/__init__.py
    DEPENDS ${py_outs}
    VERBATIM)
  add_custom_target(scat_proto_python ALL
    DEPENDS ${py_outs} ${SCAT_PYTHON_GEN}/scatdepth/__init__.py ${SCAT_PYTHON_GEN}/scatdepth/v1/__init__.py)
endif()
