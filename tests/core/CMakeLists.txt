# Suites are prefixed core_ so that `ctest -R core` selects this module.
s2g_test(s2g_core_test
  SOURCES pcd_test.cc mesh_io_test.cc mesh_test.cc rng_test.cc types_test.cc
  LIBS s2g::core)
# The PCD tests read our files back with PCL's own reader.
target_link_libraries(s2g_core_test PRIVATE pcl_common pcl_io)
target_include_directories(s2g_core_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
