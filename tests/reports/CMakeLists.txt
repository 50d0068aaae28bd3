s2g_test(s2g_reports_test
  SOURCES image_test.cc render_test.cc html_report_test.cc demo_test.cc
  LIBS s2g::reports s2g::core)
# On its one source only, like every absolute path (tests/CMakeLists.txt: ccache across clones).
set_source_files_properties(demo_test.cc PROPERTIES COMPILE_DEFINITIONS "S2G_REPORTS_DEMO_DIR=\"${CMAKE_CURRENT_BINARY_DIR}/demo\"")
s2g_test(s2g_reports_views_test SOURCES views_test.cc LIBS s2g::reports s2g::scenes s2g::sim)
s2g_test(s2g_reports_sensor_page_test
  SOURCES sensor_page_test.cc
  LIBS s2g::reports s2g::sim s2g::eval s2g::core)
# The report of a small run opened in headless Chromium (Debian's chromium, chromium-driver and
# python3-selenium): every image loads, nothing comes from outside, the console has no errors.
add_test(NAME s2g_report_browser COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.py ${CMAKE_BINARY_DIR}/s2g)
math(EXPR timeout "180 * ${S2G_TIMEOUT_SCALE}")
set_tests_properties(s2g_report_browser PROPERTIES TIMEOUT ${timeout})
s2g_sanitizer_env(s2g_report_browser)
