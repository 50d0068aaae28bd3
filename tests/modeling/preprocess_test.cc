#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <random>

#include "s2g/core/rng.h"
#include "s2g/modeling/normals.h"
#include "s2g/modeling/preprocess.h"

namespace s2g::modeling {
namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
std::vector<int> All(Eigen::Index n) {
  std::vector<int> idx(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
  return idx;
}

// A height field z = f(x, y) sampled on a jittered grid (spacing 2 mm, 6 cm square), seen from above.
struct Patch {
  Eigen::Matrix3Xd p, n;  // points on the surface and its unit normals (facing +z)
};
template <class F, class G>
Patch SamplePatch(F f, G grad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.0005, 0.0005);
  const int m = 31;
  Patch s;
  s.p.resize(3, m * m);
  s.n.resize(3, m * m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double x = -0.03 + 0.002 * i + jitter(rng), y = -0.03 + 0.002 * j + jitter(rng);
      const Eigen::Vector2d g = grad(x, y);
      s.p.col(i * m + j) << x, y, f(x, y);
      s.n.col(i * m + j) = Eigen::Vector3d(-g.x(), -g.y(), 1).normalized();
    }
  return s;
}
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * 180 / M_PI;
}

// On a cubic height field without noise, the 3rd-order MLS keeps every point on the surface (within
// 0.5 um: the tangent frame is tilted, so the field is not exactly a cubic in it) and, with the cubic's
// slopes, the surface's normals (0.012 deg); the quadratic's slopes (the default) are off by 0.33 deg
// there and the tangent plane's projection by 0.24 mm.
TEST(modeling_Mls, ThirdOrderIsExactOnACubicSurface) {
  auto f = [](double x, double y) { return 3 * x * x * y - 40 * x * y * y + 5 * x * x + 80 * x * x * x; };
  auto grad = [](double x, double y) {
    return Eigen::Vector2d(6 * x * y - 40 * y * y + 10 * x + 240 * x * x, 3 * x * x - 80 * x * y);
  };
  const Patch s = SamplePatch(f, grad, 1);
  const Eigen::Vector3d eye(0, 0, 1);
  CleanOptions o;
  o.outlier_std_mul = 1e9;  // keep every point
  o.mls_neighbours = 40;
  for (int order : {3, 1}) {
    o.mls_order = order;
    o.mls_normal_order = order;
    const Cleaned c = CleanPoints(s.p, All(s.p.cols()), eye, o);
    ASSERT_EQ(c.kept.size(), static_cast<std::size_t>(s.p.cols()));
    double worst_dz = 0, worst_deg = 0;
    for (Eigen::Index i = 0; i < s.p.cols(); ++i) {
      const Eigen::Vector3d q = c.points.p.col(i);
      worst_dz = std::max(worst_dz, std::abs(q.z() - f(q.x(), q.y())));
      const Eigen::Vector2d g = grad(q.x(), q.y());
      worst_deg = std::max(worst_deg, AngleDeg(c.points.n.col(i), Eigen::Vector3d(-g.x(), -g.y(), 1)));
      EXPECT_GT(c.points.n(2, i), 0) << "normals face the viewpoint";
    }
    std::cout << "order " << order << ": worst height error " << worst_dz * 1e6 << " um, normal " << worst_deg << " deg\n";
    if (order == 3) {
      EXPECT_LT(worst_dz, 1e-6);
      EXPECT_LT(worst_deg, 0.025);
    } else {
      EXPECT_GT(worst_dz, 1.5e-4);
      EXPECT_GT(worst_deg, 4.0);
    }
  }
}

