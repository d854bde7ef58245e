# The depth server: scat_server (engine, metrics, gRPC service, configuration) and
# build/bin/scat-serve. The only folder besides clients/ that sees gRPC and protobuf.
scat_component(${CMAKE_CURRENT_SOURCE_DIR} scat_server
  LIBS scat_proto gRPC::grpc++ gRPC::grpc++_reflection prometheus-cpp::pull prometheus-cpp::core
       yaml-cpp spdlog::spdlog ${CMAKE_DL_LIBS})
# metrics/thread_stack_floor.cc overrides pthread_attr_setstacksize for civetweb: pull it
# out of the archive into every executable that links the server and export it.
target_link_options(scat_server INTERFACE
  "LINKER:--undefined=pthread_attr_setstacksize"
  "LINKER:--export-dynamic-symbol=pthread_attr_setstacksize")
