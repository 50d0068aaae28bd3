#pragma once
/// World export (issue 7): the world model as files that other tools open, written beside world.json
/// by WriteWorldModel:
/// - world.obj (one `o`/`g` group per support plane and object) and world.stl (binary): the scene mesh;
/// - world.urdf and world.sdf: one static link per support plane and object, boxes and cylinders (and
///   spheres) as native primitives, bounded planes as thin boxes (PlaneSlab), everything else as the
///   mesh objects/<label>.stl, and so are cylinders whose height boundary (supervised modeling) has
///   uneven ends;
/// - scene.yaml: a scan2grasp scene file of the modeled world (the same shapes), so that a model loads
///   back as a scene.
/// Links and scene objects are named "support_<i>" (i-th support plane) and "<type>_<label>".
#include <filesystem>
#include <string>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/modeling/world_model.h"

namespace s2g::modeling {

/// Thickness of the box that stands for a bounded plane in URDF, SDF and scene.yaml: thin against the
/// objects on it, thick enough that a physics engine's contacts do not tunnel through it (chosen).
constexpr double kPlaneSlabThicknessM = 0.01;

/// The scene file's roll-pitch-yaw convention, also URDF's and SDF's (core/types.h).
using core::RotationFromRpy;
using core::RpyFromRotation;

/// The box whose top face (+z of its frame, the plane's normal) is the minimum-area rectangle in the
/// plane that holds the plane's boundary (projected onto the plane), `thickness_m` deep behind the
/// plane. Fails when the boundary spans no area (fewer than 3 points not on one line).
core::Result<core::Box> PlaneSlab(const BoundedPlane& plane, double thickness_m = kPlaneSlabThicknessM);

/// Writes world.obj, world.stl, world.urdf, world.sdf, scene.yaml and objects/<label>.stl (for the
/// objects exported as meshes) into the existing folder `dir`. `name` is the scene's name in
/// scene.yaml; `X_WS` the scan's viewpoint, written as scene.yaml's sensor pose unless it is the
/// identity (a scan without a viewpoint). Planes that span no area are left out of the URDF, SDF and
/// scene (they have no mesh either).
core::Status WriteWorldExports(const std::filesystem::path& dir, const WorldModel& model,
                               const std::string& name, const core::Pose& X_WS);

}  // namespace s2g::modeling
