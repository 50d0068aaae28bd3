s2g_test(s2g_modeling_test SOURCES modeling_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
