// The supervised modeller on real scans (issue 7; "real data is the judge"): on every labelled mOSD
// Kinect scan of ../shared/data/real, the table is modeled from seeds on its labelled points, several
// seeds spread over it and one seed at random points of it, and compared with the plane of all its
// labelled points and with the autonomous modeller's support plane.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "s2g/core/io.h"
#include "s2g/core/rng.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/modeling/fitting.h"
#include "s2g/modeling/supervised.h"
#include "s2g/eval/primitive_errors.h"
#include "test_paths.h"

namespace s2g::modeling {
namespace {
namespace fs = std::filesystem;

const fs::path kMosd = fs::path(S2G_SHARED_DIR) / "data" / "real" / "mosd-learn";

// The labelled mOSD scans, in name order.
std::vector<fs::path> MosdScans() {
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(kMosd))
    if (e.path().extension() == ".pcd") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  return paths;
}

// 1.4826 x the median of |r|: the robust sigma of residuals.
double RobustSigma(std::vector<double> r) {
  for (double& e : r) e = std::abs(e);
  std::nth_element(r.begin(), r.begin() + static_cast<long>(r.size() / 2), r.end());
  return 1.4826 * r[r.size() / 2];
}

double Degrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180 / M_PI;
}

// The reference table: the total-least-squares plane of the labelled table points (mOSD labels 1-9),
// refitted once on those within 3 robust sigmas of it (the labels reach over the table's edge).
struct Table {
  std::vector<int> points;  // cloud indices
  core::Plane plane;
  Eigen::Vector3d centre, u, v;
};

core::Plane Tls(const core::PointCloud& c, const std::vector<int>& idx, Eigen::Vector3d* centre) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int i : idx) m += c.xyz.col(i).cast<double>();
  m /= static_cast<double>(idx.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = c.xyz.col(i).cast<double>() - m;
    S += d * d.transpose();
  }
  core::Plane p;
  p.normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvectors().col(0);
  if (p.normal.dot(-m) < 0) p.normal = -p.normal;  // towards the camera at the origin
  p.d = -p.normal.dot(m);
  *centre = m;
  return p;
}

Table ReferenceTable(const core::PointCloud& c) {
  Table t;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.label[i] >= 1 && c.label[i] <= 9 && c.xyz.col(static_cast<Eigen::Index>(i)).allFinite()) t.points.push_back(static_cast<int>(i));
  t.plane = Tls(c, t.points, &t.centre);
  std::vector<double> r;
  for (int i : t.points) r.push_back(std::abs(t.plane.SignedDistance(c.xyz.col(i).cast<double>())));
  const double sigma = RobustSigma(r);
  std::vector<int> kept;
  for (std::size_t k = 0; k < t.points.size(); ++k)
    if (r[k] <= 3 * sigma) kept.push_back(t.points[k]);
  t.plane = Tls(c, kept, &t.centre);
  t.u = core::AnyOrthogonal(t.plane.normal);
  t.v = t.plane.normal.cross(t.u);
  return t;
}

// The table point nearest p.
Eigen::Vector3d NearestTablePoint(const core::PointCloud& c, const Table& t, const Eigen::Vector3d& p) {
  int best = t.points.front();
  double d = INFINITY;
  for (int i : t.points)
    if (const double e = (c.xyz.col(i).cast<double>() - p).squaredNorm(); e < d) d = e, best = i;
  return c.xyz.col(best).cast<double>();
}

// The k valid points nearest p, nearest first (cloud indices).
std::vector<int> NearestValid(const core::PointCloud& c, const Eigen::Vector3d& p, int k) {
  std::vector<std::pair<double, int>> d;
  for (std::size_t j = 0; j < c.size(); ++j)
    if (c.xyz.col(static_cast<Eigen::Index>(j)).allFinite())
      d.emplace_back((c.xyz.col(static_cast<Eigen::Index>(j)).cast<double>() - p).squaredNorm(), static_cast<int>(j));
  std::partial_sort(d.begin(), d.begin() + k, d.end());
  std::vector<int> out;
  for (int m = 0; m < k; ++m) out.push_back(d[static_cast<std::size_t>(m)].second);
  return out;
}

struct Found {
  bool ok = false;
  double normal_deg = 0, offset_mm = 0, iou = 0;
  std::string why;
};

