#pragma once
/// Segments scored against per-point ground-truth labels by overlap (issue 6's protocol for labelled
/// real scans): the support's intersection over union, and for each ground-truth object the IoU of
/// the predicted segment that overlaps it best.
#include <cstdint>
#include <utility>
#include <vector>

namespace s2g::eval {

struct SegmentationIoU {
  double support_iou = 0.0;
  /// (ground-truth object label, best IoU over the predicted segments), by label.
  std::vector<std::pair<std::uint32_t, double>> object_iou;
  /// The mean of object_iou (0 when there are no objects).
  double mean_object_iou() const;
};

/// `truth` and `predicted` hold one label per point, in the same order: 0 no return (ignored where
/// the truth is 0), 1 the support, 2 and above objects (truth) or segments (predicted). A predicted 0
/// on a point with a return counts against every IoU it takes part in.
SegmentationIoU ScoreSegmentation(const std::vector<std::uint32_t>& truth, const std::vector<std::uint32_t>& predicted);

}  // namespace s2g::eval
