s2g_module(core
  SOURCES src/rng.cc src/types.cc src/mesh.cc src/io.cc src/memory.cc src/yaml_reader.cc
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS pcl_common pcl_io yaml-cpp)
target_include_directories(s2g_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
