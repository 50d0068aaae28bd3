#pragma once
/// Value types shared by every module. World frame, metres, unless a name says otherwise
/// (DESIGN.md "Frames in names": X_WS is the pose of S in W, p_WQ a point in W).
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace s2g::core {

using Pose = Eigen::Isometry3d;

/// Label values shared by scans, segmentations and ground truth (DESIGN.md, scan contract).
constexpr std::uint32_t kLabelNone = 0;     ///< no return or background
constexpr std::uint32_t kLabelSupport = 1;  ///< the support surface
constexpr std::uint32_t kFirstObjectLabel = 2;
/// Every coordinate the testbed reads (a scan's points and viewpoint, a scene file's positions) lies
/// within this of the origin, 1000 m: over 30 times the longest range of the sensor presets (the
/// UTM-30LX's 30 m). Farther values are another unit or a corrupt file.
constexpr double kMaxCoordinateM = 1000.0;

/// A point cloud as a struct of arrays. Organized clouds (cameras, scanners) have height > 1 and
/// width * height points in row-major order, with NaN coordinates for cells without a return.
struct PointCloud {
  Eigen::Matrix3Xf xyz;               ///< 3 x N, world frame, metres; NaN = no return
  std::vector<std::uint32_t> label;   ///< N labels, or empty
  std::vector<std::uint32_t> view;    ///< N view indices (multi-view scans), or empty
  /// N part indices (which face or part of its object a return hit: box faces 0-5 in the order
  /// -x, +x, -y, +y, -z, +z of the box frame; cylinder side 0, bottom 1, top 2; cone side 0, base 1;
  /// lathe, sphere, mesh and terrain 0), or empty (DESIGN.md scan contract).
  std::vector<std::uint32_t> part;
  Eigen::Matrix3Xf normals;           ///< 3 x N unit normals, or empty (0 columns)
  int width = 0;                      ///< columns (organized) or N (unorganized)
  int height = 1;                     ///< rows; 1 for unorganized clouds
  Pose X_WS = Pose::Identity();       ///< sensor pose in the world (PCD VIEWPOINT)

  std::size_t size() const { return static_cast<std::size_t>(xyz.cols()); }
  bool organized() const { return height > 1; }
  bool has_labels() const { return label.size() == size(); }
  bool has_normals() const { return static_cast<std::size_t>(normals.cols()) == size() && size() > 0; }
  /// True when the point has finite coordinates.
  bool valid(std::size_t i) const { return xyz.col(static_cast<Eigen::Index>(i)).allFinite(); }
  /// Makes an unorganized cloud of n points (coordinates uninitialised).
  static PointCloud Unorganized(std::size_t n);
  /// Throws core::Error when the arrays disagree in size.
  void CheckConsistent() const;
  /// The points with the given indices, as an unorganized cloud (labels/normals carried along).
  PointCloud Select(const std::vector<int>& indices) const;
};

/// A triangle mesh, counter-clockwise faces seen from outside.
struct TriangleMesh {
  Eigen::Matrix3Xd vertices;  ///< 3 x V, metres
  Eigen::Matrix3Xi faces;     ///< 3 x F vertex indices

  std::size_t num_vertices() const { return static_cast<std::size_t>(vertices.cols()); }
  std::size_t num_faces() const { return static_cast<std::size_t>(faces.cols()); }
  bool empty() const { return faces.cols() == 0; }
  /// Throws core::Error when a face index is out of range.
  void CheckConsistent() const;
  double SurfaceArea() const;
  /// Signed volume (positive for a closed, outward-oriented mesh).
  double Volume() const;
  Eigen::AlignedBox3d Bounds() const;
  /// The mesh moved by X (vertices p -> X p).
  TriangleMesh Transformed(const Pose& X) const;
  /// Appends another mesh.
  void Append(const TriangleMesh& other);
  /// True when every edge is shared by exactly two faces with opposite orientation.
  bool IsWatertight() const;
};

/// Primitive shapes in the world frame (the parameters world.json stores).
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Ones();       ///< full edge lengths along the box axes
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< columns = box axes in the world
};
struct Cylinder {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< midpoint of the axis segment
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   ///< unit
  double radius = 0.0;
  double height = 0.0;
};
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};
/// A surface of revolution: profile [radius, height] pairs revolved about `axis` through `base`.
struct Rotational {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector2d> profile;  ///< (radius, height above base)
};
/// The plane n.p + d = 0, n unit.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
};

/// A unit vector orthogonal to v (v need not be unit).
Eigen::Vector3d AnyOrthogonal(const Eigen::Vector3d& v);

/// Pose of a camera at `eye` looking at `target` in the camera convention used throughout (z forward,
/// x right, y down), with the image's up as close to `up` as possible. Throws core::Error when eye ==
/// target or `up` is zero or parallel to the viewing direction.
Pose LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

/// Roll, pitch, yaw (radians) of a rotation matrix in the URDF/SDF convention, which is also the scene
/// file's `rpy_deg`: R = Rz(yaw) Ry(pitch) Rx(roll), rotations about the fixed x, y, z axes in that
/// order. Pitch lies in [-pi/2, pi/2], roll and yaw in [-pi, pi]. Near the gimbal lock (|pitch| -> pi/2,
/// where only roll - yaw or roll + yaw is defined) roll absorbs the error of yaw, so that the angles
/// give back R to rounding everywhere; at the lock itself yaw is 0.
/// Throws core::Error unless R is a rotation (IsRotation).
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);
/// Rz(rpy.z) Ry(rpy.y) Rx(rpy.x).
Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy);
/// How far from orthonormal (Frobenius norm of R^T R - I, and |det - 1|) a matrix may be to count as a
/// rotation: well above the rounding of fitted and JSON-read rotations (1e-15), well below any real error.
constexpr double kRotationTolerance = 1e-6;
/// Whether R is finite, orthonormal and proper to kRotationTolerance.
bool IsRotation(const Eigen::Matrix3d& R);

}  // namespace s2g::core
