// The Radius-based Surface Descriptor on surfaces of known radius (sphere, cylinder, plane), with
// exact normals and with normals from EstimateNormals, and beside PCL 1.13's RSDEstimation on the
// same points and normals.
#include <gtest/gtest.h>
#include <pcl/features/rsd.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <numeric>
#include <string>

#include "error_of.h"
#include "s2g/core/rng.h"
#include "s2g/modeling/normals.h"
#include "s2g/modeling/rsd.h"

namespace s2g::modeling {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Sample points with their exact normals, in a pose off the grid's axes.
struct Samples {
  Eigen::Matrix3Xd P, N;
  std::vector<int> interior;  // points whose whole neighbourhood lies on the surface
  std::vector<int> all() const {
    std::vector<int> idx(static_cast<std::size_t>(P.cols()));
    std::iota(idx.begin(), idx.end(), 0);
    return idx;
  }
};
const Eigen::Isometry3d kPose = [] {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.31, -0.17, 0.82);
  return X;
}();
void Place(Samples& s) {
  s.P = kPose * s.P;
  s.N = kPose.linear() * s.N;
}

/// An even (Fibonacci) sampling of a sphere of radius R at about `spacing` between neighbours.
Samples Sphere(double R, double spacing) {
  const auto n = static_cast<Eigen::Index>(4 * M_PI * R * R / (spacing * spacing));
  Samples s;
  s.P.resize(3, n), s.N.resize(3, n);
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double z = 1 - 2 * (static_cast<double>(i) + 0.5) / static_cast<double>(n), rho = std::sqrt(1 - z * z);
    const double phi = golden * static_cast<double>(i);
    s.N.col(i) = Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z);
    s.P.col(i) = R * s.N.col(i);
    s.interior.push_back(static_cast<int>(i));
  }
  Place(s);
  return s;
}

/// A grid on the side of a cylinder of radius R and the given height, about `spacing` apart; the
/// interior lies a neighbourhood radius from both ends.
Samples Cylinder(double R, double height, double spacing, double radius_m) {
  const int around = static_cast<int>(std::round(2 * M_PI * R / spacing)), along = static_cast<int>(height / spacing);
  Samples s;
  s.P.resize(3, around * along), s.N.resize(3, around * along);
  for (int a = 0; a < along; ++a)
    for (int k = 0; k < around; ++k) {
      const int i = a * around + k;
      const double t = 2 * M_PI * k / around, z = a * spacing;
      s.N.col(i) = Eigen::Vector3d(std::cos(t), std::sin(t), 0);
      s.P.col(i) = R * s.N.col(i) + Eigen::Vector3d(0, 0, z);
      if (z > radius_m && z < height - radius_m) s.interior.push_back(i);
    }
  Place(s);
  return s;
}

/// A square grid of the given side, `spacing` apart.
Samples Plane(double side, double spacing) {
  const int m = static_cast<int>(side / spacing);
  Samples s;
  s.P.resize(3, m * m), s.N.resize(3, m * m);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      s.P.col(a * m + b) = Eigen::Vector3d(a * spacing, b * spacing, 0);
      s.N.col(a * m + b) = Eigen::Vector3d::UnitZ();
      s.interior.push_back(a * m + b);
    }
  Place(s);
  return s;
}

/// The samples with isotropic Gaussian noise of sigma (metres) on the points (normals unchanged).
Samples Noisy(Samples s, double sigma, std::uint64_t seed) {
  core::Rng rng(seed);
  for (Eigen::Index i = 0; i < s.P.cols(); ++i)
    for (int r = 0; r < 3; ++r) s.P(r, i) += rng.Normal(0, sigma);
  return s;
}

/// Normals from the 30 nearest (as the pipeline estimates them), seen from far outside.
Eigen::Matrix3Xd Estimated(const Samples& s) {
  return EstimateNormals(s.P, s.all(), 30, kPose * Eigen::Vector3d(0.5, 0.7, 3.0));
}

