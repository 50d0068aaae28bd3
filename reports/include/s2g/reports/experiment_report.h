#pragma once
/// The HTML report of a run of an experiment, read from the results database and the trials'
/// artifact folders (never from memory), so a finished, resumed or merged run can be reported:
/// tables generated from the trial records' measurements, a type confusion matrix, a gallery of
/// off-screen renders (ground truth grey, model in colour, scan points), and a Markdown summary for
/// terminals.
#include <filesystem>
#include <string>

#include "s2g/core/status.h"

namespace s2g::reports {

/// The report's page of wall-clock figures (the run's start, seconds per trial and stage, the
/// sensor page's scans), beside index.html: the rest of the report a seed reproduces byte for byte.
inline constexpr const char* kTimingsPageFile = "timings.html";

struct ExperimentReportOptions {
  int image_width = 640, image_height = 480;
  /// Also write the sensor page (sensors.html, see sensor_page.h) for the experiment's
  /// sensor_page_scene, linked from index.html.
  bool sensor_page = true;
};

/// Writes `dir`/index.html, `dir`/summary.md, `dir`/timings.html (kTimingsPageFile, with
/// img/plot_time_per_stage.svg) and `dir`/img/*.png for the run `run_id` of the results
/// database `database` (empty: its latest run), whose trials' artifacts lie in the database's
/// folder; and the sensor page beside them when options.sensor_page is set. The pages are
/// self-contained. Fails naming the database and the run when there is no such run, and naming a
/// trial's file when its artifacts cannot be read.
core::Status WriteRunReport(const std::filesystem::path& dir, const std::filesystem::path& database,
                            const std::string& run_id = "", const ExperimentReportOptions& options = {});

}  // namespace s2g::reports
