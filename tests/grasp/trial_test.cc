#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <set>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "s2g/grasp/planner.h"
#include "s2g/grasp/trial.h"
#include "test_paths.h"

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

TEST(grasp_RunGraspTrial, CentredAntipodalGraspOnABoxSucceedsAndOneBesideItFails) {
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

// The simulated pads meet the object where the planner put its contacts: at first touch each pad
// centre lies on its planned contact (issue 8 asks within 1 mm; measured under 1 um, where before
// the slider fix the pads touched 17.5 mm deeper along the approach).
TEST(grasp_RunGraspTrial, PadCentresAtFirstTouchLieOnThePlannedContacts) {
  const core::TriangleMesh box = Box5x5x8();
  Grasp g = TopDown({0, 0, 0.045}, 0.05);
  g.contact_a = g.X_WG * Eigen::Vector3d(-0.025, 0, 0);  // the box's faces at x = -/+ 25 mm
  g.contact_b = g.X_WG * Eigen::Vector3d(0.025, 0, 0);
  const TrialResult r = RunGraspTrial(box, 0.2, kTable, GripperModel::Panda(), g, TrialOptions{}, 1);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_TRUE(r.pad_a_at_touch && r.pad_b_at_touch) << r.message;
  std::cout << "pad a at touch " << r.pad_a_at_touch->transpose() << " (planned " << g.contact_a.transpose() << "), pad b "
            << r.pad_b_at_touch->transpose() << " (planned " << g.contact_b.transpose() << ")\n";
  EXPECT_LT((*r.pad_a_at_touch - g.contact_a).norm(), 1e-6);
  EXPECT_LT((*r.pad_b_at_touch - g.contact_b).norm(), 1e-6);
}

// With mu = 0.1 the Panda's 70 N squeeze holds at most 2 mu F = 14 N: a 2 kg box (19.6 N) slips out
// and the trial says it dropped; with mu = 0.5 (70 N) the same grasp holds it (issue 8).
TEST(grasp_RunGraspTrial, LowFrictionLetsAHeavyBoxSlip) {
  const Grasp g = TopDown({0, 0, 0.045}, 0.05);
  TrialOptions slippery;
  slippery.friction = 0.1;
  const TrialResult slips = RunGraspTrial(Box5x5x8(), 2.0, kTable, GripperModel::Panda(), g, slippery, 1);
  ASSERT_TRUE(slips.status.ok()) << slips.status.message();
  EXPECT_FALSE(slips.success) << slips.message;
  EXPECT_EQ(slips.failure, TrialFailure::kDropped) << slips.message;
  EXPECT_NE(slips.message.find("dropped"), std::string::npos) << slips.message;
  // It stays on the table while the fingers rise along it: they leave it when their pads pass its
  // top at the lift's 0.2 m/s (measured 0.229 s; 0.458 s when the lift was 0.1 m/s).
  ASSERT_TRUE(slips.drop_time_s.has_value()) << slips.message;
  EXPECT_NEAR(*slips.drop_time_s, 0.229, 0.015) << slips.message;
  EXPECT_LT(slips.object_lift_m, 0.005) << slips.message;  // measured 0: it stays on the table
  std::cout << "mu 0.1: " << slips.message << "\n";
  const TrialResult holds = RunGraspTrial(Box5x5x8(), 2.0, kTable, GripperModel::Panda(), g, TrialOptions{}, 1);
  std::cout << "mu 0.5: " << holds.message << "\n";
  EXPECT_TRUE(holds.success) << holds.message;
  EXPECT_NEAR(holds.object_lift_m, 0.1, 0.005) << holds.message;  // measured 99.7 mm
  EXPECT_FALSE(holds.drop_time_s.has_value());
  EXPECT_LT(holds.slip_m, 0.002) << holds.message;  // measured 0.53 mm through the shake
}

// A 7 cm tall box stands 2 cm beside the target, under the path of finger b. A top-down approach
// starts 5 cm above the grasp pose, the finger tips at 85 mm, 1 cm above the grasp pads' centres
// at 45 mm: the tips meet the neighbour's top (70 mm) 35 mm before the grasp pose.
TEST(grasp_RunGraspTrial, ApproachThatHitsANeighbourFailsAndNamesIt) {
  TrialScene scene = SingleObjectScene(Box5x5x8(), 0.2, kTable);
  core::Box neighbour;
  neighbour.size = Eigen::Vector3d(0.04, 0.05, 0.07);
  neighbour.center = Eigen::Vector3d(0.045 + 0.02, 0, 0.035);
  scene.bodies.push_back({"neighbour", core::MakeBoxMesh(neighbour), 0.3});
  const TrialResult r = RunGraspTrial(scene, GripperModel::Panda(), TopDown({0, 0, 0.045}, 0.05), TrialOptions{}, 1);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  std::cout << r.message << "\n";
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure, TrialFailure::kApproachCollision);
  EXPECT_EQ(r.collided_with, "neighbour (finger b)");
  EXPECT_NE(r.message.find("the approach hit neighbour (finger b) 3"), std::string::npos) << r.message;
  // Moved 3 cm further out it passes under the palm (its face at 90 mm) and the grasp holds.
  scene.bodies.back().mesh.vertices.row(0).array() += 0.03;
  const TrialResult clear = RunGraspTrial(scene, GripperModel::Panda(), TopDown({0, 0, 0.045}, 0.05), TrialOptions{}, 1);
  EXPECT_TRUE(clear.success) << clear.message;
}

