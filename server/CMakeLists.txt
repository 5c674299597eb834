# The service layer (validation, proto <-> domain conversion, the callback
# service, metrics) and the ikd executable, which only parses flags and wires.
# Off the RPC path (options, listeners, Start) errors are absl::Status.

add_library(ik_service
  service/request_validation.cc
  service/proto_convert.cc
  service/solve_handlers.cc
  service/batch_answer.cc
  service/service_metrics.cc
  service/worker_pool.cc
  service/wire_codec.cc
  service/answered_calls.cc
  service/ik_service.cc
  service/health_service.cc
  server_limits.cc
  transport/tls_credentials.cc
  transport/transport_config.cc
  ikd_server.cc
  stop_signal.cc
  gateway/http_gateway.cc
  transport/http_server.cc
  gateway/metrics_endpoint.cc
  transport/connection_limiter.cc
  transport/grpc_listener.cc
  transport/fd_limit.cc
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
add_library(ik::service ALIAS ik_service)
target_include_directories(ik_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_service
  PUBLIC ik::solver ik::proto gRPC::grpc++ prometheus-cpp::core Threads::Threads
         absl::status absl::statusor
  PRIVATE gRPC::grpc++_reflection ik_shadow_verifier Boost::headers
          ik::version)
# The spatial limb's methods (Solve3, Solve3Batch, Solve3Stream).
target_sources(ik_service PRIVATE service/proto_convert_3d.cc service/solve_3d_handlers.cc)

# The playground (client/web/) compiled into ikd, so it needs no files at run
# time: web_assets.cc holds every file's bytes (server/gateway/web_assets.h).
file(GLOB IK_WEB_FILES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/client/web/*.html
     ${PROJECT_SOURCE_DIR}/client/web/*.js
     ${PROJECT_SOURCE_DIR}/client/web/*.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
          -DBASE_DIR=${PROJECT_SOURCE_DIR}/client/web
          "-DFILES=${IK_WEB_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${IK_WEB_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding client/web/ into ikd"
  VERBATIM)

add_executable(ikd ikd_main.cc)
target_link_libraries(ikd PRIVATE ik::service ik::common ik::version CLI11::CLI11)

if(IK_BUILD_TESTS)
  ik_test(request_validation_test SOURCES service/request_validation_test.cc
          LIBS ik::service)
  ik_test(worker_pool_test SOURCES service/worker_pool_test.cc LIBS ik::service
          LABELS concurrency)
  ik_test(connection_limiter_test SOURCES transport/connection_limiter_test.cc
          LIBS ik::service)
  ik_test(tls_credentials_test SOURCES transport/tls_credentials_test.cc
          LIBS ik::service)
  ik_test(server_limits_test SOURCES server_limits_test.cc LIBS ik::service)
  ik_test(wire_codec_test SOURCES service/wire_codec_test.cc LIBS ik::service)
  # The batch message tables against ik.proto and real largest messages.
  ik_test(message_shapes_test SOURCES message_shapes_test.cc
          LIBS ik::service ik_request_test_support)
  # A real gRPC server on a loopback port with watchers on other threads.
  ik_test(health_service_test SOURCES service/health_service_test.cc
          LIBS ik::service LABELS concurrency)
endif()
