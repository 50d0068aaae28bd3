#include "s2g/modeling/free_space.h"

#include <cmath>
#include <limits>
#include <string>

#include "s2g/core/mesh.h"

namespace s2g::modeling {
using core::Status;

namespace {
// Least-squares line y = a x + b; false when x does not vary.
bool FitLine(const std::vector<double>& x, const std::vector<double>& y, double& a, double& b) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
  const double den = n * sxx - sx * sx;
  if (!(std::abs(den) > 1e-12)) return false;
  a = (n * sxy - sx * sy) / den;
  b = (sy - a * sx) / n;
  return true;
}
}  // namespace

FreeSpace::FreeSpace(const core::PointCloud& scan, const Eigen::AlignedBox3d& roi, double max_rms_px)
    : scan_(&scan), X_SW_(scan.X_WS.inverse()) {
  if (!scan.organized()) {
    if (roi.isEmpty()) {
      status_ = Status::Fail("free-space check: the scan is not organized and no region of interest was given");
      return;
    }
    OccupancyOptions o;
    o.roi = roi;
    auto grid = OccupancyGrid::Build(scan, o);
    if (!grid.ok()) {
      status_ = Status::Fail("free-space check: " + grid.status().message());
      return;
    }
    grid_ = std::move(grid).value();
    return;
  }
  const int W = scan.width, H = scan.height;
  depth_.assign(scan.size(), std::numeric_limits<float>::quiet_NaN());
  std::vector<double> a, u, b, v;
  for (int row = 0; row < H; ++row)
    for (int col = 0; col < W; ++col) {
      const std::size_t i = static_cast<std::size_t>(row) * static_cast<std::size_t>(W) + static_cast<std::size_t>(col);
      if (!scan.valid(i)) continue;
      const Eigen::Vector3d p = X_SW_ * scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>();
      if (!(p.z() > 0)) continue;
      depth_[i] = static_cast<float>(p.z());
      if (i % 7) continue;  // the pinhole from a subsample
      a.push_back(p.x() / p.z()), u.push_back(col);
      b.push_back(p.y() / p.z()), v.push_back(row);
    }
  if (a.size() < 20 || !FitLine(a, u, fx_, cx_) || !FitLine(b, v, fy_, cy_)) {
    status_ = Status::Fail("free-space check: too few points to recover the scan's pinhole");
    return;
  }
  // Free only where the sensor saw through at the pixel and all round it: the nearest depth of the
  // 3 x 3 neighbourhood, so that a model point a pixel off a silhouette (rounding, the sensor's
  // edge blur) does not count as seen through.
  std::vector<float> nearest(depth_.size(), std::numeric_limits<float>::quiet_NaN());
  for (int row = 0; row < H; ++row)
    for (int col = 0; col < W; ++col) {
      const std::size_t i = static_cast<std::size_t>(row) * static_cast<std::size_t>(W) + static_cast<std::size_t>(col);
      if (!std::isfinite(depth_[i])) continue;
      float m = depth_[i];
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int r2 = row + dr, c2 = col + dc;
          if (r2 < 0 || c2 < 0 || r2 >= H || c2 >= W) continue;
          const float d = depth_[static_cast<std::size_t>(r2) * static_cast<std::size_t>(W) + static_cast<std::size_t>(c2)];
          if (std::isfinite(d)) m = std::min(m, d);
        }
      nearest[i] = m;
    }
  depth_ = std::move(nearest);
  double ss = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    ss += std::pow(fx_ * a[k] + cx_ - u[k], 2) + std::pow(fy_ * b[k] + cy_ - v[k], 2);
  const double rms = std::sqrt(ss / static_cast<double>(a.size()));
  if (!(rms <= max_rms_px))
    status_ = Status::Fail("free-space check: the scan's points follow no pinhole (" + std::to_string(rms) + " px rms)");
}

FreeSpace::Check FreeSpace::Test(const core::TriangleMesh& mesh, double margin_m, std::size_t n, core::Rng& rng) const {
  if (grid_) return grid_->Test(mesh, margin_m, n, rng);
  Check c;
  if (!status_.ok() || mesh.empty()) return c;
  const Eigen::Matrix3Xd s = core::SampleSurface(mesh, n, rng);
  for (Eigen::Index k = 0; k < s.cols(); ++k) {
    const Eigen::Vector3d p = X_SW_ * s.col(k);
    if (!(p.z() > 0)) continue;
    const long col = std::lround(fx_ * p.x() / p.z() + cx_), row = std::lround(fy_ * p.y() / p.z() + cy_);
    if (col < 0 || row < 0 || col >= scan_->width || row >= scan_->height) continue;
    const float measured = depth_[static_cast<std::size_t>(row) * static_cast<std::size_t>(scan_->width) + static_cast<std::size_t>(col)];
    if (!std::isfinite(measured)) continue;
    ++c.samples;
    if (measured > p.z() + margin_m) ++c.free;
  }
  return c;
}

}  // namespace s2g::modeling
