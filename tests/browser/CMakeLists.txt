# The playgrounds in a real browser (Debian's Chromium via playwright-core):
# ctest -L browser. Screenshots land in this build directory. browser.rig
# poses the three.js rig (client/web/rig.html) with SolveJoints answers.
add_test(NAME browser.playground
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.sh)
set_tests_properties(browser.playground PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 240 LABELS browser
  ENVIRONMENT "IK_IKD=$<TARGET_FILE:ikd>;IK_IK=$<TARGET_FILE:ik>;IK_ARTIFACT_DIR=${CMAKE_CURRENT_BINARY_DIR}")
add_test(NAME browser.rig
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.sh rig_test.mjs)
set_tests_properties(browser.rig PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 240 LABELS browser
  ENVIRONMENT "IK_IKD=$<TARGET_FILE:ikd>;IK_ARTIFACT_DIR=${CMAKE_CURRENT_BINARY_DIR}")
