#pragma once
// A scene scanned by the kinect_v1 preset from the scene's own sensor pose, with the given seed (the
// modeling tests' input). Needs s2g::sim.
#include <cstdint>
#include <vector>

#include "s2g/scenes/scene.h"
#include "s2g/sim/sensor.h"

namespace s2g::testing {

inline core::PointCloud KinectScan(const scenes::Scene& scene, std::uint64_t seed) {
  const sim::SceneRaycaster rc(scene);
  sim::ScanOptions options;
  options.seed = seed;
  return sim::ScanScene(scene, rc, *sim::MakeSensor("kinect_v1").value(), sim::SensorPose(scene.sensor), options).cloud;
}

/// The scan without its image structure: its points with a return, as a merged or a user's
/// unorganized PCD holds them (same order, labels kept, X_WS the sensor's pose).
inline core::PointCloud Unorganized(const core::PointCloud& scan) {
  std::vector<int> valid;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.valid(i)) valid.push_back(static_cast<int>(i));
  return scan.Select(valid);
}

/// A built-in scene by name, compiled.
inline scenes::Scene BuiltInScene(const std::string& name) {
  return scenes::CompileScene(scenes::LoadSceneSpec(name).value()).value();
}

}  // namespace s2g::testing
