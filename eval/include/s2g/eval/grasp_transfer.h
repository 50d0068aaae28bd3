#pragma once
/// The grasp-transfer benchmark (issue 8, `s2g bench grasp-transfer`): for each seed a scene is
/// scanned and modeled as in an experiment trial, and grasps are planned for every object the scan
/// sees on four meshes:
///  - gt:      the ground-truth mesh;
///  - model:   the modeling method's model (the experiment's own plan and trials);
///  - partial: the object's raw partial view triangulated as seen (no back side);
///  - hull:    the convex hull of its visible points.
/// The top-k grasps of each planner run on the ground truth in Bullet, in the whole ground-truth
/// scene. Each planner's success rate over objects × k (a missing plan is a failure) has a Wilson
/// 95% interval; the planned grasps' ε re-evaluated on the ground truth and the distance between the
/// planned contacts and the pads' first touch are averaged. (Varley et al. 2017 compare shape
/// completion with raw views the same way, planning in GraspIt on completions and evaluating on the
/// ground-truth meshes; here the outcome is measured in physics.)
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/grasp/gripper.h"

namespace s2g::eval {

/// Wilson score interval of a binomial proportion (successes of n), at z (1.96: 95%).
std::pair<double, double> WilsonInterval(int successes, int n, double z = 1.96);

/// The object's returns of an organized scan triangulated as the sensor saw them: two triangles per
/// 2 x 2 block of neighbouring pixels that all hit the object (`label`), unless an edge is longer
/// than `max_edge_m` (a depth jump), facing the sensor. Empty when the scan is unorganized.
core::TriangleMesh TriangulateAsSeen(const core::PointCloud& scan, std::uint32_t label, double max_edge_m);

struct GraspTransferOptions {
  int seeds = 3;              ///< seeds 1..seeds
  int top_k = 2;              ///< best grasps of each planner executed per object
  std::string sensor = "kinect_v1";
  std::string method = "autonomous";  ///< the modeling method of the `model` planner
  std::string gripper = "panda";
  int min_visible_points = 100;  ///< objects the scan sees fewer points of are left out
  /// Longest triangle edge of the partial view (a longer one spans a depth jump), metres.
  double max_edge_m = 0.01;
  core::Status Validate() const;
};

/// One executed (or missing) grasp.
struct TransferAttempt {
  std::string planner, object;
  std::uint64_t seed = 0;
  int rank = 0;
  bool planned = false, success = false;
  std::string outcome;          ///< the trial's outcome, or "no grasp planned"
  double eps_on_gt = 0.0;       ///< the planned grasp's ε on the ground truth
  double contact_error_m = -1;  ///< mean planned-contact to first-touch distance (< 0: no touch)
  std::string message;          ///< the trial's message
};

struct TransferRow {
  std::string planner;
  int attempts = 0, planned = 0, successes = 0;
  double success_rate = 0.0, ci_lo = 0.0, ci_hi = 0.0;
  double eps_on_gt = 0.0;         ///< mean over the planned attempts
  /// Mean over the attempts whose pads touched; < 0 (printed "none") when none did, or for a hand.
  double contact_error_mm = -1.0;
  /// `planner=<p> success=<rate> ci95=<lo>-<hi> eps_on_gt=<mean>` and the counts.
  std::string Line() const;
};

struct GraspTransferResult {
  std::string scene;
  std::vector<TransferRow> rows;  ///< gt, model, partial, hull
  std::vector<TransferAttempt> attempts;
};

/// Runs the benchmark on a scene (built-in name or file). Throws core::Error on invalid options, an
/// unknown scene, sensor, method or gripper.
GraspTransferResult BenchGraspTransfer(const std::string& scene, const GraspTransferOptions& options);

}  // namespace s2g::eval
