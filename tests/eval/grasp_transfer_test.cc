#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "s2g/core/mesh.h"
#include "s2g/eval/experiment.h"
#include "s2g/eval/grasp_transfer.h"

namespace s2g::eval {
namespace {

TEST(eval_GraspTransfer, WilsonIntervalMatchesHandComputedValues) {
  // p = 0.9, n = 10, z = 1.96: centre (0.9 + 0.19208) / 1.38416 = 0.78902, half-width
  // 1.96 sqrt(0.009 + 0.00960) / 1.38416 = 0.19312.
  const auto [lo, hi] = WilsonInterval(9, 10);
  EXPECT_NEAR(lo, 0.59590, 1e-4);
  EXPECT_NEAR(hi, 0.98214, 1e-4);
  // No success in 8: the upper end is z² / (n + z²) = 3.8416 / 11.8416.
  const auto [lo0, hi0] = WilsonInterval(0, 8);
  EXPECT_NEAR(lo0, 0.0, 1e-12);
  EXPECT_NEAR(hi0, 3.8416 / 11.8416, 1e-9);
}

TEST(eval_GraspTransfer, PartialViewIsTriangulatedAsSeenAndFacesTheSensor) {
  // A 4 x 3 organized scan of a plane 1 m in front of the sensor (looking along +z, at the origin);
  // the last column belongs to another object and one pixel jumps 5 cm back.
  core::PointCloud scan;
  scan.width = 4;
  scan.height = 3;
  scan.xyz.resize(3, 12);
  scan.label.assign(12, 2);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) scan.xyz.col(r * 4 + c) = Eigen::Vector3f(0.002f * c, 0.002f * r, 1.0f);
  for (int r = 0; r < 3; ++r) scan.label[static_cast<std::size_t>(r * 4 + 3)] = 3;
  const core::TriangleMesh full = TriangulateAsSeen(scan, 2, 0.01);
  EXPECT_EQ(full.num_faces(), 2u * 2u * 2u);  // 2 x 2 blocks of label 2, two triangles each
  EXPECT_EQ(full.num_vertices(), 9u);
  for (Eigen::Index f = 0; f < full.faces.cols(); ++f) {
    const Eigen::Vector3d a = full.vertices.col(full.faces(0, f)), b = full.vertices.col(full.faces(1, f)),
                          c = full.vertices.col(full.faces(2, f));
    EXPECT_LT((b - a).cross(c - a).z(), 0.0);  // facing the sensor at z = 0
  }
  scan.xyz(2, 5) = 1.05f;  // the centre pixel of label 2 jumps back: its 4 blocks lose 6 triangles
  EXPECT_EQ(TriangulateAsSeen(scan, 2, 0.01).num_faces(), 2u);
  scan.height = 1;  // unorganized: nothing to triangulate
  EXPECT_TRUE(TriangulateAsSeen(scan, 2, 0.01).empty());
}

// The benchmark on tabletop/mixed, seeds 1-3 (the README's table, `s2g bench grasp-transfer
// tabletop/mixed --seeds 3`): every planner has its row; grasps planned on the ground truth hold at
// least 90% of the time (issue 8), on the raw partial view (no back side) none is even planned, and
// the completed models do better than the partial views and the hulls and reach at least 90% of the
// ground truth's rate (issue 8).
TEST(eval_GraspTransfer, FourPlannersOnTheMixedTabletop) {
  GraspTransferOptions o;
  o.seeds = 3;
  const GraspTransferResult r = BenchGraspTransfer("tabletop/mixed", o);
  ASSERT_EQ(r.rows.size(), 4u);
  for (const auto& row : r.rows) std::cout << row.Line() << "\n";
  const auto& gt = r.rows[0];
  const auto& model = r.rows[1];
  const auto& partial = r.rows[2];
  const auto& hull = r.rows[3];
  EXPECT_EQ(gt.planner, "gt");
  EXPECT_EQ(partial.planner, "partial");
  for (const auto& row : r.rows) EXPECT_EQ(row.attempts, 24);  // 3 seeds x 4 objects seen x top 2
  // Measured: gt 24/24, model 23/24, partial 0/24 (none planned), hull 11/24.
  EXPECT_GE(gt.success_rate, 0.9);
  EXPECT_GE(model.success_rate, 0.9 * gt.success_rate);
  EXPECT_NEAR(gt.successes, 24, 1);
  EXPECT_NEAR(model.successes, 23, 1);
  EXPECT_EQ(partial.planned, 0);
  EXPECT_EQ(partial.successes, 0);
  EXPECT_NEAR(hull.successes, 11, 1);
  // Every grasp the model plans holds: it plans 23 of 24 (the one missing is a second rim pinch on
  // seed 2's modelled bowl) and holds 12 of 12 on the box and the can (measured).
  EXPECT_NEAR(model.planned, 23, 1);
  EXPECT_EQ(model.successes, model.planned);  // every grasp planned on a model holds (the README says so)
  int box_can = 0, box_can_held = 0;
  for (const TransferAttempt& a : r.attempts)
    if (a.planner == "model" && (a.object == "box" || a.object == "can")) {
      ++box_can;
      box_can_held += a.success;
    }
  EXPECT_EQ(box_can, 12);
  EXPECT_GE(box_can_held, 11);
  EXPECT_LT(partial.success_rate, model.success_rate);
  EXPECT_LT(hull.success_rate, model.success_rate);
  // The planned grasps' ε on the ground truth (measured 0.0132 gt, 0.0123 model) and the distance
  // from the planned contacts to the pads' first touch (1.3 mm gt, 1.9 model, 3.1 hull).
  EXPECT_NEAR(gt.eps_on_gt, 0.0132, 0.0015);
  EXPECT_NEAR(model.eps_on_gt, 0.0123, 0.0015);
  EXPECT_NEAR(gt.contact_error_mm, 1.3, 0.3);
  EXPECT_LT(partial.contact_error_mm, 0);  // none touched: nothing planned
  EXPECT_GT(hull.contact_error_mm, gt.contact_error_mm);
}


// The planning world of a modelled object holds the other objects and the modelled walls as slabs,
// not the board it stands on (the planner's support half-space stands for that).
TEST(eval_GraspTransfer, PlanningWorldHoldsWallsButNotTheBoardStoodOn) {
  modeling::WorldModel world;
  auto object = [&](modeling::ObjectParams params, core::TriangleMesh mesh) {
    modeling::ModeledObject o;
    o.label = static_cast<std::uint32_t>(world.objects.size() + 2);
    o.params = std::move(params);
    o.mesh = std::move(mesh);
    o.stands_on = core::Plane{Eigen::Vector3d::UnitZ(), 0.0};
    world.objects.push_back(o);
  };
  core::Box box;
  box.size = Eigen::Vector3d(0.05, 0.05, 0.08);
  box.center = Eigen::Vector3d(0, 0, 0.04);
  object(box, core::MakeBoxMesh(box));
  // A wall 10 cm beside it, facing it (normal -x), 40 cm wide and tall.
  modeling::BoundedPlane wall{core::Plane{-Eigen::Vector3d::UnitX(), 0.1},
                              {{0.1, -0.2, 0.0}, {0.1, 0.2, 0.0}, {0.1, 0.2, 0.4}, {0.1, -0.2, 0.4}}};
  object(wall, modeling::PlaneMesh(wall));
  // The board it stands on: the plane z = 0.
  modeling::BoundedPlane board{core::Plane{Eigen::Vector3d::UnitZ(), 0.0},
                               {{-0.3, -0.3, 0.0}, {0.3, -0.3, 0.0}, {0.3, 0.3, 0.0}, {-0.3, 0.3, 0.0}}};
  object(board, modeling::PlaneMesh(board));
  core::Box other = box;
  other.center.y() = 0.15;
  object(other, core::MakeBoxMesh(other));

  const std::vector<core::TriangleMesh> obstacles = PlanningObstacles(world, 0);
  ASSERT_EQ(obstacles.size(), 2u);  // the wall's slab and the other box
  const Eigen::Vector3d lo = obstacles[0].vertices.rowwise().minCoeff(), hi = obstacles[0].vertices.rowwise().maxCoeff();
  // The slab: the wall's rectangle, 1 cm deep behind it (x from 0.10 to 0.11).
  EXPECT_NEAR(lo.x(), 0.10, 1e-9);
  EXPECT_NEAR(hi.x(), 0.11, 1e-9);
  EXPECT_NEAR(hi.y() - lo.y(), 0.4, 1e-9);
  EXPECT_NEAR(hi.z() - lo.z(), 0.4, 1e-9);
  EXPECT_NEAR(obstacles[1].vertices.row(1).mean(), 0.15, 1e-9);
}

}  // namespace
}  // namespace s2g::eval
