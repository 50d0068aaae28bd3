s2g_test(s2g_modeling_test SOURCES modeling_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
# ASan: PCL's LCCP peer (bench/lib, segmentation_peers.cc) frees supervoxels that libpcl_segmentation
# allocated with Eigen's aligned operator new (malloc): PCL 1.13 is built as C++14, where Eigen's
# EIGEN_MAKE_ALIGNED_OPERATOR_NEW declares class operators, and our C++17 code sees none (Eigen leaves
# them to C++17's aligned new), so the shared_ptr's delete is ::operator delete. glibc frees both the
# same; ASan reports the mismatch, which it cannot suppress by stack, so it is off for this test only.
s2g_test(s2g_modeling_real_scans_test SOURCES real_scans_test.cc LIBS s2g::modeling s2g::sim s2g::eval s2g::benchlib
  ASAN_OPTIONS alloc_dealloc_mismatch=0)
s2g_test(s2g_modeling_free_space_test SOURCES free_space_test.cc LIBS s2g::modeling s2g::sim)
s2g_test(s2g_modeling_clusters_test SOURCES clusters_test.cc LIBS s2g::modeling s2g::sim pcl_common pcl_search pcl_segmentation)
target_include_directories(s2g_modeling_clusters_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_include_directories(s2g_modeling_clusters_test PRIVATE ${CMAKE_SOURCE_DIR}/modeling/src)  # nearest.h
s2g_test(s2g_modeling_rotational_test SOURCES rotational_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
s2g_test(s2g_modeling_preprocess_test SOURCES preprocess_test.cc LIBS s2g::modeling)
s2g_test(s2g_modeling_rsd_test SOURCES rsd_test.cc LIBS s2g::modeling pcl_common pcl_search pcl_kdtree pcl_features)
target_include_directories(s2g_modeling_rsd_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
s2g_test(s2g_modeling_remainder_test SOURCES remainder_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
s2g_test(s2g_modeling_occupancy_test SOURCES occupancy_test.cc LIBS s2g::modeling)
s2g_test(s2g_modeling_generated_tabletops_test SOURCES generated_tabletops_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
s2g_test(s2g_modeling_supervised_real_test SOURCES supervised_real_test.cc LIBS s2g::modeling s2g::eval)
