s2g_test(s2g_eval_tests
  SOURCES
    aggregate_test.cc
    mesh_metrics_test.cc
    primitive_errors_test.cc
    results_store_test.cc
  LIBS s2g::eval TBB::tbb)