// On a noisy sphere (r = 5 cm, 1 mm noise along the normal), MLS moves the points towards the surface
// and its normals are closer to the true ones than PCA's on the same neighbourhoods.
TEST(modeling_Mls, SmoothsANoisySphereAndItsNormals) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.001);
  const double r = 0.05;
  Eigen::Matrix3Xd p(3, 0), truth(3, 0);
  std::vector<Eigen::Vector3d> pts, dirs;
  for (double th = 0.02; th < M_PI / 2.5; th += 0.0022 / r)  // the cap facing the viewpoint (+z)
    for (double ph = 0; ph < 2 * M_PI; ph += 0.002 / (r * std::sin(th))) {
      const Eigen::Vector3d d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      dirs.push_back(d);
      pts.push_back((r + noise(rng)) * d);
    }
  p.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) p.col(static_cast<Eigen::Index>(i)) = pts[i];
  const Eigen::Vector3d eye(0, 0, 1);
  const auto idx = All(p.cols());
  CleanOptions o;
  o.outlier_std_mul = 1e9;
  o.mls_neighbours = 100;
  const Cleaned c = CleanPoints(p, idx, eye, o);
  const Eigen::Matrix3Xd pca = EstimateNormals(p, idx, 100, eye);
  std::vector<double> before, after, pca_deg, mls_deg;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const Eigen::Vector3d d = dirs[static_cast<std::size_t>(i)];
    if (d.z() < std::cos(M_PI / 3)) continue;  // away from the rim, where neighbourhoods are one-sided
    before.push_back(std::abs(p.col(i).norm() - r));
    after.push_back(std::abs(c.points.p.col(i).norm() - r));
    pca_deg.push_back(AngleDeg(pca.col(i), d));
    mls_deg.push_back(AngleDeg(c.points.n.col(i), d));
  }
  std::cout << "median |distance to the sphere| " << Median(before) * 1e3 << " -> " << Median(after) * 1e3
            << " mm; median normal error PCA " << Median(pca_deg) << " deg, MLS " << Median(mls_deg) << " deg\n";
  // Measured: 0.67 -> 0.13 mm; 1.11 deg against PCA's 1.10.
  EXPECT_LT(Median(after), 0.25 * Median(before));
  EXPECT_LT(Median(mls_deg), 1.03 * Median(pca_deg));
}

// Why the normals come from the quadratic: on the same noisy sphere a cubic's slopes are about three
// times noisier (median normal error at 100 neighbours 3.3 deg against 1.1; at 400, 0.81 against 0.34),
// while both project the points equally well.
TEST(modeling_Mls, NormalsOfTheQuadraticBeatTheCubicsUnderNoise) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.001);
  const double r = 0.05;
  std::vector<Eigen::Vector3d> pts, dirs;
  for (double th = 0.02; th < M_PI / 2.5; th += 0.0022 / r)
    for (double ph = 0; ph < 2 * M_PI; ph += 0.002 / (r * std::sin(th))) {
      const Eigen::Vector3d d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      dirs.push_back(d);
      pts.push_back((r + noise(rng)) * d);
    }
  Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) p.col(static_cast<Eigen::Index>(i)) = pts[i];
  for (const int k : {100, 400}) {
    std::array<double, 2> deg{}, pos{};
    for (const int normal_order : {2, 3}) {
      CleanOptions o;
      o.outlier_std_mul = 1e9;
      o.mls_neighbours = k;
      o.mls_normal_order = normal_order;
      const Cleaned c = CleanPoints(p, All(p.cols()), Eigen::Vector3d(0, 0, 1), o);
      std::vector<double> e, d;
      for (Eigen::Index i = 0; i < p.cols(); ++i) {
        if (dirs[static_cast<std::size_t>(i)].z() < 0.5) continue;
        e.push_back(AngleDeg(c.points.n.col(i), dirs[static_cast<std::size_t>(i)]));
        d.push_back(std::abs(c.points.p.col(i).norm() - r));
      }
      deg[static_cast<std::size_t>(normal_order - 2)] = Median(e);
      pos[static_cast<std::size_t>(normal_order - 2)] = Median(d);
    }
    std::cout << k << " neighbours: normal error quadratic " << deg[0] << " deg, cubic " << deg[1] << " deg\n";
    EXPECT_GT(deg[1], 2.0 * deg[0]);
    EXPECT_DOUBLE_EQ(pos[0], pos[1]);  // the projection is the cubic's either way
  }
}

