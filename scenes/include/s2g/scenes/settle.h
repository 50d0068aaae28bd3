#pragma once
/// Physically settled tabletops (issue 9): household objects dropped one at a time onto the table
/// and simulated in Bullet until at rest, so that their poses are ones the objects could really
/// rest in (lying, leaning, on each other), not only standing upright.
///
/// Each object is drawn by seed: a box, a can or a lathe of the generated tabletops' sizes
/// (generate.h), or, a quarter of the time when `mesh_dir` holds `*.obj` files, one of those meshes
/// (the YCB objects of ../shared/data/ycb by default; without them, primitives only). It is dropped
/// from 2-5 cm above the table or the objects under it, at a random x, y and yaw, half of them also
/// tilted up to 90 degrees. A drop is kept when afterwards every object lies wholly on the table
/// and in the sensor's view, no two bodies penetrate by more than 0.5 mm, every contact between two
/// objects lies on both objects' true surfaces (bodies are the meshes' convex hulls, so a box
/// resting on a bowl's opening is refused), and the scene simulated afresh from rest for 1 s moves
/// no object more than 0.5 mm or 0.5 degrees. Otherwise the scene is put back as it was and the
/// object drawn again.
///
/// LoadSceneSpec reaches them by name: "generated/settled-<seed>" (5 objects) or
/// "generated/settled-<seed>-n<N>" (N objects). The objects are placed freely (`pose:`), so the
/// scene writes out (SceneSpecToYaml) and loads back like any other. Single-threaded; the same seed
/// and mesh folder give bit-identical poses.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/scenes/scene.h"

namespace s2g::scenes {

/// The name prefix of settled tabletops: kSettledTabletopPrefix + seed [+ "-n" + objects].
inline constexpr const char* kSettledTabletopPrefix = "generated/settled-";

/// The mesh folder settled tabletops draw from by default: ../shared/data/ycb beside the source
/// tree.
std::filesystem::path DefaultMeshDir();

struct SettledTabletopOptions {
  int objects = 5;  ///< objects on the table, 1..kMaxSettledObjects
  /// Folder whose `*.obj` files (sorted by name) may be drawn; absent, empty or without `.obj`
  /// files: primitives only.
  std::filesystem::path mesh_dir = DefaultMeshDir();
  /// Every point of every object lies this far from the sensor (metres), as generated tabletops.
  double min_range_m = 0.8;
  double max_range_m = 1.2;
  /// Ok, or which field is out of range and its value.
  core::Status Validate() const;
};

/// Most objects a settled tabletop may ask for (assumed: the table's part in the Kinect's view,
/// about 0.6 x 0.5 m, holds some 20 household objects apart).
constexpr int kMaxSettledObjects = 20;

/// A settled tabletop drawn from `seed`. Fails when the options are invalid or the objects did not
/// all find a place in 20 drops per object.
core::Result<SceneSpec> GenerateSettledTabletop(const SettledTabletopOptions& options,
                                                std::uint64_t seed);

/// The scene of a name "generated/settled-<seed>[-n<N>]" (default options otherwise). Fails, naming
/// the name and the part that is wrong, when the seed is not a 64-bit decimal integer or N not in
/// 1..kMaxSettledObjects.
core::Result<SceneSpec> SettledSceneSpec(const std::string& name);

/// Simulates a compiled scene's objects in Bullet as the settled tabletops are made: each a free
/// rigid body (its mesh's convex hull, its mass, the inertia of its mesh at uniform density), from
/// rest, on the static support and shelves, for `duration_s` seconds. Returns every object's pose
/// X_WO at the end, in scene order. Throws core::Error for a terrain (not a rigid body) or a
/// negative duration.
std::vector<core::Pose> SimulateScene(const Scene& scene, double duration_s);

}  // namespace s2g::scenes
