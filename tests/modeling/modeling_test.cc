#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <map>

#include "s2g/core/mesh.h"
#include "s2g/eval/primitive_errors.h"
#include "s2g/eval/scene_eval.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/modeling/fitting.h"
#include "s2g/modeling/normals.h"
#include "s2g/modeling/preprocess.h"
#include "s2g/modeling/rsd.h"
#include "s2g/modeling/world_model.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/sensor.h"
#include "kinect_scan.h"
#include "temp_dir.h"

namespace s2g::modeling {
namespace {

struct Scanned {
  scenes::Scene scene;
  ModelingResult result;
  std::vector<std::uint32_t> gt_labels;  ///< the scan's ground-truth labels, point by point
};

Scanned ScanAndModel(const std::string& scene_name, std::uint64_t seed) {
  auto scene = testing::BuiltInScene(scene_name);
  const core::PointCloud cloud = testing::KinectScan(scene, seed);
  AutonomousOptions mo;
  mo.seed = seed;
  return {scene, ModelScan(cloud, mo), cloud.label};
}

// The modeled object that most of the ground-truth object's points were assigned to.
const ModeledObject* MatchByCentre(const WorldModel& w, const Eigen::Vector3d& centre) {
  const ModeledObject* best = nullptr;
  double best_d = 0.05;
  for (const auto& o : w.objects) {
    const double d = (o.mesh.Bounds().center() - centre).head<2>().norm();
    if (d < best_d) {
      best_d = d;
      best = &o;
    }
  }
  return best;
}

class modeling_BoxCanAccuracy : public ::testing::TestWithParam<std::uint64_t> {};

// With the realistic Kinect of issue 5 (noise shared over 15 px, 1/8 px disparity steps, projector
// shadows) the box's size errors grew from 0.5-0.9 mm (the idealised camera) to 3.2-6.4 mm and the
// can's axis errors from < 0.3 deg to 0.7-1.6 deg (seeds 1-3). The statistical outlier removal (issue 6)
// brought the box's back to 0.9-1.9 mm (the stray points had stretched its extent); the limits follow
// what was measured.
TEST_P(modeling_BoxCanAccuracy, TypesRightRadiusWithin2mmBoxWithin2point5mm) {
  const auto [scene, r, gt_labels] = ScanAndModel("tabletop/box_can", GetParam());
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.world.support_planes.size(), 1u);
  EXPECT_NEAR(-r.world.support_planes[0].plane.plane.d, 0.75, 0.003);
  EXPECT_EQ(r.world.objects.size(), 2u);
  const auto& can_gt = std::get<core::Cylinder>(scene.objects[0].primitive);
  const auto& box_gt = std::get<core::Box>(scene.objects[1].primitive);
  const ModeledObject* can = MatchByCentre(r.world, can_gt.center);
  const ModeledObject* box = MatchByCentre(r.world, box_gt.center);
  ASSERT_NE(can, nullptr);
  ASSERT_NE(box, nullptr);
  ASSERT_EQ(can->type(), "cylinder");
  ASSERT_EQ(box->type(), "box");
  const auto ce = eval::CompareCylinders(std::get<core::Cylinder>(can->params), can_gt);
  const auto be = eval::CompareBoxes(std::get<core::Box>(box->params), box_gt);
  std::cout << "seed " << GetParam() << ": can radius error " << ce.radius_m * 1000 << " mm, height "
            << ce.height_m * 1000 << " mm, axis " << ce.axis_angle_deg << " deg; box size error ["
            << be.size_m.transpose() * 1000 << "] mm, rotation " << be.rotation_deg << " deg\n";
  EXPECT_LT(std::abs(ce.radius_m), 0.002);
  EXPECT_LT(ce.axis_angle_deg, 2.5);
  EXPECT_LT(be.max_abs_size_m, 0.0025);
  EXPECT_LT(be.rotation_deg, 1.2);  // 0.21-0.81 measured
  // Segments: nearly all of each object's ground-truth points carry its model's label (the rest, at
  // the bottom edge, go to the support).
  ASSERT_EQ(gt_labels.size(), r.segments.label.size());
  for (const auto& [gt_label, model] : {std::pair{scene.objects[0].label, can}, std::pair{scene.objects[1].label, box}}) {
    std::size_t n = 0, right = 0;
    for (std::size_t i = 0; i < gt_labels.size(); ++i) {
      if (gt_labels[i] != gt_label) continue;
      ++n;
      right += r.segments.label[i] == model->label;
    }
    ASSERT_GT(n, 1000u);
    EXPECT_GT(static_cast<double>(right) / static_cast<double>(n), 0.9) << "ground-truth label " << gt_label;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, modeling_BoxCanAccuracy, ::testing::Values(1, 2, 3));

// tabletop/stacked: a box standing on a box, which Euclidean clustering merges. The horizontal face of
// the lower box inside the cluster is cut at, and both boxes are fitted, the upper standing on that
// face (issue 6, step 4). Measured over seeds 1-3: size errors of the base box 0.5-3.6 mm, of the top
// box 2.0-7.3 mm (turned 40 degrees on the lower one), their points' labels 92-97% right.
class modeling_Stacked : public ::testing::TestWithParam<std::uint64_t> {};
TEST_P(modeling_Stacked, StackedBoxesAreSplitIntoTwoBoxes) {
  const auto [scene, r, gt_labels] = ScanAndModel("tabletop/stacked", GetParam());
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.world.objects.size(), 3u);
  for (std::size_t g = 0; g < 2; ++g) {
    const auto& gt = scene.objects[g];
    const auto& box_gt = std::get<core::Box>(gt.primitive);
    // The model object holding most of the box's points.
    std::map<std::uint32_t, std::size_t> votes;
    std::size_t n = 0;
    for (std::size_t i = 0; i < gt_labels.size(); ++i)
      if (gt_labels[i] == gt.label) ++votes[r.segments.label[i]], ++n;
    const auto best = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    ASSERT_NE(best, votes.end());
    const ModeledObject* m = r.world.FindObject(best->first);
    ASSERT_NE(m, nullptr) << gt.name;
    ASSERT_EQ(m->type(), "box") << gt.name;
    const auto be = eval::CompareBoxes(std::get<core::Box>(m->params), box_gt);
    const double right = static_cast<double>(best->second) / static_cast<double>(n);
    std::cout << "seed " << GetParam() << " " << gt.name << ": size error [" << be.size_m.transpose() * 1000
              << "] mm, rotation " << be.rotation_deg << " deg, " << right << " of its points\n";
    EXPECT_LT(be.max_abs_size_m, g == 0 ? 0.0038 : 0.009) << gt.name;  // base box seed 3: 3.64 mm
    EXPECT_LT(be.rotation_deg, 1.5) << gt.name;  // 0.15-1.03 measured
    EXPECT_GT(right, 0.9) << gt.name;
  }
}
INSTANTIATE_TEST_SUITE_P(Seeds, modeling_Stacked, ::testing::Values(1, 2, 3));

// Objects touching side by side (tabletop/touching): Euclidean clustering gives two clusters for the
// four objects; the cut at the folds between them gives four objects of the right types. Measured
// over seeds 1-3: F@5mm 1.000 for the can and box_c, 0.926-1.000 for box_a, 0.781-0.995 for box_b (the
// fold's points go to the nearest piece, and some of box_b's to box_a), means 0.927-0.999; before the
// cut, two of the four had no model.
class modeling_Touching : public ::testing::TestWithParam<std::uint64_t> {};
TEST_P(modeling_Touching, TouchingObjectsAreCutAtTheirFolds) {
  const auto [scene, r, gt_labels] = ScanAndModel("tabletop/touching", GetParam());
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const eval::SceneMetrics m = eval::EvaluateWorld(scene, r.world, nullptr, nullptr, eval::SceneEvalOptions{});
  EXPECT_EQ(r.world.objects.size(), 4u);
  double sum = 0;
  for (const auto& o : m.objects) {
    std::cout << "seed " << GetParam() << " " << o.name << ": " << o.model_type;
    if (o.distances) std::cout << ", F@5mm " << o.distances->fscore;
    std::cout << "\n";
    EXPECT_EQ(o.model_type, o.gt_type) << o.name;
    ASSERT_TRUE(o.distances.has_value()) << o.name;
    // The can and the box beside it measured 1.000; box_a, against box_b, 0.926 and more.
    const double at_least = o.name == "box_b" ? 0.75 : o.name == "box_a" ? 0.9 : 0.98;
    EXPECT_GT(o.distances->fscore, at_least) << o.name;
    sum += o.distances->fscore;
  }
  EXPECT_GT(sum / static_cast<double>(m.objects.size()), 0.92);  // 0.927-0.999 measured
}
INSTANTIATE_TEST_SUITE_P(Seeds, modeling_Touching, ::testing::Values(1, 2, 3));

// Two supports in one view (shelf/two_boards: a board at 0.45 m and a shelf at 0.95 m, two objects on
// each; issue 6, step 4): both boards are support planes, each object stands on its own (world.json
// "stands_on"), and its model is fitted standing there. Before the shelves stage, the shelf was the
// only support and the two objects under it had no model.
class modeling_Shelves : public ::testing::TestWithParam<std::uint64_t> {};
TEST_P(modeling_Shelves, ObjectsOnEachBoardStandOnIt) {
  const auto [scene, r, gt_labels] = ScanAndModel("shelf/two_boards", GetParam());
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.world.support_planes.size(), 2u);
  std::vector<double> heights;
  for (const auto& sp : r.world.support_planes) heights.push_back(-sp.plane.plane.d / sp.plane.plane.normal.z());
  std::sort(heights.begin(), heights.end());
  EXPECT_NEAR(heights[0], 0.45, 0.0006);  // 0.24-0.29 mm off measured
  EXPECT_NEAR(heights[1], 0.95, 0.0006);
  const eval::SceneMetrics m = eval::EvaluateWorld(scene, r.world, nullptr, nullptr, eval::SceneEvalOptions{});
  EXPECT_EQ(r.world.objects.size(), 4u);
  ASSERT_TRUE(m.support_height_error_m.has_value());
  EXPECT_LT(std::abs(*m.support_height_error_m), 0.0006);
  for (const auto& o : m.objects) {
    ASSERT_TRUE(o.model_label.has_value()) << o.name;
    const ModeledObject* mo = r.world.FindObject(*o.model_label);
    const scenes::SceneObject* gt = scene.FindObject(o.gt_label);
    ASSERT_NE(mo, nullptr);
    ASSERT_NE(gt, nullptr);
    std::cout << "seed " << GetParam() << " " << o.name << ": " << o.model_type << ", stands at "
              << -mo->stands_on.d << " m, F@5mm " << (o.distances ? o.distances->fscore : 0.0) << "\n";
    EXPECT_EQ(o.model_type, o.gt_type) << o.name;
    EXPECT_NEAR(-mo->stands_on.d / mo->stands_on.normal.z(), -gt->stands_on.d, 0.0006) << o.name;
    ASSERT_TRUE(o.distances.has_value()) << o.name;
    EXPECT_GT(o.distances->fscore, 0.82) << o.name;  // 0.834 (high_can, seed 1: radius +2.4 mm) to 1.000 measured
  }
  // The boards' tops are the support's (their front edges, 6-7% of their points, are not: a table's
  // aren't either).
  std::size_t n = 0, right = 0;
  for (std::size_t i = 0; i < gt_labels.size(); ++i)
    if (gt_labels[i] == core::kLabelSupport) ++n, right += r.segments.label[i] == core::kLabelSupport;
  ASSERT_GT(n, 10000u);
  std::cout << "seed " << GetParam() << ": " << static_cast<double>(right) / static_cast<double>(n) << " of the boards' points on a support\n";
  EXPECT_GT(static_cast<double>(right) / static_cast<double>(n), 0.92);  // 0.934-0.936 measured
}
INSTANTIATE_TEST_SUITE_P(Seeds, modeling_Shelves, ::testing::Values(1, 2, 3));