// Statistical outliers: points scattered 3-8 cm above a plane patch (2 mm spacing) are removed, the
// patch kept.
TEST(modeling_Outliers, SparsePointsAroundAPatchAreRemoved) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const int m = 51, scattered = 30;
  Eigen::Matrix3Xd p(3, m * m + scattered);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) p.col(i * m + j) << -0.05 + 0.002 * i, -0.05 + 0.002 * j, 0;
  for (int s = 0; s < scattered; ++s) p.col(m * m + s) << u(rng), u(rng), 0.03 + std::abs(u(rng));
  CleanOptions o;
  o.mls = false;
  const Cleaned c = CleanPoints(p, All(p.cols()), Eigen::Vector3d(0, 0, 1), o);
  std::size_t plane_kept = 0, scattered_kept = 0;
  for (int k : c.kept) (k < m * m ? plane_kept : scattered_kept) += 1;
  std::cout << "kept " << plane_kept << " of " << m * m << " on the patch, " << scattered_kept << " of " << scattered
            << " scattered; limit " << c.outlier_distance_m * 1e3 << " mm\n";
  EXPECT_EQ(plane_kept, static_cast<std::size_t>(m * m));
  EXPECT_EQ(scattered_kept, 0u);
  ASSERT_EQ(c.removed.size(), static_cast<std::size_t>(scattered));
  for (int near : c.removed_near) EXPECT_LT(near, m * m);  // each beside a kept patch point
}

// Veiling points: a near plane (z = 1 m) over the left half of an organized image and a far one
// (z = 2 m) over the right, with one column between them interpolated along the rays: that column is
// removed, and nothing on either plane, the near plane's silhouette column included.
TEST(modeling_JumpEdges, VeilBetweenTwoSurfacesIsRemovedTheSilhouetteKept) {
  core::PointCloud scan;
  scan.width = 40;
  scan.height = 30;
  scan.xyz.resize(3, scan.width * scan.height);
  const int veil_col = 20;
  for (int r = 0; r < scan.height; ++r)
    for (int c = 0; c < scan.width; ++c) {
      const Eigen::Vector3d ray = Eigen::Vector3d((c - 19.5) / 500.0, (r - 14.5) / 500.0, 1.0);
      const double z = c < veil_col ? 1.0 : c == veil_col ? 1.5 : 2.0;
      scan.xyz.col(r * scan.width + c) = (z * ray).cast<float>();
    }
  scan.xyz.col(5).setConstant(std::numeric_limits<float>::quiet_NaN());  // a missing return changes nothing
  const std::vector<bool> veil = JumpEdgePoints(scan, 10.0);
  ASSERT_EQ(veil.size(), scan.size());
  for (int r = 0; r < scan.height; ++r)
    for (int c = 0; c < scan.width; ++c)
      EXPECT_EQ(veil[static_cast<std::size_t>(r * scan.width + c)], c == veil_col) << "row " << r << " column " << c;
  EXPECT_TRUE(JumpEdgePoints(core::PointCloud::Unorganized(10), 10.0).empty());
}

TEST(modeling_Mls, InvalidOptionsAreRefused) {
  CleanOptions o;
  o.mls_order = 4;
  EXPECT_THROW(CleanPoints(Eigen::Matrix3Xd::Zero(3, 5), All(5), Eigen::Vector3d::Zero(), o), core::Error);
  o = CleanOptions{};
  o.outlier_neighbours = 1;
  EXPECT_THROW(CleanPoints(Eigen::Matrix3Xd::Zero(3, 5), All(5), Eigen::Vector3d::Zero(), o), core::Error);
  const Cleaned two = CleanPoints(Eigen::Matrix3Xd::Zero(3, 2), All(2), Eigen::Vector3d::Zero(), CleanOptions{});
  EXPECT_EQ(two.kept.size(), 2u);
  EXPECT_FALSE(std::isfinite(two.points.n(0, 0)));
}

}  // namespace
}  // namespace s2g::modeling
