// Surfaces of revolution (issue 6, step 5; the single-view modeling paper, Sec. IV-D): the axis of
// equation (4), the contour, and lathes modeled from one simulated Kinect view; and the verification's
// rejection of a cylinder that would fill observed free space (step 6).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <filesystem>
#include <functional>

#include "s2g/core/mesh.h"
#include "s2g/eval/scene_eval.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/modeling/rotational_fit.h"
#include "s2g/modeling/rsd.h"
#include "concave_panel.h"
#include "kinect_scan.h"

namespace s2g::modeling {
namespace {

double Degrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * 180 / M_PI;
}

// Exact points and outward normals on the front half of a vase r(h) = 40 mm + 10 mm sin(20 h) about a
// tilted axis.
struct Vase {
  Eigen::Vector3d base{0.3, -0.1, 0.75};
  Eigen::Vector3d axis = Eigen::Vector3d(0.1, 0.05, 1.0).normalized();
  static double R(double h) { return 0.04 + 0.01 * std::sin(20 * h); }
  static double dR(double h) { return 0.2 * std::cos(20 * h); }
  OrientedPoints Sample(int n) const {
    const Eigen::Vector3d e1 = core::AnyOrthogonal(axis), e2 = axis.cross(e1);
    OrientedPoints op;
    op.p.resize(3, n);
    op.n.resize(3, n);
    core::Rng rng(7, 0);
    for (int i = 0; i < n; ++i) {
      const double h = 0.15 * rng.Uniform(), phi = M_PI * (rng.Uniform() - 0.5);
      const Eigen::Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
      op.p.col(i) = base + h * axis + R(h) * radial;
      op.n.col(i) = (radial - dR(h) * axis).normalized();
    }
    return op;
  }
};

TEST(modeling_Rotational, EquationFourFindsTheAxisFromAStartTenDegreesOff) {
  const Vase vase;
  const OrientedPoints op = vase.Sample(2000);
  const Axis start{op.p.rowwise().mean(), Eigen::Vector3d::UnitZ()};  // 6.4 deg from the true axis
  ASSERT_GT(Degrees(start.direction, vase.axis), 6.0);
  const Axis a = FitRevolutionAxis(op, start, 30);
  EXPECT_LT(Degrees(a.direction, vase.axis), 1e-4);
  const Eigen::Vector3d d = a.point - vase.base;
  EXPECT_LT((d - d.dot(vase.axis) * vase.axis).norm(), 1e-6);  // on the true axis
  // With the direction fixed at the truth, the position is linear in equation (4).
  const Eigen::Vector3d q = NearestAxisPoint(op, vase.axis, start.point) - vase.base;
  EXPECT_LT((q - q.dot(vase.axis) * vase.axis).norm(), 1e-9);
}

TEST(modeling_Rotational, FitRecoversTheContourOfExactData) {
  const Vase vase;
  RotationalFitOptions o;
  o.inlier_threshold_m = 0.001;
  o.axis_prior = Eigen::Vector3d::UnitZ();
  core::Rng rng(3, 0);
  const RotationalFit f = FitRotational(vase.Sample(3000), o, rng);
  ASSERT_TRUE(f.status.ok()) << f.status.message();
  EXPECT_LT(Degrees(f.axis, vase.axis), 0.01);
  EXPECT_GT(f.inliers.size(), 2900u);
  // The cubic contour against the sine profile, over the inliers' heights (0.15 m from the base).
  double worst = 0;
  const double h_base = (vase.base - f.base).dot(f.axis);
  for (double h = 0.01; h < 0.14; h += 0.005) worst = std::max(worst, std::abs(f.contour.Radius(h_base + h) - Vase::R(h)));
  EXPECT_LT(worst, 0.001);  // a cubic through one period's share of a sine: 0.6 mm measured
  EXPECT_FALSE(f.inner_contour.has_value());
}

// An upright mug body (r 40 mm, 10 cm high, the front half seen) with a handle: a tube of 6 mm radius
// bent round a 3 cm circle in a plane through the axis, beside the body. The handle's normal lines
// miss the body's axis; the RSD reads its small radius, and with it the rotational fit starts once more
// from the lines of the points that are neither capped nor of a small radius (the paper, Sec. III-B). Points with 0.5 mm noise, normals with 2 deg. Returns the
// axis position error (mm) with and without the RSD.
std::pair<double, double> MugAxisErrorWithHandle(std::uint64_t seed) {
  core::Rng rng(seed, 11);
  const Eigen::Vector3d base(0.2, 0.1, 0.0), z = Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector3d> p, n;
  auto add = [&](const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
    p.push_back(point + rng.Normal(0, 0.0005) * normal);
  // Drawn z first (GCC's order as arguments, unspecified in C++): the same data under clang.
    const double z = rng.Normal(0, 0.035), y = rng.Normal(0, 0.035), x = rng.Normal(0, 0.035);
    n.push_back((normal + Eigen::Vector3d(x, y, z)).normalized());
  };
  for (int i = 0; i < 3000; ++i) {  // the body, seen from -y
    const double phi = -M_PI * rng.Uniform(), h = 0.1 * rng.Uniform();
    const Eigen::Vector3d radial(std::cos(phi), std::sin(phi), 0);
    add(base + h * z + 0.04 * radial, radial);
  }
  const Eigen::Vector3d handle_centre = base + Eigen::Vector3d(0.04 + 0.01, 0, 0.05);
  for (int i = 0; i < 1500; ++i) {  // the handle's outer half, off the body's side (x > 0)
    const double u = M_PI * (rng.Uniform() - 0.5), v = 2 * M_PI * rng.Uniform();
    const Eigen::Vector3d centre_line = handle_centre + 0.03 * Eigen::Vector3d(std::cos(u), 0, std::sin(u));
    const Eigen::Vector3d out = std::cos(v) * Eigen::Vector3d(std::cos(u), 0, std::sin(u)) + std::sin(v) * Eigen::Vector3d::UnitY();
    if (out.y() > 0.3) continue;  // its back, hidden
    add(centre_line + 0.006 * out, out);
  }
  OrientedPoints op;
  op.p.resize(3, static_cast<Eigen::Index>(p.size()));
  op.n.resize(3, static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) op.p.col(static_cast<Eigen::Index>(i)) = p[i], op.n.col(static_cast<Eigen::Index>(i)) = n[i];
  RotationalFitOptions o;
  o.inlier_threshold_m = 0.0015;
  o.axis_prior = z;
  o.upright = true;
  auto axis_error = [&](const OrientedPoints& points) {
    core::Rng fit_rng(seed, 12);
    const RotationalFit f = FitRotational(points, o, fit_rng);
    EXPECT_TRUE(f.status.ok()) << f.status.message();
    const Eigen::Vector3d d = f.base - base;
    return (d - d.dot(z) * z).norm() * 1000;
  };
  const double without = axis_error(op);
  std::vector<int> all(p.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const RsdOptions rsd;
  op.r_min = EstimateRsd(op.p, all, op.n, rsd).r_min;
  op.r_cap_m = rsd.plane_radius_m;
  return {axis_error(op), without};
}

TEST(modeling_Rotational, SamplesAvoidTheHandlesSmallRadius) {
  std::vector<double> with, without;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto [w, wo] = MugAxisErrorWithHandle(seed);
    std::cout << "seed " << seed << ": axis " << w << " mm off with the RSD, " << wo << " mm without\n";
    with.push_back(w), without.push_back(wo);
  }
  std::sort(with.begin(), with.end());
  std::sort(without.begin(), without.end());
  std::cout << "axis error median " << with[2] << " mm with the RSD, " << without[2] << " mm without; worst "
            << with.back() << " and " << without.back() << " mm\n";
  // Measured: medians 0.069 and 1.0 mm, worst 0.12 and 29.6 mm (there a start on the handle's lines won).
  EXPECT_LT(with[2], 0.15);
  EXPECT_LT(with[2], 0.3 * without[2]);
  EXPECT_LT(with.back(), 0.25);
}

// The model's minimal radius that the choice compares with the RSD's (Contour::SmallerPrincipalRadius),
// on contours fitted to exact points: a sphere's zone (both principal radii are the sphere's), a
// cylinder's (its radius) and a cone's (the parallel's normal section, r sqrt(1 + r'^2)).
TEST(modeling_Rotational, SmallerPrincipalRadiusOfFittedContours) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  auto fit = [&](const std::function<double(double)>& r, const std::function<double(double)>& dr, double h0, double h1) {
    OrientedPoints op;
    op.p.resize(3, 3000);
    op.n.resize(3, 3000);
    core::Rng rng(5, 0);
    for (Eigen::Index i = 0; i < 3000; ++i) {
      const double h = rng.Uniform(h0, h1), phi = M_PI * (rng.Uniform() - 0.5);
      const Eigen::Vector3d radial(std::cos(phi), std::sin(phi), 0);
      op.p.col(i) = h * z + r(h) * radial;
      op.n.col(i) = (radial - dr(h) * z).normalized();
    }
    RotationalFitOptions o;
    o.inlier_threshold_m = 0.001;
    o.axis_prior = z;
    o.upright = true;
    core::Rng fit_rng(6, 0);
    const RotationalFit f = FitRotational(op, o, fit_rng);
    EXPECT_TRUE(f.status.ok()) << f.status.message();
    return f;
  };
  constexpr double kR = 0.05;
  const RotationalFit sphere = fit([](double h) { return std::sqrt(kR * kR - h * h); },
                                   [](double h) { return -h / std::sqrt(kR * kR - h * h); }, -0.03, 0.03);
  const RotationalFit cylinder = fit([](double) { return 0.04; }, [](double) { return 0.0; }, 0.0, 0.1);
  const RotationalFit cone = fit([](double h) { return 0.05 - 0.2 * h; }, [](double) { return -0.2; }, 0.0, 0.1);
  for (double t : {0.2, 0.5, 0.8}) {  // heights inside each contour, as shares of its span
    auto at = [&](const RotationalFit& f) { return f.contour.h_lo + t * (f.contour.h_hi - f.contour.h_lo); };
    const double hs = at(sphere), hc = at(cone);
    EXPECT_NEAR(sphere.contour.SmallerPrincipalRadius(hs), kR, 0.002) << t;  // the meridian's and the parallel's
    EXPECT_NEAR(cylinder.contour.SmallerPrincipalRadius(at(cylinder)), 0.04, 1e-4) << t;
    const double h_cone = cone.base.dot(z) + hc;  // contour heights are measured from the fit's base
    EXPECT_NEAR(cone.contour.SmallerPrincipalRadius(hc), (0.05 - 0.2 * h_cone) * std::sqrt(1 + 0.04), 5e-4) << t;
  }
}