// The supervised modeller with one operation.
SupervisedResult RunOne(const core::PointCloud& c, SeedOpKind kind, std::vector<Eigen::Vector3d> seeds) {
  SeedFile file;
  SeedOp op;
  op.kind = kind;
  op.id = "it";
  op.seeds = std::move(seeds);
  file.ops = {op};
  return ModelSupervised(c, file, SupervisedOptions{});
}

// Runs one plane operation and scores it against the reference table.
Found RunPlane(const core::PointCloud& c, const Table& t, std::vector<Eigen::Vector3d> seeds) {
  const SupervisedResult r = RunOne(c, SeedOpKind::kPlane, std::move(seeds));
  Found f;
  if (!r.steps.front().status.ok() || r.world.objects.empty()) {
    f.why = r.steps.front().status.message();
    return f;
  }
  const auto* p = std::get_if<BoundedPlane>(&r.world.objects.front().params);
  if (!p) return f;
  f.ok = true;
  f.normal_deg = Degrees(p->plane.normal, t.plane.normal);
  f.offset_mm = std::abs(p->plane.SignedDistance(t.centre)) * 1e3;
  std::size_t both = 0, found = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const bool in = r.segment[i] == r.world.objects.front().label;
    found += in;
    both += in && c.label[i] >= 1 && c.label[i] <= 9;
  }
  f.iou = static_cast<double>(both) / static_cast<double>(found + t.points.size() - both);
  return f;
}

// A table model is right within 2 degrees and 1 cm (at the labelled table's centre) of the reference:
// the real tables are not flatter than that, the planes of their halves part by up to 0.93 degrees
// (measured below, learn10).
bool Right(const Found& f) { return f.ok && f.normal_deg < 2.0 && f.offset_mm < 10; }

