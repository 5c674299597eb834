# Benchmarks (Google Benchmark). Speed targets live here, not in tests; see
# scripts/bench.sh and BENCHMARKS.md.
find_package(benchmark REQUIRED)
find_package(orocos_kdl QUIET)

add_executable(solver_bench solver_bench.cc)
target_link_libraries(solver_bench PRIVATE ik::solver benchmark::benchmark)
# The kernel benchmark includes the internal solver/batch_kernel.h.
target_include_directories(solver_bench PRIVATE ${PROJECT_SOURCE_DIR})
if(orocos_kdl_FOUND)
  # KDL's package sets variables only.
  target_include_directories(solver_bench SYSTEM PRIVATE
                             ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(solver_bench PRIVATE ${orocos_kdl_LIBRARIES})
  target_compile_definitions(solver_bench PRIVATE IK_HAVE_KDL)
  find_package(Eigen3 REQUIRED)
  target_link_libraries(solver_bench PRIVATE Eigen3::Eigen)
else()
  message(STATUS "orocos_kdl not found: solver_bench runs without the KDL peer")
endif()

# gRPC peers of ikd, doing the same maths (peer_maths.h) with nothing else:
# bare_ikd on the generated callback service (also, with
# --precomputed-batch, the transport's limit for SolveBatch) and sync_ikd on
# the synchronous API; scripts/bench.sh measures ikd against them.
add_executable(bare_ikd bare_ikd.cc)
target_link_libraries(bare_ikd PRIVATE ik::ikd ik::client CLI11::CLI11)
add_executable(sync_ikd sync_ikd.cc)
target_link_libraries(sync_ikd PRIVATE ik::ikd CLI11::CLI11)
