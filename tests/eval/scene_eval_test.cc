// Scoring a world model against its scene (issue 9): one-to-one matching, so that a split or a
// phantom object costs; segmentation over- and under-counts; the assignment it rests on.
#include "s2g/eval/scene_eval.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "kinect_scan.h"
#include "s2g/core/mesh.h"
#include "s2g/eval/assignment.h"
#include "s2g/eval/measurements.h"
#include "s2g/eval/segmentation_iou.h"
#include "test_paths.h"

namespace s2g::eval {
namespace {

// Least-cost assignments checked by hand: the greedy choice (row 0 takes its cheapest, column 0)
// is not optimal; a forbidden pair is never assigned; more rows than columns leave one over.
TEST(eval_AssignMinCost, OptimalOneToOneAndForbiddenPairs) {
  using C = std::optional<double>;
  const std::vector<int> a = AssignMinCost({{C(1), C(2), C(9)}, {C(2), C(9), C(9)}, {C(9), C(9), C(3)}});
  EXPECT_EQ(a, (std::vector<int>{1, 0, 2}));  // 2 + 2 + 3 = 7 beats the greedy 1 + 9 + 3
  const std::vector<int> b = AssignMinCost({{C(), C(5)}, {C(), C(1)}, {C(), C()}});
  EXPECT_EQ(b, (std::vector<int>{-1, 1, -1}));  // column 0 allowed to none; row 1 is cheaper for column 1
  const std::vector<int> c = AssignMinCost({{C(4), C()}, {C(1), C(8)}});
  EXPECT_EQ(c, (std::vector<int>{0, 1}));  // most pairs first: 4 + 8 rather than the single 1
  EXPECT_TRUE(AssignMinCost({}).empty());
  EXPECT_THROW(AssignMinCost({{C(1)}, {C(1), C(2)}}), core::Error);
  EXPECT_THROW(AssignMinCost({{C(std::nan(""))}}), core::Error);
}

core::TriangleMesh MeshOf(const core::Box& b) { return core::MakeBoxMesh(b); }
core::TriangleMesh MeshOf(const core::Cylinder& c) { return core::MakeCylinderMesh(c); }
template <class Primitive>
modeling::ModeledObject Modeled(std::uint32_t label, const Primitive& p) {
  modeling::ModeledObject o;
  o.label = label;
  o.params = p;
  o.mesh = MeshOf(p);
  o.completion = "primitive";
  return o;
}

// box_can's box as two halves, cut across its longest side.
std::pair<core::Box, core::Box> Halves(const core::Box& box) {
  core::Box a = box, b = box;
  a.size.x() = b.size.x() = 0.5 * box.size.x();
  a.center = box.center - 0.25 * box.size.x() * box.rotation.col(0);
  b.center = box.center + 0.25 * box.size.x() * box.rotation.col(0);
  return {a, b};
}

// The model of box_can's box and can exactly as they are, and the same with the box split in two:
// the split one is scored worse. One half is matched to the box (the larger share of the surface is
// missing from it: recall and F-score fall), the other is left over: an extra piece, an unmatched
// model object, and a zero in the scene F-score, which falls from 1 to (F_half + 1) / 3.
TEST(eval_EvaluateWorld, ASplitObjectScoresWorseThanAWholeOne) {
  const scenes::Scene scene = testing::BuiltInScene("tabletop/box_can");
  const scenes::SceneObject& can = scene.objects[0];
  const scenes::SceneObject& box = scene.objects[1];
  ASSERT_EQ(box.name, "box");
  const core::Box& gt_box = std::get<core::Box>(box.primitive);
  const core::Cylinder& gt_can = std::get<core::Cylinder>(can.primitive);
  modeling::WorldModel whole, split;
  whole.objects = {Modeled(2, gt_can), Modeled(3, gt_box)};
  const auto [half_a, half_b] = Halves(gt_box);
  split.objects = {Modeled(2, gt_can), Modeled(3, half_a), Modeled(4, half_b)};
  SceneEvalOptions options;
  options.distances.samples = 20000;
  const SceneMetrics w = EvaluateWorld(scene, whole, nullptr, nullptr, options);
  const SceneMetrics s = EvaluateWorld(scene, split, nullptr, nullptr, options);
  ASSERT_TRUE(w.status.ok() && s.status.ok());

  EXPECT_EQ(w.unmatched_model_objects, 0);
  EXPECT_EQ(w.extra_pieces, 0);
  ASSERT_TRUE(w.objects[1].distances);
  EXPECT_NEAR(w.objects[1].distances->fscore, 1.0, 1e-9);
  EXPECT_NEAR(*w.scene_fscore, 1.0, 1e-9);
  EXPECT_NEAR(*w.mean_fscore, 1.0, 1e-9);

  EXPECT_EQ(s.unmatched_model_objects, 1);
  EXPECT_EQ(s.extra_pieces, 1);
  ASSERT_TRUE(s.objects[1].distances);
  const MeshDistances& d = *s.objects[1].distances;
  // A box of sides a (the one cut), b, c: the half covers half of the four faces along a and one
  // end, (ab + ac + bc) of the box's S = 2(ab + bc + ca), and is within τ = 5 mm of a strip τ wide
  // beyond the cut on those four faces, 2(b + c)τ: recall 1/2 + 2(b + c)τ/S. The half's own surface
  // is ab + ac + 2bc, of which its cut face lies farther than τ = 5 mm inside the box except for a
  // strip τ wide round its border: precision 1 − (b − 2τ)(c − 2τ) / (ab + ac + 2bc).
  const double a = gt_box.size.x(), b = gt_box.size.y(), c = gt_box.size.z(), tau = 0.005;
  EXPECT_NEAR(d.recall, 0.5 + 2 * (b + c) * tau / (2 * (a * b + b * c + c * a)), 0.01);
  EXPECT_NEAR(d.precision, 1.0 - (b - 2 * tau) * (c - 2 * tau) / (a * b + a * c + 2 * b * c), 0.01);
  EXPECT_LT(d.fscore, 0.7);
  EXPECT_GT(d.chamfer_m, 0.01);  // the missing half lies up to 100 mm from the half modelled
  EXPECT_NEAR(*s.scene_fscore, (d.fscore + s.objects[0].distances->fscore) / 3.0, 1e-12);
  EXPECT_LT(*s.scene_fscore, 0.6);
  // In the trial record: the extra piece counted, the box's recall as above.
  const std::vector<Measurement> m = Measure(s);
  auto value = [&](const std::string& object, const std::string& metric) {
    for (const Measurement& x : m)
      if (x.object == object && x.metric == metric) return x.value;
    return std::nan("");
  };
  EXPECT_EQ(value("", "extra_pieces"), 1.0);
  EXPECT_EQ(value("box", "recall"), d.recall);
  EXPECT_EQ(value("box", "fscore"), d.fscore);
}

// Point segments against the truth: a split object counts one over-segmentation and half its IoU;
// two objects in one segment count one under-segmentation, and the segment scores for one of them
// only (one to one), the other getting 0.
TEST(eval_ScoreSegmentation, SplitAndMergedObjectsAreCounted) {
  // 100 points of object 2, 100 of object 3, 50 of the support.
  std::vector<std::uint32_t> truth;
  for (int i = 0; i < 100; ++i) truth.push_back(2);
  for (int i = 0; i < 100; ++i) truth.push_back(3);
  for (int i = 0; i < 50; ++i) truth.push_back(1);
  std::vector<std::uint32_t> split = truth;
  for (int i = 50; i < 100; ++i) split[static_cast<std::size_t>(i)] = 7;  // object 2's second half, segment 7
  const SegmentationIoU s = ScoreSegmentation(truth, split);
  EXPECT_EQ(s.over_segmented, 1);
  EXPECT_EQ(s.under_segmented, 0);
  ASSERT_EQ(s.object_iou.size(), 2u);
  EXPECT_DOUBLE_EQ(s.object_iou[0].second, 0.5);
  EXPECT_DOUBLE_EQ(s.object_iou[1].second, 1.0);
  EXPECT_DOUBLE_EQ(s.support_iou, 1.0);

  std::vector<std::uint32_t> merged = truth;
  for (int i = 100; i < 200; ++i) merged[static_cast<std::size_t>(i)] = 2;  // both objects in segment 2
  const SegmentationIoU u = ScoreSegmentation(truth, merged);
  EXPECT_EQ(u.over_segmented, 0);
  EXPECT_EQ(u.under_segmented, 1);
  EXPECT_DOUBLE_EQ(u.object_iou[0].second + u.object_iou[1].second, 0.5);  // 100/200 for one, 0 for the other
  EXPECT_DOUBLE_EQ(u.mean_object_iou(), 0.25);
}

// Every registered metric is defined in the README's metrics section, by name.
TEST(eval_MetricRegistry, EveryMetricIsDefinedInTheReadme) {
  std::ifstream in(std::string(S2G_SOURCE_DIR) + "/README.md");
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(readme.empty());
  std::set<std::string> names;
  for (const MetricDefinition& d : MetricRegistry()) {
    EXPECT_TRUE(names.insert(d.name).second) << "registered twice: " << d.name;
    EXPECT_NE(bool(d.of_object), bool(d.of_trial)) << d.name;
    EXPECT_FALSE(d.definition.empty()) << d.name;
    EXPECT_NE(readme.find("`" + d.name + "`"), std::string::npos) << d.name << " is not in README.md";
  }
  EXPECT_EQ(FindMetric("chamfer")->unit, "mm");
  EXPECT_EQ(FindMetric("nosuch"), nullptr);
  EXPECT_EQ(MeasurementKey("chamfer", "mm"), "chamfer_mm");
  EXPECT_EQ(MeasurementKey("fscore", "1"), "fscore");
}

}  // namespace
}  // namespace s2g::eval
