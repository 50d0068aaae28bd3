#pragma once
// A concave panel (a 150-degree arc of a 7 cm cylinder shell, 4 mm wall, 14 cm tall) standing on
// the table of a scene, turned towards the scene's sensor: its points lie on a cylinder whose near
// half would fill the space the sensor saw through (the verification tests' deliberately wrong
// model). Writes panel.obj and panel.yaml into `dir`.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "s2g/scenes/scene.h"

namespace s2g::testing {

inline core::Result<scenes::Scene> ConcavePanelScene(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream obj(dir / "panel.obj");
    constexpr double kR = 0.07, kWall = 0.004, kH = 0.14, kArc = 150 * M_PI / 180;
    constexpr int kN = 40;
    for (int i = 0; i <= kN; ++i) {
      const double a = M_PI / 2 - kArc / 2 + kArc * i / kN;  // the arc behind its axis, seen from -y
      for (double r : {kR, kR + kWall})
        for (double z : {0.0, kH}) obj << "v " << r * std::cos(a) << " " << r * std::sin(a) << " " << z << "\n";
    }
    auto quad = [&](int a, int b, int c, int d) { obj << "f " << a << " " << b << " " << c << "\nf " << a << " " << c << " " << d << "\n"; };
    for (int i = 0; i < kN; ++i) {
      const int a = 4 * i + 1, b = 4 * (i + 1) + 1;  // inner bottom, inner top, outer bottom, outer top
      quad(a, b, b + 1, a + 1);
      quad(a + 3, b + 3, b + 2, a + 2);
      quad(a + 1, b + 1, b + 3, a + 3);
      quad(a + 2, b + 2, b, a);
    }
    quad(1, 2, 4, 3);
    const int last = 4 * kN + 1;
    quad(last + 2, last + 3, last + 1, last);
    std::ofstream yaml(dir / "panel.yaml");
    yaml << "name: panel\nsupport: {size: [1.2, 0.8, 0.05], height: 0.75}\n"
            "objects:\n  - {name: panel, shape: mesh, file: panel.obj, position: [0.0, 0.0]}\n"
            "sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.0, 0.0, 0.80]}\n";
  }
  const auto spec = scenes::LoadSceneSpec((dir / "panel.yaml").string());
  if (!spec.ok()) return spec.status();
  return scenes::CompileScene(spec.value());
}

}  // namespace s2g::testing