TEST(modeling_Fitting, CylinderRefinementIsUnbiasedUnderNoise) {
  // Points on a cylinder r = 0.04 with 3 mm radial noise: the geometric refinement stays unbiased,
  // where minimising dist^2 - r^2 would give ~sqrt(r^2 + sigma^2).
  core::Rng rng(5);
  core::Cylinder gt;
  gt.center = Eigen::Vector3d(0.1, -0.2, 0.8);
  gt.axis = Eigen::Vector3d(0.1, 0.05, 1).normalized();
  gt.radius = 0.04;
  gt.height = 0.2;
  const Eigen::Vector3d u = core::AnyOrthogonal(gt.axis), v = gt.axis.cross(u);
  OrientedPoints pts;
  const int n = 4000;
  pts.p.resize(3, n);
  pts.n.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const double th = rng.Uniform(-1.2, 1.2), h = rng.Uniform(-0.1, 0.1);  // a single view sees ~140 deg
    const Eigen::Vector3d radial = std::cos(th) * u + std::sin(th) * v;
    pts.p.col(i) = gt.center + h * gt.axis + (gt.radius + rng.Normal(0, 0.003)) * radial;
    pts.n.col(i) = radial;
  }
  CylinderFitOptions o;
  o.inlier_threshold_m = 0.012;
  const CylinderFit fit = FitCylinder(pts, o, rng);
  ASSERT_TRUE(fit.status.ok()) << fit.status.message();
  EXPECT_NEAR(fit.cylinder.radius, 0.04, 0.0008);
  EXPECT_LT(std::acos(std::min(1.0, std::abs(fit.cylinder.axis.dot(gt.axis)))) * 180 / M_PI, 2.0);
  EXPECT_GT(fit.inliers.size(), 3900u);
}

