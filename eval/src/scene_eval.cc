#include "s2g/eval/scene_eval.h"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "s2g/core/mesh.h"

namespace s2g::eval {
using core::Status;

Status SceneEvalOptions::Validate() const {
  if (Status s = distances.Validate(); !s) return s;
  if (match_distance_m <= 0) return Status::Fail("SceneEvalOptions: match_distance_m must be positive");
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

std::vector<std::uint32_t> MatchObjects(const scenes::Scene& scene, const modeling::WorldModel& world,
                                        double match_distance_m) {
  std::vector<core::AabbTree> trees;
  for (const auto& o : scene.objects) trees.emplace_back(o.mesh);
  std::vector<std::uint32_t> match;
  for (const auto& m : world.objects) {
    core::Rng rng(0, m.label);
    const Eigen::Matrix3Xd s = core::SampleSurface(m.mesh, 300, rng);
    double best = match_distance_m;
    std::uint32_t label = 0;
    for (std::size_t g = 0; g < trees.size(); ++g) {
      double sum = 0;
      for (Eigen::Index i = 0; i < s.cols(); ++i) sum += trees[g].ClosestPoint(s.col(i)).distance;
      const double mean = sum / static_cast<double>(s.cols());
      if (mean < best) {
        best = mean;
        label = scene.objects[g].label;
      }
    }
    match.push_back(label);
  }
  return match;
}

SceneMetrics EvaluateWorld(const scenes::Scene& scene, const modeling::WorldModel& world_in,
                           const core::PointCloud* scan, const core::PointCloud* segments,
                           const SceneEvalOptions& options) {
  if (Status s = options.Validate(); !s) throw core::Error(s.message());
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
  SceneMetrics out;
  out.scene = scene.name;
  out.fscore_threshold_m = options.distances.fscore_threshold_m;
  const auto match = MatchObjects(scene, world, options.match_distance_m);
  for (std::uint32_t m : match) out.unmatched_model_objects += m == 0;

  const bool have_seg = scan && segments && scan->has_labels() && segments->has_labels() &&
                        scan->size() == segments->size();
  if (scan && segments && !have_seg) {
    out.status = Status::Fail("evaluation: the scan and the segments differ in size or lack labels");
    return out;
  }
  // The ground-truth label each model label stands for (support: 1 -> 1).
  std::map<std::uint32_t, std::uint32_t> model_to_gt{{core::kLabelSupport, core::kLabelSupport}};
  for (std::size_t i = 0; i < world.objects.size(); ++i) model_to_gt[world.objects[i].label] = match[i];

  double chamfer_sum = 0, fscore_sum = 0;
  int matched = 0;
  for (const auto& g : scene.objects) {
    ObjectMetrics om;
    om.name = g.name;
    om.gt_label = g.label;
    om.gt_type = GroundTruthType(g);
    // The best-fitting model object among those matched to this ground truth.
    const modeling::ModeledObject* best = nullptr;
    MeshDistances best_d;
    for (std::size_t i = 0; i < world.objects.size(); ++i) {
      if (match[i] != g.label) continue;
      MeshDistanceOptions dopt = options.distances;
      dopt.seed = options.distances.seed + g.label;
      const MeshDistances d = CompareMeshes(world.objects[i].mesh, g.mesh, dopt);
      if (!best || d.chamfer_m < best_d.chamfer_m) {
        best = &world.objects[i];
        best_d = d;
      }
    }
    if (best) {
      om.model_type = best->type();
      om.model_label = best->label;
      om.distances = best_d;
      if (best->mesh.IsWatertight())
        om.iou = VolumetricIoU(best->mesh, g.mesh, options.distances.samples, options.distances.seed + g.label).iou;
      chamfer_sum += best_d.chamfer_m;
      fscore_sum += best_d.fscore;
      ++matched;
      if (const auto* gc = std::get_if<core::Cylinder>(&g.primitive)) {
        if (const auto* mc = std::get_if<core::Cylinder>(&best->params)) om.cylinder = CompareCylinders(*mc, *gc);
      }
      if (const auto* gr = std::get_if<core::Rotational>(&g.primitive)) {
        if (const auto* mr = std::get_if<core::Rotational>(&best->params)) om.profile = CompareProfiles(*mr, *gr);
        if (const auto* mc = std::get_if<core::Cylinder>(&best->params)) om.profile = CompareProfiles(AsRotational(*mc), *gr);
      }
      if (const auto* gb = std::get_if<core::Box>(&g.primitive)) {
        if (const auto* mb = std::get_if<core::Box>(&best->params)) om.box = CompareBoxes(*mb, *gb);
      }
      if (have_seg) {
        std::size_t tp = 0, gt_n = 0, model_n = 0;
        for (std::size_t i = 0; i < scan->size(); ++i) {
          const bool is_gt = scan->label[i] == g.label, is_model = segments->label[i] == best->label;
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
  if (!scene.objects.empty()) out.mean_fscore = fscore_sum / static_cast<double>(scene.objects.size());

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

std::string MetricsToJson(const SceneMetrics& m) {
  using nlohmann::json;
  auto mm = [](const std::optional<double>& v) { return v ? json(*v * 1000.0) : json(nullptr); };
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json objs = json::array();
  for (const auto& o : m.objects) {
    json e = {{"name", o.name}, {"gt_label", o.gt_label}, {"gt_type", o.gt_type}, {"model_type", o.model_type},
              {"model_label", o.model_label ? json(*o.model_label) : json(nullptr)}};
    e["chamfer_mm"] = o.distances ? json(o.distances->chamfer_m * 1000) : json(nullptr);
    e["hausdorff_mm"] = o.distances ? json(o.distances->hausdorff_m * 1000) : json(nullptr);
    e["iou"] = o.iou ? json(*o.iou) : json(nullptr);
    e["fscore"] = o.distances ? json(o.distances->fscore) : json(0.0);
    if (o.distances) {
      json at = json::object();
      for (const auto& f : o.distances->fscores) at[f.name] = f.fscore;
      e["fscore_at"] = at;
    } else {
      e["fscore_at"] = nullptr;
    }
    e["precision"] = o.distances ? json(o.distances->precision) : json(nullptr);
    e["recall"] = o.distances ? json(o.distances->recall) : json(nullptr);
    if (o.cylinder)
      e["parameter_errors"] = {{"radius_mm", o.cylinder->radius_m * 1000}, {"height_mm", o.cylinder->height_m * 1000},
                               {"axis_deg", o.cylinder->axis_angle_deg}, {"center_mm", o.cylinder->center_m * 1000}};
    if (o.box)
      e["parameter_errors"] = {{"size_mm", {o.box->size_m.x() * 1000, o.box->size_m.y() * 1000, o.box->size_m.z() * 1000}},
                               {"max_size_mm", o.box->max_abs_size_m * 1000}, {"rotation_deg", o.box->rotation_deg},
                               {"center_mm", o.box->center_m * 1000}};
    if (o.profile)
      e["parameter_errors"] = {{"profile_rms_mm", o.profile->rms_m * 1000}, {"profile_max_mm", o.profile->max_m * 1000},
                               {"axis_deg", o.profile->axis_angle_deg}, {"axis_offset_mm", o.profile->axis_offset_m * 1000}};
    e["segment_precision"] = opt(o.segment_precision);
    e["segment_recall"] = opt(o.segment_recall);
    objs.push_back(e);
  }
  json j = {{"format", "s2g-metrics/1"},
            {"scene", m.scene},
            {"fscore_threshold_mm", m.fscore_threshold_m * 1000.0},
            {"objects", objs},
            {"support", {{"height_error_mm", mm(m.support_height_error_m)}, {"normal_error_deg", opt(m.support_normal_error_deg)}}},
            {"segmentation", {{"accuracy", opt(m.segmentation_accuracy)}, {"unmatched_model_objects", m.unmatched_model_objects}}},
            {"mean_chamfer_mm", mm(m.mean_chamfer_m)},
            {"mean_fscore", opt(m.mean_fscore)}};
  j["timing_s"] = json::object();
  for (const auto& [stage, seconds] : m.timing_s) j["timing_s"][stage] = seconds;
  return j.dump(2) + "\n";
}

}  // namespace s2g::eval
