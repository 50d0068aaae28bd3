// The three-finger hand (grasp/grippers/barrett_bh8.yaml): its kinematics, planning by approach to
// contact and close-until-contact, and its Bullet trial.
#include <gtest/gtest.h>

#include <cmath>

#include "s2g/core/mesh.h"
#include "s2g/grasp/gripper.h"
#include "s2g/grasp/planner.h"
#include "s2g/grasp/trial.h"

namespace s2g::grasp {
namespace {

const core::Plane kTable{Eigen::Vector3d::UnitZ(), 0.0};

GripperModel Barrett() {
  auto g = LoadGripper("barrett_bh8");
  EXPECT_TRUE(g.ok()) << g.status().message();
  return g.value();
}

// The YCB tomato soup can's size, standing on the table.
core::TriangleMesh Can() {
  core::Cylinder can;
  can.radius = 0.033;
  can.height = 0.102;
  can.center = Eigen::Vector3d(0, 0, 0.051);
  return core::MakeCylinderMesh(can, 64);
}

TEST(grasp_Hand, TheBarrettFileGivesThreeFingersWhoseLinksFlexTowardsTheirDirection) {
  const GripperModel hand = Barrett();
  ASSERT_EQ(hand.kind, GripperKind::kFlexingFingers);
  ASSERT_EQ(hand.fingers.size(), 3u);
  EXPECT_NEAR(hand.max_spread_rad, M_PI, 1e-12);
  EXPECT_NEAR(hand.max_flex_rad, 140.0 * M_PI / 180.0, 1e-12);
  // F3 at (-0.04, 0) flexes towards +x. Flexed 90° its link lies along +x on the palm face, its
  // inner face (now towards -z) on the hinge line: centre (-0.04 + L/2, 0, +t/2).
  const core::Pose I = core::Pose::Identity();
  const core::Box f3 = FlexFingerBox(hand, 0, 0.0, M_PI / 2, I);
  EXPECT_NEAR((f3.center - Eigen::Vector3d(-0.04 + 0.0625, 0, 0.01)).norm(), 0, 1e-12);
  EXPECT_NEAR((f3.rotation.col(2) - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  // Straight, F1 at (0.04, 0.025) points along z, its inner face towards -x at x = 0.04.
  const core::Box f1 = FlexFingerBox(hand, 1, 0.0, 0.0, I);
  EXPECT_NEAR((f1.center - Eigen::Vector3d(0.04 + 0.01, 0.025, 0.0625)).norm(), 0, 1e-12);
  // At a third of the spread (60°) F1 and F2 turn by ±60° about their bases: the three flex
  // directions are 120° apart.
  const double s = M_PI / 3;
  EXPECT_NEAR(FingerDirection(hand, 1, s).dot(FingerDirection(hand, 0, s)), -0.5, 1e-12);
  EXPECT_NEAR(FingerDirection(hand, 2, s).dot(FingerDirection(hand, 0, s)), -0.5, 1e-12);
  EXPECT_NEAR(FingerDirection(hand, 1, s).dot(FingerDirection(hand, 2, s)), -0.5, 1e-12);
}

// Approach to contact and close-until-contact on a can: force-closed three-finger grasps, and the
// best of them lifts the can in Bullet with all three fingers on it.
TEST(grasp_Hand, PlannedOnACanTheBestGraspLiftsItWithThreeFingers) {
  const GripperModel hand = Barrett();
  core::Rng rng(3);
  GraspPlanOptions options;
  options.num_candidates = 60;
  const GraspPlan plan = PlanGrasps(Can(), kTable, hand, options, rng);
  ASSERT_TRUE(plan.status.ok()) << plan.status.message();
  EXPECT_EQ(plan.sampled, 18);
  EXPECT_EQ(plan.force_closed, 5);
  const Grasp& best = plan.grasps[0];
  ASSERT_EQ(best.contacts.size(), 3u);
  EXPECT_NEAR(best.epsilon, 0.0413, 0.0005);
  EXPECT_NEAR(best.robust_epsilon, 0.0094, 0.0005);
  // Every contact lies on the can's surface, its normal into the can.
  for (const Contact& c : best.contacts) {
    const double r = std::hypot(c.position.x(), c.position.y());
    EXPECT_TRUE(std::abs(r - 0.033) < 1e-3 || std::abs(c.position.z() - 0.102) < 1e-6) << c.position.transpose();
  }
  const TrialResult trial = RunGraspTrial(Can(), 0.35, kTable, hand, best, TrialOptions{}, 1);
  ASSERT_TRUE(trial.status.ok()) << trial.status.message();
  EXPECT_TRUE(trial.success) << trial.message;
  EXPECT_EQ(trial.fingers_touching, 3) << trial.message;
  EXPECT_NEAR(trial.object_lift_m, 0.095, 0.005) << trial.message;
  // The planned re-evaluation on the same mesh gives the planned ε back.
  EXPECT_NEAR(EpsilonOn(Can(), best, hand, options), best.epsilon, 1e-9);
}

// The hand closed 8 cm beside the can meets nothing: a miss.
TEST(grasp_Hand, AHandBesideTheCanMisses) {
  const GripperModel hand = Barrett();
  Grasp g;
  g.X_WG.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // approach straight down
  g.X_WG.translation() = Eigen::Vector3d(0, 0.12, 0.13);
  g.spread_rad = M_PI / 3;
  const TrialResult trial = RunGraspTrial(Can(), 0.35, kTable, hand, g, TrialOptions{}, 1);
  ASSERT_TRUE(trial.status.ok()) << trial.status.message();
  EXPECT_FALSE(trial.success);
  EXPECT_EQ(trial.failure, TrialFailure::kMissed) << trial.message;
  EXPECT_EQ(trial.fingers_touching, 0);
  EXPECT_LT(std::abs(trial.object_lift_m), 0.002);
}

}  // namespace
}  // namespace s2g::grasp