double Median(const Eigen::VectorXd& v, const std::vector<int>& at) {
  std::vector<double> x;
  for (int i : at)
    if (std::isfinite(v[i])) x.push_back(v[i]);
  if (x.empty()) return kNaN;
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
  return x[x.size() / 2];
}
double ShareAt(const Eigen::VectorXd& v, const std::vector<int>& at, double value) {
  double n = 0;
  for (int i : at) n += v[i] == value;
  return n / static_cast<double>(at.size());
}

struct Medians {
  double r_min, r_max;
};
Medians MediansOf(const Rsd& rsd, const std::vector<int>& at) { return {Median(rsd.r_min, at), Median(rsd.r_max, at)}; }
void Print(const char* what, const char* who, const Medians& m) {
  std::cout << what << ", " << who << ": median r_min " << m.r_min << " m, r_max " << m.r_max << " m\n";
}

const RsdOptions kOptions;  // radius 3 cm, 5 intervals, cap 0.2 m
constexpr double kSpacing = 0.0015;  // 1.5 mm between samples: about 1200 neighbours within 3 cm

/// What the paper's regression d = r alpha gives on a circle of radius R (eq. 2 exactly:
/// d = 2 R sin(alpha / 2)) when each interval's extreme lies at the distance d_k: the Taylor
/// remainder of eq. 3 biases it below R.
double PaperRegression(double R, const std::vector<double>& d) {
  double aa = 0, ad = 0;
  for (double dk : d) {
    const double alpha = 2 * std::asin(dk / (2 * R));
    aa += alpha * alpha, ad += alpha * dk;
  }
  return ad / aa;
}
/// The intervals' far ends (where a sphere's or cylinder's largest angle lies: r_min) and near ends
/// (the sphere's smallest angle: r_max; the first interval's near end, d = 0, has alpha = 0).
std::vector<double> FarEnds(const RsdOptions& o) {
  std::vector<double> d;
  for (int k = 1; k <= o.distance_bins; ++k) d.push_back(k * o.radius_m / o.distance_bins);
  return d;
}
std::vector<double> NearEnds(const RsdOptions& o) {
  std::vector<double> d = FarEnds(o);
  d.pop_back();
  return d;
}

TEST(modeling_rsd, SphereWithExactNormals) {
  const double R = 0.05;
  const Samples s = Sphere(R, kSpacing);
  const Medians m = MediansOf(EstimateRsd(s.P, s.all(), s.N, kOptions), s.interior);
  Print("sphere 5 cm, exact normals", "ours", m);
  const double low = PaperRegression(R, FarEnds(kOptions)), high = PaperRegression(R, NearEnds(kOptions));
  std::cout << "  the paper's regression on exact samples: r_min " << low << ", r_max " << high << " (off by "
            << m.r_min - low << ", " << m.r_max - high << ")\n";
  // Measured off by 1.2e-8 and 5.8e-7 m: the samples' extremes lie just inside the intervals.
  EXPECT_NEAR(m.r_min, low, 2.5e-8);
  EXPECT_NEAR(m.r_max, high, 1e-6);
  // The Taylor remainder: 1.1% and 0.7% below R.
  EXPECT_NEAR(m.r_min, R, 0.012 * R);
  EXPECT_NEAR(m.r_max, R, 0.008 * R);
}

TEST(modeling_rsd, CylinderWithExactNormals) {
  const double R = 0.04;
  const Samples s = Cylinder(R, 0.2, kSpacing, kOptions.radius_m);
  const Rsd rsd = EstimateRsd(s.P, s.all(), s.N, kOptions);
  const Medians m = MediansOf(rsd, s.interior);
  Print("cylinder 4 cm, exact normals", "ours", m);
  const double low = PaperRegression(R, FarEnds(kOptions));
  std::cout << "  the paper's regression on exact samples: r_min " << low << " (off by " << m.r_min - low << "); r_max at the cap for "
            << ShareAt(rsd.r_max, s.interior, kOptions.plane_radius_m) << " of the points\n";
  // Measured off by 3.6e-5 m: on the 1.5 mm grid the farthest point around the circle in an
  // interval lies up to a spacing inside it. The Taylor remainder: 1.7% below R.
  EXPECT_NEAR(m.r_min, low, 6e-5);
  EXPECT_NEAR(m.r_min, R, 0.02 * R);
  // Along the axis the normals are parallel: an infinite radius, capped.
  EXPECT_EQ(ShareAt(rsd.r_max, s.interior, kOptions.plane_radius_m), 1.0);
}