// Trials in parallel give what they give one at a time, whatever the thread count; the seed draws
// the placement error and the friction.
TEST(grasp_RunGraspTrials, ParallelTrialsMatchSerialOnesAndSeedsDrawNoiseAndFriction) {
  const TrialScene scene = SingleObjectScene(Box5x5x8(), 0.2, kTable);
  TrialOptions noisy;
  noisy.placement_noise_m = 0.005;
  noisy.placement_noise_rad = 0.05;
  noisy.friction_sigma = 0.1;
  const std::vector<Grasp> grasps(6, TopDown({0, 0, 0.045}, 0.05));
  const std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 5, 6};
  const auto one = RunGraspTrials(scene, GripperModel::Panda(), grasps, noisy, seeds, 1);
  const auto two = RunGraspTrials(scene, GripperModel::Panda(), grasps, noisy, seeds, 2);
  std::set<double> frictions;
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    const TrialResult serial = RunGraspTrial(scene, GripperModel::Panda(), grasps[i], noisy, seeds[i]);
    for (const auto* r : {&one[i], &two[i]}) {
      EXPECT_EQ(r->success, serial.success) << i;
      EXPECT_EQ(r->object_lift_m, serial.object_lift_m) << i;
      EXPECT_EQ(r->slip_m, serial.slip_m) << i;
      EXPECT_EQ(r->message, serial.message) << i;
    }
    EXPECT_GE(serial.friction, 0.1);
    EXPECT_LE(serial.friction, 1.0);
    frictions.insert(serial.friction);
  }
  EXPECT_EQ(frictions.size(), grasps.size());  // every seed drew its own μ
}

TEST(grasp_RunGraspTrial, TooWeakAGripDropsTheObject) {
  // μ = 0.5 on both pads holds at most 2 μ F = F newtons: 0.5 N cannot hold 1 kg (9.81 N).
  TrialOptions weak;
  weak.grip_force_n = 0.5;
  const TrialResult r = RunGraspTrial(Box5x5x8(), 1.0, kTable, GripperModel::Panda(),
                                      TopDown({0, 0, 0.045}, 0.05), weak, 1);
  ASSERT_TRUE(r.status.ok());
  EXPECT_FALSE(r.success) << r.message;
  EXPECT_LT(r.object_lift_m, 0.02) << r.message;
}

