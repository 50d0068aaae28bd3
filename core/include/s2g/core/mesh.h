#pragma once
/// Mesh construction for primitives, surface sampling and an AABB tree for closest-point and ray
/// queries on triangle meshes (pure Eigen; used by grasping and evaluation, which must not depend on
/// the simulator's Embree scene).
#include <limits>
#include <memory>
#include <optional>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::core {

/// Closed box mesh (12 triangles).
TriangleMesh MakeBoxMesh(const Box& box);
/// Closed cylinder mesh with `segments` sides (flat caps).
TriangleMesh MakeCylinderMesh(const Cylinder& cylinder, int segments = 64);
/// Closed UV sphere mesh.
TriangleMesh MakeSphereMesh(const Sphere& sphere, int segments = 48, int rings = 24);
/// Closed mesh of a surface of revolution. The profile runs from the axis (or a bottom rim) up; when
/// `thickness` > 0 the profile is a thin wall (a bowl or mug) and the mesh is the closed shell between
/// the profile and its inward offset; otherwise the profile is closed to the axis at both ends.
TriangleMesh MakeRotationalMesh(const Rotational& shape, double thickness = 0.0, int segments = 64);
/// Closed tube swept along a polyline (a handle, a spout): a circle of radius `radius[i]` about each
/// path point, in the plane halfway between the adjacent segments' normal planes (rotation-minimizing
/// frames, so the tube does not twist), flat caps at both ends. `radius` has one value per path point,
/// or one for all. Throws core::Error for fewer than 2 points, coincident neighbours or radii <= 0.
TriangleMesh MakeTubeMesh(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& radius, int segments = 16);

/// `n` points uniformly distributed over the surface (area-weighted), seeded; each point's face
/// into `faces` when given.
Eigen::Matrix3Xd SampleSurface(const TriangleMesh& mesh, std::size_t n, Rng& rng, std::vector<int>* faces = nullptr);

/// Whether a mesh bounds a solid: its edges, with vertices at the same position taken as one (STL
/// files repeat them per facet) and faces that collapse to a line or point left out.
struct SurfaceTopology {
  std::size_t open_edges = 0;         ///< edges of one face only (a hole's rim)
  std::size_t nonmanifold_edges = 0;  ///< edges of three faces or more
  Eigen::Vector3d example_a = Eigen::Vector3d::Zero(), example_b = Eigen::Vector3d::Zero();  ///< one such edge
  bool closed() const { return open_edges == 0 && nonmanifold_edges == 0; }
};
SurfaceTopology CheckSurfaceTopology(const TriangleMesh& mesh);

/// Mass properties of a closed triangle mesh of uniform density.
struct MassProperties {
  double volume = 0.0;                                            ///< m³
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();             ///< the mesh's frame
  Eigen::Matrix3d inertia_per_density = Eigen::Matrix3d::Zero();  ///< about the centroid, m⁵
  double max_radius = 0.0;  ///< largest distance from the centroid to a vertex
};
/// Throws core::Error when the volume is not positive (open or inside-out mesh).
MassProperties ComputeMassProperties(const TriangleMesh& mesh);

/// Bounding-volume hierarchy over a mesh's triangles. Immutable once built; queries are thread-safe.
class AabbTree {
 public:
  explicit AabbTree(TriangleMesh mesh);
  ~AabbTree();
  AabbTree(AabbTree&&) noexcept;
  AabbTree& operator=(AabbTree&&) noexcept;

  struct Closest {
    Eigen::Vector3d point;
    double distance = 0.0;
    int face = -1;
  };
  /// Closest point on the surface to p.
  Closest ClosestPoint(const Eigen::Vector3d& p) const;

  struct Hit {
    double t = 0.0;  ///< distance along the (unit) direction
    int face = -1;
    Eigen::Vector3d point;
    Eigen::Vector3d normal;  ///< geometric normal of the hit face (outward for CCW faces)
  };
  /// First hit of the ray origin + t dir, t in (t_min, t_max]. `dir` must be unit length.
  std::optional<Hit> Raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                             double t_min = 0.0,
                             double t_max = std::numeric_limits<double>::infinity()) const;
  /// True when p is inside the closed mesh (parity of ray crossings).
  bool Contains(const Eigen::Vector3d& p) const;

  const TriangleMesh& mesh() const;
  /// Unit outward normal of a face.
  Eigen::Vector3d FaceNormal(int face) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace s2g::core
