#pragma once
/// The world model (DESIGN.md "World model"): support planes and modeled objects, world frame,
/// metres, and its on-disk form: world.json, model.ply, objects/<label>.ply, segments.pcd.
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::modeling {

/// A bounded plane: the plane and its boundary polygon (counter-clockwise about the normal).
struct BoundedPlane {
  core::Plane plane;
  std::vector<Eigen::Vector3d> boundary;
};

struct SupportPlane {
  std::uint32_t label = core::kLabelSupport;
  BoundedPlane plane;
};

/// A surface with no parameters: the triangulated points of an object that no primitive explains
/// (the paper's fallback); its mesh is the model.
struct Freeform {};

/// Parameters of a modeled object; which alternative is held gives its `type`.
using ObjectParams = std::variant<core::Box, core::Cylinder, core::Sphere, core::Rotational, BoundedPlane, Freeform>;

/// The world.json type of parameters: "box", "cylinder", "sphere", "rotational", "plane", "freeform".
std::string ObjectType(const ObjectParams& params);

/// A candidate model that the free-space verification rejected (world.json "rejected").
struct RejectedModel {
  std::string type;           ///< as ModeledObject::type()
  double plausibility = 0.0;  ///< 1 - its share of surface in observed free space
  std::size_t inliers = 0;
};

/// A part of an object that its primitive does not explain (a handle, a spout): its points,
/// triangulated on the image grid beside the primitive (the paper's step iii), in the object's mesh.
struct RemainderPart {
  std::size_t points = 0;
  std::size_t faces = 0;  ///< of its triangulated surface (a mirror image adds as many)
};

/// The object's best plane of symmetry perpendicular to the support, about which its remainder is
/// mirrored to complete the unseen side when the mirror passes the free-space check (world.json "mirror").
struct Mirror {
  core::Plane plane;
  double symmetry_m = 0.0;    ///< median distance of the mirrored points to the observed ones
  double plausibility = 0.0;  ///< 1 - the mirror image's share of surface in observed free space
  bool accepted = false;      ///< the mirror image is in the mesh
};

struct ModeledObject {
  std::uint32_t label = core::kFirstObjectLabel;
  /// The supervised operation that made it (world.json "id"; supervised.h); empty for the autonomous method.
  std::string id;
  ObjectParams params;
  core::TriangleMesh mesh;        ///< closed for completed primitives, world frame
  /// The plane it stands on (world.json "stands_on" {normal, d}): one of the support planes, or the
  /// top of the object under it.
  core::Plane stands_on;
  double visible_fraction = 0.0;  ///< fraction of the model's surface that the scan observed
  /// 1 - the fraction of the model's surface (of samples that fall on pixels with a return, or in the
  /// occupancy grid of an unorganized scan) lying in space the sensor saw through (FreeSpace); 1 when
  /// the scan cannot tell.
  double plausibility = 1.0;
  /// Faces of a box model that the scan's points support (of -x, +x, -y, +y, -z, +z in the box
  /// frame; 0 for other types), and whether the box was seen from one side only: one vertical face
  /// and neither the top nor a second side, so that its depth is not observed but assumed (the
  /// single-view modeling paper's first difficulty). world.json "seen_faces", "one_side_only".
  int seen_faces = 0;
  bool one_side_only = false;
  /// Candidates rejected because too much of them lay in observed free space.
  std::vector<RejectedModel> rejected;
  std::string completion;         ///< how the unseen side was completed ("primitive", "none": open)
  /// What the primitive does not explain, triangulated (its faces are in `mesh`), and the mirror
  /// that completes it, if any.
  std::vector<RemainderPart> remainder;
  std::optional<Mirror> mirror;
  /// A remainder that no accepted mirror completes: open, its back side unknown (world.json
  /// "remainder_open").
  bool RemainderOpen() const { return !remainder.empty() && !(mirror && mirror->accepted); }
  std::size_t fit_inliers = 0;
  double fit_rms_m = 0.0;
  /// Derived from the data for this object (world.json "fit"): its inlier threshold (3 sigma of the
  /// support's noise at its range) and the mean neighbour distance above which its points were
  /// statistical outliers (0 when none were looked for).
  double fit_threshold_m = 0.0;
  double outlier_distance_m = 0.0;
  std::size_t segment_points = 0;  ///< points assigned to this object in segments.pcd
  /// A supervised cylinder's height boundary (world.json "height_boundary" {sector_deg, heights}): per
  /// sector of `height_sector_deg` about the axis (from core::AnyOrthogonal(axis), counter-clockwise),
  /// [min, max] along the axis from the centre, NaN (null) where no point was; empty otherwise.
  std::vector<Eigen::Vector2d> height_boundary;
  double height_sector_deg = 0.0;
  /// "box", "cylinder", "sphere", "rotational", "plane", "freeform".
  std::string type() const;
};

/// What the modeller derived from the scan itself, recorded in world.json ("derived").
struct Derived {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< the up direction used, in the cloud's frame
  /// "given" (an option) or "detected" (the dominant plane below the sensor).
  std::string up_source = "given";
  double up_from_image_up_deg = 0.0;  ///< angle between `up` and the sensor image's up direction
  double noise_sigma_m = 0.0;         ///< robust residual of the support plane
  /// The same per `range_bin_m` of range from the sensor (bin k: [k, k + 1) x range_bin_m; sparse
  /// bins hold noise_sigma_m).
  std::vector<double> noise_sigma_by_range_m;
  double range_bin_m = 0.0;
  double inlier_threshold_m = 0.0;    ///< the fits' inlier threshold
};

struct WorldModel {
  Derived derived;
  std::vector<SupportPlane> support_planes;
  std::vector<ModeledObject> objects;
  /// Why the model holds nothing, when a valid scan holds no scene to model (too few returns, no
  /// dominant plane to take up from, no support plane); "" for a model of a scene. world.json's
  /// optional `empty_reason`.
  std::string empty_reason;
  /// The whole scene as one mesh: support planes (as polygons) and all objects.
  core::TriangleMesh SceneMesh() const;
  const ModeledObject* FindObject(std::uint32_t label) const;
};

/// Triangulates a bounded plane (fan from the boundary's centroid), facing along its normal.
core::TriangleMesh PlaneMesh(const BoundedPlane& plane);

/// Writes world.json, model.ply, objects/<label>.ply and segments.pcd (the input cloud with `label`
/// = segment) into `dir`, and the exports of export.h (world.obj, world.stl, world.urdf, world.sdf,
/// scene.yaml, objects/<label>.stl). Everything is written into a temporary folder beside `dir` first and renamed
/// into place, so a failed write leaves no partial model behind. An existing `dir` is replaced.
core::Status WriteWorldModel(const std::filesystem::path& dir, const WorldModel& model,
                             const core::PointCloud& segments);
/// Reads world.json and the object meshes it names. `path` is the model folder or its world.json.
core::Result<WorldModel> ReadWorldModel(const std::filesystem::path& path);

}  // namespace s2g::modeling
