#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "s2g/core/mesh.h"
#include "s2g/grasp/planner.h"

namespace s2g::grasp {
namespace {

// A 6 x 5 x 10 cm box standing on the table z = 0.
core::TriangleMesh TableBox(const Eigen::Vector3d& size = Eigen::Vector3d(0.06, 0.05, 0.10)) {
  core::Box box;
  box.size = size;
  box.center = Eigen::Vector3d(0.1, -0.2, 0.5 * size.z());
  return core::MakeBoxMesh(box);
}
const core::Plane kTable{Eigen::Vector3d::UnitZ(), 0.0};

GraspPlanOptions Options() {
  GraspPlanOptions o;
  o.num_candidates = 40;
  return o;
}

TEST(grasp_PlanGrasps, CandidatesOnABoxAreAntipodalAndFitTheGripper) {
  const core::TriangleMesh mesh = TableBox();
  const core::AabbTree tree(mesh);
  const GripperModel panda = GripperModel::Panda();
  const GraspPlanOptions options = Options();
  core::Rng rng(7);
  const GraspPlan plan = PlanGrasps(mesh, kTable, panda, options, rng);
  ASSERT_TRUE(plan.status.ok()) << plan.status.message();
  // Every pair gives at most approach_samples grasps: those whose pads lie on the box over their
  // length (no pad hangs over an edge).
  EXPECT_GT(plan.sampled, 0);
  EXPECT_LE(plan.sampled, options.num_candidates * options.approach_samples);
  const double cos_cone = std::cos(std::atan(options.friction));
  for (const Grasp& g : plan.grasps) {
    const Eigen::Vector3d ab = g.contact_b - g.contact_a;
    // Both pads' ends (half a pad length along the approach z) lie on the box's faces.
    const Eigen::Vector3d z = g.X_WG.linear().col(2);
    for (double end : {-0.5, 0.5})
      for (const Eigen::Vector3d& c : {g.contact_a, g.contact_b})
        EXPECT_LT(tree.ClosestPoint(c + end * panda.pad_length_m * z).distance, options.closing_tolerance_m);
    EXPECT_LE(g.width_m, panda.max_opening_m);
    EXPECT_NEAR(ab.norm(), g.width_m, 1e-12);
    EXPECT_LT(tree.ClosestPoint(g.contact_a).distance, 1e-9);
    EXPECT_LT(tree.ClosestPoint(g.contact_b).distance, 1e-9);
    // Antipodal: the contact line lies inside both friction cones.
    EXPECT_GE(ab.normalized().dot(-g.normal_a), cos_cone - 1e-12);
    EXPECT_GE((-ab).normalized().dot(-g.normal_b), cos_cone - 1e-12);
    // Frame G: orthonormal, x along the contact line, origin between the contacts.
    EXPECT_TRUE(g.X_WG.linear().isUnitary(1e-9));
    EXPECT_NEAR(g.X_WG.linear().determinant(), 1.0, 1e-9);
    EXPECT_GT(g.X_WG.linear().col(0).dot(ab.normalized()), 1.0 - 1e-12);
    EXPECT_LT((g.X_WG.translation() - 0.5 * (g.contact_a + g.contact_b)).norm(), 1e-12);
  }
  // Widths on this box are its 5 and 6 cm sides (the 10 cm height does not fit).
  for (const Grasp& g : plan.grasps) EXPECT_LT(g.width_m, 0.07);
}

TEST(grasp_PlanGrasps, CollisionFreeGraspsStayAboveTheSupport) {
  const core::TriangleMesh mesh = TableBox();
  const GripperModel panda = GripperModel::Panda();
  const GraspPlanOptions options = Options();
  core::Rng rng(11);
  const GraspPlan plan = PlanGrasps(mesh, kTable, panda, options, rng);
  ASSERT_GT(plan.collision_free, 0);
  // Some approaches (from below, sideways through the table) must have been rejected.
  EXPECT_LT(plan.collision_free, plan.sampled);
  int checked = 0;
  for (const Grasp& g : plan.grasps) {
    if (!g.collision_free) continue;
    ++checked;
    for (double opening : {panda.max_opening_m, g.width_m})
      for (const core::Box& box : GripperBoxes(panda, opening, g.X_WG))
        for (const Eigen::Vector3d& corner : BoxCorners(box))
          EXPECT_GE(kTable.SignedDistance(corner), options.support_clearance_m - 1e-9);
    EXPECT_FALSE(GripperInCollision(mesh, kTable, panda, g.X_WG, panda.max_opening_m,
                                    options.support_clearance_m));
  }
  EXPECT_EQ(checked, plan.collision_free);
  // Best first: the first grasp is collision-free and force-closed; the robust ε never increases
  // along the collision-free, force-closed prefix.
  ASSERT_GT(plan.force_closed, 0);
  EXPECT_TRUE(plan.grasps.front().collision_free);
  EXPECT_GT(plan.grasps.front().epsilon, 0.0);
  for (int i = 1; i < plan.force_closed; ++i)
    EXPECT_LE(plan.grasps[i].robust_epsilon, plan.grasps[i - 1].robust_epsilon);
  // The robust ε separates the candidates (the nominal ε of a soft pinch barely does): its spread
  // over the force-closed, collision-free grasps.
  std::vector<double> robust, nominal;
  for (int i = 0; i < plan.force_closed; ++i) {
    robust.push_back(plan.grasps[i].robust_epsilon);
    nominal.push_back(plan.grasps[i].epsilon);
  }
  std::sort(robust.begin(), robust.end());
  std::sort(nominal.begin(), nominal.end());
  const auto quantile = [](const std::vector<double>& v, double q) { return v[static_cast<std::size_t>(q * (v.size() - 1))]; };
  std::printf("%d grasps: robust eps 10/50/90%% %.5f %.5f %.5f, nominal eps %.5f %.5f %.5f\n", plan.force_closed,
              quantile(robust, 0.1), quantile(robust, 0.5), quantile(robust, 0.9), quantile(nominal, 0.1),
              quantile(nominal, 0.5), quantile(nominal, 0.9));
  // Measured (seed 11): 37 grasps, robust 0.00815 / 0.01277 / 0.01577 (90/10 ratio 1.93), nominal
  // 0.02018 / 0.02139 / 0.02288 (1.13). (Before the pads had to lie on the box over their length,
  // the pinches hanging over its edges made the robust spread 2.8.)
  EXPECT_EQ(plan.force_closed, 37);
  EXPECT_NEAR(quantile(robust, 0.9) / quantile(robust, 0.1), 1.93, 0.05);
  EXPECT_NEAR(quantile(nominal, 0.9) / quantile(nominal, 0.1), 1.13, 0.02);
}

// tabletop/mixed's bowl (4 mm wall, rim 60 mm up at r 80 mm): only rim pinches fit the Panda, and
// few of them are clear. Sampling goes on past num_candidates until min_good_grasps are good, and
// every pad lies on the wall over its length, so no pinch holds the rim's top strip only.
TEST(grasp_PlanGrasps, ThinRimGetsEnoughGraspsWithWholePadsOnTheWall) {
  core::Rotational bowl;
  bowl.profile = {{0.0, 0.0}, {0.045, 0.0}, {0.07, 0.035}, {0.08, 0.06}};
  const core::TriangleMesh mesh = core::MakeRotationalMesh(bowl, 0.004);
  const GripperModel panda = GripperModel::Panda();
  const GraspPlanOptions options;
  core::Rng rng(5);
  const GraspPlan plan = PlanGrasps(mesh, kTable, panda, options, rng);
  ASSERT_TRUE(plan.status.ok()) << plan.status.message();
  std::printf("bowl: %d sampled, %d collision-free, %d force-closed\n", plan.sampled, plan.collision_free, plan.force_closed);
  EXPECT_GE(plan.force_closed, options.min_good_grasps);
  // Each pad's upper end (half a pad length back along the approach) is on the wall, not above the
  // rim: measured 0.0419-0.0521 m for the contacts, the ends up to the rim within the tolerance.
  for (int i = 0; i < plan.force_closed; ++i) {
    const Grasp& g = plan.grasps[static_cast<std::size_t>(i)];
    const double rise = 0.5 * panda.pad_length_m * std::abs(g.X_WG.linear().col(2).z());
    for (const Eigen::Vector3d& c : {g.contact_a, g.contact_b}) EXPECT_LE(c.z() + rise, 0.06 + options.closing_tolerance_m);
  }
  // Without going on past num_candidates, the same draws give fewer.
  GraspPlanOptions first_only = options;
  first_only.max_candidates = options.num_candidates;
  core::Rng rng2(5);
  const GraspPlan fewer = PlanGrasps(mesh, kTable, panda, first_only, rng2);
  std::printf("first %d pairs only: %d sampled, %d force-closed\n", options.num_candidates, fewer.sampled, fewer.force_closed);
  EXPECT_EQ(plan.force_closed, 4);
  EXPECT_EQ(fewer.force_closed, 3);
}

// A 12 cm tall neighbour 3 cm beside the box: grasps whose gripper, at the grasp pose or anywhere
// on its approach from 5 cm back, would meet it are rejected.
TEST(grasp_PlanGrasps, ApproachesThroughANeighbourAreRejected) {
  const core::TriangleMesh mesh = TableBox();
  core::Box n;
  n.size = Eigen::Vector3d(0.04, 0.10, 0.12);
  n.center = Eigen::Vector3d(0.1 + 0.03 + 0.03 + 0.02, -0.2, 0.06);
  const core::TriangleMesh neighbour = core::MakeBoxMesh(n);
  const GripperModel panda = GripperModel::Panda();
  const GraspPlanOptions options = Options();
  core::Rng r1(11), r2(11);
  const GraspPlan alone = PlanGrasps(mesh, kTable, panda, options, r1);
  const GraspPlan crowded = PlanGrasps(mesh, kTable, {&neighbour}, panda, options, r2);
  ASSERT_EQ(alone.sampled, crowded.sampled);  // the same candidates
  std::printf("collision-free: %d alone, %d beside the neighbour\n", alone.collision_free, crowded.collision_free);
  // Measured: 54 alone, 30 beside it.
  EXPECT_LT(crowded.collision_free, 0.7 * alone.collision_free);
  ASSERT_GT(crowded.collision_free, 0);
  int checked = 0;
  for (const Grasp& g : crowded.grasps) {
    if (!g.collision_free) continue;
    for (double back : {0.0, 0.01, 0.025, options.approach_m}) {
      core::Pose X = g.X_WG;
      X.translation() -= back * X.linear().col(2);
      EXPECT_FALSE(GripperInCollision(neighbour, kTable, panda, X, panda.max_opening_m)) << back;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 4 * crowded.collision_free);
}

TEST(grasp_PlanGrasps, CollisionCheckSeesTheSupportAndTheObject) {
  const core::TriangleMesh mesh = TableBox();
  const GripperModel panda = GripperModel::Panda();
  // Top-down pinch across the 6 cm side: x = world x, approach z = world -z.
  core::Pose X_WG = core::Pose::Identity();
  X_WG.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  X_WG.translation() = Eigen::Vector3d(0.1, -0.2, 0.07);
  EXPECT_FALSE(GripperInCollision(mesh, kTable, panda, X_WG, 0.08));
  EXPECT_TRUE(GripperInCollision(mesh, kTable, panda, X_WG, 0.04));  // fingers inside the box
  // Pushed down 6 cm the finger tips (1 cm below the pad centre) go through the table.
  X_WG.translation().z() = 0.005;
  EXPECT_TRUE(GripperInCollision(mesh, kTable, panda, X_WG, 0.08));
  // Palm on the object: pads 4 cm up, so the palm face (4.4 cm above them) is 1.6 cm into the box.
  X_WG.translation().z() = 0.04;
  EXPECT_TRUE(GripperInCollision(mesh, kTable, panda, X_WG, 0.08));
}

TEST(grasp_PlanGrasps, SameSeedSameCandidates) {
  const core::TriangleMesh mesh = TableBox();
  const GripperModel panda = GripperModel::Panda();
  core::Rng rng_a(3), rng_b(3), rng_c(4);
  const GraspPlan a = PlanGrasps(mesh, kTable, panda, Options(), rng_a);
  const GraspPlan b = PlanGrasps(mesh, kTable, panda, Options(), rng_b);
  const GraspPlan c = PlanGrasps(mesh, kTable, panda, Options(), rng_c);
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  EXPECT_EQ(a.collision_free, b.collision_free);
  for (std::size_t i = 0; i < a.grasps.size(); ++i) {
    EXPECT_EQ(a.grasps[i].X_WG.matrix(), b.grasps[i].X_WG.matrix());
    EXPECT_EQ(a.grasps[i].epsilon, b.grasps[i].epsilon);
    EXPECT_EQ(a.grasps[i].contact_a, b.grasps[i].contact_a);
  }
  ASSERT_FALSE(c.grasps.empty());
  EXPECT_NE(a.grasps.front().contact_a, c.grasps.front().contact_a);
}

TEST(grasp_PlanGrasps, ObjectWiderThanTheOpeningHasNoGrasp) {
  const core::TriangleMesh cube = TableBox(Eigen::Vector3d(0.1, 0.1, 0.1));
  core::Rng rng(1);
  const GraspPlan plan = PlanGrasps(cube, kTable, GripperModel::Panda(), Options(), rng);
  EXPECT_FALSE(plan.status.ok());
  EXPECT_EQ(plan.sampled, 0);
}

TEST(grasp_PlanGrasps, RejectsInvalidOptions) {
  GraspPlanOptions o;
  o.friction = -1;
  core::Rng rng(1);
  EXPECT_FALSE(o.Validate().ok());
  EXPECT_THROW(PlanGrasps(TableBox(), kTable, GripperModel::Panda(), o, rng), core::Error);
  EXPECT_THROW(PlanGrasps(core::TriangleMesh{}, kTable, GripperModel::Panda(), {}, rng), core::Error);
  GraspPlanOptions few;
  few.max_candidates = few.num_candidates - 1;  // would stop before the pairs it must find
  EXPECT_NE(few.Validate().message().find("max_candidates must be >= num_candidates (got 99 < 100)"), std::string::npos)
      << few.Validate().message();
  GraspPlanOptions negative;
  negative.min_good_grasps = -1;
  EXPECT_NE(negative.Validate().message().find("min_good_grasps must be >= 0"), std::string::npos);
}

}  // namespace
}  // namespace s2g::grasp