TEST(modeling_rsd, PlaneIsCapped) {
  const Samples s = Plane(0.2, 0.002);
  const Rsd rsd = EstimateRsd(s.P, s.all(), s.N, kOptions);
  EXPECT_EQ(ShareAt(rsd.r_min, s.all(), kOptions.plane_radius_m), 1.0);
  EXPECT_EQ(ShareAt(rsd.r_max, s.all(), kOptions.plane_radius_m), 1.0);
}

TEST(modeling_rsd, IgnoresNormalOrientationAndPointOrder) {
  const Samples s = Cylinder(0.04, 0.1, 0.002, kOptions.radius_m);
  const Rsd rsd = EstimateRsd(s.P, s.all(), s.N, kOptions);
  // Flip a random half of the normals and shuffle the points: the same radii, point for point. (Equal
  // angles at different distances are frequent on this grid; which one counts must not depend on
  // the order.)
  core::Rng rng(7);
  Eigen::Matrix3Xd flipped = s.N;
  for (Eigen::Index i = 0; i < flipped.cols(); ++i)
    if (rng.Uniform() < 0.5) flipped.col(i) = -flipped.col(i);
  std::vector<int> idx = s.all();
  for (std::size_t i = idx.size() - 1; i > 0; --i) std::swap(idx[i], idx[rng.UniformInt(i + 1)]);
  Eigen::Matrix3Xd shuffled(3, flipped.cols());
  for (std::size_t k = 0; k < idx.size(); ++k) shuffled.col(static_cast<Eigen::Index>(k)) = flipped.col(idx[k]);
  const Rsd other = EstimateRsd(s.P, idx, shuffled, kOptions);
  std::size_t same = 0;
  for (std::size_t k = 0; k < idx.size(); ++k)
    same += other.r_min[static_cast<Eigen::Index>(k)] == rsd.r_min[idx[k]] &&
            other.r_max[static_cast<Eigen::Index>(k)] == rsd.r_max[idx[k]];
  EXPECT_EQ(same, idx.size());
}

/// Sphere (5 cm), cylinder (4 cm) and plane with normals from EstimateNormals (30 nearest) on samples
/// with Gaussian noise of sigma: the medians, and the shares at the cap.
struct WithEstimated {
  Medians sphere, cylinder, plane;
  double cylinder_r_max_capped, plane_r_min_capped, plane_r_max_capped;
};
WithEstimated EstimatedNormalsOn(double sigma) {
  WithEstimated w;
  const Samples sphere = Noisy(Sphere(0.05, kSpacing), sigma, 1);
  w.sphere = MediansOf(EstimateRsd(sphere.P, sphere.all(), Estimated(sphere), kOptions), sphere.interior);
  const Samples cylinder = Noisy(Cylinder(0.04, 0.2, kSpacing, kOptions.radius_m), sigma, 2);
  const Rsd rc = EstimateRsd(cylinder.P, cylinder.all(), Estimated(cylinder), kOptions);
  w.cylinder = MediansOf(rc, cylinder.interior);
  w.cylinder_r_max_capped = ShareAt(rc.r_max, cylinder.interior, kOptions.plane_radius_m);
  const Samples plane = Noisy(Plane(0.2, 0.002), sigma, 3);
  const Rsd rp = EstimateRsd(plane.P, plane.all(), Estimated(plane), kOptions);
  w.plane = MediansOf(rp, plane.all());
  w.plane_r_min_capped = ShareAt(rp.r_min, plane.all(), kOptions.plane_radius_m);
  w.plane_r_max_capped = ShareAt(rp.r_max, plane.all(), kOptions.plane_radius_m);
  const std::string noise = sigma > 0 ? ", noise " + std::to_string(sigma * 1000).substr(0, 3) + " mm" : "";
  Print(("sphere 5 cm" + noise).c_str(), "estimated normals", w.sphere);
  Print(("cylinder 4 cm" + noise).c_str(), "estimated normals", w.cylinder);
  Print(("plane" + noise).c_str(), "estimated normals", w.plane);
  std::cout << "  at the cap: cylinder r_max " << w.cylinder_r_max_capped << ", plane r_min " << w.plane_r_min_capped
            << ", r_max " << w.plane_r_max_capped << "\n";
  return w;
}