TEST(modeling_SupervisedRealScans, TableFromSeveralSeedsAndFromOneSeedOnTheMosdScans) {
  if (!fs::is_directory(kMosd)) GTEST_SKIP() << "no real scans at " << kMosd << " (../shared/data absent)";
  constexpr int kOneSeedPicks = 10;
  int scans = 0, several_right = 0, one_on = 0, one_right = 0, one_wrong = 0;
  double several_deg = 0, several_iou = 0, worst_halves = 0;
  core::Rng rng(5, 0);
  for (const auto& path : MosdScans()) {
    auto cloud = core::ReadPcd(path);
    ASSERT_TRUE(cloud.ok()) << cloud.status().message();
    const core::PointCloud& c = cloud.value();
    ASSERT_TRUE(c.has_labels()) << path;
    const Table t = ReferenceTable(c);
    // How flat the real table is: the planes of its two halves, along u and along v, part by this.
    double halves_deg = 0;
    {
      std::vector<int> side[4];
      for (int i : t.points) {
        const Eigen::Vector3d d = c.xyz.col(i).cast<double>() - t.centre;
        side[d.dot(t.u) < 0].push_back(i), side[2 + (d.dot(t.v) < 0)].push_back(i);
      }
      Eigen::Vector3d m;
      for (int k : {0, 2}) halves_deg = std::max(halves_deg, Degrees(Tls(c, side[k], &m).normal, Tls(c, side[k + 1], &m).normal));
    }
    worst_halves = std::max(worst_halves, halves_deg);
    ++scans;
    // The table's extent in its plane: the 5% and 95% quantiles along u and v.
    std::vector<double> us, vs;
    for (int i : t.points) {
      const Eigen::Vector3d d = c.xyz.col(i).cast<double>() - t.centre;
      us.push_back(d.dot(t.u)), vs.push_back(d.dot(t.v));
    }
    std::sort(us.begin(), us.end()), std::sort(vs.begin(), vs.end());
    auto q = [](const std::vector<double>& s, double f) { return s[static_cast<std::size_t>(f * static_cast<double>(s.size() - 1))]; };
    // Several seeds: four, evenly around the table (the paper: "the best results are obtained when seed
    // points are evenly spaced around the plane"), on an ellipse over 70% of that extent, each snapped
    // to the nearest table point.
    const double cu = 0.5 * (q(us, 0.05) + q(us, 0.95)), cv = 0.5 * (q(vs, 0.05) + q(vs, 0.95));
    const double au = 0.35 * (q(us, 0.95) - q(us, 0.05)), av = 0.35 * (q(vs, 0.95) - q(vs, 0.05));
    std::vector<Eigen::Vector3d> seeds;
    for (int k = 0; k < 4; ++k) {
      const double a = 2 * M_PI * k / 4 + M_PI / 4;
      seeds.push_back(NearestTablePoint(c, t, t.centre + (cu + au * std::cos(a)) * t.u + (cv + av * std::sin(a)) * t.v));
    }
    const Found several = RunPlane(c, t, seeds);
    const bool several_ok = Right(several);
    several_right += several_ok;
    several_deg += several.normal_deg, several_iou += several.iou;

    // The autonomous modeller's support plane, beside it.
    const ModelingResult autonomous = ModelScan(c, AutonomousOptions{});
    ASSERT_FALSE(autonomous.world.support_planes.empty()) << path;
    const double autonomous_deg = Degrees(autonomous.world.support_planes.front().plane.plane.normal, t.plane.normal);
    EXPECT_LT(autonomous_deg, 0.05) << path;  // measured 0.01-0.02: the reference plane is the table's

    // One seed at random table points whose 50 nearest valid points are all table points.
    int on = 0, right = 0, wrong = 0;
    std::string first_failure;
    for (int n = 0; n < kOneSeedPicks; ++n) {
      const int i = t.points[static_cast<std::size_t>(rng.Uniform() * static_cast<double>(t.points.size())) % t.points.size()];
      const Eigen::Vector3d p = c.xyz.col(i).cast<double>();
      bool all_table = true;
      for (int j : NearestValid(c, p, 50)) all_table &= c.label[static_cast<std::size_t>(j)] >= 1 && c.label[static_cast<std::size_t>(j)] <= 9;
      if (!all_table) continue;
      ++on;
      const Found f = RunPlane(c, t, {p});
      const bool ok = Right(f);
      right += ok, wrong += f.ok && !ok;
      if (f.ok && !ok)
        std::cout << path.filename().string() << ": wrong one-seed table, " << f.normal_deg << " deg, " << f.offset_mm << " mm, IoU "
                  << f.iou << "\n";
      if (!f.ok && first_failure.empty()) first_failure = f.why;
    }
    one_on += on, one_right += right, one_wrong += wrong;
    std::cout << std::fixed << std::setprecision(2) << path.filename().string() << ": several seeds " << several.normal_deg
              << " deg, " << several.offset_mm << " mm, IoU " << several.iou << (several.ok ? "" : " (" + several.why + ")")
              << "; halves " << halves_deg << " deg; autonomous support " << autonomous_deg << " deg; one seed right " << right << " of " << on << ", wrong "
              << wrong << (first_failure.empty() ? "" : "; e.g. " + first_failure) << "\n";
  }
  std::cout << "several seeds: " << several_right << " of " << scans << " tables right, mean " << several_deg / scans
            << " deg, IoU " << several_iou / scans << "; one seed: " << one_right << " of " << one_on << " right, "
            << one_wrong << " wrong; the tables' halves part by up to " << worst_halves << " deg\n";
  EXPECT_EQ(scans, 11);
  EXPECT_EQ(several_right, scans);            // measured 11 of 11
  EXPECT_LT(several_deg / scans, 0.08);       // measured 0.06 degrees
  EXPECT_GT(several_iou / scans, 0.74);       // measured 0.77 (the autonomous modeller's table: 0.99)
  EXPECT_GE(one_right, 0.9 * one_on);         // measured 100 of 108 (92.6%)
  EXPECT_EQ(one_wrong, 0);
  EXPECT_LT(worst_halves, 1.0);               // measured 0.93: the 2 degree criterion stands
}


// The mOSD object of a label: labels 20-29 are the first object, 30-39 the second, ... (the README
// beside the scans); 0 for the table and the invalid points.
std::uint32_t MosdObject(std::uint32_t label) { return label >= 20 ? label / 10 : 0; }

// The labelled object most of a model object's segment belongs to (0: the table or none).
std::uint32_t MajorityObject(const core::PointCloud& c, const ModelingResult& model, std::uint32_t label) {
  std::map<std::uint32_t, int> votes;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (model.segments.label[i] == label) ++votes[MosdObject(c.label[i])];
  const auto best = std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; });
  return best == votes.end() ? 0 : best->first;
}

