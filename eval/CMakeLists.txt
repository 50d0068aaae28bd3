s2g_module(eval
  SOURCES
    src/mesh_metrics.cc
    src/primitive_errors.cc
    src/results_store.cc
  PUBLIC_DEPS s2g::core
  PRIVATE_DEPS SQLite::SQLite3 TBB::tbb)