TEST(modeling_Fitting, PlaneRansacFindsTheTableNotTheBox) {
  core::Rng rng(3);
  Eigen::Matrix3Xd p(3, 3000);
  for (int i = 0; i < 2000; ++i) p.col(i) << rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), 0.75 + rng.Normal(0, 0.002);
  for (int i = 2000; i < 3000; ++i) p.col(i) << rng.Uniform(-0.1, 0.1), -0.1, rng.Uniform(0.75, 0.9);  // a vertical face
  PlaneFitOptions o;
  o.normal_prior = Eigen::Vector3d::UnitZ();
  const PlaneFit f = FitPlane(p, o, rng);
  ASSERT_TRUE(f.status.ok());
  EXPECT_GT(f.plane.normal.z(), 0.999);
  EXPECT_NEAR(-f.plane.d, 0.75, 0.001);
  EXPECT_NEAR(f.rms_m, 0.002, 0.0004);
  EXPECT_GE(f.inliers.size(), 1990u);
  EXPECT_LE(f.inliers.size(), 2100u);
}

// RANSAC with normals: the front face of a table, a strip 5 cm high and a metre long, lies within
// 1 cm of planes tilted up to 15 deg from up; by distance alone one of them takes the whole strip, but
// its points' normals (horizontal) are 75 deg or more from such a plane's, so with normals none holds.
TEST(modeling_Fitting, PlaneRansacWithNormalsTakesNoStripForAPlane) {
  core::Rng rng(5);
  Eigen::Matrix3Xd p(3, 3000), n(3, 3000);
  for (int i = 0; i < 3000; ++i) {
    p.col(i) << rng.Uniform(-0.5, 0.5), -0.4 + rng.Normal(0, 0.001), rng.Uniform(0.70, 0.75);
    n.col(i) = Eigen::Vector3d(0, -1, 0);
  }
  PlaneFitOptions o;
  o.normal_prior = Eigen::Vector3d::UnitZ();
  o.max_angle_deg = 15;
  const PlaneFit by_distance = FitPlane(p, o, rng);
  ASSERT_TRUE(by_distance.status.ok());
  EXPECT_GT(by_distance.inliers.size(), 1500u);  // a tilted plane through the strip
  o.normals = &n;
  const PlaneFit with_normals = FitPlane(p, o, rng);
  EXPECT_FALSE(with_normals.status.ok());
}