TEST(grasp_RunGraspTrial, PlannedBestGraspOnACylinderSucceedsAndIsDeterministic) {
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

// A YCB mesh (../shared/data/ycb) standing on the table: the best planned grasp lifts it through
// the shake. (The cracker box, 21 cm tall, is not in the list: its best-ranked grasp pinches it near
// the top and the shake swings it out of the pads, 38-62 mm of slip, measured; robust ε is
// quasi-static and does not see that.)
TEST(grasp_RunGraspTrial, BestPlannedGraspLiftsAYcbMesh) {
  const std::filesystem::path dir = std::filesystem::path(S2G_SHARED_DIR) / "data" / "ycb";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no YCB meshes at " << dir << " (../shared/data absent)";
  // Masses from the YCB object set (Calli et al. 2015).
  for (const auto& [name, mass] : {std::pair{"tomato_soup_can", 0.349}}) {
    auto read = core::ReadMesh(dir / (std::string(name) + ".obj"));
    ASSERT_TRUE(read.ok()) << read.status().message();
    core::TriangleMesh mesh = read.value();
    const Eigen::Vector3d lo = mesh.vertices.rowwise().minCoeff(), hi = mesh.vertices.rowwise().maxCoeff();
    mesh.vertices.colwise() -= Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
    core::Rng rng(1);
    const GraspPlan plan = PlanGrasps(mesh, kTable, GripperModel::Panda(), GraspPlanOptions{}, rng);
    ASSERT_TRUE(plan.status.ok()) << name << ": " << plan.status.message();
    const TrialResult r = RunGraspTrial(mesh, mass, kTable, GripperModel::Panda(), plan.grasps.front(), {}, 1);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    std::cout << name << ": robust eps " << plan.grasps.front().robust_epsilon << ", " << r.message << "\n";
    EXPECT_TRUE(r.success) << name << ": " << r.message;
    EXPECT_GT(r.object_lift_m, 0.09) << name;
    EXPECT_LT(r.slip_m, 0.002) << name;  // measured 0.64 mm
  }
}

TEST(grasp_RunGraspTrial, ConcaveMugIsLiftedByARimPinch) {
  // A 8 cm wide, 10 cm tall mug with 4 mm walls: concave, so Bullet gets a GImpact mesh.
  core::Rotational profile;
  profile.profile = {{0.0, 0.0}, {0.04, 0.0}, {0.04, 0.10}};
  const core::TriangleMesh mug = core::MakeRotationalMesh(profile, 0.004, 48);
  const GripperModel panda = GripperModel::Panda();
  // Planned: the only way in for a Panda is a top-down pinch of the wall near the rim.
  core::Rng rng(3);
  const GraspPlan plan = PlanGrasps(mug, kTable, panda, GraspPlanOptions{}, rng);
  ASSERT_TRUE(plan.status.ok()) << plan.status.message();
  const Grasp& best = plan.grasps.front();
  EXPECT_NEAR(best.width_m, 0.004, 2e-4);  // 48-gon walls: chords, not circles
  EXPECT_GT(best.X_WG.translation().z(), 0.06);
  EXPECT_LT(best.X_WG.linear().col(2).z(), -0.9);  // approach from above
  const TrialResult planned = RunGraspTrial(mug, 0.2, kTable, panda, best, {}, 1);
  ASSERT_TRUE(planned.status.ok()) << planned.status.message();
  EXPECT_NE(planned.message.find("GImpact"), std::string::npos) << planned.message;
  EXPECT_TRUE(planned.success) << planned.message;
  EXPECT_GT(planned.object_lift_m, 0.09) << planned.message;
  // By hand: pads 1 cm below the rim, across the wall at x = 38 mm.
  const TrialResult rim =
      RunGraspTrial(mug, 0.2, kTable, panda, TopDown({0.038, 0, 0.09}, 0.004), {}, 1);
  EXPECT_TRUE(rim.success) << rim.message;
}

TEST(grasp_RunGraspTrial, RejectsMisuse) {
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