TEST(modeling_Rotational, DistanceIsTheCylindersForAStraightProfile) {
  core::Cylinder c;
  c.center = {0.1, 0.2, 0.8};
  c.axis = Eigen::Vector3d(0.2, 0.0, 1.0).normalized();
  c.radius = 0.04;
  c.height = 0.12;
  core::Rotational r;
  r.axis = c.axis;
  r.base = c.center - 0.5 * c.height * c.axis;
  r.profile = {{c.radius, 0.0}, {c.radius, c.height}};
  core::Rng rng(5, 0);
  for (int i = 0; i < 200; ++i) {
    const double z = rng.Uniform() - 0.5, y = rng.Uniform() - 0.5, x = rng.Uniform() - 0.5;  // z first: as GCC drew them
    const Eigen::Vector3d p = c.center + 0.1 * Eigen::Vector3d(x, y, z);
    EXPECT_NEAR(DistanceToRotational(r, p), DistanceToCylinder(c, p), 1e-12);
  }
}

// Models a built-in scene's Kinect scan and scores it.
struct Scored {
  scenes::Scene scene;
  eval::SceneMetrics metrics;
};
Scored ModelAndScore(const std::string& scene_name, std::uint64_t seed) {
  auto scene = testing::BuiltInScene(scene_name);
  const core::PointCloud cloud = testing::KinectScan(scene, seed);
  AutonomousOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  o.seed = seed;
  const ModelingResult r = ModelScan(cloud, o);
  EXPECT_TRUE(r.status.ok()) << r.status.message();
  auto metrics = eval::EvaluateWorld(scene, r.world, &cloud, &r.segments, eval::SceneEvalOptions{});
  return {std::move(scene), std::move(metrics)};
}

