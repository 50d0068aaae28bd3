#pragma once
/// The trial record's numbers: every measurement a trial yields, named and unit-tagged,
/// `{object, metric, unit, value}`. The metrics JSON, the results database's `measurements` table
/// and the report's tables are all generated from this one list (DESIGN.md), and the metrics are
/// registered in one place (measurements.cc): a new metric is one function plus one entry there.
/// Timings are kept apart (SceneMetrics::timing_s, written to their own file, TimingsPath): they are
/// not reproducible, the rest is, byte for byte, for a seed.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "s2g/eval/scene_eval.h"

namespace s2g::eval {

struct Measurement {
  std::string object;  ///< ground-truth object name; "" for the trial as a whole
  std::string metric;  ///< a MetricDefinition's name
  std::string unit;    ///< "mm", "deg", "1" (a ratio), "count", "bytes"
  double value = 0.0;
};

/// One registered metric: its name, unit and definition (the README's metrics section repeats
/// them), and how it is read off an object's metrics (`of_object`) or the trial's (`of_trial`);
/// exactly one is set. Empty when the metric does not apply.
struct MetricDefinition {
  std::string name, unit, definition;
  std::function<std::optional<double>(const ObjectMetrics&)> of_object;
  std::function<std::optional<double>(const SceneMetrics&)> of_trial;
};
/// Every metric, objects' first, in the order tables show them.
const std::vector<MetricDefinition>& MetricRegistry();
/// The registered metric of that name, or nullptr.
const MetricDefinition* FindMetric(const std::string& name);

/// The key a measurement goes by in JSON and table headers: the name, with `_unit` appended for a
/// unit of measure ("chamfer_mm", "axis_error_deg"), without it for ratios, counts and byte sizes
/// ("fscore", "model_faces", "model_bytes").
std::string MeasurementKey(const std::string& metric, const std::string& unit);

/// The measurements of a trial's metrics: per ground-truth object in scene order, every object
/// metric that applies, then every trial metric that applies (object "").
std::vector<Measurement> Measure(const SceneMetrics& metrics);

/// The metrics JSON of DESIGN.md (`s2g eval`, a trial's metrics.json), format s2g-metrics/3: per
/// ground-truth object its name, labels and types and one key (MeasurementKey) per measurement; the
/// trial's measurements under "trial". Lengths in mm. No timings (TimingsToJson).
std::string MetricsToJson(const SceneMetrics& metrics);

/// The timings that go with a results file, format s2g-timings/1: `seconds` per stage, in order.
std::string TimingsToJson(const std::vector<std::pair<std::string, double>>& seconds);

/// Where the timings of the results file `results` live: beside it, `<stem>.timings<extension>`
/// (metrics.json: metrics.timings.json; results.sqlite: results.timings.sqlite).
std::filesystem::path TimingsPath(const std::filesystem::path& results);

}  // namespace s2g::eval
