s2g_module(modeling
  SOURCES src/fitting.cc src/rotational_fit.cc src/world_model.cc src/autonomous.cc src/free_space.cc src/occupancy.cc src/clusters.cc src/normals.cc src/nearest.cc src/preprocess.cc src/candidates.cc src/candidates/box.cc src/candidates/cylinder.cc src/candidates/rotational.cc src/freeform.cc src/remainder.cc src/rsd.cc
  PUBLIC_DEPS s2g::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
