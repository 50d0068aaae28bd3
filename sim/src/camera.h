#pragma once
// Building blocks shared by the camera-like sensor kinds (private to sim): pinhole intrinsics,
// per-pixel counter-based random numbers, correlated noise fields and the tiled ray cast.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/sim/raycaster.h"
#include "s2g/sim/sensor.h"

namespace s2g::sim::detail {

/// Pinhole intrinsics. Sensor frame S: z forward (optical axis), x right, y down.
struct Pinhole {
  int width = 640;
  int height = 480;
  double fx = 580.0, fy = 580.0;  ///< focal lengths, pixels
  double cx = 319.5, cy = 239.5;  ///< principal point, pixels
  double min_depth_m = 0.5;       ///< returns with depth z outside [min, max] are dropped
  double max_depth_m = 4.0;

  /// Binds the intrinsics and the depth limits.
  void Bind(Params& p) {
    BindIntrinsics(p);
    p.Add("min_depth_m", min_depth_m, "nearest depth with a return, metres");
    p.Add("max_depth_m", max_depth_m, "farthest depth with a return, metres");
  }
  /// Binds width, height, fx, fy, cx, cy (for kinds with range limits of their own).
  void BindIntrinsics(Params& p) {
    p.Add("width", width, "image columns");
    p.Add("height", height, "image rows");
    p.Add("fx", fx, "focal length along x, pixels");
    p.Add("fy", fy, "focal length along y, pixels");
    p.Add("cx", cx, "principal point x, pixels");
    p.Add("cy", cy, "principal point y, pixels");
  }
  core::Status Validate() const {
    if (width <= 0 || height <= 0 || width > 20000 || height > 20000)
      return core::Status::Fail("width and height must lie in [1, 20000], got " + std::to_string(width) + " x " +
                                std::to_string(height));
    if (!(fx > 0 && fy > 0)) return core::Status::Fail("fx and fy must be positive");
    if (!(min_depth_m > 0 && max_depth_m > min_depth_m))
      return core::Status::Fail("need 0 < min_depth_m < max_depth_m");
    return core::Status::Ok();
  }
  /// The ray through (u, v) with z = 1, sensor frame.
  Eigen::Vector3f Ray(double u, double v) const {
    return Eigen::Vector3f(static_cast<float>((u - cx) / fx), static_cast<float>((v - cy) / fy), 1.0f);
  }
  std::size_t pixels() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
};

/// Counter-based random numbers: the value for (seed, stream, index) is a hash, so any pixel's noise
/// can be drawn in any order on any thread with the same result.
inline std::uint64_t Hash64(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL ^ (stream + 1) * 0xD1B54A32D192ED03ULL ^ index * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  z = (z ^ (z >> 29)) * 0xBF58476D1CE4E5B9ULL;
  return z ^ (z >> 32);
}
/// Uniform in [0, 1).
inline float Uniform01(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return static_cast<float>(Hash64(seed, stream, index) >> 40) * 0x1.0p-24f;
}
/// The standard normal quantile at p in (0, 1), by Wichura's algorithm AS 241 (PPND7, Applied
/// Statistics 37, 1988; |error| < 5e-7): a rational function in the central 85%, one log and one
/// sqrt in the tails.
inline double NormalQuantile(double p) {
  const double q = p - 0.5;
  if (std::abs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    return q * (((59.109374720 * r + 159.29113202) * r + 50.434271938) * r + 3.3871327179) /
           (((67.187563600 * r + 78.757757664) * r + 17.895169469) * r + 1.0);
  }
  double r = std::sqrt(-std::log(q < 0 ? p : 1.0 - p));
  double x;
  if (r <= 5.0) {
    r -= 1.6;
    x = (((0.17023821103 * r + 1.3067284816) * r + 2.7568153900) * r + 1.4234372777) /
        ((0.12021132975 * r + 0.73700164250) * r + 1.0);
  } else {
    r -= 5.0;
    x = (((0.017337203997 * r + 0.42868294337) * r + 3.0812263860) * r + 6.6579051150) /
        ((0.012258202635 * r + 0.24197894225) * r + 1.0);
  }
  return q < 0 ? -x : x;
}
/// Standard normal by inversion (NormalQuantile) of a 24-bit uniform from one hash. Several times
/// cheaper than a polar-method normal, and order-independent like Uniform01.
inline float FastNormal(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return static_cast<float>(NormalQuantile((static_cast<double>(Hash64(seed, stream, index) >> 40) + 0.5) * 0x1.0p-24));
}
/// The normal quantiles of the 65536 16-bit uniforms: entry k is NormalQuantile((k + 0.5) / 65536).
/// Four normals from one Hash64 at one table load each: a normal discretised to 65536 equiprobable
/// levels, truncated at +-4.32 sigma (the quantile of 0.5 / 65536), its variance 1 - 2e-5. For the
/// per-pixel draws of the 300k-pixel camera frames, where a hash and a rational per draw would cost
/// more than the ray. Built once, on first use.
const float* Normal16Table();
/// The k-th 16-bit field (k in 0..3) of a hash.
inline std::uint32_t Bits16(std::uint64_t h, int k) { return static_cast<std::uint32_t>(h >> (16 * k)) & 0xFFFFu; }

/// A width x height field of unit-variance Gaussian-like noise shared over a K x K window, K = 2
/// radius_px + 1: white noise averaged over the window centred on each pixel, as the error of a
/// window-matching depth sensor is shared by the windows that overlap. Its correlation between
/// pixels (du, dv) apart is (1 - |du|/K)(1 - |dv|/K) for |du|, |dv| < K, 0 beyond. radius 0 gives
/// white noise. Deterministic for a seed and stream, whatever the thread count.
std::vector<float> CorrelatedField(int width, int height, int radius_px, std::uint64_t seed, std::uint64_t stream);

/// One 16-ray packet of camera pixels and what its rays hit: entries k < n are pixels (u[k], v[k]).
struct PixelPacket {
  int n = 0;
  int u[SceneRaycaster::kPacket], v[SceneRaycaster::kPacket];
  Eigen::Vector3f dir_S[SceneRaycaster::kPacket], dir_W[SceneRaycaster::kPacket];  ///< unit rays
  SceneRaycaster::Hit hit[SceneRaycaster::kPacket];
};

/// Casts one ray per pixel centre, in 4x4 tiles of 16-ray coherent packets, tile rows in parallel,
/// and calls visit(packet) for every packet.
template <class Visit>
void CastPixelPackets(const SceneRaycaster& rc, const Pinhole& cam, const core::Pose& X_WS, Visit&& visit) {
  const Eigen::Matrix3f R = X_WS.linear().cast<float>();
  const Eigen::Vector3f origin = X_WS.translation().cast<float>();
  constexpr int kTile = 4;
  const int tiles_x = (cam.width + kTile - 1) / kTile, tiles_y = (cam.height + kTile - 1) / kTile;
  tbb::parallel_for(0, tiles_y, [&](int ty) {
    PixelPacket p;
    for (int tx = 0; tx < tiles_x; ++tx) {
      p.n = 0;
      for (int dv = 0; dv < kTile; ++dv)
        for (int du = 0; du < kTile; ++du) {
          const int u = tx * kTile + du, v = ty * kTile + dv;
          if (u >= cam.width || v >= cam.height) continue;
          p.u[p.n] = u, p.v[p.n] = v;
          p.dir_S[p.n] = cam.Ray(u, v).normalized();
          p.dir_W[p.n] = R * p.dir_S[p.n];
          ++p.n;
        }
      rc.Cast16(origin, p.dir_W, p.hit, p.n, true);
      visit(static_cast<const PixelPacket&>(p));
    }
  });
}

/// As CastPixelPackets, calling visit(u, v, dir_S (unit), dir_W (unit), hit) for every pixel.
template <class Visit>
void CastPixels(const SceneRaycaster& rc, const Pinhole& cam, const core::Pose& X_WS, Visit&& visit) {
  CastPixelPackets(rc, cam, X_WS, [&](const PixelPacket& p) {
    for (int k = 0; k < p.n; ++k) visit(p.u[k], p.v[k], p.dir_S[k], p.dir_W[k], p.hit[k]);
  });
}

/// Probability that rises linearly from 0 at `start` to 1 at `end` (0 when end <= start and x < end).
inline double Ramp(double x, double start, double end) {
  if (x <= start) return 0.0;
  if (x >= end) return 1.0;
  return (x - start) / (end - start);
}

/// Which pixels' surface points (hit distance t along the unit pixel ray, inf for none) are hidden
/// from a second viewpoint at +baseline_m along the camera's x axis (a projector, or the right camera
/// of a stereo pair): 1 where a surface blocks the segment from the point to it. Exact shadow rays
/// (rtcOccluded16) are cast only for the pixels that a row scan of the disparities marks as possibly
/// hidden. `disparity`, when given, holds fx baseline / z of each pixel with a hit (saves computing it).
std::vector<std::uint8_t> HiddenFrom(const SceneRaycaster& rc, const Pinhole& cam, const core::Pose& X_WS,
                                     double baseline_m, const std::vector<float>& t,
                                     const std::vector<float>* disparity = nullptr);

/// acos(x) for x in [0, 1] to within 6.7e-5 rad (Abramowitz & Stegun 4.4.45): enough for incidence
/// angles in noise models, several times cheaper than std::acos.
inline float FastAcos(float x) {
  return std::sqrt(1.0f - x) * (1.5707288f + x * (-0.2121144f + x * (0.0742610f - 0.0187293f * x)));
}
/// Largest argument of RoundPositive.
constexpr float kRoundMax = 2e9f;
/// round(x) for 0 <= x <= kRoundMax, without the library call (half-way cases round up); written
/// so that the compiler can vectorise it (a 32-bit conversion).
inline float RoundPositive(float x) { return static_cast<float>(static_cast<std::int32_t>(x + 0.5f)); }
/// min and max as plain selects, which the compiler vectorises (std::min returns a reference).
inline float Min(float a, float b) { return a < b ? a : b; }
inline float Max(float a, float b) { return a > b ? a : b; }

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// An empty organized cloud (all NaN, label 0, part 0) of the camera's size at X_WS.
core::PointCloud EmptyOrganized(int width, int height, const core::Pose& X_WS);

}  // namespace s2g::sim::detail
