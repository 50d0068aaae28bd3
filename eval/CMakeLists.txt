s2g_module(eval
  SOURCES
    src/aggregate.cc
    src/mesh_metrics.cc
    src/primitive_errors.cc
    src/results_store.cc
    src/scene_eval.cc
    src/experiment.cc
    src/grasp_transfer.cc
    src/segmentation_iou.cc
    src/supervisor.cc
  PUBLIC_DEPS s2g::core s2g::scenes s2g::sim s2g::modeling s2g::grasp
  PRIVATE_DEPS SQLite::SQLite3 TBB::tbb nlohmann_json::nlohmann_json yaml-cpp)
