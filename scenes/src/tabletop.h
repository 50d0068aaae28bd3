#pragma once
// What the tabletop generators share (generate.cc, settle.cc): the table, the household objects'
// shapes and sizes, and the Kinect placed in front of the table. Internal to s2g_scenes.
#include <Eigen/Core>
#include <string>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/scenes/scene.h"

namespace s2g::scenes::internal {

// The table of the built-in scenes (scenes/library/tabletop/): 1.2 x 0.8 m, its top 0.75 m high
// (a common dining and desk table height).
constexpr double kTableLengthM = 1.2, kTableDepthM = 0.8, kTableThicknessM = 0.05,
                 kTableHeightM = 0.75;
constexpr double kTableMarginM = 0.03;  // objects stay this far inside the table's edges

/// The generated tabletops' table.
SupportSpec Table();

/// One object's shape and size (its name `<kind>_<index>`): a box, a can or a lathe, a third each;
/// the lathe a bowl, a mug body, a vase or a bottle, a quarter each; sizes from household (YCB)
/// ranges.
ObjectSpec DrawObject(core::Rng& rng, int index);

/// The sensor's view: whether a world point is in its image (with a margin) and its range band.
struct View {
  Eigen::Vector3d eye, forward, right, up;
  double min_range = 0.0, max_range = 0.0;
  bool Sees(const Eigen::Vector3d& p_W) const;
};

/// Draws the Kinect's pose in front of the table (1 m from a point above its centre, looking down
/// 25-40 degrees, up to 20 degrees to either side) into `sensor`; returns its view with that range
/// band.
View PlaceSensor(core::Rng& rng, double min_range_m, double max_range_m, SensorSpec& sensor);

/// The seed of a generated scene's name: `seed` must be a decimal integer that fits 64 bits, else
/// the failure names `name` and gives `example`.
core::Result<std::uint64_t> ParseSeed(const std::string& name, const std::string& seed,
                                      const std::string& example);

}  // namespace s2g::scenes::internal
