s2g_test(s2g_cli_test SOURCES cli_test.cc LIBS)
add_dependencies(s2g_cli_test s2g)
