# The pure solver library: domain types, forward kinematics, the analytic
# solver. No gRPC, protobuf or prometheus here, and none may be added.
add_library(ik_solver
  types.cc forward_kinematics.cc two_bone_solver.cc batch_kernel.cc joint_limits.cc
  reach_shaping.cc)
add_library(ik::solver ALIAS ik_solver)
target_include_directories(ik_solver PUBLIC ${PROJECT_SOURCE_DIR})
# The batch kernel vectorises with libmvec's atan2/hypot/cos; see
# batch_kernel.cc for why these two flags and no -ffast-math.
set_source_files_properties(batch_kernel.cc PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
# Both paths must round alike (see batch_kernel.cc): no FMA contraction even
# when built with -march flags that allow it.
set_source_files_properties(two_bone_solver.cc PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off")
# The spatial limb with a pole: its own file, same rounding rules.
target_sources(ik_solver PRIVATE two_bone_3d.cc)
set_source_files_properties(two_bone_3d.cc PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off")
target_link_libraries(ik_solver PRIVATE mvec m)

if(IK_BUILD_TESTS)
  ik_test(two_bone_solver_test SOURCES two_bone_solver_test.cc LIBS ik::solver)
  ik_test(batch_kernel_test SOURCES batch_kernel_test.cc LIBS ik::solver)
  ik_test(reach_shaping_test SOURCES reach_shaping_test.cc LIBS ik::solver)
  ik_test(joint_limits_test SOURCES joint_limits_test.cc LIBS ik::solver)
  ik_test(two_bone_solver_options_test SOURCES two_bone_solver_options_test.cc LIBS ik::solver)
  ik_test(two_bone_3d_test SOURCES two_bone_3d_test.cc LIBS ik::solver)
  ik_test(forward_kinematics_test SOURCES forward_kinematics_test.cc
          LIBS ik::solver)
endif()
