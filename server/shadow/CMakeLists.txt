# Live shadow verification inside ikd: the service's AnswerSampler
# (server/service/answer_sampler.h) backed by the independent verifier, so
# this target, not the service, links verify/ (and through it Ceres).
add_library(ik_shadow_verifier shadow_verifier.cc)
add_library(ik::shadow_verifier ALIAS ik_shadow_verifier)
target_include_directories(ik_shadow_verifier PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_shadow_verifier
  PUBLIC ik::service ik_verify_cases ik_verify_proto prometheus-cpp::core
         Threads::Threads)

if(IK_BUILD_TESTS)
  # Its producers and worker race by design: the concurrency label puts it
  # under TSan.
  ik_test(shadow_verifier_test SOURCES shadow_verifier_test.cc
          LIBS ik_shadow_verifier ik_verify_suite LABELS concurrency)
endif()
