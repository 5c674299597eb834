# Integration tests: real ikd servers on ephemeral loopback ports, real HTTP
# scrapes, real client processes.
add_library(ik_test_support process_util.cc)
target_link_libraries(ik_test_support PUBLIC Threads::Threads)

# --- service (server/) tests -------------------------------------------------
ik_test(ik_service_test SOURCES ik_service_test.cc LIBS ik::service)

# Reflection client stubs for tests only; this binary talks to an ikd process
# and links no server code, so its generated classes cannot clash with the
# ones inside libgrpc++_reflection.
ik_proto_library(ik_reflection_proto ${CMAKE_CURRENT_SOURCE_DIR}/protos
                 grpc/reflection/v1alpha/reflection.proto)
ik_test(reflection_test SOURCES reflection_test.cc
        LIBS ik_reflection_proto ik::proto ik_test_support)
ik_test(metrics_test SOURCES metrics_test.cc LIBS ik::proto ik_test_support)
ik_test(ikd_process_test SOURCES ikd_process_test.cc
        LIBS ik::proto ik_test_support)
add_dependencies(reflection_test ikd)
add_dependencies(metrics_test ikd)
add_dependencies(ikd_process_test ikd)
# --- client (client/) tests --------------------------------------------------
# The `ik` binary as a child process against a live ikd, plus library checks.
ik_test(ik_client_test SOURCES ik_client_test.cc
        LIBS ik_test_support ik::proto ik::client nlohmann_json::nlohmann_json)
add_dependencies(ik_client_test ik ikd)
# --- verification (verify/) tests --------------------------------------------
