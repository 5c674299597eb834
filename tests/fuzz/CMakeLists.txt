# The request fuzzer (docs/testing.md, "Fuzzing").
#
# With IK_FUZZ=ON (clang), solve_request_fuzzer is a libFuzzer binary; the
# libraries it links carry -fsanitize=fuzzer-no-link, ASan and UBSan from the
# top-level CMakeLists.txt. In every other build the same checks link against
# a plain main that replays the committed seed corpus as a test, so each
# compiler and sanitizer configuration re-checks the corpus.
set(IK_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
if(IK_FUZZ)
  add_executable(solve_request_fuzzer solve_request_fuzzer.cc)
  target_compile_options(solve_request_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(solve_request_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(solve_request_fuzzer PRIVATE ik::service)
else()
  add_executable(solve_request_fuzz_replay solve_request_fuzzer.cc
                 replay_main.cc)
  target_link_libraries(solve_request_fuzz_replay PRIVATE ik::service)
  add_test(NAME SolveRequestFuzzer.ReplaysSeedCorpus
           COMMAND solve_request_fuzz_replay ${IK_FUZZ_CORPUS})
endif()