// Calls f(path, cloud, primitive, object) for every autonomous model object of type P on every
// labelled mOSD scan whose segment is mostly one labelled object.
template <class P, class F>
void ForEachLabelledObject(F&& f) {
  for (const auto& path : MosdScans()) {
    auto cloud = core::ReadPcd(path);
    ASSERT_TRUE(cloud.ok()) << cloud.status().message();
    const core::PointCloud& c = cloud.value();
    const ModelingResult autonomous = ModelScan(c, AutonomousOptions{});
    for (const auto& o : autonomous.world.objects)
      if (const auto* p = std::get_if<P>(&o.params))
        if (const std::uint32_t object = MajorityObject(c, autonomous, o.label); object != 0) f(path, c, *p, object);
  }
}

double RadialResidual(const core::Cylinder& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d w = p - c.center;
  return (w - w.dot(c.axis) * c.axis).norm() - c.radius;
}

// The reference can: the geometric least-squares cylinder (RefineCylinder: Levenberg-Marquardt on
// |dist(p, axis) - r|) of the object's labelled side points, started from the autonomous modeller's
// cylinder of it. Three rounds: the side points are those at least 0.8 r from the axis (not the lid)
// and within 3 robust sigmas of the cylinder; then the refit.
struct Can {
  core::Cylinder cylinder;
  std::vector<int> points, side;
  double rms_m = 0;
};

Can ReferenceCan(const core::PointCloud& c, std::uint32_t object, const core::Cylinder& start) {
  constexpr double kLidRadiusFraction = 0.8;
  Can can;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (MosdObject(c.label[i]) == object && c.xyz.col(static_cast<Eigen::Index>(i)).allFinite()) can.points.push_back(static_cast<int>(i));
  can.cylinder = start;
  for (int round = 0; round < 3; ++round) {
    std::vector<double> r;
    std::vector<int> off_lid;
    for (int i : can.points)
      if (const double e = RadialResidual(can.cylinder, c.xyz.col(i).cast<double>()); e >= (kLidRadiusFraction - 1) * can.cylinder.radius)
        r.push_back(std::abs(e)), off_lid.push_back(i);
    const double sigma = RobustSigma(r);
    can.side.clear();
    for (std::size_t k = 0; k < off_lid.size(); ++k)
      if (r[k] <= 3 * sigma) can.side.push_back(off_lid[k]);
    Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(can.side.size()));
    for (std::size_t k = 0; k < can.side.size(); ++k) P.col(static_cast<Eigen::Index>(k)) = c.xyz.col(can.side[k]).cast<double>();
    can.cylinder = RefineCylinder(P, can.cylinder, 50);
  }
  double ss = 0;
  for (int i : can.side) ss += std::pow(RadialResidual(can.cylinder, c.xyz.col(i).cast<double>()), 2);
  can.rms_m = std::sqrt(ss / static_cast<double>(can.side.size()));
  return can;
}

struct FoundCylinder {
  bool ok = false;
  double radius_mm = 0, axis_deg = 0, offset_mm = 0;
  std::string why;
};

// How far c is from the reference: radius, axis angle, and the distance of c's axis from the
// reference axis's point nearest the can's points' centroid.
FoundCylinder Compare(const core::Cylinder& c, const Can& can, const core::PointCloud& cloud) {
  FoundCylinder f;
  f.ok = true;
  f.radius_mm = (c.radius - can.cylinder.radius) * 1e3;
  f.axis_deg = Degrees(c.axis, can.cylinder.axis);
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int i : can.points) m += cloud.xyz.col(i).cast<double>();
  m /= static_cast<double>(can.points.size());
  const Eigen::Vector3d on_ref = can.cylinder.center + (m - can.cylinder.center).dot(can.cylinder.axis) * can.cylinder.axis;
  const Eigen::Vector3d w = on_ref - c.center;
  f.offset_mm = (w - w.dot(c.axis) * c.axis).norm() * 1e3;
  return f;
}

