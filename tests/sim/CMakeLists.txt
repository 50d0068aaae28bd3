s2g_test(s2g_sim_test SOURCES sim_test.cc LIBS s2g::sim TBB::tbb)
