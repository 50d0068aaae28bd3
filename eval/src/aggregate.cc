#include "s2g/eval/aggregate.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "s2g/core/status.h"

namespace s2g::eval {
namespace {
void CheckFinite(const std::vector<double>& values, const char* what) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw core::Error(std::string(what) + ": value " + std::to_string(i) + " is not finite (" +
                        std::to_string(values[i]) + ")");
}
// The q-quantile of sorted values, linear between ranks.
double SortedQuantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double rank = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (rank - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}
}  // namespace

double Quantile(std::vector<double> values, double q) {
  if (!(q >= 0.0 && q <= 1.0)) throw core::Error("Quantile: q must lie in [0, 1], got " + std::to_string(q));
  CheckFinite(values, "Quantile");
  std::sort(values.begin(), values.end());
  return SortedQuantile(values, q);
}

Distribution Summarize(std::vector<double> values) {
  CheckFinite(values, "Summarize");
  Distribution d;
  d.count = values.size();
  if (values.empty()) return d;
  std::sort(values.begin(), values.end());
  d.min = values.front();
  d.max = values.back();
  d.median = SortedQuantile(values, 0.5);
  d.p90 = SortedQuantile(values, 0.9);
  d.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  d.sorted = std::move(values);
  return d;
}

double Distribution::ShareAtMost(double x) const {
  if (sorted.empty()) return 0.0;
  const auto n = std::upper_bound(sorted.begin(), sorted.end(), x) - sorted.begin();
  return static_cast<double>(n) / static_cast<double>(sorted.size());
}

double Distribution::ShareAtLeast(double x) const {
  if (sorted.empty()) return 0.0;
  const auto n = sorted.end() - std::lower_bound(sorted.begin(), sorted.end(), x);
  return static_cast<double>(n) / static_cast<double>(sorted.size());
}

ObjectAccuracy SummarizeObjects(const std::vector<SceneMetrics>& scenes) {
  ObjectAccuracy a;
  std::vector<double> radius, axis, box, profile, fscore;
  for (const auto& s : scenes)
    for (const auto& o : s.objects) {
      if (o.gt_type != "box" && o.gt_type != "cylinder" && o.gt_type != "rotational") continue;
      ++a.objects;
      a.type_right += o.model_type == o.gt_type;
      fscore.push_back(o.distances && o.distances->status.ok() ? o.distances->fscore : 0.0);
      if (o.cylinder) {
        radius.push_back(std::abs(o.cylinder->radius_m));
        axis.push_back(o.cylinder->axis_angle_deg);
      }
      if (o.box) box.push_back(o.box->max_abs_size_m);
      if (o.profile) profile.push_back(o.profile->rms_m);
    }
  a.cylinder_radius_abs_m = Summarize(std::move(radius));
  a.cylinder_axis_deg = Summarize(std::move(axis));
  a.box_max_size_m = Summarize(std::move(box));
  a.profile_rms_m = Summarize(std::move(profile));
  a.fscore = Summarize(std::move(fscore));
  return a;
}

}  // namespace s2g::eval
