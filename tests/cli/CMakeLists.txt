s2g_test(s2g_cli_test SOURCES cli_test.cc LIBS)
add_dependencies(s2g_cli_test s2g)

# The supervisor's web view driven in headless Chromium through chromedriver (Debian's python3-selenium,
# which Debian's /usr/bin/python3 imports; scripts/install-deps.sh installs all three).
add_test(NAME s2g_web_view COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web_view_test.py $<TARGET_FILE:s2g>)
math(EXPR timeout "120 * ${S2G_TIMEOUT_SCALE}")
set_tests_properties(s2g_web_view PROPERTIES TIMEOUT ${timeout})
s2g_sanitizer_env(s2g_web_view)
