#include <gtest/gtest.h>

#include "s2g/core/mesh.h"
#include "s2g/grasp/planner.h"
#include "s2g/grasp/trial.h"

namespace s2g::grasp {
namespace {

const core::Plane kTable{Eigen::Vector3d::UnitZ(), 0.0};

// 5 x 5 x 8 cm box on the table at the origin, 200 g.
core::TriangleMesh Box5x5x8() {
  core::Box box;
  box.size = Eigen::Vector3d(0.05, 0.05, 0.08);
  box.center = Eigen::Vector3d(0, 0, 0.04);
  return core::MakeBoxMesh(box);
}

// Top-down grasp: closing along world x, approach along world -z, pads at height z.
Grasp TopDown(const Eigen::Vector3d& p_WG, double width) {
  Grasp g;
  g.X_WG.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  g.X_WG.translation() = p_WG;
  g.width_m = width;
  return g;
}

TEST(RunGraspTrial, CentredAntipodalGraspOnABoxSucceedsAndOneBesideItFails) {
  const core::TriangleMesh box = Box5x5x8();
  const GripperModel panda = GripperModel::Panda();
  const TrialOptions options;

  const TrialResult centred =
      RunGraspTrial(box, 0.2, kTable, panda, TopDown({0, 0, 0.045}, 0.05), options, 1);
  ASSERT_TRUE(centred.status.ok()) << centred.status.message();
  EXPECT_TRUE(centred.success) << centred.message;
  EXPECT_NEAR(centred.object_lift_m, options.lift_m, 0.01) << centred.message;
  EXPECT_NEAR(centred.final_opening_m, 0.05, 0.004) << centred.message;
  EXPECT_TRUE(centred.touching_a && centred.touching_b);

  // 6 cm to the side the fingers (2 cm wide) close on air.
  const TrialResult beside =
      RunGraspTrial(box, 0.2, kTable, panda, TopDown({0, 0.06, 0.045}, 0.05), options, 1);
  ASSERT_TRUE(beside.status.ok()) << beside.status.message();
  EXPECT_FALSE(beside.success) << beside.message;
  EXPECT_LT(std::abs(beside.object_lift_m), 0.005) << beside.message;
  EXPECT_LT(beside.final_opening_m, 0.005) << beside.message;
  EXPECT_FALSE(beside.touching_a || beside.touching_b);
}

TEST(RunGraspTrial, TooWeakAGripDropsTheObject) {
  // μ = 0.5 on both pads holds at most 2 μ F = F newtons: 0.5 N cannot hold 1 kg (9.81 N).
  TrialOptions weak;
  weak.grip_force_n = 0.5;
  const TrialResult r = RunGraspTrial(Box5x5x8(), 1.0, kTable, GripperModel::Panda(),
                                      TopDown({0, 0, 0.045}, 0.05), weak, 1);
  ASSERT_TRUE(r.status.ok());
  EXPECT_FALSE(r.success) << r.message;
  EXPECT_LT(r.object_lift_m, 0.02) << r.message;
}

TEST(RunGraspTrial, PlannedBestGraspOnACylinderSucceedsAndIsDeterministic) {
  core::Cylinder cyl;
  cyl.radius = 0.03;
  cyl.height = 0.12;
  cyl.center = Eigen::Vector3d(0.2, 0.1, 0.06);
  const core::TriangleMesh can = core::MakeCylinderMesh(cyl, 48);
  const GripperModel panda = GripperModel::Panda();
  core::Rng rng(5);
  const GraspPlan plan = PlanGrasps(can, kTable, panda, GraspPlanOptions{}, rng);
  ASSERT_TRUE(plan.status.ok()) << plan.status.message();
  const TrialResult a = RunGraspTrial(can, 0.3, kTable, panda, plan.grasps.front(), {}, 9);
  const TrialResult b = RunGraspTrial(can, 0.3, kTable, panda, plan.grasps.front(), {}, 9);
  EXPECT_TRUE(a.success) << a.message;
  EXPECT_EQ(a.object_lift_m, b.object_lift_m);
  EXPECT_EQ(a.final_opening_m, b.final_opening_m);
}

TEST(RunGraspTrial, RejectsMisuse) {
  TrialOptions o;
  o.time_step_s = 0;
  EXPECT_FALSE(o.Validate().ok());
  EXPECT_THROW(RunGraspTrial(Box5x5x8(), 0.2, kTable, GripperModel::Panda(),
                             TopDown({0, 0, 0.045}, 0.05), o, 1),
               core::Error);
  EXPECT_THROW(RunGraspTrial(Box5x5x8(), 0.0, kTable, GripperModel::Panda(),
                             TopDown({0, 0, 0.045}, 0.05), {}, 1),
               core::Error);
}

}  // namespace
}  // namespace s2g::grasp
