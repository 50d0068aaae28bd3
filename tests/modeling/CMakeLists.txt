s2g_test(s2g_modeling_test SOURCES modeling_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
s2g_test(s2g_modeling_real_scans_test SOURCES real_scans_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
s2g_test(s2g_modeling_free_space_test SOURCES free_space_test.cc LIBS s2g::modeling s2g::sim)