FoundCylinder RunCylinder(const core::PointCloud& c, const Can& can, std::vector<Eigen::Vector3d> seeds) {
  const SupervisedResult r = RunOne(c, SeedOpKind::kCylinder, std::move(seeds));
  if (!r.steps.front().status.ok() || r.world.objects.empty()) {
    FoundCylinder f;
    f.why = r.steps.front().status.message();
    return f;
  }
  return Compare(std::get<core::Cylinder>(r.world.objects.front().params), can, c);
}

// A can is right within 5 mm of radius, 3 degrees of axis and 5 mm of axis position.
bool Right(const FoundCylinder& f) { return f.ok && std::abs(f.radius_mm) <= 5 && f.axis_deg <= 3 && f.offset_mm <= 5; }

// The outside of a can that the camera (at the origin) sees: its side points whose outward radial
// direction faces the camera (the cups show their inner walls too), and their own geometric
// least-squares cylinder. This is the reference for the seeded operations, which model the surface
// their seeds lie on: on the cups the outside alone bends as a cylinder up to 5.9 mm wider than the
// one the inner wall holds as well (measured below; the Kinect's depth at the grazing edges).
Can OutsideOf(const core::PointCloud& c, const Can& can) {
  Can out;
  out.points = can.points;
  for (int i : can.side) {
    const Eigen::Vector3d p = c.xyz.col(i).cast<double>(), w = p - can.cylinder.center;
    if ((w - w.dot(can.cylinder.axis) * can.cylinder.axis).dot(-p) > 0) out.side.push_back(i);
  }
  Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(out.side.size()));
  for (std::size_t k = 0; k < out.side.size(); ++k) P.col(static_cast<Eigen::Index>(k)) = c.xyz.col(out.side[k]).cast<double>();
  out.cylinder = RefineCylinder(P, can.cylinder, 50);
  return out;
}

// Four seeds as the simulated supervisor places them (eval/supervisor.cc): in (arc length, height)
// about the axis, over the outside, the first two along the axis at 10% and 90% of the seen height,
// the other two across it at 10% and 90% of the seen arc, each the outside point nearest its target.
std::vector<Eigen::Vector3d> FourSeeds(const core::PointCloud& c, const Can& outside) {
  const core::Cylinder& ref = outside.cylinder;
  const Eigen::Vector3d ux = core::AnyOrthogonal(ref.axis), uy = ref.axis.cross(ux);
  Eigen::Vector2d mean_dir = Eigen::Vector2d::Zero();
  for (int i : outside.side) {
    const Eigen::Vector3d w = c.xyz.col(i).cast<double>() - ref.center;
    mean_dir += Eigen::Vector2d(w.dot(ux), w.dot(uy)).normalized();
  }
  const double a0 = std::atan2(mean_dir.y(), mean_dir.x());
  std::vector<Eigen::Vector2d> coord;
  std::vector<double> arcs, heights;
  for (int i : outside.side) {
    const Eigen::Vector3d w = c.xyz.col(i).cast<double>() - ref.center;
    coord.emplace_back(std::remainder(std::atan2(w.dot(uy), w.dot(ux)) - a0, 2 * M_PI) * ref.radius, w.dot(ref.axis));
    arcs.push_back(coord.back().x()), heights.push_back(coord.back().y());
  }
  auto quantile = [](std::vector<double> v, double f) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(f * static_cast<double>(v.size() - 1))];
  };
  const double s10 = quantile(arcs, 0.1), s90 = quantile(arcs, 0.9), h10 = quantile(heights, 0.1), h90 = quantile(heights, 0.9);
  const double sm = 0.5 * (s10 + s90), hm = 0.5 * (h10 + h90);
  std::vector<Eigen::Vector3d> seeds;
  for (const Eigen::Vector2d& target : {Eigen::Vector2d(sm, h10), Eigen::Vector2d(sm, h90), Eigen::Vector2d(s10, hm), Eigen::Vector2d(s90, hm)}) {
    std::size_t nearest = 0;
    for (std::size_t k = 1; k < coord.size(); ++k)
      if ((coord[k] - target).squaredNorm() < (coord[nearest] - target).squaredNorm()) nearest = k;
    seeds.push_back(c.xyz.col(outside.side[nearest]).cast<double>());
  }
  return seeds;
}