TEST(modeling_rsd, WithEstimatedNormals) {
  // Measured: sphere 48.79 / 50.27 mm, cylinder 39.02 mm (r_max capped at 99.8% of the points), the
  // plane capped everywhere. PCA normals smooth over their 30 neighbours, which adds angle noise.
  const WithEstimated w = EstimatedNormalsOn(0);
  EXPECT_NEAR(w.sphere.r_min, 0.05, 0.0018);
  EXPECT_NEAR(w.sphere.r_max, 0.05, 0.0004);
  EXPECT_NEAR(w.cylinder.r_min, 0.04, 0.0015);
  EXPECT_GT(w.cylinder_r_max_capped, 0.997);
  EXPECT_EQ(w.plane_r_min_capped, 1.0);
  EXPECT_EQ(w.plane_r_max_capped, 1.0);
}

TEST(modeling_rsd, WithEstimatedNormalsOnNoisySamples) {
  // 0.5 mm of noise turns normals by a few degrees, which inflates each interval's largest angle
  // and shrinks its smallest. Measured: sphere 38.3 / 69.7 mm, cylinder 34.2 mm (r_max capped at
  // 99.9%), the plane's r_min 0.14 m (capped at 1% of the points), its r_max capped at 99.99%. The
  // paper smooths with MLS before the RSD for this reason.
  const WithEstimated w = EstimatedNormalsOn(0.0005);
  EXPECT_LT(w.sphere.r_min, 0.05);
  EXPECT_NEAR(w.sphere.r_min, 0.05, 0.0175);
  EXPECT_GT(w.sphere.r_max, 0.05);
  EXPECT_NEAR(w.sphere.r_max, 0.05, 0.03);
  EXPECT_LT(w.cylinder.r_min, 0.04);
  EXPECT_NEAR(w.cylinder.r_min, 0.04, 0.009);
  EXPECT_GT(w.cylinder_r_max_capped, 0.9985);
  EXPECT_GT(w.plane.r_min, kOptions.plane_radius_m - 0.089);
  EXPECT_GT(w.plane_r_max_capped, 0.9998);
}

/// PCL 1.13's RSDEstimation on the same points and normals (radius search on a k-d tree): the
/// medians over the interior, and its output.
Medians Pcl(const Samples& s, const Eigen::Matrix3Xd& normals, const RsdOptions& o,
            pcl::PointCloud<pcl::PrincipalRadiiRSD>& out) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr cloud_normals(new pcl::PointCloud<pcl::Normal>);
  for (Eigen::Index i = 0; i < s.P.cols(); ++i) {
    const Eigen::Vector3f p = s.P.col(i).cast<float>(), n = normals.col(i).cast<float>();
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    cloud_normals->push_back(pcl::Normal(n.x(), n.y(), n.z()));
  }
  pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> rsd;
  rsd.setInputCloud(cloud);
  rsd.setInputNormals(cloud_normals);
  rsd.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  rsd.setRadiusSearch(o.radius_m);
  rsd.setNrSubdivisions(o.distance_bins);
  rsd.setPlaneRadius(o.plane_radius_m);
  rsd.compute(out);
  Eigen::VectorXd r_min(s.P.cols()), r_max(s.P.cols());
  for (Eigen::Index i = 0; i < s.P.cols(); ++i)
    r_min[i] = out[static_cast<std::size_t>(i)].r_min, r_max[i] = out[static_cast<std::size_t>(i)].r_max;
  return {Median(r_min, s.interior), Median(r_max, s.interior)};
}