// The "Must show": lathes' profiles from one view within 3 mm RMS. Measured over seeds 1-3:
// tabletop/lathes bowl 0.78-1.29 mm, vase 1.62-2.40, bottle 1.04-2.11; tabletop/mixed mug 0.72-1.10,
// bowl 1.64-2.38 (with the statistical outlier removal; 0.40-2.54 overall before); axes within
// 0.07 deg; F@5mm >= 0.99 but for seed 1's vase (0.879) and seed 2's bottle (0.918); the box and the
// can keep their types.
class modeling_Lathes : public ::testing::TestWithParam<std::uint64_t> {};
TEST_P(modeling_Lathes, ProfilesWithin2point7mmRmsAndTypesRight) {
  for (const char* name : {"tabletop/lathes", "tabletop/mixed"}) {
    const Scored s = ModelAndScore(name, GetParam());
    for (const auto& o : s.metrics.objects) {
      std::cout << name << " " << o.name << ": " << o.model_type;
      if (o.profile) std::cout << ", profile RMS " << o.profile->rms_m * 1000 << " mm, axis " << o.profile->axis_angle_deg << " deg";
      if (o.distances) std::cout << ", F@5mm " << o.distances->fscore;
      std::cout << "\n";
      EXPECT_EQ(o.model_type, o.gt_type) << name << " " << o.name;
      ASSERT_TRUE(o.distances.has_value()) << o.name;
      if (o.gt_type == "rotational") {
        ASSERT_TRUE(o.profile.has_value()) << o.name;
        EXPECT_LT(o.profile->rms_m, 0.0027) << name << " " << o.name;
        EXPECT_LT(o.profile->axis_angle_deg, 0.2) << o.name;
        EXPECT_GT(o.distances->fscore, 0.86) << o.name;
      }
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Seeds, modeling_Lathes, ::testing::Values(1, 2, 3));

// A concave panel (a 150-degree arc of a 7 cm cylinder shell, 14 cm tall) turned towards the sensor:
// its points lie on a cylinder, whose near half would fill the space the sensor saw through. The
// verification rejects the cylinder (plausibility 0.55 measured) and, with no other model explaining
// the points, the panel is triangulated (the paper's fallback).
TEST(modeling_Verification, CylinderFillingObservedFreeSpaceIsRejected) {
  const auto scene = testing::ConcavePanelScene(std::filesystem::path(::testing::TempDir()) / "s2g_concave_panel");
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  const core::PointCloud cloud = testing::KinectScan(scene.value(), 1);
  AutonomousOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  const ModelingResult r = ModelScan(cloud, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.world.objects.size(), 1u);
  const ModeledObject& panel = r.world.objects[0];
  EXPECT_EQ(panel.type(), "freeform");
  EXPECT_EQ(panel.completion, "none");
  bool cylinder_rejected = false;
  for (const auto& rej : panel.rejected) {
    std::cout << "rejected " << rej.type << ": plausibility " << rej.plausibility << ", " << rej.inliers << " inliers\n";
    if (rej.type == "cylinder") {
      cylinder_rejected = true;
      EXPECT_LT(rej.plausibility, 0.6);  // the rule's limit (40% in free space); 0.55 measured
      EXPECT_GT(static_cast<double>(rej.inliers), 0.9 * static_cast<double>(panel.segment_points));  // it fits the points
    }
  }
  EXPECT_TRUE(cylinder_rejected);
  // The triangulated front of the panel: every face within reach of the true surface.
  const auto metrics = eval::EvaluateWorld(scene.value(), r.world, &cloud, &r.segments, eval::SceneEvalOptions{});
  ASSERT_TRUE(metrics.objects[0].distances.has_value());
  std::cout << "panel: F@5mm " << metrics.objects[0].distances->fscore << ", precision "
            << metrics.objects[0].distances->precision << "\n";
  EXPECT_GT(metrics.objects[0].distances->precision, 0.99);  // 1.0 measured
  EXPECT_NEAR(metrics.objects[0].distances->recall, 0.73, 0.03);  // 0.731: no back side
  EXPECT_LT(panel.mesh.num_faces(), 2000u);
}

}  // namespace
}  // namespace s2g::modeling
