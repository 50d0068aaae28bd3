#pragma once
/// Aggregates of object metrics over many scenes (issue 6's accuracy goals are medians and shares
/// over the objects of generated tabletops).
#include <cstddef>
#include <limits>
#include <vector>

#include "s2g/eval/scene_eval.h"

namespace s2g::eval {

/// Order statistics of a sample. With no values, count is 0 and the numbers are NaN.
struct Distribution {
  std::size_t count = 0;
  double min = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();  ///< the middle value, or the mean of the two
  double p90 = std::numeric_limits<double>::quiet_NaN();     ///< 90th percentile, linear between ranks
  double max = std::numeric_limits<double>::quiet_NaN();
  double mean = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> sorted;  ///< the values, ascending
  /// The share of the values at most / at least `x` (0 with no values).
  double ShareAtMost(double x) const;
  double ShareAtLeast(double x) const;
};
/// Throws core::Error when a value is NaN or infinite (naming its index).
Distribution Summarize(std::vector<double> values);
/// The `q`-quantile (0 <= q <= 1) of the values, linear between ranks (R's type 7, numpy's default);
/// NaN for no values. Throws core::Error for q outside [0, 1] or a value that is not finite.
double Quantile(std::vector<double> values, double q);

/// Issue 6's numbers over the ground-truth objects of many scenes that have primitive parameters
/// (gt_type box, cylinder or rotational; meshes and spheres are left out).
struct ObjectAccuracy {
  std::size_t objects = 0;     ///< ground-truth boxes, cylinders and surfaces of revolution
  std::size_t type_right = 0;  ///< of them, modeled with the ground truth's type
  double type_right_share() const { return objects ? static_cast<double>(type_right) / static_cast<double>(objects) : 0.0; }
  Distribution cylinder_radius_abs_m;  ///< |radius error| of cylinders modeled as cylinders
  Distribution cylinder_axis_deg;      ///< axis angle of cylinders modeled as cylinders
  Distribution box_max_size_m;         ///< largest |size error| of boxes modeled as boxes
  /// Profile RMS of surfaces of revolution modeled as one or as a cylinder (CompareProfiles).
  Distribution profile_rms_m;
  /// F-score of every object's model against its full ground-truth mesh; an object without a model
  /// (or whose meshes could not be compared) counts 0.
  Distribution fscore;
};
ObjectAccuracy SummarizeObjects(const std::vector<SceneMetrics>& scenes);

}  // namespace s2g::eval