// A box standing on z = 0 (yaw 20 deg; two sides seen) whose cluster also holds a curved part, an arc of
// a 6 cm cylinder whose normals turn from 5 to 35 deg past the box's yaw (clutter leaning on it). Normals
// with 1 deg noise, the RSD from them (rsd.h defaults). The yaw's sample consensus counts the arc's
// normals near the box's as inliers; weighted by their minimal radius (the paper, Sec. IV-C), they
// count less. Returns the yaw error (deg) with and without the RSD.
std::pair<double, double> BoxYawErrorWithCurvedClutter(std::uint64_t seed) {
  core::Rng rng(seed, 7);
  const double yaw = 20 * M_PI / 180;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Vector3d> p, n;
  auto add = [&](const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
    p.push_back(point);
  // Drawn z first (GCC's order as arguments, unspecified in C++): the same data under clang.
    const double z = rng.Normal(0, 0.0175), y = rng.Normal(0, 0.0175), x = rng.Normal(0, 0.0175);
    n.push_back((normal + Eigen::Vector3d(x, y, z)).normalized());
  };
  // Faces +x (8 x 15 cm) and +y (12 x 15 cm) of a 12 x 8 x 15 cm box at the origin, 3 mm apart.
  // Each point's z drawn first (GCC's order as arguments, unspecified in C++): the same under clang.
  for (int i = 0; i < 1333; ++i) {
    const double z = rng.Uniform(0, 0.15), y = rng.Uniform(-0.04, 0.04);
    add(R * Eigen::Vector3d(0.06, y, z), R.col(0));
  }
  for (int i = 0; i < 2000; ++i) {
    const double z = rng.Uniform(0, 0.15), x = rng.Uniform(-0.06, 0.06);
    add(R * Eigen::Vector3d(x, 0.04, z), R.col(1));
  }
  // The arc, beside the +x face, denser (nearer the sensor).
  const Eigen::Vector3d axis_at = R * Eigen::Vector3d(0.06, -0.1, 0);
  for (int i = 0; i < 1500; ++i) {
    const double a = yaw + rng.Uniform(5, 35) * M_PI / 180;
    const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0);
    add(axis_at + 0.06 * radial + Eigen::Vector3d(0, 0, rng.Uniform(0, 0.15)), radial);
  }
  OrientedPoints op;
  op.p.resize(3, static_cast<Eigen::Index>(p.size()));
  op.n.resize(3, static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) op.p.col(static_cast<Eigen::Index>(i)) = p[i], op.n.col(static_cast<Eigen::Index>(i)) = n[i];
  std::vector<int> all(p.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const core::Plane table{Eigen::Vector3d::UnitZ(), 0.0};
  auto yaw_error = [&](const OrientedPoints& points) {
    core::Rng fit_rng(seed, 8);
    const BoxFit fit = FitBoxOnPlane(points, table, BoxFitOptions{}, fit_rng);
    EXPECT_TRUE(fit.status.ok()) << fit.status.message();
    const double a = std::atan2(fit.box.rotation(1, 0), fit.box.rotation(0, 0)) - yaw;
    const double m = std::fmod(std::abs(a), M_PI / 2);
    return std::min(m, M_PI / 2 - m) * 180 / M_PI;
  };
  const double without = yaw_error(op);
  const RsdOptions rsd;
  op.r_min = EstimateRsd(op.p, all, op.n, rsd).r_min;
  op.r_cap_m = rsd.plane_radius_m;
  return {yaw_error(op), without};
}

