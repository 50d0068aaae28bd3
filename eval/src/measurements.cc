#include "s2g/eval/measurements.h"

#include <nlohmann/json.hpp>

namespace s2g::eval {
namespace {
using Opt = std::optional<double>;
constexpr double kMm = 1000.0;  // metres to millimetres

Opt Mm(const std::optional<double>& metres) { return metres ? Opt(*metres * kMm) : std::nullopt; }
template <class T>
Opt Count(const std::optional<T>& n) {
  return n ? Opt(static_cast<double>(*n)) : std::nullopt;
}
// A distance figure of a matched object.
template <class F>
std::function<Opt(const ObjectMetrics&)> Dist(F f) {
  return [f](const ObjectMetrics& o) -> Opt { return o.distances ? Opt(f(*o.distances)) : std::nullopt; };
}
template <class F>
std::function<Opt(const ObjectMetrics&)> Split(F f) {
  return [f](const ObjectMetrics& o) -> Opt { return o.distances && o.distances->split ? f(*o.distances->split) : std::nullopt; };
}
std::function<Opt(const ObjectMetrics&)> FscoreAt(const std::string& name) {
  return [name](const ObjectMetrics& o) -> Opt {
    if (!o.distances) return 0.0;  // not modelled: nothing of it is recalled
    for (const auto& f : o.distances->fscores)
      if (f.name == name) return f.fscore;
    return std::nullopt;
  };
}
template <class F>
std::function<Opt(const SceneMetrics&)> Grasps(F f) {
  return [f](const SceneMetrics& m) -> Opt { return m.grasps ? f(*m.grasps) : std::nullopt; };
}

std::vector<MetricDefinition> Registry() {
  using O = const ObjectMetrics&;
  using T = const SceneMetrics&;
  std::vector<MetricDefinition> r = {
      // Surface distances (MeshDistances): uniform area-weighted samples of both meshes, each
      // sample's exact distance to the other surface.
      {"chamfer", "mm", "L1 Chamfer distance: the mean of the two directions' mean sample-to-surface distances",
       Dist([](const MeshDistances& d) { return d.chamfer_m * kMm; }), {}},
      {"chamfer_accuracy", "mm", "mean distance of the model's samples to the ground-truth surface",
       Dist([](const MeshDistances& d) { return d.model_to_gt_mean_m * kMm; }), {}},
      {"chamfer_completeness", "mm", "mean distance of the ground truth's samples to the model surface",
       Dist([](const MeshDistances& d) { return d.gt_to_model_mean_m * kMm; }), {}},
      {"chamfer_l2", "mm", "L2 Chamfer distance: the mean of the two directions' root-mean-square distances",
       Dist([](const MeshDistances& d) { return d.chamfer_l2_m * kMm; }), {}},
      {"hausdorff", "mm", "symmetric Hausdorff distance: the largest sample-to-surface distance of either direction",
       Dist([](const MeshDistances& d) { return d.hausdorff_m * kMm; }), {}},
      {"fscore", "1", "F-score at the trial's threshold (5 mm): 2PR/(P+R); 0 for an object not modelled",
       [](O o) -> Opt { return o.distances ? o.distances->fscore : 0.0; }, {}},
      {"precision", "1", "fraction of the model's samples within the threshold of the ground truth",
       Dist([](const MeshDistances& d) { return d.precision; }), {}},
      {"recall", "1", "fraction of the ground truth's samples within the threshold of the model",
       Dist([](const MeshDistances& d) { return d.recall; }), {}},
      {"fscore_1pct_diag", "1", "F-score at 1% of the ground truth's bounding-box diagonal", FscoreAt("1%diag"), {}},
      {"fscore_2mm", "1", "F-score at 2 mm", FscoreAt("2mm"), {}},
      {"fscore_5mm", "1", "F-score at 5 mm", FscoreAt("5mm"), {}},
      {"fscore_10mm", "1", "F-score at 10 mm", FscoreAt("10mm"), {}},
      {"normal_consistency", "1", "mean |n_model . n_gt| over both meshes' samples and the other surface's closest faces",
       Dist([](const MeshDistances& d) { return d.normal_consistency; }), {}},
      {"iou", "1", "volumetric IoU of a closed model with the ground truth (points uniform in both's bounding box, inside by a 3-ray parity vote)",
       [](O o) { return o.iou; }, {}},
      {"seen_fraction", "1", "fraction of the ground truth's surface samples within 1 cm of a scan return of the object",
       Split([](const MeshDistances::SeenSplit& s) -> Opt { return s.seen_fraction; }), {}},
      {"completeness_seen", "mm", "mean distance to the model of the ground truth's samples the sensor saw",
       Split([](const MeshDistances::SeenSplit& s) { return Mm(s.seen_to_model_mean_m); }), {}},
      {"completeness_unseen", "mm", "mean distance to the model of the ground truth's samples the sensor did not see (the back side)",
       Split([](const MeshDistances::SeenSplit& s) { return Mm(s.unseen_to_model_mean_m); }), {}},
      {"recall_seen", "1", "recall of the seen part of the ground truth",
       Split([](const MeshDistances::SeenSplit& s) { return s.recall_seen; }), {}},
      {"recall_unseen", "1", "recall of the unseen part of the ground truth (what back-side completion is for)",
       Split([](const MeshDistances::SeenSplit& s) { return s.recall_unseen; }), {}},
      // Primitive parameter errors (primitive_errors.h).
      {"radius_error", "mm", "cylinder radius, model minus ground truth", [](O o) { return o.cylinder ? Opt(o.cylinder->radius_m * kMm) : std::nullopt; }, {}},
      {"height_error", "mm", "cylinder height, model minus ground truth", [](O o) { return o.cylinder ? Opt(o.cylinder->height_m * kMm) : std::nullopt; }, {}},
      {"axis_error", "deg", "angle between the model's and the ground truth's axes (cylinder or surface of revolution)",
       [](O o) { return o.cylinder ? Opt(o.cylinder->axis_angle_deg) : o.profile ? Opt(o.profile->axis_angle_deg) : std::nullopt; }, {}},
      {"center_error", "mm", "distance between the centres (cylinder: axis midpoints; box)",
       [](O o) { return o.cylinder ? Opt(o.cylinder->center_m * kMm) : o.box ? Opt(o.box->center_m * kMm) : std::nullopt; }, {}},
      {"box_size_error", "mm", "largest absolute error of a box's three side lengths, axes matched",
       [](O o) { return o.box ? Opt(o.box->max_abs_size_m * kMm) : std::nullopt; }, {}},
      {"box_rotation_error", "deg", "rotation between the boxes' frames, modulo relabelling the axes",
       [](O o) { return o.box ? Opt(o.box->rotation_deg) : std::nullopt; }, {}},
      {"profile_rms", "mm", "RMS of the outer profile's radius error over the height (surface of revolution)",
       [](O o) { return o.profile ? Opt(o.profile->rms_m * kMm) : std::nullopt; }, {}},
      {"profile_max", "mm", "largest outer-profile radius error", [](O o) { return o.profile ? Opt(o.profile->max_m * kMm) : std::nullopt; }, {}},
      // Segmentation, model size, view, grasps.
      {"segment_precision", "1", "fraction of the matched segment's points that are the object's", [](O o) { return o.segment_precision; }, {}},
      {"segment_recall", "1", "fraction of the object's points in the matched segment", [](O o) { return o.segment_recall; }, {}},
      {"segment_iou", "1", "IoU of the object's points with its segment, matched one to one (Hungarian)", [](O o) { return o.segment_iou; }, {}},
      {"model_faces", "count", "triangles of the matched model object's mesh", [](O o) { return Count(o.model_faces); }, {}},
      {"model_bytes", "bytes", "size of the matched model mesh as binary PLY data: 12 bytes per vertex, 13 per triangle",
       [](O o) -> Opt { return o.model_faces ? Opt(12.0 * static_cast<double>(*o.model_vertices) + 13.0 * static_cast<double>(*o.model_faces)) : std::nullopt; }, {}},
      {"visible_fraction", "1", "the model's own estimate of the fraction of the object in view (world.json)", [](O o) { return o.visible_fraction; }, {}},
      {"grasps_tried", "count", "grasps executed on the object in Bullet", [](O o) { return Count(o.grasps_tried); }, {}},
      {"grasps_held", "count", "of those, the grasps that lifted and held it", [](O o) { return Count(o.grasps_held); }, {}},
      // The trial.
      {"scan_points", "count", "valid returns of the scan", {}, [](T m) -> Opt { return static_cast<double>(m.scan_points); }},
      {"model_objects", "count", "objects of the world model (support planes not counted)", {}, [](T m) -> Opt { return static_cast<double>(m.model_objects); }},
      {"unmatched_model_objects", "count", "model objects matched to no ground-truth object one to one (phantoms and extra pieces)", {},
       [](T m) -> Opt { return static_cast<double>(m.unmatched_model_objects); }},
      {"extra_pieces", "count", "unmatched model objects nearest to an object already matched: pieces of a split object", {},
       [](T m) -> Opt { return static_cast<double>(m.extra_pieces); }},
      {"over_segmented", "count", "point segments lying mostly inside an object, beyond the first, summed over the objects", {},
       [](T m) { return Count(m.over_segmented); }},
      {"under_segmented", "count", "objects lying mostly inside a segment, beyond the first, summed over the segments", {},
       [](T m) { return Count(m.under_segmented); }},
      {"mean_segment_iou", "1", "mean over the objects of segment_iou", {}, [](T m) { return m.mean_segment_iou; }},
      {"segmentation_accuracy", "1", "fraction of valid points whose segment stands for their object", {}, [](T m) { return m.segmentation_accuracy; }},
      {"mean_chamfer", "mm", "mean Chamfer distance over the modelled objects", {}, [](T m) { return Mm(m.mean_chamfer_m); }},
      {"mean_fscore", "1", "mean F-score over the ground-truth objects (0 for one not modelled)", {}, [](T m) { return m.mean_fscore; }},
      {"scene_fscore", "1", "mean F-score over the ground-truth objects and the unmatched model objects, which count 0", {},
       [](T m) { return m.scene_fscore; }},
      {"support_height_error", "mm", "signed height error of the model's support plane at the table's centre", {}, [](T m) { return Mm(m.support_height_error_m); }},
      {"support_normal_error", "deg", "angle between the model's and the table's support normals", {}, [](T m) { return m.support_normal_error_deg; }},
      {"grasp_trials", "count", "grasps executed in Bullet on the ground truth", {},
       Grasps([](const GraspRunFigures& g) -> Opt { return static_cast<double>(g.trials); })},
      {"grasp_successes", "count", "of those, the grasps that held", {},
       Grasps([](const GraspRunFigures& g) -> Opt { return static_cast<double>(g.successes); })},
      {"grasp_success_ci95_lo", "1", "Wilson 95% interval of the grasp success rate, lower end", {}, Grasps([](const GraspRunFigures& g) { return g.ci95_lo; })},
      {"grasp_success_ci95_hi", "1", "its upper end", {}, Grasps([](const GraspRunFigures& g) { return g.ci95_hi; })},
      {"mean_epsilon_on_gt", "1", "mean ε (Ferrari-Canny L1) of the executed grasps re-closed on the ground truth", {},
       Grasps([](const GraspRunFigures& g) { return g.mean_eps_on_gt; })},
      {"mean_contact_error", "mm", "mean distance from planned contacts to where the pads first touched", {},
       Grasps([](const GraspRunFigures& g) { return Mm(g.mean_contact_error_m); })},
  };
  return r;
}
}  // namespace

const std::vector<MetricDefinition>& MetricRegistry() {
  static const std::vector<MetricDefinition> registry = Registry();
  return registry;
}

const MetricDefinition* FindMetric(const std::string& name) {
  for (const auto& d : MetricRegistry())
    if (d.name == name) return &d;
  return nullptr;
}

std::string MeasurementKey(const std::string& metric, const std::string& unit) {
  return unit == "1" || unit == "count" || unit == "bytes" ? metric : metric + "_" + unit;
}

std::vector<Measurement> Measure(const SceneMetrics& m) {
  std::vector<Measurement> out;
  for (const ObjectMetrics& o : m.objects)
    for (const MetricDefinition& d : MetricRegistry())
      if (d.of_object)
        if (const auto v = d.of_object(o)) out.push_back({o.name, d.name, d.unit, *v});
  for (const MetricDefinition& d : MetricRegistry())
    if (d.of_trial)
      if (const auto v = d.of_trial(m)) out.push_back({"", d.name, d.unit, *v});
  return out;
}

std::string MetricsToJson(const SceneMetrics& m) {
  using json = nlohmann::ordered_json;
  json objects = json::array();
  for (const ObjectMetrics& o : m.objects)
    objects.push_back({{"name", o.name}, {"gt_label", o.gt_label}, {"gt_type", o.gt_type}, {"model_type", o.model_type},
                       {"model_label", o.model_label ? json(*o.model_label) : json(nullptr)}, {"scored_in_view", o.scored_in_view}});
  json trial = json::object();
  for (const Measurement& x : Measure(m)) {
    json* target = &trial;
    for (std::size_t i = 0; i < m.objects.size(); ++i)
      if (!x.object.empty() && m.objects[i].name == x.object) target = &objects[i];
    (*target)[MeasurementKey(x.metric, x.unit)] = x.value;
  }
  const json j = {{"format", "s2g-metrics/3"},
            {"scene", m.scene},
            {"samples", m.samples},
            {"seed", m.seed},
            {"fscore_threshold_mm", m.fscore_threshold_m * kMm},
            {"objects", objects},
            {"trial", trial}};
  return j.dump(2) + "\n";
}

std::string TimingsToJson(const std::vector<std::pair<std::string, double>>& seconds) {
  using json = nlohmann::ordered_json;
  json stages = json::object();
  for (const auto& [stage, s] : seconds) stages[stage] = s;
  return json({{"format", "s2g-timings/1"}, {"seconds", stages}}).dump(2) + "\n";
}

std::filesystem::path TimingsPath(const std::filesystem::path& results) {
  std::filesystem::path p = results;
  return p.replace_filename(results.stem().string() + ".timings" + results.extension().string());
}

}  // namespace s2g::eval
