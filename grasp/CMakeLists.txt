s2g_module(grasp
  SOURCES
    src/collision_scene.cc
    src/grasp_bench.cc
    src/hand.cc
    src/gripper.cc
    src/planner.cc
    src/qhull_util.cc
    src/quality.cc
    src/robust.cc
    src/trial.cc
  PUBLIC_DEPS s2g::core Eigen3::Eigen
  PRIVATE_DEPS fcl TBB::tbb yaml-cpp ${QHULL_R_LIB})
s2g_link_bullet(s2g_grasp)
# An absolute path, on the one source that reads it (sim/CMakeLists.txt: ccache across clones).
set_source_files_properties(src/gripper.cc PROPERTIES COMPILE_DEFINITIONS "S2G_GRIPPER_LIBRARY=\"${CMAKE_CURRENT_SOURCE_DIR}/grippers\"")