TEST(modeling_Fitting, BoxYawWeightedByTheMinimalRadiusIgnoresCurvedClutter) {
  double with = 0, without = 0;
  constexpr int kSeeds = 5;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const auto [w, wo] = BoxYawErrorWithCurvedClutter(seed);
    std::cout << "seed " << seed << ": yaw error " << w << " deg with the RSD, " << wo << " deg without\n";
    with += w / kSeeds, without += wo / kSeeds;
  }
  std::cout << "mean yaw error " << with << " deg with the RSD, " << without << " deg without\n";
  // Measured: 1.50 deg with the RSD (1.23-1.59), 3.38 without (3.33-3.43).
  EXPECT_LT(with, 1.7);
  EXPECT_GT(without, 3.0);
  EXPECT_LT(with, 0.5 * without);
}

// industrial/corner_pipes at 2.2-2.5 m, where the Kinect's depth steps are 14-18 mm: Euclidean
// clustering breaks the pipes into dozens of pieces (43-44 model objects for 5 before the join);
// joined where one primitive explains them, each pipe is one cylinder. Up is detected (walls and
// floor in view).
TEST(modeling_Pipeline, CornerPipesPiecesJoinIntoOneCylinderEach) {
  const auto [scene, r, gt_labels] = ScanAndModel("industrial/corner_pipes", 1);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_LT(std::acos(std::min(1.0, r.world.derived.up.z())) * 180 / M_PI, 1.0);
  EXPECT_LE(r.world.objects.size(), 5u);
  for (const auto& gt : scene.objects) {
    if (gt.shape != scenes::Shape::kCylinder) continue;
    const auto& c_gt = std::get<core::Cylinder>(gt.primitive);
    const ModeledObject* m = nullptr;
    for (const auto& o : r.world.objects)
      if (o.type() == "cylinder" && (std::get<core::Cylinder>(o.params).center - c_gt.center).norm() < 0.1) m = &o;
    ASSERT_NE(m, nullptr) << gt.name;
    const auto e = eval::CompareCylinders(std::get<core::Cylinder>(m->params), c_gt);
    std::cout << gt.name << ": radius error " << e.radius_m * 1000 << " mm, axis " << e.axis_angle_deg << " deg\n";
    // -1.9 and -4.1 mm measured (-2.0 and -3.5 before the statistical outlier removal, which trims the
    // 14-18 mm depth steps' outer points).
    EXPECT_LT(std::abs(e.radius_m), 0.0045) << gt.name;
    EXPECT_LT(e.axis_angle_deg, 0.25) << gt.name;  // 0.03 and 0.12 measured
  }
}

