# Suites are prefixed grasp_ so that `ctest -R grasp` selects this module (gtest_discover_tests
# registers tests as Suite.Test).
s2g_test(grasp_tests
  SOURCES gripper_test.cc hand_test.cc quality_test.cc planner_test.cc trial_test.cc
  LIBS s2g::grasp)
