# The service layer: what answers a call once it has arrived. Request
# validation, proto <-> domain conversion, the planar, spatial and joint-frame
# handlers, the callback IkService and the health service, the wire codec,
# metrics and the worker pool. Links the solver, the generated API, gRPC and
# prometheus-cpp's core; never the transport layer, Boost or the verifier
# (answers are sampled through AnswerSampler, answer_sampler.h).
add_library(ik_service
  request_validation.cc
  proto_convert.cc
  proto_convert_3d.cc
  proto_convert_joints.cc
  solve_handlers.cc
  solve_3d_handlers.cc
  solve_joints_handlers.cc
  batch_answer.cc
  service_metrics.cc
  worker_pool.cc
  wire_codec.cc
  answered_calls.cc
  ik_service.cc
  health_service.cc)
add_library(ik::service ALIAS ik_service)
target_include_directories(ik_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_service
  PUBLIC ik::solver ik::proto gRPC::grpc++ prometheus-cpp::core Threads::Threads
  PRIVATE ik::version)

if(IK_BUILD_TESTS)
  # Links the service alone: no Beast, no Ceres (docs/architecture.md).
  ik_test(request_validation_test SOURCES request_validation_test.cc
          LIBS ik::service)
  ik_test(worker_pool_test SOURCES worker_pool_test.cc LIBS ik::service
          LABELS concurrency)
  ik_test(wire_codec_test SOURCES wire_codec_test.cc LIBS ik::service)
  # Every field of every message the converters handle. It compiles the
  # three converters itself, so it links the solver and the messages only.
  ik_test(proto_convert_test
          SOURCES proto_convert_test.cc proto_convert.cc proto_convert_3d.cc
                  proto_convert_joints.cc
          LIBS ik::solver ik::proto)
  # A real gRPC server on a loopback port with watchers on other threads.
  ik_test(health_service_test SOURCES health_service_test.cc
          LIBS ik::service LABELS concurrency)
endif()
