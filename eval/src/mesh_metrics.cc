#include "s2g/eval/mesh_metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/eval/point_distances.h"  // Fscore

namespace s2g::eval {
namespace {

// Random streams of the options' seed used for each mesh's samples.
constexpr std::uint64_t kModelStream = 0;
constexpr std::uint64_t kGtStream = 1;

struct DirectedStats {
  double mean = 0.0;
  double max = 0.0;
  double rms = 0.0;
  double normal_agreement = 0.0;  // mean |n . n'| of each sample's face and its closest face
  std::vector<double> dist;  // each sample's distance
  std::vector<double> agreement;  // each sample's |n . n'|
  /// The fraction of samples within `threshold`.
  double Within(double threshold) const {
    return static_cast<double>(std::count_if(dist.begin(), dist.end(), [&](double d) { return d <= threshold; })) /
           static_cast<double>(dist.size());
  }
};

// The statistics of per-sample distances and normal agreements (at least one), summed in index order.
DirectedStats Reduced(std::vector<double> dist, std::vector<double> agreement) {
  DirectedStats s;
  double sum = 0.0, sum_sq = 0.0, sum_agreement = 0.0;
  for (std::size_t i = 0; i < dist.size(); ++i) {
    sum += dist[i];
    sum_sq += dist[i] * dist[i];
    sum_agreement += agreement[i];
    s.max = std::max(s.max, dist[i]);
  }
  const auto n = static_cast<double>(dist.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sum_sq / n);
  s.normal_agreement = sum_agreement / n;
  s.dist = std::move(dist);
  s.agreement = std::move(agreement);
  return s;
}

// Distances of `points` (samples of the faces `faces` of the surface in `own`) to the surface in
// `other`, and the agreement of their normals. Each sample's values go to its own slot, then the
// slots are reduced serially in index order, so the sums do not depend on the thread schedule.
DirectedStats Directed(const Eigen::Matrix3Xd& points, const std::vector<int>& faces, const core::AabbTree& own,
                       const core::AabbTree& other) {
  const auto n = static_cast<std::size_t>(points.cols());
  std::vector<double> dist(n), agreement(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        const Eigen::Vector3d p = points.col(static_cast<Eigen::Index>(i));
                        const core::AabbTree::Closest c = other.ClosestPoint(p);
                        dist[i] = c.distance;
                        agreement[i] = std::abs(own.FaceNormal(faces[i]).dot(other.FaceNormal(c.face)));
                      }
                    });
  return Reduced(std::move(dist), std::move(agreement));
}

// The statistics of the samples where keep[i] (at least one).
DirectedStats Subset(const DirectedStats& all, const std::vector<char>& keep) {
  std::vector<double> dist, agreement;
  for (std::size_t i = 0; i < all.dist.size(); ++i)
    if (keep[i]) dist.push_back(all.dist[i]), agreement.push_back(all.agreement[i]);
  return Reduced(std::move(dist), std::move(agreement));
}

// The seen/unseen split of the ground truth's samples (their distances to the model in `ba`).
MeshDistances::SeenSplit SplitBySight(const std::vector<char>& seen, const DirectedStats& ba, double threshold) {
  double sum[2] = {0, 0};
  std::size_t n[2] = {0, 0}, within[2] = {0, 0};
  for (std::size_t i = 0; i < seen.size(); ++i) {
    const int part = seen[i] ? 0 : 1;
    const double d = ba.dist[i];
    sum[part] += d;
    ++n[part];
    within[part] += d <= threshold;
  }
  MeshDistances::SeenSplit out;
  out.seen_fraction = static_cast<double>(n[0]) / static_cast<double>(seen.size());
  if (n[0]) {
    out.seen_to_model_mean_m = sum[0] / static_cast<double>(n[0]);
    out.recall_seen = static_cast<double>(within[0]) / static_cast<double>(n[0]);
  }
  if (n[1]) {
    out.unseen_to_model_mean_m = sum[1] / static_cast<double>(n[1]);
    out.recall_unseen = static_cast<double>(within[1]) / static_cast<double>(n[1]);
  }
  return out;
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
                            const MeshDistanceOptions& options, const SeenTest& gt_seen) {
  if (const core::Status valid = options.Validate(); !valid.ok()) {
    throw core::Error("CompareMeshes: " + valid.message());
  }
  MeshDistances out;
  core::Status status = CheckMesh(model, "model");
  if (status.ok()) status = CheckMesh(gt, "ground-truth");
  if (!status.ok()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.chamfer_m = out.hausdorff_m = out.fscore = out.precision = out.recall = nan;
    out.model_to_gt_mean_m = out.gt_to_model_mean_m = out.chamfer_l2_m = out.normal_consistency = nan;
    out.status = status;
    return out;
  }

  core::Rng model_rng(options.seed, kModelStream);
  core::Rng gt_rng(options.seed, kGtStream);
  std::vector<int> model_faces, gt_faces;
  const Eigen::Matrix3Xd model_points = core::SampleSurface(model, options.samples, model_rng, &model_faces);
  const Eigen::Matrix3Xd gt_points = core::SampleSurface(gt, options.samples, gt_rng, &gt_faces);
  const core::AabbTree model_tree(model);
  const core::AabbTree gt_tree(gt);

  const DirectedStats ab = Directed(model_points, model_faces, model_tree, gt_tree);
  DirectedStats ba = Directed(gt_points, gt_faces, gt_tree, model_tree);
  if (gt_seen) {
    std::vector<char> seen(static_cast<std::size_t>(gt_points.cols()));
    for (Eigen::Index i = 0; i < gt_points.cols(); ++i) seen[static_cast<std::size_t>(i)] = gt_seen(gt_points.col(i));
    out.split = SplitBySight(seen, ba, options.fscore_threshold_m);
    if (options.gt_seen_only && out.split->seen_fraction > 0) ba = Subset(ba, seen);
  }
  out.model_to_gt_mean_m = ab.mean;
  out.gt_to_model_mean_m = ba.mean;
  out.chamfer_m = 0.5 * (ab.mean + ba.mean);
  out.chamfer_l2_m = 0.5 * (ab.rms + ba.rms);
  out.normal_consistency = 0.5 * (ab.normal_agreement + ba.normal_agreement);
  out.hausdorff_m = std::max(ab.max, ba.max);
  out.precision = ab.Within(options.fscore_threshold_m);
  out.recall = ba.Within(options.fscore_threshold_m);
  out.fscore = Fscore(out.precision, out.recall);
  out.samples = options.samples;
  const double diagonal = (gt.vertices.rowwise().maxCoeff() - gt.vertices.rowwise().minCoeff()).norm();
  for (const auto& [name, threshold] : {std::pair<std::string, double>{"1%diag", 0.01 * diagonal}, {"2mm", 0.002},
                                        {"5mm", 0.005}, {"10mm", 0.010}})
    out.fscores.push_back({name, threshold, Fscore(ab.Within(threshold), ba.Within(threshold))});
  return out;
}

