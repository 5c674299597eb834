# The transport layer: ikd's listening sockets and what happens on them
# before a call reaches the service. The plaintext gRPC accept loop, the
# HTTP server under the gateway and /metrics, connection caps, descriptor
# limits, TLS credentials and gRPC's channel arguments. Links gRPC, Boost
# (Beast and Asio, private) and absl; never the service or the solver.
add_library(ik_transport
  listen_address.cc
  connection_limiter.cc
  grpc_listener.cc
  accept_failure_watch.cc
  memory_guard.cc
  http_server.cc
  fd_limit.cc
  tls_credentials.cc
  transport_config.cc)
add_library(ik::transport ALIAS ik_transport)
target_include_directories(ik_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_transport
  PUBLIC gRPC::grpc++ prometheus-cpp::core Threads::Threads absl::status
         absl::statusor
  PRIVATE Boost::headers)

if(IK_BUILD_TESTS)
  ik_test(connection_limiter_test SOURCES connection_limiter_test.cc
          LIBS ik::transport)
  ik_test(tls_credentials_test SOURCES tls_credentials_test.cc
          LIBS ik::transport)
  ik_test(memory_guard_test SOURCES memory_guard_test.cc LIBS ik::transport)
  ik_test(listen_address_test SOURCES listen_address_test.cc
          LIBS ik::transport)
endif()
