# The independent verifier of the analytic solver: Ceres numerical IK, its own
# forward kinematics and geometry. ik_verify shares no code with ik_solver and
# must never link it (nor gRPC); only the ik-verify runner's --in-process mode
# and the tests link the solver, to produce answers to check.
find_package(Ceres REQUIRED)
find_package(absl CONFIG REQUIRED)

add_library(ik_verify types.cc geometry.cc numerical_ik.cc verifier.cc
            verifier_extensions.cc verifier3.cc
            cases.cc logging.cc)
add_library(ik::verify ALIAS ik_verify)
target_include_directories(ik_verify PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_verify
  PUBLIC Ceres::ceres absl::status absl::statusor absl::strings
         nlohmann_json::nlohmann_json)

# Conversions between the API's messages and the verifier's types.
add_library(ik_verify_proto proto_convert.cc)
target_link_libraries(ik_verify_proto PUBLIC ik::verify ik::proto)

# Live shadow verification inside ikd (server/shadow_verifier.h); linked by
# the server, defined here so server/CMakeLists.txt stays the server's.
add_library(ik_shadow_verifier ${PROJECT_SOURCE_DIR}/server/shadow_verifier.cc)
target_link_libraries(ik_shadow_verifier
  PUBLIC ik_verify_proto prometheus-cpp::core Threads::Threads)

# The suite runner and its parts (answer sources, outputs). The in-process
# source links the solver: it produces the answers to check.
add_library(ik_verify_suite suite.cc report_writer.cc)
target_link_libraries(ik_verify_suite
  PUBLIC ik_verify_proto ik::solver gRPC::grpc++ Threads::Threads)
add_executable(ik-verify ik_verify_main.cc)
target_link_libraries(ik-verify PRIVATE ik_verify_suite ik::version CLI11::CLI11)

if(IK_BUILD_TESTS)
  ik_test(verifier_test SOURCES verifier_test.cc LIBS ik_verify_suite)
  # The independence test reads the library's sources.
  target_compile_definitions(verifier_test
    PRIVATE IK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  ik_test(verifier_fault_test SOURCES verifier_fault_test.cc
          LIBS ik_verify_suite)
  ik_test(verifier_extensions_test SOURCES verifier_extensions_test.cc
          LIBS ik_verify_suite)
  ik_test(verifier3_test SOURCES verifier3_test.cc LIBS ik_verify_suite)
  ik_test(cases_test SOURCES cases_test.cc LIBS ik::verify)
  # Its producers and worker race by design: the concurrency label puts it
  # under TSan.
  ik_test(shadow_verifier_test
          SOURCES ${PROJECT_SOURCE_DIR}/server/shadow_verifier_test.cc
          LIBS ik_shadow_verifier ik_verify_suite LABELS concurrency)
endif()

# Per-case cost of the verifier; a benchmark, not a test (run it by hand).
find_package(benchmark CONFIG QUIET)
if(benchmark_FOUND)
  add_executable(verify_benchmark verify_benchmark.cc)
  target_link_libraries(verify_benchmark PRIVATE ik_verify_suite
                        benchmark::benchmark)
endif()
