#pragma once
// A scene scanned as the supervised-modeling tests scan the industrial scenes: its sensor preset from
// its two sensor.views, view 1 registered with an error of exactly 2 mm and 0.2 degrees (issue 7's
// "two views with 2 mm / 0.2° registration error"). Needs s2g::sim.
#include <cmath>
#include <cstdint>

#include "s2g/scenes/scene.h"
#include "s2g/sim/multi_view.h"

namespace s2g::testing {

inline core::PointCloud SandiaScan(const scenes::Scene& scene, std::uint64_t seed) {
  sim::MultiViewOptions mv;
  for (const auto& v : scene.sensor.views) mv.views.push_back(sim::SensorPose(v));
  mv.scan.seed = seed;
  sim::RegistrationError e1;
  e1.translation_m = Eigen::Vector3d(1, -1, 1).normalized() * 0.002;
  e1.rotation_rad = Eigen::Vector3d(0.3, 0.5, 0.8).normalized() * (0.2 * M_PI / 180.0);
  mv.fixed_errors = {sim::RegistrationError{}, e1};
  return sim::ScanViews(scene, sim::SceneRaycaster(scene), *sim::MakeSceneSensor(scene, "").value(), mv).cloud;
}

}  // namespace s2g::testing