// A tall box seen face on from below its top: only its front face is in view, so its depth is not
// observed and the model says so (issue 6, "Must show"); the box of box_can, seen on two sides and
// the top, is not flagged.
TEST(modeling_Pipeline, BoxSeenFromOneSideOnlyIsFlagged) {
  const auto spec = scenes::ParseSceneSpec(
      "name: one_side\n"
      "support: {size: [1.2, 0.8, 0.05], height: 0.75}\n"
      "objects:\n"
      "  - {name: box, shape: box, size: [0.20, 0.10, 0.40], position: [0.0, 0.1]}\n"
      "sensor: {model: kinect_v1, position: [0.0, -0.9, 1.05], look_at: [0.0, 0.1, 0.85]}\n",
      "one_side.yaml", ".");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  const auto scene = scenes::CompileScene(spec.value()).value();
  AutonomousOptions mo;
  mo.up = Eigen::Vector3d::UnitZ();
  const ModelingResult r = ModelScan(testing::KinectScan(scene, 1), mo);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.world.objects.size(), 1u);
  const ModeledObject& box = r.world.objects[0];
  std::cout << "face on: " << box.type() << ", " << box.seen_faces << " faces seen\n";
  EXPECT_EQ(box.type(), "box");
  EXPECT_EQ(box.seen_faces, 1);
  EXPECT_TRUE(box.one_side_only);

  const auto box_can = ScanAndModel("tabletop/box_can", 1).result;
  for (const auto& o : box_can.world.objects) {
    EXPECT_FALSE(o.one_side_only) << o.type();
    if (o.type() == "box") {
      EXPECT_EQ(o.seen_faces, 3);  // two sides and the top
    }
  }
}

// Veiling points on the project's own Hokuyo model (utm30lx_tilt, sigma 1 cm: a spot split by a jump
// edge returns a point between the surfaces). JumpEdgePoints at 10 deg removes 88 of the 91 returns
// more than 2.5 sigma from every ground-truth surface of tabletop/box_can (seed 1), 2.0% of those
// nearer, and 0.36% of those within 5 mm (50 of 13 893).
TEST(modeling_JumpEdges, HokuyoVeilingPointsAreRemoved) {
  const auto scene = testing::BuiltInScene("tabletop/box_can");
  const sim::SceneRaycaster rc(scene);
  sim::ScanOptions options;
  options.seed = 1;
  const core::PointCloud scan =
      sim::ScanScene(scene, rc, *sim::MakeSensor("utm30lx_tilt").value(), sim::SensorPose(scene.sensor), options).cloud;
  ASSERT_TRUE(scan.organized());
  core::TriangleMesh truth = scene.SupportMesh();
  for (const auto& o : scene.objects) truth.Append(o.mesh);
  const core::AabbTree tree(truth);
  const std::vector<bool> veil = JumpEdgePoints(scan, 10.0);
  // Returns by their distance to the truth: over 25 mm, under it, under 5 mm; and how many removed.
  std::array<std::size_t, 3> all{}, removed{};
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.valid(i)) continue;
    const double d = tree.ClosestPoint(scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>()).distance;
    for (std::size_t k : d > 0.025 ? std::vector<std::size_t>{0} : d < 0.005 ? std::vector<std::size_t>{1, 2} : std::vector<std::size_t>{1}) {
      ++all[k];
      removed[k] += veil[i];
    }
  }
  std::array<double, 3> share{};
  for (std::size_t k = 0; k < 3; ++k) share[k] = static_cast<double>(removed[k]) / static_cast<double>(all[k]);
  std::cout << "removed: " << removed[0] << " of " << all[0] << " returns over 25 mm off the surfaces, " << removed[1]
            << " of " << all[1] << " under, " << removed[2] << " of " << all[2] << " under 5 mm\n";
  ASSERT_GT(all[0], 50u);
  EXPECT_GT(share[0], 0.93);
  EXPECT_LT(share[1], 0.025);
  EXPECT_LT(share[2], 0.005);
}

