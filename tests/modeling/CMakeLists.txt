s2g_test(s2g_modeling_test SOURCES modeling_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
s2g_test(s2g_modeling_real_scans_test SOURCES real_scans_test.cc LIBS s2g::modeling s2g::sim s2g::eval pcl_common pcl_search
  pcl_segmentation pcl_sample_consensus)
target_include_directories(s2g_modeling_real_scans_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
s2g_test(s2g_modeling_free_space_test SOURCES free_space_test.cc LIBS s2g::modeling s2g::sim)
s2g_test(s2g_modeling_clusters_test SOURCES clusters_test.cc LIBS s2g::modeling s2g::sim pcl_common pcl_search pcl_segmentation)
target_include_directories(s2g_modeling_clusters_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
s2g_test(s2g_modeling_rotational_test SOURCES rotational_test.cc LIBS s2g::modeling s2g::sim s2g::eval)
