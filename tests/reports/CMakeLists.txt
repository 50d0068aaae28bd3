s2g_test(s2g_reports_test
  SOURCES image_test.cc render_test.cc
  LIBS s2g::reports s2g::core)
