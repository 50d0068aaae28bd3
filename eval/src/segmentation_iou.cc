#include "s2g/eval/segmentation_iou.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::eval {

double SegmentationIoU::mean_object_iou() const {
  if (object_iou.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& [label, iou] : object_iou) sum += iou;
  return sum / static_cast<double>(object_iou.size());
}

SegmentationIoU ScoreSegmentation(const std::vector<std::uint32_t>& truth, const std::vector<std::uint32_t>& predicted) {
  if (truth.size() != predicted.size())
    throw core::Error("ScoreSegmentation: " + std::to_string(truth.size()) + " true labels but " +
                      std::to_string(predicted.size()) + " predicted");
  std::map<std::uint32_t, std::size_t> truth_size, predicted_size;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> overlap;  // (truth, predicted)
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == core::kLabelNone) continue;
    ++truth_size[truth[i]];
    ++predicted_size[predicted[i]];
    ++overlap[{truth[i], predicted[i]}];
  }
  auto iou = [&](std::uint32_t t, std::uint32_t p) {
    const auto it = overlap.find({t, p});
    if (it == overlap.end()) return 0.0;
    return static_cast<double>(it->second) / static_cast<double>(truth_size[t] + predicted_size[p] - it->second);
  };
  SegmentationIoU out;
  if (truth_size.count(core::kLabelSupport)) out.support_iou = iou(core::kLabelSupport, core::kLabelSupport);
  for (const auto& [t, n] : truth_size) {
    if (t < core::kFirstObjectLabel) continue;
    double best = 0.0;
    for (const auto& [p, m] : predicted_size)
      if (p >= core::kFirstObjectLabel) best = std::max(best, iou(t, p));
    out.object_iou.emplace_back(t, best);
  }
  return out;
}

}  // namespace s2g::eval
