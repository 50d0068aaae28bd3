s2g_test(s2g_eval_tests
  SOURCES
    aggregate_test.cc
    experiment_runner_test.cc
    grasp_transfer_test.cc
    mesh_metrics_test.cc
    point_distances_test.cc
    primitive_errors_test.cc
    results_store_test.cc
    scene_eval_test.cc
  LIBS s2g::eval TBB::tbb)
# World export (issue 7), validated with the real tools that scripts/install-deps.sh installs:
# check_urdf (liburdfdom-tools) and SDFormat's parser (libsdformat-dev). The tests fail, not skip,
# when either is missing.
find_program(S2G_CHECK_URDF check_urdf)
find_package(sdformat12 QUIET)
s2g_test(s2g_eval_export_test SOURCES export_test.cc LIBS s2g::eval)
target_compile_definitions(s2g_eval_export_test PRIVATE S2G_CHECK_URDF="${S2G_CHECK_URDF}")
if(sdformat12_FOUND)
  target_link_libraries(s2g_eval_export_test PRIVATE sdformat12::sdformat12)
  target_compile_definitions(s2g_eval_export_test PRIVATE S2G_HAVE_SDFORMAT)
endif()
# Supervised modeling on the industrial scenes, seeds from the simulated supervisor (issue 7).
s2g_test(s2g_eval_supervised_test SOURCES supervised_test.cc LIBS s2g::eval s2g::sim)
# The Hausdorff distance against MeshLab's (issue 9): Debian's meshlab run headless under xvfb-run.
s2g_test(s2g_eval_meshlab_test SOURCES meshlab_test.cc LIBS s2g::eval)
