#include "s2g/eval/mesh_metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "s2g/core/rng.h"

namespace s2g::eval {
namespace {

// Random streams of the options' seed used for each mesh's samples.
constexpr std::uint64_t kModelStream = 0;
constexpr std::uint64_t kGtStream = 1;

struct DirectedStats {
  double mean = 0.0;
  double max = 0.0;
  double within = 0.0;  // fraction of samples within the threshold
};

// Distances of `points` to the surface in `tree`. Each sample's distance goes to its own slot, then
// the slots are reduced serially in index order, so the sums do not depend on the thread schedule.
DirectedStats Directed(const Eigen::Matrix3Xd& points, const core::AabbTree& tree,
                       double threshold) {
  const auto n = static_cast<std::size_t>(points.cols());
  std::vector<double> dist(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        dist[i] =
                            tree.ClosestPoint(points.col(static_cast<Eigen::Index>(i))).distance;
                      }
                    });
  DirectedStats s;
  std::size_t within = 0;
  double sum = 0.0;
  for (double d : dist) {
    sum += d;
    s.max = std::max(s.max, d);
    if (d <= threshold) ++within;
  }
  s.mean = sum / static_cast<double>(n);
  s.within = static_cast<double>(within) / static_cast<double>(n);
  return s;
}

core::Status CheckMesh(const core::TriangleMesh& mesh, const char* what) {
  if (mesh.empty()) return core::Status::Fail(std::string(what) + " mesh has no faces");
  mesh.CheckConsistent();
  const double area = mesh.SurfaceArea();
  if (!(area > 0.0) || !std::isfinite(area)) {
    return core::Status::Fail(std::string(what) + " mesh has zero or non-finite surface area (" +
                              std::to_string(area) + " m^2)");
  }
  return core::Status::Ok();
}

}  // namespace

core::Status MeshDistanceOptions::Validate() const {
  if (samples == 0) return core::Status::Fail("MeshDistanceOptions.samples must be > 0, got 0");
  if (!(fscore_threshold_m > 0.0) || !std::isfinite(fscore_threshold_m)) {
    return core::Status::Fail(
        "MeshDistanceOptions.fscore_threshold_m must be finite and > 0, got " +
        std::to_string(fscore_threshold_m));
  }
  return core::Status::Ok();
}

MeshDistances CompareMeshes(const core::TriangleMesh& model, const core::TriangleMesh& gt,
                            const MeshDistanceOptions& options) {
  if (const core::Status valid = options.Validate(); !valid.ok()) {
    throw core::Error("CompareMeshes: " + valid.message());
  }
  MeshDistances out;
  core::Status status = CheckMesh(model, "model");
  if (status.ok()) status = CheckMesh(gt, "ground-truth");
  if (!status.ok()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.chamfer_m = out.hausdorff_m = out.fscore = out.precision = out.recall = nan;
    out.model_to_gt_mean_m = out.gt_to_model_mean_m = nan;
    out.status = status;
    return out;
  }

  core::Rng model_rng(options.seed, kModelStream);
  core::Rng gt_rng(options.seed, kGtStream);
  const Eigen::Matrix3Xd model_points = core::SampleSurface(model, options.samples, model_rng);
  const Eigen::Matrix3Xd gt_points = core::SampleSurface(gt, options.samples, gt_rng);
  const core::AabbTree model_tree(model);
  const core::AabbTree gt_tree(gt);

  const DirectedStats ab = Directed(model_points, gt_tree, options.fscore_threshold_m);
  const DirectedStats ba = Directed(gt_points, model_tree, options.fscore_threshold_m);
  out.model_to_gt_mean_m = ab.mean;
  out.gt_to_model_mean_m = ba.mean;
  out.chamfer_m = 0.5 * (ab.mean + ba.mean);
  out.hausdorff_m = std::max(ab.max, ba.max);
  out.precision = ab.within;
  out.recall = ba.within;
  const double pr = out.precision + out.recall;
  out.fscore = pr > 0.0 ? 2.0 * out.precision * out.recall / pr : 0.0;
  out.samples = options.samples;
  return out;
}

}  // namespace s2g::eval