/// PCL's radius on a circle of radius R: the extreme angle at distance ends[k] (as in
/// PaperRegression) paired with its interval's centre, ends[k] + to_centre, times PCL's factor.
double PclModel(double R, const std::vector<double>& ends, double to_centre, double factor) {
  double aa = 0, ad = 0;
  for (double dk : ends) {
    const double alpha = 2 * std::asin(dk / (2 * R));
    aa += alpha * alpha, ad += alpha * (dk + to_centre);
  }
  return factor * ad / aa;
}

double Err(double r, double R) { return std::abs(r - R); }

// PCL 1.13's computeRSD (pcl/features/impl/rsd.hpp) pairs each interval's extreme angle with the
// interval's centre, which lies below the largest angle's distance and above the smallest one's, and
// then applies "a small correction of the systematic error": min_radius * 1.1, max_radius * 0.9. But
// its min_radius is the line through the *smallest* angles (the larger radius) and max_radius the one
// through the largest, so the factors widen the bias instead of closing it: on the exact sphere PCL
// gives r_min 0.9 * 42.8 mm and r_max 1.1 * 57.6 mm (the right way round: 47.1 and 51.9 mm). Its
// plane radius is honoured (the cap is applied before the factors), so a plane comes out at
// r_min = 0.9 cap and r_max = 1.1 cap, neither the cap. The plane-radius fix the changelog lists
// (#4852, in Debian's 1.13.0 changelog; issue #2140) is GRSDEstimation's: it did not pass its
// plane radius to the RSDEstimation inside it; RSDEstimation's setPlaneRadius works in 1.13.
TEST(modeling_rsd, BesidePclRsdEstimation) {
  constexpr double kCoarser = 0.002;  // PCL's radius search is slow with a thousand neighbours
  for (bool estimated : {false, true}) {
    const std::string normals = estimated ? "estimated normals" : "exact normals";
    pcl::PointCloud<pcl::PrincipalRadiiRSD> out;
    const double Rs = 0.05, Rc = 0.04;
    const Samples sphere = Sphere(Rs, kCoarser);
    const Eigen::Matrix3Xd ns = estimated ? Estimated(sphere) : sphere.N;
    const Medians ours_s = MediansOf(EstimateRsd(sphere.P, sphere.all(), ns, kOptions), sphere.interior);
    const Medians pcl_s = Pcl(sphere, ns, kOptions, out);
    Print(("sphere 5 cm, " + normals).c_str(), "ours", ours_s);
    Print(("sphere 5 cm, " + normals).c_str(), "PCL ", pcl_s);
    const Samples cylinder = Cylinder(Rc, 0.2, kCoarser, kOptions.radius_m);
    const Eigen::Matrix3Xd nc = estimated ? Estimated(cylinder) : cylinder.N;
    const Medians ours_c = MediansOf(EstimateRsd(cylinder.P, cylinder.all(), nc, kOptions), cylinder.interior);
    const Medians pcl_c = Pcl(cylinder, nc, kOptions, out);
    Print(("cylinder 4 cm, " + normals).c_str(), "ours", ours_c);
    Print(("cylinder 4 cm, " + normals).c_str(), "PCL ", pcl_c);
    EXPECT_LT(Err(ours_s.r_min, Rs), Err(pcl_s.r_min, Rs)) << normals;
    EXPECT_LT(Err(ours_s.r_max, Rs), Err(pcl_s.r_max, Rs)) << normals;
    EXPECT_LT(Err(ours_c.r_min, Rc), Err(pcl_c.r_min, Rc)) << normals;
    EXPECT_EQ(ours_c.r_max, kOptions.plane_radius_m) << normals;
    EXPECT_FLOAT_EQ(static_cast<float>(pcl_c.r_max), 1.1f * static_cast<float>(kOptions.plane_radius_m)) << normals;
    if (estimated) continue;
    const double half = kOptions.radius_m / kOptions.distance_bins / 2;
    const double pcl_low = PclModel(Rs, FarEnds(kOptions), -half, 0.9), pcl_high = PclModel(Rs, NearEnds(kOptions), half, 1.1);
    const double pcl_cylinder = PclModel(Rc, FarEnds(kOptions), -half, 0.9);
    std::cout << "  PCL's pairing and factors on exact samples: sphere r_min " << pcl_low << ", r_max " << pcl_high
              << ", cylinder r_min " << pcl_cylinder << "\n";
    EXPECT_NEAR(pcl_s.r_min, pcl_low, 1.5e-4);
    EXPECT_NEAR(pcl_s.r_max, pcl_high, 3e-4);
    EXPECT_NEAR(pcl_c.r_min, pcl_cylinder, 1e-3);
  }
  const Samples plane = Plane(0.2, 0.002);
  pcl::PointCloud<pcl::PrincipalRadiiRSD> out;
  Pcl(plane, plane.N, kOptions, out);
  const float cap = static_cast<float>(kOptions.plane_radius_m);
  std::size_t at_factors = 0;
  for (const auto& r : out) at_factors += r.r_min == cap * 0.9f && r.r_max == cap * 1.1f;
  std::cout << "plane, exact normals, PCL: r_min 0.9 cap and r_max 1.1 cap at " << at_factors << " of " << out.size() << " points\n";
  EXPECT_EQ(at_factors, out.size());
}

