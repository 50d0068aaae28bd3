// Issue 6's accuracy goals on generated tabletops (scenes/generate.h): each scene scanned by the
// simulated Kinect v1 at 0.8-1.2 m, modeled autonomously, every object scored against its ground
// truth (eval::EvaluateWorld) and the objects of all scenes aggregated (eval::SummarizeObjects).
// `ctest -R modeling_GeneratedTabletops -V` prints one row per object and one per goal.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "s2g/core/mesh.h"
#include "s2g/eval/aggregate.h"
#include "s2g/eval/scene_eval.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/scenes/generate.h"
#include "s2g/scenes/scene.h"
#include "kinect_scan.h"

namespace s2g::modeling {
namespace {

constexpr std::uint64_t kFirstSeed = 1, kScenes = 30;  // generated/tabletop-1 .. -30

// The size of a ground-truth object, for the rows: a box's "120x60x150", else "r 40 h 120" (mm).
std::string SizeOf(const scenes::SceneObject& o) {
  char buf[64];
  if (const auto* b = std::get_if<core::Box>(&o.primitive)) {
    std::snprintf(buf, sizeof buf, "%.0fx%.0fx%.0f", b->size.x() * 1000, b->size.y() * 1000, b->size.z() * 1000);
  } else {
    const Eigen::Vector3d s = o.mesh.Bounds().sizes();
    std::snprintf(buf, sizeof buf, "r %.0f h %.0f", 0.5 * std::max(s.x(), s.y()) * 1000, s.z() * 1000);
  }
  return buf;
}

// The share of an object's surface that the sensor would see were it alone but that other objects
// hide: of kOcclusionSamples surface samples whose ray from the sensor first meets the object at the
// sample (within 1 mm), those whose ray meets another object first. The Kinect's projector shadows
// are not counted.
constexpr std::size_t kOcclusionSamples = 1000;
double OccludedShare(const scenes::Scene& scene, std::size_t index, const std::vector<core::AabbTree>& trees) {
  const Eigen::Vector3d eye = scene.sensor.position;
  core::Rng rng(index, 7);
  const Eigen::Matrix3Xd s = core::SampleSurface(scene.objects[index].mesh, kOcclusionSamples, rng);
  std::size_t seen = 0, hidden = 0;
  for (Eigen::Index i = 0; i < s.cols(); ++i) {
    const double d = (s.col(i) - eye).norm();
    const Eigen::Vector3d dir = (s.col(i) - eye) / d;
    const auto self = trees[index].Raycast(eye, dir);
    if (!self || self->t < d - 0.001) continue;
    ++seen;
    for (std::size_t j = 0; j < trees.size(); ++j)
      if (j != index && trees[j].Raycast(eye, dir, 0.0, d - 0.001)) {
        ++hidden;
        break;
      }
  }
  return seen ? static_cast<double>(hidden) / static_cast<double>(seen) : 0.0;
}

std::string Mm(const std::optional<double>& v) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", *v * 1000);
  return buf;
}

// One of the issue's goals, measured: passes when the measured value keeps within `limit` (a
// regression limit near the value measured when this test was written) and, where the limit is within
// the goal, when the goal is met; a goal not met is printed "GOAL NOT MET" and asserted at `limit`.
void CheckGoal(const std::string& metric, double measured, double goal, double limit, bool at_most, double scale,
               const char* unit) {
  const bool met = at_most ? measured <= goal : measured >= goal;
  const char* op = at_most ? "<=" : ">=";
  std::printf("GOAL %-40s goal %s %6.3f %-3s measured %6.3f  limit %6.3f  %s\n", metric.c_str(), op, goal * scale, unit,
              measured * scale, limit * scale, met ? "met" : "GOAL NOT MET");
  if (at_most) {
    EXPECT_LE(measured, limit) << metric;
  } else {
    EXPECT_GE(measured, limit) << metric;
  }
  if (at_most ? limit <= goal : limit >= goal) {
    EXPECT_TRUE(met) << metric << ": the goal was met when the limit was set";
  } else if (!met) {
    std::printf("GOAL NOT MET: %s = %.3f %s (goal %s %.3f); asserted at the measured %s %.3f\n", metric.c_str(),
                measured * scale, unit, op, goal * scale, op, limit * scale);
  }
}

// A number that is no goal of the issue (the tails), held near its measured value.
void CheckTail(const std::string& metric, double measured, double limit, bool at_most, double scale, const char* unit) {
  std::printf("TAIL %-40s measured %6.3f %-3s limit %s %6.3f\n", metric.c_str(), measured * scale, unit,
              at_most ? "<=" : ">=", limit * scale);
  if (at_most) {
    EXPECT_LE(measured, limit) << metric;
  } else {
    EXPECT_GE(measured, limit) << metric;
  }
}

// What fails, over generated/tabletop-1..30 (the rows say which object; "occl" is the share of its
// visible surface hidden by other objects):
// - types, 3 of 137: a can (r 38 h 100; two more in seeds 31-40) taken for a surface of
//   revolution and a mug body (r 38 h 110, 7.5% flare: 2.9 mm, inside the 5 mm inlier threshold) for a
//   cylinder: both candidates hold all the points, so the choice falls to their plausibility, where the
//   cylinder's silhouette reaches into observed free space; and a box 66% hidden behind a can, whose
//   pieces no candidate fits (not modeled).
// - boxes seen on one side and the top ("2 faces seen"): the size across the one side comes from the
//   top face's far edge (median 2.3 mm, up to 7.6 mm; 1.4 mm with 3 faces).
// - cylinders beyond 1.05 m: radius and centre err together along the view (the visible arc fixes
//   neither), up to 3.5 mm unoccluded; F@5mm drops to 0.71-0.85 as the back side moves.
// - bowls: the foot, under the flared wall, is not seen and the profile's extrapolation misses it by
//   5-9 mm (profile RMS 3.8-4.4 mm).
TEST(modeling_GeneratedTabletops, IssueSixGoals) {
  std::vector<eval::SceneMetrics> scenes_metrics;
  double model_seconds = 0;
  std::printf("%-5s %-9s %-13s %-10s %-10s %6s %5s %5s %6s %6s %7s %8s %7s %8s %7s %7s\n", "seed", "object", "size mm",
              "gt", "model", "range", "pts", "occl", "F@5", "prec", "rad mm", "axis deg", "box mm", "prof mm", "ctr mm",
              "seg rec");
  for (std::uint64_t seed = kFirstSeed; seed < kFirstSeed + kScenes; ++seed) {
    const std::string name = scenes::kGeneratedTabletopPrefix + std::to_string(seed);
    const auto spec = scenes::LoadSceneSpec(name);
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    const auto compiled = scenes::CompileScene(spec.value());
    ASSERT_TRUE(compiled.ok()) << compiled.status().message();
    const scenes::Scene& scene = compiled.value();
    const core::PointCloud cloud = testing::KinectScan(scene, seed);
    AutonomousOptions options;
    options.up = Eigen::Vector3d::UnitZ();  // s2g scans are in the world frame
    options.seed = seed;
    const auto t0 = std::chrono::steady_clock::now();
    const ModelingResult r = ModelScan(cloud, options);
    model_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(r.status.ok()) << name << ": " << r.status.message();
    eval::SceneMetrics m = eval::EvaluateWorld(scene, r.world, &cloud, &r.segments, eval::SceneEvalOptions{});
    ASSERT_TRUE(m.status.ok()) << name << ": " << m.status.message();
    std::vector<core::AabbTree> trees;
    for (const auto& g : scene.objects) trees.emplace_back(g.mesh);
    for (std::size_t i = 0; i < m.objects.size(); ++i) {
      const eval::ObjectMetrics& o = m.objects[i];
      const scenes::SceneObject& g = scene.objects[i];
      std::size_t points = 0;
      for (std::size_t k = 0; k < cloud.size(); ++k) points += cloud.valid(k) && cloud.label[k] == g.label;
      const double range = (g.mesh.Bounds().center() - scene.sensor.position).norm();
      char axis[16] = "-";
      if (o.cylinder) std::snprintf(axis, sizeof axis, "%.2f", o.cylinder->axis_angle_deg);
      if (o.profile) std::snprintf(axis, sizeof axis, "%.2f", o.profile->axis_angle_deg);
      // Centre error: of the cylinder or box; of a surface of revolution, its axis' offset.
      const std::optional<double> centre = o.cylinder ? std::optional<double>(o.cylinder->center_m)
                                           : o.box    ? std::optional<double>(o.box->center_m)
                                           : o.profile ? std::optional<double>(o.profile->axis_offset_m)
                                                       : std::nullopt;
      std::string note = o.model_type == o.gt_type ? "" : "  TYPE WRONG";
      const ModeledObject* model = o.model_label ? r.world.FindObject(*o.model_label) : nullptr;
      if (model && o.box) note += "  " + std::to_string(model->seen_faces) + " faces seen";
      std::printf("%-5llu %-9s %-13s %-10s %-10s %6.3f %5zu %5.2f %6.3f %6.3f %7s %8s %7s %8s %7s %7.3f%s\n",
                  static_cast<unsigned long long>(seed), o.name.c_str(), SizeOf(g).c_str(), o.gt_type.c_str(),
                  o.model_type.c_str(), range, points, OccludedShare(scene, i, trees),
                  o.distances ? o.distances->fscore : 0.0, o.distances ? o.distances->precision : 0.0,
                  Mm(o.cylinder ? std::optional<double>(o.cylinder->radius_m) : std::nullopt).c_str(), axis,
                  Mm(o.box ? std::optional<double>(o.box->max_abs_size_m) : std::nullopt).c_str(),
                  Mm(o.profile ? std::optional<double>(o.profile->rms_m) : std::nullopt).c_str(), Mm(centre).c_str(),
                  o.segment_recall.value_or(0.0), note.c_str());
    }
    scenes_metrics.push_back(std::move(m));
  }
  const eval::ObjectAccuracy a = eval::SummarizeObjects(scenes_metrics);
  std::printf("%llu scenes (generated/tabletop-%llu..%llu), %zu objects, modeling %.1f s\n",
              static_cast<unsigned long long>(kScenes), static_cast<unsigned long long>(kFirstSeed),
              static_cast<unsigned long long>(kFirstSeed + kScenes - 1), a.objects, model_seconds);
  auto row = [](const char* what, const eval::Distribution& d, double scale) {
    std::printf("SUMMARY %-22s n %3zu  median %7.3f  p90 %7.3f  max %7.3f  mean %7.3f\n", what, d.count,
                d.median * scale, d.p90 * scale, d.max * scale, d.mean * scale);
  };
  row("|cylinder radius| mm", a.cylinder_radius_abs_m, 1000);
  row("cylinder axis deg", a.cylinder_axis_deg, 1);
  row("box max |size| mm", a.box_max_size_m, 1000);
  row("profile RMS mm", a.profile_rms_m, 1000);
  row("F@5mm", a.fscore, 1);
  std::printf("SUMMARY type right %zu of %zu (%.3f)\n", a.type_right, a.objects, a.type_right_share());
  ASSERT_GE(a.objects, 100u);
  ASSERT_GE(a.cylinder_radius_abs_m.count, 30u);
  ASSERT_GE(a.box_max_size_m.count, 30u);
  ASSERT_GE(a.profile_rms_m.count, 25u);

  // The issue's goals as it states them: medians over the objects, the share of right types, and the
  // mean F-score over all objects (an unmodeled one counting 0). Limits near the values measured over
  // generated/tabletop-1..30 (137 objects): 0.635 mm, 0.692 deg, 1.505 mm, 1.306 mm, 0.978, 0.980.
  CheckGoal("median |cylinder radius error|", a.cylinder_radius_abs_m.median, 0.0015, 0.0008, true, 1000, "mm");
  CheckGoal("median cylinder axis error", a.cylinder_axis_deg.median, 2.0, 0.85, true, 1, "deg");
  CheckGoal("median box max |size error|", a.box_max_size_m.median, 0.003, 0.0018, true, 1000, "mm");
  CheckGoal("median profile RMS", a.profile_rms_m.median, 0.003, 0.0016, true, 1000, "mm");
  CheckGoal("type right share", a.type_right_share(), 0.95, 0.96, false, 1, "");
  CheckGoal("mean F@5mm", a.fscore.mean, 0.9, 0.97, false, 1, "");
  // The profile RMS and F-score goals read per object (every lathe within 3 mm, every model at 0.9):
  // not met; 0.917 (33 of 36) and 0.942 measured.
  CheckGoal("share of lathes with profile RMS <= 3 mm", a.profile_rms_m.ShareAtMost(0.003), 1.0, 0.88, false, 1, "");
  CheckGoal("share of objects with F@5mm >= 0.9", a.fscore.ShareAtLeast(0.9), 1.0, 0.92, false, 1, "");
  // The tails, so that a regression of the worst objects shows: measured 0.800, 0.956, 0.852 of the
  // objects within the median goals' limits; 90th percentiles 1.747 mm, 3.500 mm, 2.464 mm.
  CheckTail("share |cylinder radius error| <= 1.5 mm", a.cylinder_radius_abs_m.ShareAtMost(0.0015), 0.75, false, 1, "");
  CheckTail("share cylinder axis error <= 2 deg", a.cylinder_axis_deg.ShareAtMost(2.0), 0.93, false, 1, "");
  CheckTail("share box max |size error| <= 3 mm", a.box_max_size_m.ShareAtMost(0.003), 0.80, false, 1, "");
  CheckTail("p90 |cylinder radius error|", a.cylinder_radius_abs_m.p90, 0.0021, true, 1000, "mm");
  CheckTail("p90 box max |size error|", a.box_max_size_m.p90, 0.004, true, 1000, "mm");
  CheckTail("p90 profile RMS", a.profile_rms_m.p90, 0.0029, true, 1000, "mm");
}

}  // namespace
}  // namespace s2g::modeling
