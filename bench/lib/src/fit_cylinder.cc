#include "s2g/bench/fit_cylinder.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Shape_detection/Efficient_RANSAC.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>

#include "s2g/core/rng.h"
#include "s2g/modeling/fitting.h"
#include "s2g/modeling/normals.h"

namespace s2g::bench {
using core::Status;

Status FitCylinderBenchOptions::Validate() const {
  if (trials < 1 || points < 100) return Status::Fail("fit-cylinder bench: need trials >= 1 and points >= 100");
  if (!(radius_m > 0 && height_m > 0 && sigma_m >= 0)) return Status::Fail("fit-cylinder bench: need radius, height > 0, sigma >= 0");
  if (normal_neighbours < 3) return Status::Fail("fit-cylinder bench: normal_neighbours must be at least 3");
  return Status::Ok();
}

std::string FitCylinderRow::Line() const {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "method=" << method << " config=" << config << " radius_err_mm=" << radius_err_mm
    << " axis_err_deg=" << axis_err_deg << " ms=" << ms << " normals_ms=" << normals_ms << " failures=" << failures;
  return s.str();
}

namespace {
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

// One noisy half-view of a cylinder, seen from the origin.
struct View {
  Eigen::Vector3d axis, center;
  Cloud::Ptr xyz{new Cloud};
};
View MakeView(const FitCylinderBenchOptions& o, core::Rng& rng) {
  View v;
  // Standing roughly upright in a camera frame (y down), tilted up to 20 degrees, about 1 m away.
  const double tilt = rng.Uniform(0, 20) * M_PI / 180, az = rng.Uniform(0, 2 * M_PI);
  v.axis = Eigen::Vector3d(std::sin(tilt) * std::cos(az), -std::cos(tilt), std::sin(tilt) * std::sin(az)).normalized();
  // z first: the order GCC gave the three draws as the constructor's arguments (generate.cc, DrawLathe).
  const double z = rng.Uniform(0.9, 1.1), y = rng.Uniform(-0.1, 0.1), x = rng.Uniform(-0.1, 0.1);
  v.center = Eigen::Vector3d(x, y, z);
  const Eigen::Vector3d e1 = core::AnyOrthogonal(v.axis), e2 = v.axis.cross(e1);
  while (static_cast<int>(v.xyz->size()) < o.points) {
    const double phi = rng.Uniform(0, 2 * M_PI), h = rng.Uniform(-0.5, 0.5) * o.height_m;
    const Eigen::Vector3d n = std::cos(phi) * e1 + std::sin(phi) * e2;
    const Eigen::Vector3d p = v.center + h * v.axis + o.radius_m * n;
    if (n.dot(-p) <= 0) continue;  // the far half: hidden
    const Eigen::Vector3f q = (p + o.sigma_m * rng.Normal() * p.normalized()).cast<float>();
    v.xyz->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  return v;
}

pcl::PointCloud<pcl::Normal>::Ptr Normals(const Cloud::Ptr& xyz, int k) {
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(xyz);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setKSearch(k);
  ne.setViewPoint(0, 0, 0);
  ne.compute(*normals);
  return normals;
}

struct Fit {
  double radius;
  Eigen::Vector3d axis;
  double normals_ms;  // of the method's time, its normal estimation
};
double MsSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
// A method: from the points (and the k of the normals it estimates) to a cylinder, or nothing.
using Method = std::function<std::optional<Fit>(const Cloud::Ptr&, int)>;

// Ours: our normals (modeling::EstimateNormals, the same k nearest), our fit.
std::optional<Fit> Ours(const Cloud::Ptr& xyz, int k) {
  modeling::OrientedPoints op;
  op.p.resize(3, static_cast<Eigen::Index>(xyz->size()));
  for (std::size_t i = 0; i < xyz->size(); ++i) op.p.col(static_cast<Eigen::Index>(i)) = (*xyz)[i].getVector3fMap().cast<double>();
  std::vector<int> all(xyz->size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const auto t0 = Clock::now();
  op.n = modeling::EstimateNormals(op.p, all, k, Eigen::Vector3d::Zero());
  const double normals_ms = MsSince(t0);
  modeling::CylinderFitOptions o;  // free axis, as the peers; 5 mm
  core::Rng rng(1);
  const auto f = modeling::FitCylinder(op, o, rng);
  if (!f.status.ok()) return std::nullopt;
  return Fit{f.cylinder.radius, f.cylinder.axis, normals_ms};
}

Method Pcl(int iterations) {
  return [iterations](const Cloud::Ptr& xyz, int k) -> std::optional<Fit> {
    const auto t0 = Clock::now();
    const auto normals = Normals(xyz, k);
    const double normals_ms = MsSince(t0);
    pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_CYLINDER);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setNormalDistanceWeight(0.1);
    seg.setMaxIterations(iterations);
    seg.setDistanceThreshold(0.005);
    seg.setRadiusLimits(0.005, 0.5);
    seg.setInputCloud(xyz);
    seg.setInputNormals(normals);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients c;
    seg.segment(inliers, c);
    if (c.values.size() != 7) return std::nullopt;
    return Fit{c.values[6], Eigen::Vector3d(c.values[3], c.values[4], c.values[5]).normalized(), normals_ms};
  };
}

Method Cgal(double epsilon) {
  return [epsilon](const Cloud::Ptr& xyz, int k) -> std::optional<Fit> {
    const auto t0 = Clock::now();
    const auto normals = Normals(xyz, k);
    const double normals_ms = MsSince(t0);
    using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Pwn = std::pair<Kernel::Point_3, Kernel::Vector_3>;
    using Pwns = std::vector<Pwn>;
    using Traits = CGAL::Shape_detection::Efficient_RANSAC_traits<Kernel, Pwns, CGAL::First_of_pair_property_map<Pwn>,
                                                                  CGAL::Second_of_pair_property_map<Pwn>>;
    using Ransac = CGAL::Shape_detection::Efficient_RANSAC<Traits>;
    using Cylinder = CGAL::Shape_detection::Cylinder<Traits>;
    Pwns pwn;
    pwn.reserve(xyz->size());
    for (std::size_t i = 0; i < xyz->size(); ++i) {
      const auto& n = (*normals)[i];
      if (!std::isfinite(n.normal_x)) continue;
      const auto& p = (*xyz)[i];
      pwn.emplace_back(Kernel::Point_3(p.x, p.y, p.z), Kernel::Vector_3(n.normal_x, n.normal_y, n.normal_z));
    }
    Ransac ransac;
    ransac.set_input(pwn);
    ransac.add_shape_factory<Cylinder>();
    Ransac::Parameters prm;
    prm.epsilon = epsilon;
    prm.cluster_epsilon = 0.01;  // points of one shape lie within 1 cm of each other (the view's spacing is ~2 mm)
    prm.normal_threshold = 0.9;  // 25 degrees
    prm.min_points = pwn.size() / 10;
    prm.probability = 0.05;  // CGAL's default
    ransac.detect(prm);
    const Cylinder* best = nullptr;
    for (const auto& s : ransac.shapes())
      if (const auto* c = dynamic_cast<const Cylinder*>(s.get()))
        if (!best || c->indices_of_assigned_points().size() > best->indices_of_assigned_points().size()) best = c;
    if (!best) return std::nullopt;
    const auto d = best->axis().to_vector();
    return Fit{best->radius(), Eigen::Vector3d(d.x(), d.y(), d.z()).normalized(), normals_ms};
  };
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

std::vector<FitCylinderRow> BenchFitCylinder(const FitCylinderBenchOptions& o) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  struct Entry {
    FitCylinderRow row;
    Method fit;
    std::vector<double> radius, axis, ms, normals_ms;
  };
  std::vector<Entry> entries;
  entries.push_back({{"s2g", "pairs_500_refined_5mm"}, Ours, {}, {}, {}, {}});
  entries.push_back({{"pcl", "iterations_10000_weight_0.1_5mm"}, Pcl(10000), {}, {}, {}, {}});
  entries.push_back({{"pcl", "iterations_200_weight_0.1_5mm"}, Pcl(200), {}, {}, {}, {}});
  entries.push_back({{"cgal", "efficient_ransac_eps_5mm"}, Cgal(0.005), {}, {}, {}, {}});
  entries.push_back({{"cgal", "efficient_ransac_eps_2mm"}, Cgal(0.002), {}, {}, {}, {}});
  // CGAL's sample consensus draws from its global generator, seeded from the clock by default.
  CGAL::get_default_random() = CGAL::Random(static_cast<unsigned>(o.seed));
  for (int t = 0; t < o.trials; ++t) {
    core::Rng rng(o.seed, static_cast<std::uint64_t>(t));
    const View v = MakeView(o, rng);
    for (Entry& e : entries) {
      const auto t0 = Clock::now();
      const auto fit = e.fit(v.xyz, o.normal_neighbours);
      e.ms.push_back(MsSince(t0));
      if (!fit) {
        ++e.row.failures;
        continue;
      }
      e.normals_ms.push_back(fit->normals_ms);
      e.radius.push_back(std::abs(fit->radius - o.radius_m) * 1000);
      e.axis.push_back(std::acos(std::clamp(std::abs(fit->axis.dot(v.axis)), 0.0, 1.0)) * 180 / M_PI);
    }
  }
  std::vector<FitCylinderRow> rows;
  for (Entry& e : entries) {
    e.row.radius_err_mm = Median(e.radius);
    e.row.axis_err_deg = Median(e.axis);
    e.row.ms = Median(e.ms);
    e.row.normals_ms = Median(e.normals_ms);
    rows.push_back(e.row);
  }
  return rows;
}

}  // namespace s2g::bench