using testing::ErrorOf;

TEST(modeling_rsd, RejectsInvalidOptionsAndInputs) {
  const Samples s = Sphere(0.05, 0.005);
  struct Bad {
    void (*set)(RsdOptions&);
    const char* names;  // what the message must name
  };
  for (const Bad& bad : {Bad{[](RsdOptions& o) { o.radius_m = 0; }, "radius_m"},
                         Bad{[](RsdOptions& o) { o.radius_m = kNaN; }, "radius_m"},
                         Bad{[](RsdOptions& o) { o.distance_bins = 0; }, "distance_bins"},
                         Bad{[](RsdOptions& o) { o.distance_bins = 1001; }, "distance_bins"},
                         Bad{[](RsdOptions& o) { o.plane_radius_m = -0.1; }, "plane_radius_m"},
                         Bad{[](RsdOptions& o) { o.plane_radius_m = std::numeric_limits<double>::infinity(); }, "plane_radius_m"}}) {
    RsdOptions o;
    bad.set(o);
    EXPECT_NE(o.Validate().message().find(bad.names), std::string::npos) << o.Validate().message();
    const std::string thrown = ErrorOf([&] { EstimateRsd(s.P, s.all(), s.N, o); });
    EXPECT_NE(thrown.find(bad.names), std::string::npos) << thrown;
  }
  EXPECT_TRUE(kOptions.Validate().ok());
  EXPECT_NE(ErrorOf([&] { EstimateRsd(s.P, s.all(), s.N.leftCols(3), kOptions); }).find("3 columns"), std::string::npos);
  const int past_end = static_cast<int>(s.P.cols());
  EXPECT_NE(ErrorOf([&] { EstimateRsd(s.P, {0, past_end}, s.N.leftCols(2), kOptions); }).find(std::to_string(past_end)),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { EstimateRsd(s.P, {-1}, s.N.leftCols(1), kOptions); }).find("-1"), std::string::npos);
  const Rsd none = EstimateRsd(s.P, {}, Eigen::Matrix3Xd(3, 0), kOptions);
  EXPECT_FALSE(none.status.ok());
  EXPECT_NE(none.status.message().find("no points"), std::string::npos);
  EXPECT_EQ(none.r_min.size(), 0);
  EXPECT_EQ(none.r_max.size(), 0);
}

