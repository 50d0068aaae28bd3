#pragma once
/// The report's sensor page: one scene scanned by every sensor preset, side by side. Each preset
/// scans the scene from the scene's sensor pose with a fixed seed, once as shipped and once ideal
/// (sim::ScanOptions::noise = false). The page shows each scan's points from one common oblique
/// camera (the same for every sensor) and from the sensor, coloured by the range error
/// |measured - ideal| along each return's ray (the ideal range being where that ray meets the
/// ground truth), and a table of resolution, returns, coverage, dropouts, median error and scan
/// time.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "s2g/core/status.h"

namespace s2g::reports {

/// The page's file name inside the report folder.
inline constexpr const char* kSensorPageFile = "sensors.html";

struct SensorPageOptions {
  std::string scene = "tabletop/mixed";       ///< built-in scene name or scene file
  std::uint64_t seed = 1;                     ///< noise seed of every sensor's scan
  int image_width = 640, image_height = 480;  ///< each rendered view, pixels
  float point_size_px = 2.0f;                 ///< scan points, output pixels
  /// Ends of the logarithmic colour scale of the range error; smaller errors take the first
  /// colour, larger ones the last.
  double error_min_mm = 0.5, error_max_mm = 50.0;
  std::string back_link;  ///< page to link back to (e.g. "index.html"), or empty for none
  /// Fails naming the field: non-positive image size or point size, or unless
  /// 0 < error_min_mm < error_max_mm.
  core::Status Validate() const;
};

/// What the page shows of one sensor preset.
struct SensorPageRow {
  std::string sensor;         ///< preset name
  std::string kind;           ///< sensor kind
  std::string summary;        ///< the preset's summary line
  int width = 0, height = 0;  ///< organized scan size (columns x rows)
  std::size_t returns = 0;
  double return_fraction = 0.0;  ///< returns / (width * height)
  /// Median over the returns of |measured - ideal| range along the return's ray (from the sensor's
  /// origin through the point; ideal = where that ray meets the ground truth), millimetres.
  std::optional<double> median_error_mm;
  std::size_t off_surface_returns = 0;  ///< returns whose ray meets no surface
  double dropped_fraction = 0.0;        ///< ideal scan's returns that the scan lacks, as a fraction
  double scan_ms = 0.0;                 ///< wall time of the (noisy) scan (not on the page: a timing)
  std::string common_image, sensor_image;  ///< relative to the page; empty when not rendered
  core::Status status;                     ///< ok, or why the preset could not be made or scanned
};

struct SensorPage {
  std::string scene;                ///< the scene's name
  std::vector<SensorPageRow> rows;  ///< one per preset of sim::SensorPresets(), in its order
  double seconds = 0.0;             ///< wall time of building the page (not on it: a timing)
};

/// Scans options.scene with every preset of sim::SensorPresets() (each as shipped: the scene's
/// own sensor parameters are not applied) and writes `dir`/sensors.html with its images under
/// `dir`/img/ (sensors_<preset>_common.png, sensors_<preset>_sensor.png). A preset that cannot be
/// made or scanned keeps a row with its failure and no images. Fails when the options are invalid,
/// the scene cannot be loaded or compiled, a render fails or a file cannot be written.
core::Result<SensorPage> WriteSensorPage(const std::filesystem::path& dir,
                                         const SensorPageOptions& options);

/// The colour (components in [0, 1]) of a range error on the page's logarithmic scale from
/// `min_mm` (first colour) to `max_mm` (last colour), clamped at both ends.
Eigen::Vector3f RangeErrorColour(double error_mm, double min_mm, double max_mm);

}  // namespace s2g::reports
