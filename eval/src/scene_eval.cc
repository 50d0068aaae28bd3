#include "s2g/eval/scene_eval.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <unordered_map>

#include "s2g/core/mesh.h"
#include "s2g/eval/assignment.h"
#include "s2g/eval/segmentation_iou.h"
#include "s2g/scenes/structure.h"

namespace s2g::eval {
using core::Status;

Status SceneEvalOptions::Validate() const {
  if (Status s = distances.Validate(); !s) return s;
  if (!(match_distance_m > 0)) return Status::Fail("SceneEvalOptions: match_distance_m must be positive");
  if (!(seen_radius_m > 0)) return Status::Fail("SceneEvalOptions: seen_radius_m must be positive");
  return Status::Ok();
}

std::string GroundTruthType(const scenes::SceneObject& o) {
  switch (o.shape) {
    case scenes::Shape::kBox: return "box";
    case scenes::Shape::kCylinder: return "cylinder";
    case scenes::Shape::kSphere: return "sphere";
    case scenes::Shape::kCone:
    case scenes::Shape::kLathe: return "rotational";
    case scenes::Shape::kMesh:
    case scenes::Shape::kTerrain: return "freeform";
  }
  return "freeform";
}

namespace {
// Mean distance of each model object's surface samples to each ground-truth object ([model][gt]).
std::vector<std::vector<double>> MeanDistances(const scenes::Scene& scene, const modeling::WorldModel& world) {
  constexpr std::size_t kMatchSamples = 300;
  std::vector<core::AabbTree> trees;
  for (const auto& o : scene.objects) trees.emplace_back(o.mesh);
  std::vector<std::vector<double>> mean(world.objects.size(), std::vector<double>(trees.size()));
  for (std::size_t m = 0; m < world.objects.size(); ++m) {
    core::Rng rng(0, world.objects[m].label);
    const Eigen::Matrix3Xd s = core::SampleSurface(world.objects[m].mesh, kMatchSamples, rng);
    for (std::size_t g = 0; g < trees.size(); ++g) {
      double sum = 0;
      for (Eigen::Index i = 0; i < s.cols(); ++i) sum += trees[g].ClosestPoint(s.col(i)).distance;
      mean[m][g] = sum / static_cast<double>(s.cols());
    }
  }
  return mean;
}

// The index of the nearest ground-truth object within `limit`, or -1.
int Nearest(const std::vector<double>& mean, double limit) {
  int best = -1;
  for (std::size_t g = 0; g < mean.size(); ++g)
    if (mean[g] < limit && (best < 0 || mean[g] < mean[static_cast<std::size_t>(best)])) best = static_cast<int>(g);
  return best;
}

// Whether a point lies within `radius` of one of a set of points: a hash grid of cells `radius` wide.
class NearPoints {
 public:
  NearPoints(const std::vector<Eigen::Vector3d>& points, double radius) : radius_(radius) {
    for (const auto& p : points) cells_[Key(Cell(p))].push_back(p);
  }
  bool operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = Cell(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const auto& q : it->second)
            if ((q - p).squaredNorm() <= radius_ * radius_) return true;
        }
    return false;
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const { return (p / radius_).array().floor().cast<int>(); }
  static std::int64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<std::int64_t>(c.x() & 0x1fffff) << 42) | (static_cast<std::int64_t>(c.y() & 0x1fffff) << 21) |
           static_cast<std::int64_t>(c.z() & 0x1fffff);
  }
  double radius_;
  std::unordered_map<std::int64_t, std::vector<Eigen::Vector3d>> cells_;
};

// The scan's returns per ground-truth label.
std::map<std::uint32_t, std::vector<Eigen::Vector3d>> ReturnsByLabel(const core::PointCloud& scan) {
  std::map<std::uint32_t, std::vector<Eigen::Vector3d>> out;
  if (!scan.has_labels()) return out;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.valid(i)) out[scan.label[i]].push_back(scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>());
  return out;
}

// The parameter errors of a model object against its ground truth, where the types allow them.
void ScoreParameters(const scenes::SceneObject& g, const modeling::ModeledObject& m, ObjectMetrics& om) {
  if (const auto* gc = std::get_if<core::Cylinder>(&g.primitive)) {
    if (const auto* mc = std::get_if<core::Cylinder>(&m.params)) om.cylinder = CompareCylinders(*mc, *gc);
  }
  if (const auto* gr = std::get_if<core::Rotational>(&g.primitive)) {
    if (const auto* mr = std::get_if<core::Rotational>(&m.params)) om.profile = CompareProfiles(*mr, *gr);
    if (const auto* mc = std::get_if<core::Cylinder>(&m.params)) om.profile = CompareProfiles(AsRotational(*mc), *gr);
  }
  if (const auto* gb = std::get_if<core::Box>(&g.primitive)) {
    if (const auto* mb = std::get_if<core::Box>(&m.params)) om.box = CompareBoxes(*mb, *gb);
  }
}
}  // namespace

