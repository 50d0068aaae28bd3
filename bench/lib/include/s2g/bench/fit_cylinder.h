#pragma once
/// `s2g bench fit-cylinder` (issue 6, "Speed and accuracy"): the cylinder fit side by side with its
/// peers on the same noisy half-views of a cylinder. Each trial draws a cylinder of radius 40 mm with a
/// random tilt and position about 1 m in front of a sensor, samples the half facing the sensor, moves
/// every point along its ray by Gaussian noise (sigma 2 mm), estimates normals from the 30 nearest
/// neighbours (the peers with PCL's NormalEstimation, ours with modeling::EstimateNormals) and fits.
/// Times include the normals.
#include <cstdint>
#include <string>
#include <vector>

#include "s2g/core/status.h"

namespace s2g::bench {

struct FitCylinderBenchOptions {
  int trials = 21;            ///< noisy views; medians over them are reported
  int points = 5000;          ///< per view
  double radius_m = 0.04;
  double height_m = 0.15;
  double sigma_m = 0.002;     ///< noise along the rays
  int normal_neighbours = 30;
  std::uint64_t seed = 1;
  core::Status Validate() const;
};

struct FitCylinderRow {
  std::string method;  ///< s2g, pcl or cgal
  std::string config;  ///< the method's settings
  double radius_err_mm = 0.0;  ///< median |radius - true radius|
  double axis_err_deg = 0.0;   ///< median angle between the axes
  double ms = 0.0;             ///< median time per view, normals included
  double normals_ms = 0.0;     ///< median time of the normals alone (over the views with a fit)
  int failures = 0;            ///< views on which the method found no cylinder
  std::string Line() const;
};

/// One row per method and setting: ours; PCL's SACSegmentationFromNormals at 10 000 and 200
/// iterations (normal weight 0.1, 5 mm); CGAL's Efficient RANSAC at epsilon 5 and 2 mm.
std::vector<FitCylinderRow> BenchFitCylinder(const FitCylinderBenchOptions& options);

}  // namespace s2g::bench
