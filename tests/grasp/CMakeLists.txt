s2g_test(grasp_tests
  SOURCES quality_test.cc planner_test.cc trial_test.cc
  LIBS s2g::grasp)
