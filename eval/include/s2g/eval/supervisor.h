#pragma once
/// The simulated supervisor of supervised modeling (modeling/supervised.h): from a scene's ground
/// truth and a scan's `label` and `part` fields, it chooses seed points on the scan points of every
/// visible ground-truth face and cylinder, as the paper's operator did by hand
/// (../shared/papers/supervised-world-modeling-with-primitives.md, section 2), and the operations
/// that complete the model (intersections, corners, cylinders on planes, boxes from three planes).
#include <cstdint>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/modeling/supervised.h"
#include "s2g/scenes/scene.h"

namespace s2g::eval {

/// A ground-truth surface the supervisor gave seeds for.
struct SupervisedTarget {
  enum class Kind { kPlane, kCylinder, kTerrain };
  Kind kind = Kind::kPlane;
  std::string id;               ///< the id of its operation in the seed file
  std::uint32_t label = 0;      ///< scan label of its object (1 = the support)
  std::uint32_t part = 0;       ///< scan part of the face (box faces 0-5, cylinder side 0)
  std::size_t points = 0;       ///< scan points on it
  /// kPlane: the face's plane (normal outwards), centre, in-plane axes and full size.
  core::Plane plane;
  Eigen::Vector3d face_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d face_u = Eigen::Vector3d::UnitX(), face_v = Eigen::Vector3d::UnitY();
  Eigen::Vector2d face_size = Eigen::Vector2d::Zero();
  /// kCylinder: the true cylinder.
  core::Cylinder cylinder;
};

enum class SeedLayout { kEven, kClustered };

struct SupervisorOptions {
  int plane_seeds = 4;     ///< 1 (the one-seed method) or at least 3
  int cylinder_seeds = 4;  ///< 1 or 4
  /// kEven: spread around the visible part of the surface (the paper: "the best results are
  /// obtained when seed points are evenly spaced around the plane"); kClustered: close together
  /// near its middle.
  SeedLayout layout = SeedLayout::kEven;
  /// Each pick lands this far off (per world axis, Gaussian sigma) before it snaps to the scan.
  double pick_error_m = 0.0;
  std::uint64_t seed = 0;  ///< of the pick errors
  /// A surface is visible, and gets seeds, with at least this many scan points (assumed: fewer make
  /// no face a person would pick).
  std::size_t min_points = 300;
  /// Faces narrower than this get no seeds (assumed: a board's 2 cm edge is a few noise widths of the
  /// Sandia scanner, no plane a person would model).
  double min_face_size_m = 0.05;
  /// Add the model-building operations: corners of three meeting planes, intersections of two,
  /// cylinders on the plane their base stands on, boxes from three visible faces.
  bool build = true;
  core::Status Validate() const;
};

struct Supervision {
  modeling::SeedFile seeds;
  std::vector<SupervisedTarget> targets;  ///< one per seeded surface, in operation order
};

/// The seed file for a scan of the scene. Fails when the scan has no `part` field or no label.
core::Result<Supervision> Supervise(const scenes::Scene& scene, const core::PointCloud& scan, const SupervisorOptions& options);

}  // namespace s2g::eval
