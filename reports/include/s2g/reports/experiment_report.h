#pragma once
/// The HTML report of an experiment: tables of trial, object and grasp results and a gallery of
/// off-screen renders (ground truth grey, model in colour, scan points).
#include <filesystem>

#include "s2g/eval/experiment.h"

namespace s2g::reports {

struct ExperimentReportOptions {
  int image_width = 640, image_height = 480;
  int scan_point_stride = 3;  ///< draw every n-th scan point
  bool side_view = true;      ///< also render from the side, where the unseen back sides show
};

/// Writes `dir`/index.html and `dir`/img/*.png for the experiment. The page is self-contained.
core::Status WriteExperimentReport(const std::filesystem::path& dir, const eval::ExperimentSpec& spec,
                                   const eval::ExperimentResult& result,
                                   const ExperimentReportOptions& options = {});

}  // namespace s2g::reports
