#pragma once
/// Simulated range sensors behind one interface. A sensor is data: a YAML preset in `sim/sensors/`
/// (`name`, `kind` and that kind's parameters, each with its source in a comment) simulated by one of
/// a few sensor kinds (structured-light camera, time-of-flight camera, stereo pair, scanning laser on
/// a pan/tilt unit). Any parameter can be overridden from the scene file's `sensor:` block or the
/// command line. A scan follows the file contract of DESIGN.md (organized PCD + JSON sidecar that
/// repeats every parameter used).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/raycaster.h"

namespace s2g::sim {

/// The parameters of a sensor kind: names bound to the kind's fields, so that presets, scene files
/// and the command line set them by name and the sidecar lists them all.
class Params {
 public:
  enum class Type { kNumber, kInteger, kBool, kString };
  void Add(const std::string& key, double& field, const std::string& doc);
  void Add(const std::string& key, int& field, const std::string& doc);
  void Add(const std::string& key, bool& field, const std::string& doc);
  void Add(const std::string& key, std::string& field, const std::string& doc);
  /// A noise magnitude (a sigma, or a term of one): as Add, and scaled by ScaleNoise.
  void AddNoise(const std::string& key, double& field, const std::string& doc);
  /// Multiplies every noise magnitude by `factor` (an experiment's noise multiplier); fails for a
  /// factor that is negative or not finite.
  core::Status ScaleNoise(double factor);
  /// Sets a parameter from its text (a YAML scalar). `where` ("file:line" or "--set") prefixes the
  /// message; an unknown key fails naming the nearest valid key and listing all of them.
  core::Status Set(const std::string& key, const std::string& value, const std::string& where);
  struct Entry {
    std::string key;
    Type type;
    void* field;
    std::string doc;
    bool noise = false;  ///< a noise magnitude (AddNoise)
  };
  const std::vector<Entry>& entries() const { return entries_; }
  /// The value as text (numbers with 17 significant digits).
  static std::string ValueText(const Entry& e);
  std::string Keys() const;  ///< "a, b, c"

 private:
  std::vector<Entry> entries_;
};

/// What a scan says of its sensor (the sidecar's `sensor` block).
struct SensorInfo {
  std::string name;    ///< preset name ("kinect_v1")
  std::string kind;    ///< sensor kind ("structured_light")
  std::string preset;  ///< the preset file
  struct Value {
    std::string key;
    Params::Type type;
    std::string text;  ///< Params::ValueText
  };
  std::vector<Value> params;  ///< every parameter, as used
};

struct ScanOptions {
  std::uint64_t seed = 0;
  /// false: an ideal sensor — no random or systematic error (noise, quantisation, bias, dropouts,
  /// mixed pixels, artifacts); its sampling pattern, range limits and visibility (shadows,
  /// occlusions) stay.
  bool noise = true;
  core::Status Validate() const { return core::Status::Ok(); }
};

/// One scan: an organized cloud (width x height, NaN for no return) in the world frame with labels
/// per DESIGN.md (0 none, 1 support, 2.. objects in scene-file order) and the `part` of each return.
/// Multi-view scans are unorganized and carry `view`.
struct Scan {
  core::PointCloud cloud;
  SensorInfo sensor;
  ScanOptions options;
  std::size_t returns = 0;  ///< points with a return
  std::string scene_name;
  std::string scene_source;
  std::vector<std::pair<std::uint32_t, std::string>> label_names;  ///< label -> object name
  /// Extra sidecar entries (e.g. multi-view poses and registration errors), as JSON text per key.
  std::vector<std::pair<std::string, std::string>> extra_json;
};

/// A simulated range sensor. Sensors are made by MakeSensor and are not copyable (their Params point
/// into them); Acquire is const and may be called from several threads.
class Sensor {
 public:
  virtual ~Sensor() = default;
  Sensor(const Sensor&) = delete;
  Sensor& operator=(const Sensor&) = delete;

  /// Scans with the sensor at X_WS (sensor frame: z forward, x right, y down). The cloud's points and
  /// labels; the caller's scene fields are filled by ScanScene.
  virtual core::PointCloud Acquire(const SceneRaycaster& raycaster, const core::Pose& X_WS,
                                   const ScanOptions& options) const = 0;
  /// Checks the parameters after every override; the message names the offending parameter.
  virtual core::Status Validate() const = 0;

  const std::string& name() const { return name_; }
  const std::string& kind() const { return kind_; }
  SensorInfo Info() const;
  Params& params() { return params_; }
  const Params& params() const { return params_; }
  /// Names the sensor (MakeSensor does this from the preset).
  void SetIdentity(std::string name, std::string kind, std::string preset) {
    name_ = std::move(name), kind_ = std::move(kind), preset_ = std::move(preset);
  }

 protected:
  Sensor() = default;
  Params params_;  ///< kinds bind their fields in their constructors

 private:
  std::string name_, kind_, preset_;
};

/// A sensor kind's factory; kinds are registered in sensor_kinds.cc.
using SensorFactory = std::function<std::unique_ptr<Sensor>()>;
struct SensorKind {
  std::string name;
  std::string description;
  SensorFactory make;
};
const std::vector<SensorKind>& SensorKinds();

/// The sensor from preset `name` (sim/sensors/<name>.yaml) with `overrides` applied in order. Fails
/// naming an unknown sensor (listing the presets), an unknown kind or parameter (naming the nearest
/// and listing the valid ones), or a value that does not validate.
core::Result<std::unique_ptr<Sensor>> MakeSensor(const std::string& name,
                                                 const std::vector<scenes::SensorParam>& overrides = {});
/// The sensor from a sensor file (a preset's format: `name`, `kind` and that kind's parameters) with
/// `overrides` applied in order; fails as MakeSensor does, naming the file and line.
core::Result<std::unique_ptr<Sensor>> LoadSensor(const std::filesystem::path& preset_file,
                                                 const std::vector<scenes::SensorParam>& overrides = {});
/// The scene's sensor: its model (or `model_override` when non-empty) with the scene's parameters,
/// then `overrides` (e.g. from the command line).
core::Result<std::unique_ptr<Sensor>> MakeSceneSensor(const scenes::Scene& scene, const std::string& model_override,
                                                      const std::vector<scenes::SensorParam>& overrides = {});

struct PresetInfo {
  std::string name, kind, summary;  ///< summary: the preset's `summary:` line
  std::filesystem::path file;
};
/// The presets in sim/sensors/, sorted by name.
std::vector<PresetInfo> SensorPresets();
std::vector<std::string> SensorNames();
/// The folder of the sensor presets.
std::filesystem::path SensorPresetDir();

/// Parses "key=value" (a command-line override).
core::Result<scenes::SensorParam> ParseParamAssignment(const std::string& text);

/// Pose of the scene's sensor (its `position` looking at `look_at`, image up towards world +z, or +y
/// when it looks straight up or down).
core::Pose SensorPose(const scenes::SensorSpec& sensor);
core::Pose SensorPose(const scenes::SensorView& view);

/// Scans the scene with the sensor at X_WS and fills the scan's scene fields.
Scan ScanScene(const scenes::Scene& scene, const SceneRaycaster& raycaster, const Sensor& sensor,
               const core::Pose& X_WS, const ScanOptions& options);

/// Writes the PCD (binary_compressed) and the sidecar `<stem>.json` beside it, atomically.
core::Status WriteScan(const std::filesystem::path& pcd_path, const Scan& scan);

}  // namespace s2g::sim
