#pragma once
// A scene scanned by the kinect_v1 preset from the scene's own sensor pose, with the given seed (the
// modeling tests' input). Needs s2g::sim.
#include <cstdint>

#include "s2g/scenes/scene.h"
#include "s2g/sim/sensor.h"

namespace s2g::testing {

inline core::PointCloud KinectScan(const scenes::Scene& scene, std::uint64_t seed) {
  const sim::SceneRaycaster rc(scene);
  sim::ScanOptions options;
  options.seed = seed;
  return sim::ScanScene(scene, rc, *sim::MakeSensor("kinect_v1").value(), sim::SensorPose(scene.sensor), options).cloud;
}

/// A built-in scene by name, compiled.
inline scenes::Scene BuiltInScene(const std::string& name) {
  return scenes::CompileScene(scenes::LoadSceneSpec(name).value()).value();
}

}  // namespace s2g::testing
