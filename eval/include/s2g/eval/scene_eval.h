#pragma once
/// Where ground truth meets a world model: matches modeled objects to ground-truth objects and
/// scores each match (mesh distances, primitive parameter errors, segmentation).
#include <optional>
#include <string>
#include <vector>

#include "s2g/eval/mesh_metrics.h"
#include "s2g/eval/primitive_errors.h"
#include "s2g/modeling/world_model.h"
#include "s2g/scenes/scene.h"

namespace s2g::eval {

struct SceneEvalOptions {
  MeshDistanceOptions distances;
  /// A model object matches the ground-truth object nearest to its surface, if the mean distance of
  /// its mesh samples to that object is below this.
  double match_distance_m = 0.03;
  core::Status Validate() const;
};

struct ObjectMetrics {
  std::string name;
  std::uint32_t gt_label = 0;
  std::string gt_type;               ///< world.json type of the ground truth: box, cylinder, rotational, ...
  std::string model_type = "none";   ///< type of the matched model object, or "none"
  std::optional<std::uint32_t> model_label;
  std::optional<MeshDistances> distances;
  /// Volumetric IoU of the matched model with the ground truth (VolumetricIoU, the distances'
  /// sample count and seed); only for a closed model mesh (a plane's is a sheet).
  std::optional<double> iou;
  std::optional<CylinderError> cylinder;
  std::optional<BoxError> box;
  /// For a ground-truth surface of revolution modeled as one or as a cylinder.
  std::optional<ProfileError> profile;
  /// Point-level segmentation, when the scan's ground-truth labels are known.
  std::optional<double> segment_precision, segment_recall;
};

struct SceneMetrics {
  std::string scene;
  std::vector<ObjectMetrics> objects;
  std::optional<double> support_height_error_m;  ///< the model's support plane nearest to the table top, vs it
  std::optional<double> support_normal_error_deg;
  std::optional<double> segmentation_accuracy;   ///< fraction of valid points whose segment is right
  int unmatched_model_objects = 0;
  double fscore_threshold_m = 0.0;               ///< the F-score's distance threshold
  /// Wall-clock seconds of the stages that produced and scored the model ("scan", "model", "grasp",
  /// "eval"), as far as they are known to whoever fills it in.
  std::vector<std::pair<std::string, double>> timing_s;
  std::optional<double> mean_chamfer_m;          ///< over matched objects
  std::optional<double> mean_fscore;             ///< over all ground-truth objects (unmatched count 0)
  core::Status status;
};

/// For each model object, the label of the ground-truth object it models (0 when none).
std::vector<std::uint32_t> MatchObjects(const scenes::Scene& scene, const modeling::WorldModel& world,
                                        double match_distance_m);

/// Scores a world model against the scene. `scan` (ground-truth labels) and `segments` (model labels),
/// same size and order, are optional: without them there is no segmentation score.
SceneMetrics EvaluateWorld(const scenes::Scene& scene, const modeling::WorldModel& world,
                           const core::PointCloud* scan, const core::PointCloud* segments,
                           const SceneEvalOptions& options);

/// The metrics JSON of DESIGN.md (`s2g eval`): one entry per ground-truth object, lengths in mm.
std::string MetricsToJson(const SceneMetrics& metrics);

/// The world.json type name of a ground-truth object ("box", "cylinder", "sphere", "rotational",
/// "freeform" for meshes).
std::string GroundTruthType(const scenes::SceneObject& object);

}  // namespace s2g::eval