// The cans of the mOSD scans (every autonomous cylinder whose segment is mostly one labelled object:
// eight on learn33-44: a 9 cm cookie tin whose lid overhangs its side, in four scans; a 9 cm plastic
// container; two cups and a Pringles can of about 4 cm), modeled from four seeds and from one seed at random outside points whose 100
// nearest are all the can's, against the outside's own cylinder.
TEST(modeling_SupervisedRealScans, CansFromFourSeedsAndFromOneSeedOnTheMosdScans) {
  if (!fs::is_directory(kMosd)) GTEST_SKIP() << "no real scans at " << kMosd << " (../shared/data absent)";
  constexpr int kOneSeedPicks = 10;
  int cans = 0, four_right = 0, four_wrong = 0, one_on = 0, one_right = 0, one_wrong = 0, autonomous_right = 0;
  double four_radius = 0, four_axis = 0, widest_outside = 0;
  core::Rng rng(7, 0);
  ForEachLabelledObject<core::Cylinder>([&](const fs::path& path, const core::PointCloud& c, const core::Cylinder& cylinder, std::uint32_t object) {
    ++cans;
    const Can whole = ReferenceCan(c, object, cylinder);
    const Can outside = OutsideOf(c, whole);
    const FoundCylinder outside_vs_whole = Compare(outside.cylinder, whole, c);
    widest_outside = std::max(widest_outside, outside_vs_whole.radius_mm);
    const FoundCylinder a = Compare(cylinder, whole, c);  // the autonomous fit uses every side point
    autonomous_right += Right(a);

    const FoundCylinder four = RunCylinder(c, outside, FourSeeds(c, outside));
    four_right += Right(four), four_wrong += four.ok && !Right(four);
    if (Right(four)) four_radius += std::abs(four.radius_mm), four_axis += four.axis_deg;

    int on = 0, right = 0, wrong = 0;
    std::string first_failure;
    for (int n = 0; n < kOneSeedPicks; ++n) {
      const int i = outside.side[static_cast<std::size_t>(rng.Uniform() * static_cast<double>(outside.side.size())) % outside.side.size()];
      const Eigen::Vector3d p = c.xyz.col(i).cast<double>();
      bool all_can = true;
      for (int j : NearestValid(c, p, 100)) all_can &= MosdObject(c.label[static_cast<std::size_t>(j)]) == object;
      if (!all_can) continue;
      ++on;
      const FoundCylinder f = RunCylinder(c, outside, {p});
      const bool ok = Right(f);
      right += ok, wrong += f.ok && !ok;
      if (f.ok && !ok)
        std::cout << std::fixed << std::setprecision(2) << path.filename().string() << ": wrong one-seed can, radius "
                  << f.radius_mm << " mm, axis " << f.axis_deg << " deg, axis " << f.offset_mm << " mm off\n";
      if (!f.ok && first_failure.empty()) first_failure = f.why;
    }
    one_on += on, one_right += right, one_wrong += wrong;
    std::cout << std::fixed << std::setprecision(2) << path.filename().string() << " object " << object << ": r "
              << whole.cylinder.radius * 1e3 << " mm, RMS " << whole.rms_m * 1e3 << " mm (" << whole.side.size() << " side points); its outside "
              << outside_vs_whole.radius_mm << " mm, " << outside_vs_whole.axis_deg << " deg off that; autonomous " << a.radius_mm << " mm, "
              << a.axis_deg << " deg, " << a.offset_mm << " mm off it; four seeds "
              << (four.ok ? "" : "fail (" + four.why + ")") << four.radius_mm << " mm, " << four.axis_deg << " deg, " << four.offset_mm
              << " mm off the outside; one seed right " << right << " of " << on << ", wrong " << wrong
              << (first_failure.empty() ? "" : "; e.g. " + first_failure) << "\n";
  });
  std::cout << "cans: " << cans << "; autonomous right " << autonomous_right << "; four seeds right " << four_right
            << " (mean |radius| " << four_radius / four_right << " mm, axis " << four_axis / four_right << " deg), wrong "
            << four_wrong << "; one seed right " << one_right << " of " << one_on << ", wrong " << one_wrong
            << "; outsides up to " << widest_outside << " mm wider\n";
  EXPECT_EQ(cans, 8);
  EXPECT_EQ(four_right, 4);           // measured 4: the cups, the can and the container; the tin fails
  EXPECT_EQ(four_wrong, 0);           // ... once on the arc's spread, thrice unsettled; none wrong
  EXPECT_LT(four_radius / four_right, 1.1);  // measured 1.00 mm
  EXPECT_LT(four_axis / four_right, 0.4);    // measured 0.35 degrees
  EXPECT_EQ(one_on, 73);
  EXPECT_GE(one_right, 20);           // measured 22 of 73 (30%: far short of the simulated 95%)
  EXPECT_LE(one_wrong, 5);            // measured 5, all on the tin (5.6-7.0 mm too wide)
  EXPECT_EQ(autonomous_right, 4);     // measured 4: the tin is 5.7-8.7 mm and 3-6 degrees off
  EXPECT_NEAR(widest_outside, 5.94, 0.1);
}