// Every threshold the pipeline derives from the data is in world.json and reads back: the support's
// noise per 25 cm of range, and per object its inlier threshold (3 sigma at its range, at least the
// support's) and its outlier limit.
TEST(modeling_Pipeline, DerivedThresholdsAreRecordedInWorldJson) {
  const auto r = ScanAndModel("tabletop/box_can", 1).result;
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const testing::TempDir dir("derived");
  ASSERT_TRUE(WriteWorldModel(dir / "model", r.world, r.segments).ok());
  const auto back = ReadWorldModel(dir / "model");
  ASSERT_TRUE(back.ok()) << back.status().message();
  const Derived& d = back.value().derived;
  EXPECT_DOUBLE_EQ(d.range_bin_m, 0.25);
  ASSERT_EQ(d.noise_sigma_by_range_m, r.world.derived.noise_sigma_by_range_m);
  ASSERT_GE(d.noise_sigma_by_range_m.size(), 4u);  // the table spans 0.75-1.25 m or more
  std::cout << "noise by range:";
  for (double sg : d.noise_sigma_by_range_m) std::cout << " " << sg * 1000;
  std::cout << " mm\n";
  ASSERT_EQ(back.value().objects.size(), r.world.objects.size());
  for (std::size_t i = 0; i < r.world.objects.size(); ++i) {
    const ModeledObject& o = back.value().objects[i];
    EXPECT_NEAR(o.stands_on.d, r.world.support_planes[0].plane.plane.d, 1e-12);  // both on the table
    EXPECT_NEAR((o.stands_on.normal - r.world.objects[i].stands_on.normal).norm(), 0.0, 1e-12);
    std::cout << o.type() << ": threshold " << o.fit_threshold_m * 1000 << " mm, outliers beyond "
              << o.outlier_distance_m * 1000 << " mm\n";
    EXPECT_DOUBLE_EQ(o.fit_threshold_m, r.world.objects[i].fit_threshold_m);
    EXPECT_DOUBLE_EQ(o.outlier_distance_m, r.world.objects[i].outlier_distance_m);
    // Measured: both at the support's 5 mm (their ranges' 3 sigma is below it), outliers beyond 8.8 mm
    // (can) and 9.4 mm (box) of mean neighbour distance (the Kinect's points lie 1.5-2 mm apart at 1 m).
    EXPECT_GE(o.fit_threshold_m, d.inlier_threshold_m);
    EXPECT_LT(o.fit_threshold_m, 1.2 * d.inlier_threshold_m);
    EXPECT_GT(o.outlier_distance_m, 0.007);
    EXPECT_LT(o.outlier_distance_m, 0.012);
  }
}

