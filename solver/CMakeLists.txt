# The pure solver library: domain types, forward kinematics, the analytic
# solver. No gRPC, protobuf or prometheus here, and none may be added.
add_library(ik_solver
  types.cc forward_kinematics.cc two_bone_solver.cc batch_kernel.cc joint_limits.cc
  reach_shaping.cc)
add_library(ik::solver ALIAS ik_solver)
# Internal headers (solver/batch_kernel.h) by their project-rooted path; not
# exported: embedders see only include/ (below).
target_include_directories(ik_solver PRIVATE ${PROJECT_SOURCE_DIR})
# The public surface, installed as <prefix>/include/ik/*.h and included as
# "ik/....h" in the tree too; the other headers here (batch_kernel.h) are
# internal. Installed and exported as ikd::solver (packaging/CMakeLists.txt):
# a static library, position-independent so that it links into plugins and
# shared libraries as well as programs.
target_sources(ik_solver PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ik/types.h
  include/ik/forward_kinematics.h
  include/ik/joint_limits.h
  include/ik/reach_shaping.h
  include/ik/two_bone_solver.h
  include/ik/two_bone_3d.h
  include/ik/two_bone_joints.h)
target_compile_features(ik_solver PUBLIC cxx_std_20)
set_target_properties(ik_solver PROPERTIES
  EXPORT_NAME solver OUTPUT_NAME ikd_solver POSITION_INDEPENDENT_CODE ON)
# The batch kernel vectorises with libmvec's atan2/hypot/cos; see
# batch_kernel.cc for why these two flags and no -ffast-math.
set_source_files_properties(batch_kernel.cc PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
# Both paths must round alike (see batch_kernel.cc): no FMA contraction even
# when built with -march flags that allow it. No errno from libm (the solver
# never reads it), so square roots are one instruction with no error branch.
set_source_files_properties(two_bone_solver.cc PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
# The spatial limb with a pole and the joint-frame chain: their own files,
# same rounding rules.
target_sources(ik_solver PRIVATE two_bone_3d.cc two_bone_joints.cc)
set_source_files_properties(two_bone_3d.cc two_bone_joints.cc PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off")
target_link_libraries(ik_solver PRIVATE mvec m)

if(IK_BUILD_TESTS)
  ik_test(two_bone_solver_test SOURCES two_bone_solver_test.cc LIBS ik::solver)
  ik_test(batch_kernel_test SOURCES batch_kernel_test.cc LIBS ik::solver)
  ik_test(reach_shaping_test SOURCES reach_shaping_test.cc LIBS ik::solver)
  ik_test(joint_limits_test SOURCES joint_limits_test.cc LIBS ik::solver)
  ik_test(two_bone_solver_options_test SOURCES two_bone_solver_options_test.cc LIBS ik::solver)
  ik_test(two_bone_3d_test SOURCES two_bone_3d_test.cc LIBS ik::solver)
  ik_test(two_bone_joints_test SOURCES two_bone_joints_test.cc LIBS ik::solver)
  ik_test(two_bone_joints_ozz_test SOURCES two_bone_joints_ozz_test.cc
          LIBS ik::solver)
  ik_test(forward_kinematics_test SOURCES forward_kinematics_test.cc
          LIBS ik::solver)
endif()
