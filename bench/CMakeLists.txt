find_package(benchmark REQUIRED)
add_executable(s2g_bench bench_main.cc)
target_link_libraries(s2g_bench PRIVATE s2g::sim s2g::modeling s2g::benchlib benchmark::benchmark embree TBB::tbb
  pcl_common pcl_search pcl_features pcl_segmentation pcl_sample_consensus)
target_include_directories(s2g_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
s2g_warnings(s2g_bench)
target_compile_definitions(s2g_bench PRIVATE S2G_SHARED_DIR="${S2G_SHARED_DIR}")
