#pragma once
/// Simulated range sensors: a pinhole depth camera ray-cast with Embree 3 against a compiled scene,
/// with the sensor's noise model, writing the scan contract of DESIGN.md (organized PCD + sidecar).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/scenes/scene.h"

namespace s2g::sim {

/// A pinhole depth camera and its noise. Camera frame S: z forward (optical axis), x right, y down.
struct DepthCameraModel {
  std::string name = "kinect_v1";
  int width = 640;
  int height = 480;
  double fx = 580.0, fy = 580.0;  ///< focal lengths, pixels
  double cx = 319.5, cy = 239.5;  ///< principal point, pixels
  double min_depth_m = 0.5;       ///< returns with depth z outside [min, max] are dropped (NaN)
  double max_depth_m = 4.0;
  /// Axial noise sigma_z(z) = axial_a + axial_b * (z - axial_z0)^2 metres, applied along the ray
  /// (so that the depth z has that standard deviation).
  double axial_a_m = 0.0012;
  double axial_b_per_m = 0.0019;
  double axial_z0_m = 0.4;
  double lateral_sigma_px = 0.8;  ///< ray direction jitter, pixels (lateral noise)
  /// Standard deviation of the depth noise at depth z.
  double AxialSigma(double z) const { return axial_a_m + axial_b_per_m * (z - axial_z0_m) * (z - axial_z0_m); }
  core::Status Validate() const;
};

/// Kinect v1 (structured light): 640x480, f = 580 px, 0.5-4.0 m. Axial noise after Nguyen, Izadi and
/// Lovell, "Modeling Kinect Sensor Noise for Improved 3D Reconstruction and Tracking" (3DIMPVT 2012):
/// sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 m; lateral noise ~0.8 px.
DepthCameraModel KinectV1();
/// The sensor preset with this name ("kinect_v1"), or a failure listing the known names.
core::Result<DepthCameraModel> SensorByName(const std::string& name);
std::vector<std::string> SensorNames();

/// Pose of the scene's sensor (its `position` looking at `look_at`, image up towards world +z, or +y
/// when it looks straight up or down).
core::Pose SensorPose(const scenes::SensorSpec& sensor);

struct ScanOptions {
  std::uint64_t seed = 0;
  bool noise = true;  ///< false: exact ray-cast depths
  core::Status Validate() const { return core::Status::Ok(); }
};

/// One organized scan: width x height points, world frame, NaN for no return, labels per DESIGN.md
/// (0 none, 1 support, 2.. objects in scene-file order).
struct Scan {
  core::PointCloud cloud;
  DepthCameraModel sensor;
  ScanOptions options;
  std::size_t returns = 0;  ///< points with a return
  std::string scene_name;
  std::string scene_source;
  std::vector<std::pair<std::uint32_t, std::string>> label_names;  ///< label -> object name
  core::Status status;
};

/// An Embree BVH over a compiled scene's support and objects; immutable and shareable across
/// threads once built.
class SceneRaycaster {
 public:
  explicit SceneRaycaster(const scenes::Scene& scene);
  ~SceneRaycaster();
  SceneRaycaster(const SceneRaycaster&) = delete;
  SceneRaycaster& operator=(const SceneRaycaster&) = delete;

  struct Hit {
    float t = 0.0f;  ///< distance along the unit direction; inf when nothing was hit
    std::uint32_t label = core::kLabelNone;
  };
  /// Casts one ray (unit direction) from origin.
  Hit Cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) const;
  /// Casts 16 rays at once (Embree's packet interface); dirs unit length.
  void Cast16(const Eigen::Vector3f& origin, const Eigen::Vector3f* dirs, Hit* hits) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Scans the scene with the camera at X_WS. Rows are processed in parallel; the noise of each pixel
/// comes from its own seeded stream, so the result does not depend on the thread count.
Scan ScanScene(const scenes::Scene& scene, const SceneRaycaster& raycaster, const DepthCameraModel& sensor,
               const core::Pose& X_WS, const ScanOptions& options);

/// Writes the PCD (binary_compressed) and the sidecar `<stem>.json` beside it, atomically.
core::Status WriteScan(const std::filesystem::path& pcd_path, const Scan& scan);

}  // namespace s2g::sim
