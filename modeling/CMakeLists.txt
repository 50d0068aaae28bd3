s2g_module(modeling
  SOURCES src/fitting.cc src/rotational_fit.cc src/world_model.cc src/autonomous.cc src/free_space.cc src/clusters.cc src/normals.cc src/candidates.cc src/candidates/box.cc src/candidates/cylinder.cc src/candidates/rotational.cc src/freeform.cc
  PUBLIC_DEPS s2g::core
  PRIVATE_DEPS pcl_common pcl_kdtree pcl_search pcl_features nlohmann_json::nlohmann_json)
target_include_directories(s2g_modeling SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
