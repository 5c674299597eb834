# The independent verifier of the analytic solver: Ceres numerical IK, its own
# forward kinematics and geometry. ik_verify shares no code with ik_solver and
# must never link it (nor gRPC, nor the API's messages); what feeds it answers
# lives in verify_suite/.
#
# The library is every non-test source of this folder (globbed, so a new file
# cannot be left out of it), and independence_test reads the same set: a
# solver, server, gRPC or suite include in any of them fails it.
find_package(Ceres REQUIRED)

file(GLOB ik_verify_sources CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER ik_verify_sources EXCLUDE REGEX "_test\\.cc$")
add_library(ik_verify ${ik_verify_sources})
add_library(ik::verify ALIAS ik_verify)
target_include_directories(ik_verify PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_verify
  PUBLIC Ceres::ceres absl::status absl::statusor absl::strings)

if(IK_BUILD_TESTS)
  # Reads this folder's sources; links nothing of the project.
  ik_test(independence_test SOURCES independence_test.cc LABELS verify)
  target_compile_definitions(independence_test
    PRIVATE IK_VERIFY_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  # The verifier's tests check the analytic solver's answers (AnalyticClaim),
  # so they link the suite's in-process source; the library never does.
  ik_test(verifier_test SOURCES verifier_test.cc LIBS ik_verify_suite
          LABELS verify)
  ik_test(verifier_fault_test SOURCES verifier_fault_test.cc
          LIBS ik_verify_suite LABELS verify)
  ik_test(reach_shaping_checks_test SOURCES reach_shaping_checks_test.cc
          LIBS ik_verify_suite LABELS verify)
  ik_test(verifier_3d_test SOURCES verifier_3d_test.cc LIBS ik_verify_cases
          LABELS verify)
  # Its right answers are hand-made poses: it links the verifier alone.
  ik_test(joints_verifier_test SOURCES joints_verifier_test.cc LIBS ik_verify
          LABELS verify)
  ik_test(joints_verifier_solver_test SOURCES joints_verifier_solver_test.cc
          LIBS ik_verify_suite LABELS verify)
endif()
