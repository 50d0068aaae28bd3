# CGAL only in the random surfaces' Delaunay triangulation (src/supervised/random_surface.cc).
find_package(CGAL REQUIRED)
s2g_module(modeling
  SOURCES src/fitting.cc src/rotational_fit.cc src/world_model.cc src/export.cc src/autonomous.cc src/free_space.cc src/occupancy.cc src/clusters.cc src/normals.cc src/nearest.cc src/preprocess.cc src/candidates.cc src/candidates/box.cc src/candidates/cylinder.cc src/candidates/rotational.cc src/freeform.cc src/triangulate_points.cc src/remainder.cc src/rsd.cc src/plane_geometry.cc src/visible_fraction.cc
    src/supervised/seed_file.cc src/supervised/primed.cc src/supervised/plane.cc src/supervised/cylinder.cc
    src/supervised/random_surface.cc src/supervised/building.cc src/supervised/supervised.cc
  PUBLIC_DEPS s2g::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp CGAL::CGAL pcl_common pcl_search pcl_kdtree pcl_surface)
# PCL only in the greedy projection triangulation (src/triangulate_points.cc).
target_include_directories(s2g_modeling SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
