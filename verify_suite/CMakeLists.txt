# What feeds the independent verifier (verify/) answers and reports on them:
# the case catalogue, random cases and case files; the answer sources (the
# analytic library in process, a live ikd over gRPC); the verification loop
# and the agreement checks; the text, JSON and SVG reports; and ik-verify.
# Everything here may link the solver and gRPC; verify/ never links this.

# Cases and their JSON forms, and the API's messages as verifier types: what
# ikd's shadow verification needs without the solver or gRPC.
add_library(ik_verify_cases catalogue.cc random_cases.cc case_files.cc)
target_link_libraries(ik_verify_cases
  PUBLIC ik::verify nlohmann_json::nlohmann_json)
add_library(ik_verify_proto proto_convert.cc)
target_link_libraries(ik_verify_proto PUBLIC ik::verify ik::proto)

# The runner. The in-process source links the solver: it produces the answers
# to check.
add_library(ik_verify_suite
  case_result.cc case_selection.cc batch_grouping.cc in_process_source.cc server_source.cc
  agreement.cc verify_results.cc summary.cc text_report.cc json_report.cc
  svg_report.cc)
target_link_libraries(ik_verify_suite
  PUBLIC ik_verify_cases ik_verify_proto ik::solver gRPC::grpc++
         Threads::Threads)
add_executable(ik-verify ik_verify_main.cc)
target_link_libraries(ik-verify PRIVATE ik_verify_suite ik::version CLI11::CLI11)

if(IK_BUILD_TESTS)
  ik_test(cases_test SOURCES cases_test.cc LIBS ik_verify_cases LABELS verify)
endif()

# Per-case cost of the verifier; a benchmark, not a test (run it by hand).
find_package(benchmark CONFIG QUIET)
if(benchmark_FOUND)
  add_executable(verify_benchmark verify_benchmark.cc)
  target_link_libraries(verify_benchmark PRIVATE ik_verify_suite
                        benchmark::benchmark)
endif()