TEST(modeling_rsd, NaNWhereNoNormalOrNoNeighbour) {
  Samples s = Sphere(0.05, 0.005);
  s.N.col(0).setConstant(kNaN);
  s.N.col(1).setZero();
  s.P.col(2) = Eigen::Vector3d(5, 5, 5);  // far from every other point
  s.P.col(3).setConstant(kNaN);
  const Rsd rsd = EstimateRsd(s.P, s.all(), s.N, kOptions);
  ASSERT_TRUE(rsd.status.ok());
  for (int i : {0, 1, 2, 3}) EXPECT_TRUE(std::isnan(rsd.r_min[i]) && std::isnan(rsd.r_max[i])) << i;
  std::size_t in_range = 0;
  for (Eigen::Index i = 4; i < s.P.cols(); ++i)
    in_range += rsd.r_min[i] > 0 && rsd.r_min[i] <= rsd.r_max[i] && rsd.r_max[i] <= kOptions.plane_radius_m;
  EXPECT_EQ(in_range, static_cast<std::size_t>(s.P.cols() - 4));
  // A single point has no neighbour.
  const Rsd one = EstimateRsd(s.P, {5}, s.N.col(5), kOptions);
  EXPECT_TRUE(one.status.ok());
  EXPECT_TRUE(std::isnan(one.r_min[0]));
}

TEST(modeling_rsd, SkipsCoincidentPoints) {
  // A copy of point 0 at the same place with a normal 30 degrees off: d = 0 fits any radius, so
  // point 0's radii stay as they were (the pair would otherwise lower its r_min, to 36.7 mm).
  const Samples s = Sphere(0.05, 0.003);
  const Rsd before = EstimateRsd(s.P, s.all(), s.N, kOptions);
  Eigen::Matrix3Xd P(3, s.P.cols() + 1), N(3, s.P.cols() + 1);
  P << s.P, s.P.col(0);
  N << s.N, Eigen::AngleAxisd(M_PI / 6, s.N.col(0).unitOrthogonal()) * s.N.col(0);
  std::vector<int> idx(static_cast<std::size_t>(P.cols()));
  std::iota(idx.begin(), idx.end(), 0);
  const Rsd after = EstimateRsd(P, idx, N, kOptions);
  EXPECT_EQ(after.r_min[0], before.r_min[0]);
  EXPECT_EQ(after.r_max[0], before.r_max[0]);
}

/// The most points that one cell of the RSD's neighbour grid (radius_m a side, from the origin) holds.
std::size_t FullestCell(const Eigen::Matrix3Xd& P, double cell) {
  std::map<std::array<long, 3>, std::size_t> count;
  std::size_t most = 0;
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    const Eigen::Vector3d k = (P.col(i) / cell).array().floor();
    most = std::max(most, ++count[{static_cast<long>(k.x()), static_cast<long>(k.y()), static_cast<long>(k.z())}]);
  }
  return most;
}

// Denser than any scan of the tests (rsd.cc: at most 687 points in a 3 cm cell), the cells offer every
// s-th point as neighbour, so the cost stays linear: the radii keep the accuracy the dense samples of
// SphereWithExactNormals have: on 0.7 mm samples (up to 2 358 points a cell, the fullest thinned to
// every second) both lie on the paper's regression, measured 5.5e-8 and 1.0e-7 m off.
TEST(modeling_rsd, DenserThanAKinectTheNeighboursAreThinnedAndTheRadiiKeepTheirAccuracy) {
  const double R = 0.05;
  const Samples s = Sphere(R, 0.0007);
  const std::size_t fullest = FullestCell(s.P, kOptions.radius_m);
  std::cout << "sphere 5 cm at 0.7 mm: " << s.P.cols() << " points, at most " << fullest << " in a 3 cm cell\n";
  ASSERT_GT(fullest, 2048u);  // the thinning's threshold (rsd.cc, kMaxCellNeighbours)
  const Medians m = MediansOf(EstimateRsd(s.P, s.all(), s.N, kOptions), s.interior);
  Print("sphere 5 cm at 0.7 mm, exact normals", "ours, thinned", m);
  const double low = PaperRegression(R, FarEnds(kOptions)), high = PaperRegression(R, NearEnds(kOptions));
  std::cout << "  off the paper's regression by " << m.r_min - low << ", " << m.r_max - high << " m\n";
  EXPECT_NEAR(m.r_min, low, 1e-7);
  EXPECT_NEAR(m.r_max, high, 2e-7);
}

}  // namespace
}  // namespace s2g::modeling