namespace {
// Three directions far from each other and from the axes (grazing an axis-aligned mesh's edges).
const Eigen::Vector3d kVoteDirections[3] = {Eigen::Vector3d(0.5773, 0.5917, 0.5636).normalized(),
                                            Eigen::Vector3d(-0.6201, 0.1873, 0.7619).normalized(),
                                            Eigen::Vector3d(0.2113, -0.8331, 0.5110).normalized()};
constexpr std::size_t kIouBlock = 1024;  // points per random stream

// Parity of the surface crossings of the ray from p along d (each hit found from just past the last).
bool OddCrossings(const core::AabbTree& tree, const Eigen::Vector3d& p, const Eigen::Vector3d& d) {
  constexpr double kStep = 1e-9;  // metres past a hit before the next search
  int crossings = 0;
  for (double t = 0.0; const auto hit = tree.Raycast(p, d, t);) {
    ++crossings;
    t = hit->t + kStep;
  }
  return crossings % 2 == 1;
}

bool InsideByVote(const core::AabbTree& tree, const Eigen::Vector3d& p) {
  int votes = 0;
  for (const Eigen::Vector3d& d : kVoteDirections) votes += OddCrossings(tree, p, d) ? 1 : 0;
  return votes >= 2;
}
}  // namespace

VolumeOverlap VolumetricIoU(const core::TriangleMesh& a, const core::TriangleMesh& b, std::size_t samples,
                            std::uint64_t seed) {
  if (a.empty() || b.empty()) throw core::Error("VolumetricIoU: a mesh has no faces");
  if (samples == 0) throw core::Error("VolumetricIoU: samples must be > 0");
  a.CheckConsistent();
  b.CheckConsistent();
  const core::AabbTree ta(a), tb(b);
  const Eigen::Vector3d lo = a.vertices.rowwise().minCoeff().cwiseMin(b.vertices.rowwise().minCoeff());
  const Eigen::Vector3d hi = a.vertices.rowwise().maxCoeff().cwiseMax(b.vertices.rowwise().maxCoeff());
  const std::size_t blocks = (samples + kIouBlock - 1) / kIouBlock;
  // Per block: points in A, in B, in both; summed in block order afterwards.
  std::vector<std::array<std::size_t, 3>> counts(blocks, {0, 0, 0});
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t k) {
    core::Rng rng(seed, k);
    const std::size_t end = std::min(samples, (k + 1) * kIouBlock);
    for (std::size_t i = k * kIouBlock; i < end; ++i) {
      // z first: GCC's order when the draws were the constructor's arguments (supervisor.cc).
      const double z = rng.Uniform(lo.z(), hi.z()), y = rng.Uniform(lo.y(), hi.y()), x = rng.Uniform(lo.x(), hi.x());
      const Eigen::Vector3d p(x, y, z);
      const bool in_a = InsideByVote(ta, p), in_b = InsideByVote(tb, p);
      counts[k][0] += in_a;
      counts[k][1] += in_b;
      counts[k][2] += in_a && in_b;
    }
  });
  std::size_t n_a = 0, n_b = 0, n_ab = 0;
  for (const auto& c : counts) n_a += c[0], n_b += c[1], n_ab += c[2];
  const double cell = (hi - lo).prod() / static_cast<double>(samples);
  VolumeOverlap v;
  v.samples = samples;
  v.volume_a_m3 = cell * static_cast<double>(n_a);
  v.volume_b_m3 = cell * static_cast<double>(n_b);
  v.intersection_m3 = cell * static_cast<double>(n_ab);
  const std::size_t n_union = n_a + n_b - n_ab;
  v.iou = n_union > 0 ? static_cast<double>(n_ab) / static_cast<double>(n_union) : 0.0;
  return v;
}

}  // namespace s2g::eval
