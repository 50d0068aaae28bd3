#pragma once
/// Seeded tabletop scenes (issue 6, "Generated tabletops"): a table and 3-6 household-sized boxes,
/// cans and lathes (bowls, mug bodies, vases, bottles) standing apart, seen by a Kinect v1 from the
/// front and above at 0.8-1.2 m. LoadSceneSpec reaches them by name: "generated/tabletop-<seed>",
/// the seed a decimal integer (e.g. "generated/tabletop-7"); the same seed gives the same scene.
#include <cstdint>
#include <string>

#include "s2g/core/status.h"
#include "s2g/scenes/scene.h"

namespace s2g::scenes {

/// The name prefix of generated tabletops: kGeneratedTabletopPrefix + seed.
inline constexpr const char* kGeneratedTabletopPrefix = "generated/tabletop-";

struct TabletopOptions {
  int min_objects = 3;  ///< objects on the table, drawn uniformly in [min_objects, max_objects]
  int max_objects = 6;
  /// Smallest distance between two objects' footprints (metres). The single-view modeling paper
  /// "relies on a physical separation between the objects for segmentation"; 3 cm is twice the
  /// modeling's Euclidean clustering distance (AutonomousOptions::cluster_tolerance_m, 1.5 cm).
  double min_gap_m = 0.03;
  /// Every point of every object lies this far from the sensor (metres): the 0.8-1.2 m.
  double min_range_m = 0.8;
  double max_range_m = 1.2;
  /// Ok, or which field is out of range and its value.
  core::Status Validate() const;
};

/// A tabletop scene drawn from `seed` (core::Rng, so the same on every platform). Fails when the
/// options are invalid or no arrangement satisfying them was found.
core::Result<SceneSpec> GenerateTabletop(const TabletopOptions& options, std::uint64_t seed);

/// The scene of a generated name ("generated/tabletop-<seed>", default options, or a settled tabletop's,
/// settle.h). Fails, naming the name, when the seed is not a decimal integer that fits 64 bits or the
/// generator is unknown.
core::Result<SceneSpec> GeneratedSceneSpec(const std::string& name);

/// Whether `name` asks for a generated scene (starts with "generated/").
bool IsGeneratedSceneName(const std::string& name);

}  // namespace s2g::scenes
