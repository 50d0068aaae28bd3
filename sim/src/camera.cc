#include "camera.h"

#include <tbb/parallel_for.h>

namespace s2g::sim::detail {

const float* Normal16Table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<float>(NormalQuantile((static_cast<double>(k) + 0.5) / 65536.0));
    return t;
  }();
  return table.data();
}

std::vector<float> CorrelatedField(int width, int height, int radius_px, std::uint64_t seed, std::uint64_t stream) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<float> out(n);
  if (radius_px <= 0) {
    tbb::parallel_for(0, height, [&](int v) {
      for (int u = 0; u < width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
        out[i] = FastNormal(seed, stream, i);
      }
    });
    return out;
  }
  // The white noise under the window is uniform with unit variance, four 16-bit draws per hash: the
  // mean of K^2 >= 9 of them is Gaussian to well within what any sensor's noise is known to (central
  // limit theorem), at a fifth of the cost of a normal per pixel.
  const int r = radius_px, K = 2 * r + 1, W = width + 2 * r, H = height + 2 * r;
  const int hashes_per_row = (W + 3) / 4;
  constexpr float kUnit = 3.4641016f / 65536.0f;  // sqrt(12) per 16-bit step: variance 1
  std::vector<float> rows(static_cast<std::size_t>(width) * static_cast<std::size_t>(H));  // horizontal means
  tbb::parallel_for(0, H, [&](int v) {
    std::vector<float> white(static_cast<std::size_t>(hashes_per_row) * 4);
    for (int k = 0; k < hashes_per_row; ++k) {
      const std::uint64_t h = Hash64(seed, stream, static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(hashes_per_row) + static_cast<std::uint64_t>(k));
      for (int j = 0; j < 4; ++j)
        white[static_cast<std::size_t>(4 * k + j)] = static_cast<float>((h >> (16 * j)) & 0xFFFF) * kUnit - 1.7320508f;
    }
    float sum = 0.0f;
    for (int u = 0; u < K; ++u) sum += white[static_cast<std::size_t>(u)];
    float* out_row = rows.data() + static_cast<std::ptrdiff_t>(v) * width;
    for (int u = 0; u < width; ++u) {
      out_row[u] = sum;
      if (u + 1 < width) sum += white[static_cast<std::size_t>(u + K)] - white[static_cast<std::size_t>(u)];
    }
  });
  // Vertical sums over K rows, in fixed chunks of rows (so the rounding, and the bytes, do not depend
  // on the thread count). The sum of K x K unit-variance values divided by K has variance 1.
  constexpr int kChunk = 32;
  const float inv_k = 1.0f / static_cast<float>(K);
  tbb::parallel_for(0, (height + kChunk - 1) / kChunk, [&](int chunk) {
    const int v0 = chunk * kChunk, v1 = std::min(height, v0 + kChunk);
    std::vector<float> acc(static_cast<std::size_t>(width), 0.0f);
    for (int k = 0; k < K; ++k)
      for (int u = 0; u < width; ++u) acc[static_cast<std::size_t>(u)] += rows[static_cast<std::size_t>(v0 + k) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
    for (int v = v0; v < v1; ++v) {
      const float* add = rows.data() + static_cast<std::ptrdiff_t>(v + K) * width;
      const float* sub = rows.data() + static_cast<std::ptrdiff_t>(v) * width;
      float* o = out.data() + static_cast<std::ptrdiff_t>(v) * width;
      for (int u = 0; u < width; ++u) {
        o[u] = acc[static_cast<std::size_t>(u)] * inv_k;
        if (v + K < H) acc[static_cast<std::size_t>(u)] += add[u] - sub[u];
      }
    }
  });
  return out;
}