// What the RSD reads on a simulated Kinect scan (tabletop/box_can, seed 1) with PCA normals and with
// the MLS's. The paper's boxes start from "enough points with a capped minimal radius"; on the
// Kinect's noise neither gives that: the minimal radius comes from the largest angle per distance
// interval, which the noise sets. Measured: the box's faces 30 mm median (PCA) and 39 mm (MLS), capped
// at 0.5% and 0.9% of the points; the can (r 33 mm) 24 and 29 mm. So the fits use it softly, as
// weights and one more start rather than hard thresholds (README, "The RSD in the fits").
TEST(modeling_Rsd, OnKinectPointsWithPcaAndMlsNormals) {
  const auto scene = testing::BuiltInScene("tabletop/box_can");
  const core::PointCloud scan = testing::KinectScan(scene, 1);
  Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(scan.size()));
  for (Eigen::Index i = 0; i < P.cols(); ++i) P.col(i) = scan.xyz.col(i).cast<double>();
  const Eigen::Vector3d eye = scan.X_WS.translation();
  for (const auto& obj : scene.objects) {
    std::vector<int> idx;
    ImagePixels image{scan.width, scan.height, {}};
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.valid(i) && scan.label[i] == obj.label) idx.push_back(static_cast<int>(i)), image.pixel.push_back(static_cast<int>(i));
    ASSERT_GT(idx.size(), 1000u);
    CleanOptions co;
    co.outlier_std_mul = std::numeric_limits<double>::infinity();
    const Cleaned mls = CleanPoints(P, idx, eye, co, &image);
    std::vector<int> all(idx.size());
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
    for (const bool smoothed : {false, true}) {
      const Eigen::Matrix3Xd pts = smoothed ? mls.points.p : Eigen::Matrix3Xd(P(Eigen::all, idx));
      const Eigen::Matrix3Xd n = smoothed ? mls.points.n : EstimateNormals(P, idx, 30, eye);
      const Rsd rsd = EstimateRsd(pts, all, n, RsdOptions{});
      std::vector<double> r;
      std::size_t capped = 0;
      for (Eigen::Index i = 0; i < rsd.r_min.size(); ++i)
        if (std::isfinite(rsd.r_min[i])) r.push_back(rsd.r_min[i]), capped += rsd.r_min[i] >= 0.2;
      std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
      const double median = r[r.size() / 2], share = static_cast<double>(capped) / static_cast<double>(r.size());
      std::cout << obj.name << (smoothed ? " MLS" : " PCA") << " normals: median r_min " << median * 1000
                << " mm, capped " << share << "\n";
      if (obj.name == "can") {
        EXPECT_NEAR(median, smoothed ? 0.029 : 0.0235, 0.003);
      } else {
        EXPECT_NEAR(median, smoothed ? 0.0385 : 0.030, 0.004);
        EXPECT_LT(share, smoothed ? 0.015 : 0.008);
      }
    }
  }
}

TEST(modeling_Pipeline, SameSeedSameWorld) {
  const auto a = ScanAndModel("tabletop/box_can", 9).result;
  const auto b = ScanAndModel("tabletop/box_can", 9).result;
  ASSERT_EQ(a.world.objects.size(), b.world.objects.size());
  for (std::size_t i = 0; i < a.world.objects.size(); ++i) {
    EXPECT_EQ(a.world.objects[i].mesh.vertices, b.world.objects[i].mesh.vertices);
    EXPECT_EQ(a.world.objects[i].fit_inliers, b.world.objects[i].fit_inliers);
  }
  EXPECT_EQ(a.segments.label, b.segments.label);
}

// Every point twice (issue 10's duplicate points: a cloud merged with itself): the same objects, of
// the same types, in the same places, and no NaN anywhere.
TEST(modeling_Pipeline, DuplicatedPointsGiveTheSameObjects) {
  const scenes::Scene scene = testing::BuiltInScene("tabletop/box_can");
  const core::PointCloud once = testing::Unorganized(testing::KinectScan(scene, 1));
  std::vector<int> twice;
  for (int i = 0; i < static_cast<int>(once.size()); ++i) twice.insert(twice.end(), {i, i});
  AutonomousOptions o;
  o.seed = 1;
  const ModelingResult a = ModelScan(once, o), b = ModelScan(once.Select(twice), o);
  ASSERT_TRUE(a.status.ok() && b.status.ok()) << b.status.message();
  ASSERT_EQ(a.world.objects.size(), 2u);
  ASSERT_EQ(b.world.objects.size(), a.world.objects.size());
  for (const ModeledObject& x : a.world.objects) {
    const ModeledObject* y = MatchByCentre(b.world, x.mesh.Bounds().center());
    ASSERT_NE(y, nullptr);
    EXPECT_EQ(y->type(), x.type());
    EXPECT_TRUE(y->mesh.vertices.allFinite());
    const double off = (y->mesh.Bounds().sizes() - x.mesh.Bounds().sizes()).cwiseAbs().maxCoeff();
    std::cout << x.type() << ": bounds differ by " << off * 1000 << " mm with every point twice\n";
    EXPECT_LT(off, 0.0025) << x.type();  // measured: box 2.10 mm (its extent from the outlier removal), can 0.28 mm
  }
}

}  // namespace
}  // namespace s2g::modeling
