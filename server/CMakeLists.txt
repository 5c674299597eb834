# ikd's server, in layers that are also libraries (docs/architecture.md
# "Layers" draws them and says who may link whom):
#   transport/  ik_transport        sockets, listeners, caps, TLS, channel args
#   service/    ik_service          validation, conversion, handlers, health
#   shadow/     ik_shadow_verifier  the service's AnswerSampler, on verify/
#   gateway/    ik_gateway          HTTP/JSON gateway, playground, /metrics
#   here        ik_ikd, ikd         ikd's options and limits, the wiring, main
# Off the RPC path (options, listeners, Start) errors are absl::Status.
add_subdirectory(transport)
add_subdirectory(service)
add_subdirectory(shadow)
add_subdirectory(gateway)

# ikd's configuration, its limit checks and the wiring of every layer
# (IkdServer); the only library that links them all.
add_library(ik_ikd ikd_server.cc server_limits.cc stop_signal.cc)
add_library(ik::ikd ALIAS ik_ikd)
target_include_directories(ik_ikd PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_ikd
  PUBLIC ik::service ik::transport ik::gateway absl::status absl::statusor
  PRIVATE ik::shadow_verifier gRPC::grpc++_reflection prometheus-cpp::core)

# main() parses the flags into ServerOptions and wires; nothing else.
add_executable(ikd ikd_main.cc)
target_link_libraries(ikd PRIVATE ik::ikd ik::common ik::version CLI11::CLI11)

if(IK_BUILD_TESTS)
  ik_test(server_limits_test SOURCES server_limits_test.cc LIBS ik::ikd)
  # The batch message tables against ik.proto, real largest messages and
  # the limits of every layer that reads them.
  ik_test(message_shapes_test SOURCES message_shapes_test.cc
          LIBS ik::ikd ik_request_test_support)
endif()