// With the second viewpoint P at +b along x (a projector, the right camera of a stereo pair), the
// segment from a surface point p (depth z, column u) to P projects onto p's own image row, and its
// point at column u' has
// disparity d(z) + (u' - u). Something the camera sees at column u' can block it only if its
// disparity d(u') exceeds that, i.e. if g(u') = d(u') - u' > g(u) for some u' > u. So only pixels with
// such a u' in their row (a suffix maximum of g), or whose segment leaves the image before the near
// range, get a real shadow ray; the rest are lit. A silhouette edge (a disparity jump of more than
// kJumpPx from its left neighbour) counts as reaching one pixel further, and kMarginPx covers the
// sub-pixel rest, so that occluders between two sampled columns are not missed.
std::vector<std::uint8_t> HiddenFrom(const SceneRaycaster& rc, const Pinhole& cam, const core::Pose& X_WS,
                                     double baseline_m, const std::vector<float>& t,
                                     const std::vector<float>* disparity_in) {
  constexpr float kMarginPx = 0.5f;
  constexpr float kJumpPx = 1.0f;
  const int W = cam.width, H = cam.height;
  const Eigen::Matrix3f R = X_WS.linear().cast<float>();
  const Eigen::Vector3f origin = X_WS.translation().cast<float>();
  const Eigen::Vector3f projector = (X_WS * Eigen::Vector3d(baseline_m, 0, 0)).cast<float>();
  std::vector<std::uint8_t> hidden(t.size(), 0);
  std::vector<float> own;
  if (!disparity_in) {
    own.assign(t.size(), 0.0f);
    const double fb = cam.fx * baseline_m;
    tbb::parallel_for(0, H, [&](int v) {
      for (int u = 0; u < W; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
        if (std::isfinite(t[i])) own[i] = static_cast<float>(fb / (t[i] * cam.Ray(u, v).normalized().z()));
      }
    });
  }
  const std::vector<float>& disparity = disparity_in ? *disparity_in : own;
  const float d_near = static_cast<float>(cam.fx * baseline_m / cam.min_depth_m);
  tbb::parallel_for(0, H, [&](int v) {
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
    std::vector<int> candidates;
    float suffix = -std::numeric_limits<float>::infinity();
    for (int u = W - 1; u >= 0; --u) {
      const std::size_t i = row + static_cast<std::size_t>(u);
      if (!std::isfinite(t[i])) continue;
      const float g = disparity[i] - static_cast<float>(u);
      if (suffix > g - kMarginPx || static_cast<float>(u) + d_near - disparity[i] >= static_cast<float>(W))
        candidates.push_back(u);
      // A surface's left silhouette edge may reach up to a pixel beyond its last sample.
      const bool left_edge = u == 0 || !std::isfinite(t[i - 1]) || disparity[i] - disparity[i - 1] > kJumpPx;
      suffix = std::max(suffix, left_edge ? g + 1.0f : g);
    }
    Eigen::Vector3f orig[SceneRaycaster::kPacket], dirs[SceneRaycaster::kPacket];
    float tfar[SceneRaycaster::kPacket];
    bool occluded[SceneRaycaster::kPacket];
    for (std::size_t k0 = 0; k0 < candidates.size(); k0 += SceneRaycaster::kPacket) {
      const int n = static_cast<int>(std::min<std::size_t>(SceneRaycaster::kPacket, candidates.size() - k0));
      for (int k = 0; k < n; ++k) {
        const int u = candidates[k0 + static_cast<std::size_t>(k)];
        const std::size_t i = row + static_cast<std::size_t>(u);
        const Eigen::Vector3f p = origin + t[i] * (R * cam.Ray(u, v).normalized());
        const Eigen::Vector3f to = projector - p;
        tfar[k] = to.norm() * (1.0f - 1e-4f);
        dirs[k] = to / to.norm();
        orig[k] = p;
      }
      rc.Occluded16(orig, dirs, tfar, occluded, n);
      for (int k = 0; k < n; ++k)
        if (occluded[k]) hidden[row + static_cast<std::size_t>(candidates[k0 + static_cast<std::size_t>(k)])] = 1;
    }
  });
  return hidden;
}

core::PointCloud EmptyOrganized(int width, int height, const core::Pose& X_WS) {
  core::PointCloud c;
  c.width = width;
  c.height = height;
  c.X_WS = X_WS;
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  c.xyz.setConstant(3, static_cast<Eigen::Index>(n), kNaN);
  c.label.assign(n, core::kLabelNone);
  c.part.assign(n, 0);
  return c;
}

}  // namespace s2g::sim::detail
