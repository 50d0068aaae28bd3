#pragma once
// Helpers shared by the scenes tests: a scratch directory that removes itself, and file writing.

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>

#include "temp_dir.h"

namespace s2g::scenes::testing {

using s2g::testing::Spit;
using s2g::testing::TempDir;

/// A closed, outward-oriented box as OBJ text (six quads): x in [-0.05, 0.05], y in [-0.03, 0.03],
/// z in [0.02, 0.22] (its origin is not at its base, so standing it on the support must lift it).
inline std::string DrillObj() {
  return "# a stand-in for the drill\n"
         "v -0.05 -0.03 0.02\nv 0.05 -0.03 0.02\nv 0.05 0.03 0.02\nv -0.05 0.03 0.02\n"
         "v -0.05 -0.03 0.22\nv 0.05 -0.03 0.22\nv 0.05 0.03 0.22\nv -0.05 0.03 0.22\n"
         "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 3 4 8 7\nf 1 5 8 4\nf 2 3 7 6\n";
}
constexpr double kDrillVolume = 0.1 * 0.06 * 0.2;

/// The example scene of DESIGN.md ("Scene file"), verbatim.
inline std::string DesignExampleYaml() {
  return R"(name: box_can
support: {size: [1.2, 0.8, 0.05], height: 0.75}   # table top; its upper face is z = height
objects:
  - {name: can, shape: cylinder, radius: 0.033, height: 0.12, position: [0.05, -0.10]}
  - {name: box, shape: box, size: [0.20, 0.10, 0.15], position: [-0.10, 0.05], yaw_deg: 30}
  - {name: bowl, shape: lathe, profile: [[0.0, 0.0], [0.05, 0.0], [0.075, 0.06]], thickness: 0.004,
     position: [0.2, 0.1]}
  - {name: drill, shape: mesh, file: drill.obj, position: [-0.2, -0.1], yaw_deg: 90}
  - {name: pipe, shape: cylinder, radius: 0.1, height: 1.5, pose: {position: [1, 2, 0], rpy_deg: [0, 0, 0]}}
sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.0, 0.0, 0.80]}
)";
}

}  // namespace s2g::scenes::testing