std::vector<std::uint32_t> MatchObjects(const scenes::Scene& scene, const modeling::WorldModel& world,
                                        double match_distance_m) {
  std::vector<std::uint32_t> match;
  for (const auto& mean : MeanDistances(scene, world)) {
    const int g = Nearest(mean, match_distance_m);
    match.push_back(g < 0 ? 0u : scene.objects[static_cast<std::size_t>(g)].label);
  }
  return match;
}

SceneMetrics EvaluateWorld(const scenes::Scene& scene, const modeling::WorldModel& world_in,
                           const core::PointCloud* scan, const core::PointCloud* segments,
                           const SceneEvalOptions& options) {
  if (Status s = options.Validate(); !s) throw core::Error(s.message());
  SceneMetrics out;
  out.scene = scene.name;
  out.fscore_threshold_m = options.distances.fscore_threshold_m;
  out.model_objects = world_in.objects.size();
  out.samples = options.distances.samples;
  out.seed = options.distances.seed;
  const bool have_seg = scan && segments && scan->has_labels() && segments->has_labels() &&
                        scan->size() == segments->size();
  if (scan && segments && !have_seg) {
    out.status = Status::Fail("evaluation: the scan and the segments differ in size or lack labels");
    return out;
  }
  if (scan)
    for (std::size_t i = 0; i < scan->size(); ++i) out.scan_points += scan->valid(i);
  // Without a table in the ground truth, the support the model found is one of the scene's objects
  // (a floor): score the support planes like modeled planes.
  modeling::WorldModel world = world_in;
  if (!scene.support_plane)
    for (const auto& sp : world_in.support_planes) {
      modeling::ModeledObject o;
      o.label = sp.label;
      o.params = sp.plane;
      o.mesh = modeling::PlaneMesh(sp.plane);
      o.completion = "none";
      world.objects.push_back(std::move(o));
    }

  // Candidates: model objects within the match distance of a ground-truth object, compared in full;
  // then one to one, by least total Chamfer distance.
  const auto mean = MeanDistances(scene, world);
  std::map<std::uint32_t, NearPoints> seen;
  if (scan)
    for (auto& [label, points] : ReturnsByLabel(*scan)) seen.emplace(label, NearPoints(points, options.seen_radius_m));
  std::vector<std::vector<std::optional<double>>> cost(world.objects.size(), std::vector<std::optional<double>>(scene.objects.size()));
  std::map<std::pair<std::size_t, std::size_t>, MeshDistances> compared;
  for (std::size_t m = 0; m < world.objects.size(); ++m)
    for (std::size_t g = 0; g < scene.objects.size(); ++g) {
      if (mean[m][g] >= options.match_distance_m) continue;
      const scenes::SceneObject& gt = scene.objects[g];
      MeshDistanceOptions dopt = options.distances;
      dopt.seed = options.distances.seed + gt.label;
      dopt.gt_seen_only = scenes::IsSlab(gt);
      const auto it = seen.find(gt.label);
      const SeenTest test = it == seen.end() ? SeenTest{} : SeenTest(std::cref(it->second));
      const MeshDistances d = CompareMeshes(world.objects[m].mesh, gt.mesh, dopt, test);
      cost[m][g] = d.chamfer_m;
      compared.emplace(std::pair{m, g}, d);
    }
  const std::vector<int> assigned = AssignMinCost(cost);
  std::vector<int> model_of(scene.objects.size(), -1);
  for (std::size_t m = 0; m < assigned.size(); ++m)
    if (assigned[m] >= 0) model_of[static_cast<std::size_t>(assigned[m])] = static_cast<int>(m);
  for (std::size_t m = 0; m < assigned.size(); ++m) {
    if (assigned[m] >= 0) continue;
    ++out.unmatched_model_objects;
    const int g = Nearest(mean[m], options.match_distance_m);
    out.extra_pieces += g >= 0 && model_of[static_cast<std::size_t>(g)] >= 0;
  }

  std::optional<SegmentationIoU> seg;
  if (have_seg) {
    std::vector<std::uint32_t> truth(scan->label.begin(), scan->label.end()), predicted(segments->label.begin(), segments->label.end());
    for (std::size_t i = 0; i < scan->size(); ++i)
      if (!scan->valid(i)) truth[i] = core::kLabelNone;
    seg = ScoreSegmentation(truth, predicted);
    out.over_segmented = seg->over_segmented;
    out.under_segmented = seg->under_segmented;
    if (!seg->object_iou.empty()) out.mean_segment_iou = seg->mean_object_iou();
  }
  double chamfer_sum = 0, fscore_sum = 0;
  int matched = 0;
  for (std::size_t gi = 0; gi < scene.objects.size(); ++gi) {
    const scenes::SceneObject& g = scene.objects[gi];
    ObjectMetrics om;
    om.name = g.name;
    om.gt_label = g.label;
    om.gt_type = GroundTruthType(g);
    if (seg)
      for (const auto& [label, iou] : seg->object_iou)
        if (label == g.label) om.segment_iou = iou;
    if (model_of[gi] >= 0) {
      const auto mi = static_cast<std::size_t>(model_of[gi]);
      const modeling::ModeledObject& best = world.objects[mi];
      om.model_type = best.type();
      om.model_label = best.label;
      om.visible_fraction = best.visible_fraction;
      om.model_faces = static_cast<std::size_t>(best.mesh.faces.cols());
      om.model_vertices = static_cast<std::size_t>(best.mesh.vertices.cols());
      om.distances = compared.at({mi, gi});
      om.scored_in_view = scenes::IsSlab(g) && om.distances->split.has_value();
      if (best.mesh.IsWatertight())
        om.iou = VolumetricIoU(best.mesh, g.mesh, options.distances.samples, options.distances.seed + g.label).iou;
      chamfer_sum += om.distances->chamfer_m;
      fscore_sum += om.distances->fscore;
      ++matched;
      ScoreParameters(g, best, om);
      if (have_seg) {
        std::size_t tp = 0, gt_n = 0, model_n = 0;
        for (std::size_t i = 0; i < scan->size(); ++i) {
          const bool is_gt = scan->label[i] == g.label, is_model = segments->label[i] == best.label;
          gt_n += is_gt;
          model_n += is_model;
          tp += is_gt && is_model;
        }
        om.segment_precision = model_n ? static_cast<double>(tp) / static_cast<double>(model_n) : 0.0;
        om.segment_recall = gt_n ? static_cast<double>(tp) / static_cast<double>(gt_n) : 0.0;
      }
    }
    out.objects.push_back(std::move(om));
  }
  if (matched > 0) out.mean_chamfer_m = chamfer_sum / matched;
  if (!scene.objects.empty()) {
    out.mean_fscore = fscore_sum / static_cast<double>(scene.objects.size());
    out.scene_fscore = fscore_sum / static_cast<double>(scene.objects.size() + static_cast<std::size_t>(out.unmatched_model_objects));
  }

  if (scene.support_plane && !world.support_planes.empty()) {
    // The model's support plane nearest to the table's (a scan with shelves has several), by the
    // height error at the table's centre along the true normal.
    const core::Plane& gp = *scene.support_plane;
    const Eigen::Vector3d c = scene.support->center + 0.5 * scene.support->size.z() * gp.normal;
    for (const auto& sp : world.support_planes) {
      const core::Plane& mp = sp.plane.plane;
      const double t = -mp.SignedDistance(c) / mp.normal.dot(gp.normal);
      if (out.support_height_error_m && std::abs(*out.support_height_error_m) <= std::abs(t)) continue;
      out.support_height_error_m = t;
      out.support_normal_error_deg = std::acos(std::clamp(std::abs(mp.normal.dot(gp.normal)), 0.0, 1.0)) * 180.0 / M_PI;
    }
  }
  if (have_seg) {
    // The ground-truth label each model label stands for (support: 1 -> 1).
    std::map<std::uint32_t, std::uint32_t> model_to_gt{{core::kLabelSupport, core::kLabelSupport}};
    for (std::size_t i = 0; i < world.objects.size(); ++i) {
      const int g = Nearest(mean[i], options.match_distance_m);
      model_to_gt[world.objects[i].label] = g < 0 ? 0u : scene.objects[static_cast<std::size_t>(g)].label;
    }
    std::size_t right = 0, n = 0;
    for (std::size_t i = 0; i < scan->size(); ++i) {
      if (!scan->valid(i)) continue;
      ++n;
      const auto it = model_to_gt.find(segments->label[i]);
      const std::uint32_t predicted = it == model_to_gt.end() ? 0u : it->second;
      right += predicted == scan->label[i];
    }
    if (n) out.segmentation_accuracy = static_cast<double>(right) / static_cast<double>(n);
  }
  return out;
}

}  // namespace s2g::eval
