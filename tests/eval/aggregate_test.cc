#include "s2g/eval/aggregate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "s2g/core/status.h"

namespace s2g::eval {
namespace {

TEST(eval_Aggregate, OrderStatisticsOfASample) {
  const Distribution d = Summarize({3.0, 1.0, 2.0, 4.0});
  EXPECT_EQ(d.count, 4u);
  EXPECT_DOUBLE_EQ(d.min, 1.0);
  EXPECT_DOUBLE_EQ(d.median, 2.5);  // the mean of the two middle values
  EXPECT_DOUBLE_EQ(d.p90, 3.7);     // rank 0.9 x 3 = 2.7: 3 + 0.7 x (4 - 3)
  EXPECT_DOUBLE_EQ(d.max, 4.0);
  EXPECT_DOUBLE_EQ(d.mean, 2.5);
  EXPECT_EQ(d.sorted, (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
  EXPECT_DOUBLE_EQ(d.ShareAtMost(2.0), 0.5);  // bounds count
  EXPECT_DOUBLE_EQ(d.ShareAtMost(0.5), 0.0);
  EXPECT_DOUBLE_EQ(d.ShareAtLeast(2.0), 0.75);
  EXPECT_DOUBLE_EQ(d.ShareAtLeast(4.5), 0.0);
  EXPECT_DOUBLE_EQ(Summarize({5.0, -1.0, 7.0}).median, 5.0);
  EXPECT_DOUBLE_EQ(Quantile({10.0, 0.0}, 0.25), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({10.0, 0.0}, 1.0), 10.0);
  const Distribution none = Summarize({});
  EXPECT_EQ(none.count, 0u);
  EXPECT_TRUE(std::isnan(none.median));
  EXPECT_DOUBLE_EQ(none.ShareAtMost(1.0), 0.0);
  EXPECT_DOUBLE_EQ(none.ShareAtLeast(1.0), 0.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

TEST(eval_Aggregate, NonFiniteValuesAndBadQuantilesThrow) {
  try {
    Summarize({1.0, std::numeric_limits<double>::quiet_NaN()});
    FAIL() << "no throw";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("value 1 is not finite"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Quantile({1.0}, 1.5), core::Error);
  EXPECT_THROW(Quantile({1.0}, -0.1), core::Error);
  EXPECT_THROW(Quantile({std::numeric_limits<double>::infinity()}, 0.5), core::Error);
}

ObjectMetrics Object(const std::string& gt, const std::string& model, std::optional<double> fscore) {
  ObjectMetrics o;
  o.gt_type = gt;
  o.model_type = model;
  if (fscore) {
    MeshDistances d;
    d.fscore = *fscore;
    o.distances = d;
  }
  return o;
}

TEST(eval_Aggregate, ObjectsOfManyScenes) {
  SceneMetrics a, b;
  ObjectMetrics box = Object("box", "box", 0.95);
  box.box = BoxError{};
  box.box->max_abs_size_m = 0.002;
  a.objects.push_back(box);
  a.objects.push_back(Object("cylinder", "rotational", 0.9));  // wrong type: no cylinder errors
  ObjectMetrics lathe = Object("rotational", "cylinder", 0.8);  // wrong type, but a profile
  lathe.profile = ProfileError{};
  lathe.profile->rms_m = 0.004;
  a.objects.push_back(lathe);
  ObjectMetrics can = Object("cylinder", "cylinder", 1.0);
  can.cylinder = CylinderError{};
  can.cylinder->radius_m = -0.001;
  can.cylinder->axis_angle_deg = 0.5;
  b.objects.push_back(can);
  b.objects.push_back(Object("box", "none", std::nullopt));  // not modeled: F-score 0
  ObjectMetrics failed = Object("box", "freeform", std::numeric_limits<double>::quiet_NaN());
  failed.distances->status = core::Status::Fail("no faces");
  b.objects.push_back(failed);                                // not comparable: F-score 0
  b.objects.push_back(Object("freeform", "freeform", 0.5));  // a mesh object: left out
  const ObjectAccuracy acc = SummarizeObjects({a, b});
  EXPECT_EQ(acc.objects, 6u);
  EXPECT_EQ(acc.type_right, 2u);
  EXPECT_DOUBLE_EQ(acc.type_right_share(), 2.0 / 6.0);
  EXPECT_EQ(acc.cylinder_radius_abs_m.count, 1u);
  EXPECT_DOUBLE_EQ(acc.cylinder_radius_abs_m.median, 0.001);
  EXPECT_DOUBLE_EQ(acc.cylinder_axis_deg.median, 0.5);
  EXPECT_DOUBLE_EQ(acc.box_max_size_m.median, 0.002);
  EXPECT_DOUBLE_EQ(acc.profile_rms_m.median, 0.004);
  EXPECT_EQ(acc.fscore.count, 6u);
  EXPECT_DOUBLE_EQ(acc.fscore.mean, (0.95 + 0.9 + 0.8 + 1.0) / 6);
  EXPECT_DOUBLE_EQ(acc.fscore.min, 0.0);
  EXPECT_EQ(SummarizeObjects({}).objects, 0u);
  EXPECT_DOUBLE_EQ(SummarizeObjects({}).type_right_share(), 0.0);
}

}  // namespace
}  // namespace s2g::eval
