#pragma once
/// Human-supervised world modeling with geometric primitives (the Sandia method,
/// ../shared/papers/supervised-world-modeling-with-primitives.md; "the paper" below). A supervisor
/// gives seed points and operations (a seed file); each primitive is segmented and modeled from the
/// unfiltered, unsegmented x-y-z data, then the model is completed with well-defined intersections.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/modeling/world_model.h"

namespace s2g::modeling {

// ---------------------------------------------------------------------------------------------
// The seed file (YAML, format "s2g-seeds/1").

enum class SeedOpKind { kPlane, kCylinder, kRandomSurface, kIntersect, kCorner, kCylinderOnPlane, kBoxFromPlanes };
/// "plane", "cylinder", "random_surface", "intersect", "corner", "cylinder_on_plane", "box_from_planes".
std::string SeedOpName(SeedOpKind kind);

/// One operation of a seed file.
struct SeedOp {
  SeedOpKind kind = SeedOpKind::kPlane;
  std::string id;
  /// plane: one seed or at least three; cylinder: one, or four (the first two roughly along the axis).
  /// World frame, metres; each snaps to the nearest scan point.
  std::vector<Eigen::Vector3d> seeds;
  /// The ids this operation works on: intersect 2 planes, corner 3 planes, box_from_planes 3 adjacent
  /// planes, cylinder_on_plane {cylinder, plane}, random_surface {its viewing plane} or none.
  std::vector<std::string> refs;
  /// random_surface: the viewing plane's normal when no plane id is given.
  std::optional<Eigen::Vector3d> view_normal;
  /// random_surface: the points to triangulate lie in this world-frame box.
  Eigen::AlignedBox3d region;
  /// plane: it is a support surface (a table top, a floor objects stand on): world.json lists it
  /// under support_planes (label 1), and the objects stand on it (`support: true`).
  bool support = false;
  std::string where;  ///< "file:line" of the operation, for messages
};

struct SeedFile {
  std::vector<SeedOp> ops;
  std::string source;  ///< the file it was read from
};

/// Parses a seed file. Errors name the source, line, operation and field: unknown operations or
/// keys, missing or repeated ids, references to unknown, later or wrongly typed operations, wrong
/// numbers of seeds, and coincident or collinear seeds.
core::Result<SeedFile> ParseSeedFile(const std::string& yaml_text, const std::string& source);
core::Result<SeedFile> ReadSeedFile(const std::filesystem::path& path);
/// The seed file as YAML text (ParseSeedFile reads it back to the same operations).
std::string SeedFileYaml(const SeedFile& seeds);
/// Writes it atomically (temporary file, then rename).
core::Status WriteSeedFile(const std::filesystem::path& path, const SeedFile& seeds);

// ---------------------------------------------------------------------------------------------
// The operations.

struct SupervisedOptions {
  /// The 1-D segmentation keeps points within band_sigmas x sigma_z of the plane ("a factor of the
  /// standard deviation", section 3.1; the factor is not given: 3, assumed).
  double band_sigmas = 3.0;
  /// The seeds' bounding box is expanded to this many times its size before the 2-D segmentation
  /// (section 3.1: "twice the original size").
  double seed_box_growth = 2.0;
  /// The 2-D segmentation's bins along each axis and the fraction of the fullest bin under which a
  /// bin and everything outward of it is discarded (section 3.1: ten regions, 15%).
  int bins = 10;
  double sparse_bin_fraction = 0.15;
  /// Wing-point removal (section 3.1, figure 1).
  bool remove_wings = true;
  /// One-seed plane: its nearest points give the initial plane (section 3.1: 50).
  int plane_neighbours = 50;
  /// Cylinder arc sweep: the step towards the arc's end (section 3.2: 7.5 degrees) and the factor of
  /// sigma_r bounding each neighbourhood and the segmentation by radius (not given: 3, assumed).
  double arc_step_deg = 7.5;
  double radius_sigmas = 3.0;
  /// Cylinder height boundary: min/max along the axis in sectors of this angle (section 3.2: 10).
  double sector_deg = 10.0;
  /// One-seed cylinder: the box around the seed grows until it holds this many points (section 3.2:
  /// 100).
  int cylinder_neighbours = 100;
  /// One-seed operations succeed only when the seed's 50 (plane) or 100 (cylinder) nearest points lie
  /// on the surface found as well as on their own best plane or cylinder: the RMS of their distances
  /// from it, less their mean, at most this many times that of their own fit. The paper's caveat ("it
  /// is important to choose the seed point so that the closest 50 points are all within the plane")
  /// made a check (ours; assumed 2: two overlaid views misregistered by millimetres make the ratio
  /// 1.5-2.2 on the corner_pipes scans). Straddling an edge, they lie far from the one surface found.
  double max_neighbour_residual_ratio = 2.0;
  /// ... and when at least this fraction of them are among its inliers (ours, assumed: the paper's
  /// "all", less the 3-sigma band's tail and a margin).
  double min_neighbour_inlier_fraction = 0.9;
  /// ... and when their mean distance from it is at most this many times its inliers' robust sigma
  /// (ours. Measured: the right picks lie at most 0.74 sigma off on the Sandia scans and 1.88 on the
  /// mOSD Kinect scans, whose tables warp; a pick on a board's edge whose plane took the ground beside
  /// it lay 2.1 off while the bounds were set).
  double max_neighbour_offset_sigmas = 2.0;
  /// ... and (planes) when their own least-squares plane departs from the plane found by at most this
  /// much at the farthest of them (ours: a seed on an edge has its neighbours' plane tilted towards the
  /// other face. Measured: the right picks depart at most 3.98 mm on the Sandia scans of the
  /// industrial scenes and 3.47 mm on the mOSD Kinect scans, whose 50 nearest reach 5-7 mm but whose
  /// depth steps tilt their plane by up to 23 degrees; 17 of the 22 Sandia picks not modeled right
  /// depart further).
  double max_neighbour_departure_m = 0.005;
  /// Four-seed cylinders succeed only when the arc sweep's sigma_r is at most this many times the
  /// noise at the seeds (the largest, over the seeds, spread of their 100 nearest points about the
  /// arc's cylinder, less their mean offset from it; on quantised depths, the spread across the depth
  /// steps): an arc that spreads far more than the surface at each seed is not one cylinder (ours.
  /// Measured: 0.68-1.11 on the Sandia scans of the industrial scenes, 1.08-1.12 on the Kinect scans
  /// of corner_pipes, 0.44-0.92 on the mOSD Kinect scans' cans and cups, all modeled right; on their
  /// cookie tin, whose lid overhangs its side, 0.79-11.9: the check fails the worst, the others fail
  /// as their fit runs away and never settles, cylinder.cc's kMaxRefineRounds).
  double max_arc_noise_ratio = 4.0;
  /// One-seed cylinders succeed only when their radius is at most this many times the radius of
  /// curvature (1 / curvature) of the quadric the axis came from: a radius the seed's neighbourhood
  /// does not bend to is not its cylinder (ours. Measured: 0.56-1.60 for the picks modeled right on
  /// the Sandia scans, 0.23-1.6 on the mOSD Kinect scans; 4 of the 10 wrong real picks lay at
  /// 9.4-182).
  double max_curvature_radius_ratio = 2.0;
  int mesh_segments = 64;  ///< around a cylinder's axis in its mesh
  core::Status Validate() const;
};

/// A bounded plane found from seeds (section 3.1).
struct SeedPlane {
  BoundedPlane plane;         ///< normal towards the sensor side of the seeds (see SegmentPlane)
  std::vector<int> inliers;   ///< columns of the data
  double sigma_z_m = 0.0;     ///< the spread the 1-D segmentation used
  double rms_m = 0.0;         ///< of the inliers about the plane
  core::Status status;
};
/// A plane from one seed or from several (>= 3), on 3 x N finite points. `view_point` orients the
/// normal towards the side it lies on (the sensor).
SeedPlane SegmentPlane(const Eigen::Matrix3Xd& data, const std::vector<Eigen::Vector3d>& seeds,
                       const Eigen::Vector3d& view_point, const SupervisedOptions& options);

/// A bounded cylinder (section 3.2): radius, axis, centre and the height boundary h: per sector of
/// `sector_deg` about the axis, the min and max position along the axis (from `cylinder.center`).
struct SeedCylinder {
  core::Cylinder cylinder;  ///< centre and height span the boundary's extremes
  double sector_deg = 10.0;
  /// Per sector (angle k * sector_deg from the axis frame's u = AnyOrthogonal(axis)): [min, max]
  /// along the axis from the centre; NaN for sectors without points.
  std::vector<Eigen::Vector2d> heights;
  std::vector<int> inliers;
  double sigma_r_m = 0.0;  ///< the robust radial spread of the final segment about the cylinder
  double rms_m = 0.0;      ///< of the inliers' radial distances about the surface
  core::Status status;
};
/// `views` (empty, or one per column of data): which view of an overlaid multi-view scan each point
/// came from. The radius is then the inlier-weighted mean of each view's own fit (from the joint
/// one), since one view's registration error moves its whole arc against the others' and bends the
/// joint circle (ours; the paper names registration errors among its data's difficulties).
SeedCylinder SegmentCylinder(const Eigen::Matrix3Xd& data, const std::vector<Eigen::Vector3d>& seeds,
                             const SupervisedOptions& options, const std::vector<std::uint32_t>& views = {});

/// A random surface (section 3.3): the points in `region`, rotated so that `view_normal` is z',
/// triangulated by a 2-D Delaunay triangulation of (x', y') (the dual of the paper's Voronoi
/// tessellation), z' restored. The primitives modeled before it are incorporated (the paper's second
/// example, step 3): each one's outline seen along the normal (the convex hull of its mesh in x'y',
/// sampled every few centimetres) joins the triangulation as constrained edges, the points inside it
/// are dropped and the triangles inside it removed, so that the surface meets every primitive on its
/// outline, without a gap.
/// Points along a primitive's outline in a random surface are at most this far apart (assumed: about
/// the Sandia scanner's point spacing).
constexpr double kOutlineStepM = 0.02;
struct SeedSurface {
  core::TriangleMesh mesh;  ///< world frame, vertices = the selected points, then the outlines' points
  std::vector<int> points;  ///< per vertex: its column of the data, or -1 for a point of an outline
  core::Status status;
};
SeedSurface TriangulateRegion(const Eigen::Matrix3Xd& data, const std::vector<int>& candidates,
                              const Eigen::AlignedBox3d& region, const Eigen::Vector3d& view_normal,
                              const std::vector<core::TriangleMesh>& primitives = {});
/// The outline of a primitive's mesh seen along `view_normal`: the vertices of its convex hull in
/// the plane orthogonal to it, in order, with points added along each edge at most `step_m` apart.
std::vector<Eigen::Vector3d> Outline(const core::TriangleMesh& mesh, const Eigen::Vector3d& view_normal, double step_m);

// Model building (section 4).

/// The line where two planes meet: a point on it and its unit direction; nullopt when (nearly)
/// parallel.
struct Line3 {
  Eigen::Vector3d point, direction;
};
std::optional<Line3> IntersectPlanes(const core::Plane& a, const core::Plane& b);
/// The point where three planes meet; nullopt when two are (nearly) parallel.
std::optional<Eigen::Vector3d> IntersectPlanes(const core::Plane& a, const core::Plane& b, const core::Plane& c);
/// Cuts the bounded plane at the line where it meets `other` (keeping the side that holds most of its
/// boundary) and extends it to the line: the boundary's projections onto the line join it, and the
/// convex hull is taken again. Fails when the planes are parallel.
core::Status ExtendToIntersection(BoundedPlane& plane, const core::Plane& other);
/// Extends or trims each sector's end nearer the plane so that it lies in the plane (section 4: "the
/// height points around the outside of the cylinder can be either extended or drawn back until they
/// lay in the plane"). Fails when the axis is (nearly) parallel to the plane.
core::Status StandOnPlane(SeedCylinder& cylinder, const core::Plane& plane);
/// A box from three adjacent planes (section 4): origin at their intersection, axes along the
/// intersection lines (made orthonormal), each dimension the largest extent of the planes'
/// boundaries along its axis.
core::Result<core::Box> BoxFromPlanes(const BoundedPlane& a, const BoundedPlane& b, const BoundedPlane& c);

/// A closed mesh of the cylinder with its height boundary.
core::TriangleMesh SeedCylinderMesh(const SeedCylinder& cylinder, int segments);

// ---------------------------------------------------------------------------------------------
// A whole seed file.

/// What one operation did, for the command line, world.json ("supervised") and the web view.
struct SupervisedStep {
  std::string id, op;
  core::Status status;
  std::size_t points = 0;  ///< inliers or vertices
  double rms_m = 0.0;
  std::string summary;     ///< e.g. "cylinder r 100.3 mm, axis (0.00, 0.00, 1.00), 12034 points"
};

struct SupervisedResult {
  WorldModel world;                     ///< objects labelled 2.. in operation order, each with its id
  std::vector<std::uint32_t> segment;   ///< per cloud point: the label of the object it went to, or 0
  std::vector<SupervisedStep> steps;    ///< one per operation, in order
};

/// Runs the seed file's operations in order on the cloud's finite points. A failed operation is
/// reported in its step (and operations that need it fail too); the others still make the model.
/// Throws core::Error on invalid options.
SupervisedResult ModelSupervised(const core::PointCloud& cloud, const SeedFile& seeds,
                                 const SupervisedOptions& options);

}  // namespace s2g::modeling
