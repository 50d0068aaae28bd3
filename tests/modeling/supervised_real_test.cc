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

#include "s2g/core/io.h"
#include "s2g/core/rng.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/modeling/supervised.h"

namespace s2g::modeling {
namespace {
namespace fs = std::filesystem;

const fs::path kMosd = fs::path(S2G_SHARED_DIR) / "data" / "real" / "mosd-learn";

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
  std::vector<double> sorted = r;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double sigma = 1.4826 * sorted[sorted.size() / 2];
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

struct Found {
  bool ok = false;
  double normal_deg = 0, offset_mm = 0, iou = 0;
  std::string why;
};

// Runs one plane operation and scores it against the reference table.
Found RunPlane(const core::PointCloud& c, const Table& t, std::vector<Eigen::Vector3d> seeds) {
  SeedFile file;
  SeedOp op;
  op.kind = SeedOpKind::kPlane;
  op.id = "table";
  op.seeds = std::move(seeds);
  file.ops = {op};
  const SupervisedResult r = ModelSupervised(c, file, SupervisedOptions{});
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
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(kMosd))
    if (e.path().extension() == ".pcd") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  for (const auto& path : paths) {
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
      std::vector<std::pair<double, int>> d;
      for (std::size_t j = 0; j < c.size(); ++j)
        if (c.xyz.col(static_cast<Eigen::Index>(j)).allFinite())
          d.emplace_back((c.xyz.col(static_cast<Eigen::Index>(j)).cast<double>() - p).squaredNorm(), static_cast<int>(j));
      std::partial_sort(d.begin(), d.begin() + 50, d.end());
      bool all_table = true;
      for (int m = 0; m < 50; ++m) all_table &= c.label[static_cast<std::size_t>(d[m].second)] >= 1 && c.label[static_cast<std::size_t>(d[m].second)] <= 9;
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

}  // namespace
}  // namespace s2g::modeling