// The boxes of the mOSD scans (every autonomous box whose segment is mostly one labelled object and
// shows three faces, each with at least kMinFacePoints points), rebuilt by the supervised building
// operations: a plane from four seeds on each of the three faces (on an ellipse over 70% of the face,
// each snapped to the nearest of its points), then box_from_planes. The faces are the labelled object
// points nearest to each face of the autonomous box (within 1 cm of its plane). There is no true
// box: the supervised box is compared with the autonomous one and with the labelled points.
TEST(modeling_SupervisedRealScans, BoxesFromThreeSeededFacesOnTheMosdScans) {
  if (!fs::is_directory(kMosd)) GTEST_SKIP() << "no real scans at " << kMosd << " (../shared/data absent)";
  constexpr std::size_t kMinFacePoints = 300;
  int boxes = 0, built = 0, agree = 0, closer = 0, skewed = 0;
  double farthest_autonomous = 0, nearest_supervised = INFINITY, farthest_supervised = 0;
  ForEachLabelledObject<core::Box>([&](const fs::path& path, const core::PointCloud& c, const core::Box& box, std::uint32_t object) {
    // The object's points by the autonomous box face whose plane they lie nearest (within 1 cm).
    std::vector<int> face[6];
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (MosdObject(c.label[i]) != object || !c.xyz.col(static_cast<Eigen::Index>(i)).allFinite()) continue;
      const Eigen::Vector3d w = box.rotation.transpose() * (c.xyz.col(static_cast<Eigen::Index>(i)).cast<double>() - box.center);
      int f = -1;
      double d = 0.01;
      for (int a = 0; a < 3; ++a)
        for (int sgn : {0, 1})
          if (const double e = std::abs(w[a] - (sgn ? 0.5 : -0.5) * box.size[a]); e < d) d = e, f = 2 * a + sgn;
      if (f >= 0) face[f].push_back(static_cast<int>(i));
    }
    std::vector<int> seen;  // one face per axis: the fuller of each pair
    for (int a = 0; a < 3; ++a) {
      const int f = face[2 * a].size() >= face[2 * a + 1].size() ? 2 * a : 2 * a + 1;
      if (face[f].size() >= kMinFacePoints) seen.push_back(f);
    }
    if (seen.size() < 3) return;
    ++boxes;
    SeedFile file;
    for (int f : seen) {
      const int a = f / 2, u = (a + 1) % 3, v = (a + 2) % 3;
      std::vector<double> us, vs;
      for (int i : face[f]) {
        const Eigen::Vector3d w = box.rotation.transpose() * (c.xyz.col(i).cast<double>() - box.center);
        us.push_back(w[u]), vs.push_back(w[v]);
      }
      std::sort(us.begin(), us.end()), std::sort(vs.begin(), vs.end());
      auto q = [](const std::vector<double>& x, double p) { return x[static_cast<std::size_t>(p * static_cast<double>(x.size() - 1))]; };
      SeedOp op;
      op.kind = SeedOpKind::kPlane;
      op.id = "face" + std::to_string(f);
      for (int k = 0; k < 4; ++k) {
        const double ang = 2 * M_PI * k / 4 + M_PI / 4;
        const double tu = 0.5 * (q(us, 0.05) + q(us, 0.95)) + 0.35 * (q(us, 0.95) - q(us, 0.05)) * std::cos(ang);
        const double tv = 0.5 * (q(vs, 0.05) + q(vs, 0.95)) + 0.35 * (q(vs, 0.95) - q(vs, 0.05)) * std::sin(ang);
        int nearest = face[f].front();
        double dn = INFINITY;
        for (int i : face[f]) {
          const Eigen::Vector3d w = box.rotation.transpose() * (c.xyz.col(i).cast<double>() - box.center);
          if (const double e = std::pow(w[u] - tu, 2) + std::pow(w[v] - tv, 2); e < dn) dn = e, nearest = i;
        }
        op.seeds.push_back(c.xyz.col(nearest).cast<double>());
      }
      file.ops.push_back(op);
    }
    SeedOp make;
    make.kind = SeedOpKind::kBoxFromPlanes;
    make.id = "box";
    for (const auto& op : file.ops) make.refs.push_back(op.id);
    file.ops.push_back(make);
    const SupervisedResult r = ModelSupervised(c, file, SupervisedOptions{});
    const core::Box* found = nullptr;
    for (const auto& m : r.world.objects)
      if (m.id == "box") found = std::get_if<core::Box>(&m.params);
    std::ostringstream line;
    line << std::fixed << std::setprecision(2) << path.filename().string() << " object " << object << ": autonomous box "
         << box.size.x() * 1e3 << " x " << box.size.y() * 1e3 << " x " << box.size.z() * 1e3 << " mm, faces";
    for (int f : seen) line << " " << face[f].size();
    if (!found) {
      for (const auto& st : r.steps)
        if (!st.status.ok()) line << "; " << st.status.message(), skewed += st.status.message().find("from perpendicular") != std::string::npos;
      std::cout << line.str() << "\n";
      return;
    }
    ++built;
    // How far the object's labelled points lie from each box's surface, on average.
    auto mean_distance = [&](const core::Box& b) {
      double sum = 0;
      int n = 0;
      for (std::size_t i = 0; i < c.size(); ++i)
        if (MosdObject(c.label[i]) == object && c.xyz.col(static_cast<Eigen::Index>(i)).allFinite())
          sum += DistanceToBox(b, c.xyz.col(static_cast<Eigen::Index>(i)).cast<double>()), ++n;
      return sum / n * 1e3;
    };
    const double d_autonomous = mean_distance(box), d_supervised = mean_distance(*found);
    line << "; points " << d_autonomous << " mm from the autonomous box, " << d_supervised << " from the supervised";
    closer += d_supervised < d_autonomous;
    farthest_autonomous = std::max(farthest_autonomous, d_autonomous);
    nearest_supervised = std::min(nearest_supervised, d_supervised), farthest_supervised = std::max(farthest_supervised, d_supervised);
    const eval::BoxError e = eval::CompareBoxes(*found, box);
    // Within 1 cm in every size and 4 degrees of the autonomous box.
    agree += e.max_abs_size_m <= 0.01 && e.rotation_deg <= 4;
    line << "; supervised " << found->size.x() * 1e3 << " x " << found->size.y() * 1e3 << " x " << found->size.z() * 1e3
         << " mm: sizes " << e.size_m.x() * 1e3 << ", " << e.size_m.y() * 1e3 << ", " << e.size_m.z() * 1e3 << " mm, rotation "
         << e.rotation_deg << " deg off the autonomous box";
    std::cout << line.str() << "\n";
  });
  std::cout << "boxes with three faces seen: " << boxes << ", built " << built << ", within 1 cm and 4 degrees of the autonomous box "
            << agree << "; nearer the points than it " << closer << "\n";
  EXPECT_EQ(boxes, 7);
  // Measured 5: on learn0 and learn17 box_from_planes fails, its planes 86.9 and 9.9 degrees from
  // perpendicular (before that check: boxes 95 mm and 43 degrees, and 28 mm, off).
  EXPECT_EQ(built, 5);
  EXPECT_EQ(skewed, 2);
  EXPECT_GE(agree, 4);   // measured 4 (2.1-9.5 mm at most, 1.1-3.7 degrees apart); learn25's is 60 mm too tall
  EXPECT_EQ(closer, 0);  // measured: the labelled points lie 1.0-2.2 mm from the autonomous boxes, 1.9-3.6 from these
  EXPECT_NEAR(farthest_autonomous, 2.2, 0.1);
  EXPECT_NEAR(nearest_supervised, 1.9, 0.1);
  EXPECT_NEAR(farthest_supervised, 3.6, 0.1);
}

}  // namespace
}  // namespace s2g::modeling

