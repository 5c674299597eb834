# The service layer (validation, proto <-> domain conversion, the callback
# service, metrics) and the ikd executable, which only parses flags and wires.
add_library(ik_service
  request_validation.cc
  proto_convert.cc
  solve_handlers.cc
  service_metrics.cc
  worker_pool.cc
  wire_codec.cc
  ik_service.cc
  ikd_server.cc
  stop_signal.cc)
add_library(ik::service ALIAS ik_service)
target_link_libraries(ik_service
  PUBLIC ik::solver ik::proto gRPC::grpc++ prometheus-cpp::core Threads::Threads
  PRIVATE prometheus-cpp::pull gRPC::grpc++_reflection ik_shadow_verifier)
# The spatial limb's methods (issue 7).
target_sources(ik_service PRIVATE proto_convert_3d.cc solve3_handlers.cc)

add_executable(ikd ikd_main.cc)
target_link_libraries(ikd PRIVATE ik::service CLI11::CLI11)

if(IK_BUILD_TESTS)
  ik_test(request_validation_test SOURCES request_validation_test.cc
          LIBS ik::service)
  ik_test(worker_pool_test SOURCES worker_pool_test.cc LIBS ik::service)
endif()
