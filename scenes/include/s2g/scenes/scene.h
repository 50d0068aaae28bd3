#pragma once
/// Scene specifications (YAML, DESIGN.md "Scene file") and compiled ground-truth scenes.
/// Spec -> compiled: a SceneSpec is editable and loaded from YAML; CompileScene gives an immutable
/// Scene (world-frame meshes, exact primitive parameters, labels) that threads may share.
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::scenes {

enum class Shape { kBox, kCylinder, kSphere, kCone, kLathe, kMesh, kTerrain };
/// "box", "cylinder", ... (the names used in scene files and in world.json `type`).
std::string ShapeName(Shape shape);

/// How a surface looks to a range sensor (`material: {reflectivity, specular, textureless}` in a scene
/// file). Sensors use it for dropouts, returned amplitude, reflectance artifacts and stereo holes.
struct Material {
  double reflectivity = 0.6;  ///< diffuse (Lambertian) albedo at the sensor's wavelength, 0..1
  double specular = 0.0;      ///< 0 = matte .. 1 = mirror-like
  bool textureless = false;   ///< no visible texture (passive stereo cannot match it)
};

/// A tube attached to a lathe (a mug's or a teapot's handle, a spout): a circle swept along `path`
/// (object frame; in a scene file [x, z] points lie in the object's x-z plane, y = 0, or [x, y, z]),
/// with one radius for all points or one per point (core::MakeTubeMesh).
struct TubeSpec {
  std::vector<Eigen::Vector3d> path;
  std::vector<double> radius;
};

/// One object of a scene file, as written (object frame: z up, origin at the centre of its base for
/// cylinders, cones and lathes, at the centre for boxes and spheres, as in the mesh file for meshes;
/// a terrain's at the centre of its extent, z = 0 its mean height).
struct ObjectSpec {
  std::string name;
  Shape shape = Shape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: full edge lengths; terrain: x, y extent (z 0), metres
  double radius = 0.0;                             ///< cylinder, sphere, cone (base radius)
  double height = 0.0;                             ///< cylinder, cone
  std::vector<Eigen::Vector2d> profile;            ///< lathe: [radius, height] pairs
  double thickness = 0.0;                          ///< lathe: wall thickness (0 = solid)
  std::vector<TubeSpec> tubes;                     ///< lathe: handles and spouts (`tubes:`)
  std::filesystem::path file;                      ///< mesh: absolute path (resolved against the scene file)
  double amplitude = 0.0;                          ///< terrain: RMS height about its mean over its footprint, metres
  double grain = 0.0;  ///< terrain: correlation length (the heights' correlation falls to 1/e), metres
  std::uint64_t seed = 0;                          ///< terrain: seed of its heights
  /// Standing on the support at (x, y) with the given yaw, or placed freely.
  bool on_support = true;
  /// Which support it stands on (`on:` in a scene file): 0 the table, k the scene's k-th shelf.
  int on = 0;
  Eigen::Vector2d position_xy = Eigen::Vector2d::Zero();
  double yaw_deg = 0.0;
  core::Pose X_WO = core::Pose::Identity();  ///< free pose (when !on_support)
  std::optional<double> mass_kg;             ///< default: volume x kDefaultDensity
  Material material;
};

constexpr double kDefaultDensityKgM3 = 500.0;  ///< wood/cardboard-like household objects
/// The largest length a scene file may give (sizes, radii, heights, thicknesses, terrain grain and
/// amplitude): 100 m, over three times the longest range of the sensor presets (the UTM-30LX's
/// 30 m). Larger numbers are typing errors, not scenes a range sensor can scan.
constexpr double kMaxSceneLengthM = 100.0;
/// Every coordinate a scene file gives (positions, profiles, paths, the sensor's pose) lies within
/// this of the origin (core's bound for every coordinate read).
constexpr double kMaxSceneCoordinateM = core::kMaxCoordinateM;

struct SupportSpec {
  Eigen::Vector3d size = Eigen::Vector3d(1.2, 0.8, 0.05);  ///< table top box, metres
  double height = 0.75;                                    ///< z of its upper face
  Eigen::Vector2d position_xy = Eigen::Vector2d::Zero();
  Material material;
};

/// A sensor parameter set in a scene file's `sensor:` block (any key other than model, position,
/// look_at and views). `sim` checks the key against the sensor's parameters.
struct SensorParam {
  std::string key;
  std::string value;  ///< the YAML scalar as written
  std::string where;  ///< "file:line" for messages
};

/// One viewpoint of a multi-view scan.
struct SensorView {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at = Eigen::Vector3d::UnitX();
};

struct SensorSpec {
  std::string model = "kinect_v1";
  Eigen::Vector3d position = Eigen::Vector3d(0.0, -0.9, 1.35);
  Eigen::Vector3d look_at = Eigen::Vector3d(0.0, 0.0, 0.8);
  std::vector<SensorParam> params;  ///< overrides of the preset's parameters
  std::vector<SensorView> views;    ///< `views:` for multi-view scans (empty: the one pose above)
};

struct SceneSpec {
  std::string name;
  std::optional<SupportSpec> support;
  /// More support boards (`shelves:`, each as `support:` but of the support's material), labelled as
  /// the support; objects stand on shelf k with `on: k`.
  std::vector<SupportSpec> shelves;
  std::vector<ObjectSpec> objects;
  SensorSpec sensor;
  std::string source;  ///< the file it was read from, or the built-in name
};

/// Parses a scene from YAML text. `source` names the file in messages; relative `file:` paths are
/// resolved against `base_dir`. Unknown keys, wrong types and impossible values fail with a message
/// "source:line: key: problem".
core::Result<SceneSpec> ParseSceneSpec(const std::string& yaml_text, const std::string& source,
                                       const std::filesystem::path& base_dir);
/// Loads a scene file, a built-in scene by name (e.g. "tabletop/box_can"), or a generated tabletop
/// ("generated/tabletop-<seed>", e.g. "generated/tabletop-7", generate.h; "generated/settled-<seed>"
/// or "generated/settled-<seed>-n<N>", settle.h).
core::Result<SceneSpec> LoadSceneSpec(const std::string& name_or_path);

/// The scene as a scene file that ParseSceneSpec reads back to the same spec: numbers in their shortest
/// form that reads back exactly, but free poses' `rpy_deg`, rounded to 1e-9 degrees (a rotation's
/// angles are not exact in a double); mesh files by their absolute paths. Writing the spec read back
/// gives the same text.
std::string SceneSpecToYaml(const SceneSpec& spec);

/// Names of the built-in scenes under scenes/library/, sorted.
std::vector<std::string> BuiltinSceneNames();
/// The folder holding the built-in scenes.
std::filesystem::path BuiltinSceneDir();

/// A terrain's heights (`shape: terrain`): Gaussian-filtered white noise on a regular grid over its
/// extent, scaled so that its surface (as TerrainMesh triangulates it) has mean height 0 and RMS height
/// `amplitude` over its footprint, exactly. Object frame, metres.
struct HeightField {
  Eigen::MatrixXd z;  ///< z(i, j) is the height at x = x0 + i dx, y = y0 + j dy
  double x0 = 0.0, y0 = 0.0, dx = 0.0, dy = 0.0;
  /// The height of the compiled terrain's top surface at (x, y) (its triangles, interpolated
  /// linearly: exactly the mesh). Throws core::Error outside the extent.
  double At(double x, double y) const;
};
/// Grid spacing of a terrain: kTerrainSamplesPerGrain points per correlation length (assumed: 4
/// resolve the filtered noise's bumps to a small fraction of `amplitude`).
constexpr int kTerrainSamplesPerGrain = 4;
/// Most grid points a terrain may have (assumed: a 1000 x 1000 grid, 2 M triangles, keeps a scene's
/// meshes within a few hundred MB).
constexpr double kMaxTerrainPoints = 1e6;
/// Grid points along one axis of a terrain of this extent and grain.
int TerrainGridPoints(double extent_m, double grain_m);
/// The heights of a terrain spec (deterministic in its seed). Throws core::Error unless it is a
/// terrain with positive size, amplitude and grain.
HeightField TerrainHeights(const ObjectSpec& terrain);
/// The terrain as a closed mesh in its own frame: the height field's top, vertical skirts along its
/// edges and a flat bottom kTerrainDepthM below its lowest point.
core::TriangleMesh TerrainMesh(const HeightField& heights);
/// Depth of a terrain's flat bottom below its lowest point, metres (assumed: a bed of loose material
/// deep enough for objects sunk into it).
constexpr double kTerrainDepthM = 0.1;

/// Ground-truth parameters of an object, in the world frame.
using Primitive = std::variant<std::monostate, core::Box, core::Cylinder, core::Sphere, core::Rotational>;

struct SceneObject {
  std::string name;
  std::uint32_t label = core::kFirstObjectLabel;  ///< 2.. in scene-file order
  Shape shape = Shape::kBox;
  core::TriangleMesh mesh;  ///< watertight, world frame
  Primitive primitive;      ///< exact parameters (monostate for mesh objects)
  double thickness = 0.0;   ///< lathe wall thickness
  core::Pose X_WO = core::Pose::Identity();
  /// The plane it rests on: the top of its table or shelf, or (placed freely) z = its lowest point.
  core::Plane stands_on;
  double mass_kg = 0.0;
  Material material;
  /// Part index of each mesh face (PointCloud::part: box faces 0-5 as -x, +x, -y, +y, -z, +z of the
  /// box frame; cylinder side 0, bottom 1, top 2; cone side 0, base 1; lathe 0 and its tubes 1, 2, ...;
  /// sphere, mesh, terrain 0). A lathe's `primitive` is its body alone, without the tubes.
  std::vector<std::uint32_t> face_part;
  /// A terrain's heights, object frame (world: X_WO); empty for other shapes.
  std::optional<HeightField> terrain;
};

struct Scene {
  std::string name;
  std::string source;
  std::optional<core::Box> support;      ///< the table top box (label 1), if any
  std::optional<core::Plane> support_plane;  ///< its upper face, normal +z
  std::vector<core::Box> shelves;         ///< more support boards (label 1, the support's material)
  Material support_material;
  std::vector<SceneObject> objects;
  SensorSpec sensor;

  /// The support's mesh, its shelves' after it (empty if none).
  core::TriangleMesh SupportMesh() const;
  /// Part index of each face of SupportMesh() (box faces 0-5 of each board).
  std::vector<std::uint32_t> SupportFaceParts() const;
  /// The object with this label, or nullptr.
  const SceneObject* FindObject(std::uint32_t label) const;
};

/// Builds the ground truth: meshes in the world frame, objects standing on the support.
core::Result<Scene> CompileScene(const SceneSpec& spec);

}  // namespace s2g::scenes
