#include "s2g/eval/primitive_errors.h"

#include <gtest/gtest.h>

#include <cmath>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"

namespace s2g::eval {
namespace {

Eigen::Matrix3d Rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

TEST(eval_PrimitiveErrors, CylinderSignedErrorsAndSignInvariantAxis) {
  core::Cylinder gt;
  gt.center = Eigen::Vector3d(0.05, -0.10, 0.81);
  gt.axis = Eigen::Vector3d::UnitZ();
  gt.radius = 0.033;
  gt.height = 0.12;

  core::Cylinder model = gt;
  model.axis = -gt.axis;  // the same line
  model.radius = 0.035;
  model.height = 0.115;
  model.center += Eigen::Vector3d(0.003, 0.004, 0.0);
  const CylinderError e = CompareCylinders(model, gt);
  EXPECT_NEAR(e.radius_m, 0.002, 1e-12);
  EXPECT_NEAR(e.height_m, -0.005, 1e-12);
  EXPECT_NEAR(e.axis_angle_deg, 0.0, 1e-9);
  EXPECT_NEAR(e.center_m, 0.005, 1e-12);

  // Tilted by 10 degrees (and not unit length), or by 170 degrees (the same line as 10).
  model.axis = 3.0 * (Rot(10.0, Eigen::Vector3d::UnitX()) * gt.axis);
  EXPECT_NEAR(CompareCylinders(model, gt).axis_angle_deg, 10.0, 1e-9);
  model.axis = Rot(170.0, Eigen::Vector3d(1, 1, 0)) * gt.axis;
  EXPECT_NEAR(CompareCylinders(model, gt).axis_angle_deg, 10.0, 1e-9);
  // A tiny tilt is resolved (acos would lose it).
  model.axis = Rot(1e-5, Eigen::Vector3d::UnitY()) * gt.axis;
  EXPECT_NEAR(CompareCylinders(model, gt).axis_angle_deg, 1e-5, 1e-10);

  model.axis = Eigen::Vector3d::Zero();
  EXPECT_THROW(CompareCylinders(model, gt), core::Error);
}

class eval_BoxErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    gt_.center = Eigen::Vector3d(-0.10, 0.05, 0.825);
    gt_.size = Eigen::Vector3d(0.20, 0.10, 0.15);
    gt_.rotation = Rot(30.0, Eigen::Vector3d::UnitZ());
  }
  core::Box gt_;
};

TEST_F(eval_BoxErrors, PermutedAndFlippedAxesGiveZeroError) {
  core::Box model = gt_;
  // Model axes (gt y, gt z, gt x) with sizes to match: the same box, labelled differently.
  model.rotation.col(0) = gt_.rotation.col(1);
  model.rotation.col(1) = gt_.rotation.col(2);
  model.rotation.col(2) = gt_.rotation.col(0);
  model.size = Eigen::Vector3d(0.10, 0.15, 0.20);
  BoxError e = CompareBoxes(model, gt_);
  EXPECT_NEAR(e.size_m.norm(), 0.0, 1e-12);
  EXPECT_NEAR(e.max_abs_size_m, 0.0, 1e-12);
  EXPECT_NEAR(e.rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(e.center_m, 0.0, 1e-12);

  // Left-handed labelling of the same box (one axis flipped).
  model.rotation.col(1) = -gt_.rotation.col(2);
  ASSERT_LT(model.rotation.determinant(), 0.0);
  e = CompareBoxes(model, gt_);
  EXPECT_NEAR(e.max_abs_size_m, 0.0, 1e-12);
  EXPECT_NEAR(e.rotation_deg, 0.0, 1e-6);

  // Turned 180 degrees about its own x axis: a symmetry of every box.
  model = gt_;
  model.rotation = gt_.rotation * Rot(180.0, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(CompareBoxes(model, gt_).rotation_deg, 0.0, 1e-6);
}

TEST_F(eval_BoxErrors, SizeErrorsFollowTheMatchedAxes) {
  core::Box model = gt_;
  // gt sizes + (2, -1, 3) mm, stored in the model's order (gt z, gt x, gt y), turned 5 degrees
  // about gt z and moved by (1, 2, 2) mm.
  model.rotation.col(0) = gt_.rotation.col(2);
  model.rotation.col(1) = gt_.rotation.col(0);
  model.rotation.col(2) = gt_.rotation.col(1);
  model.rotation = Rot(5.0, gt_.rotation.col(2)) * model.rotation;
  model.size = Eigen::Vector3d(0.153, 0.202, 0.099);
  model.center += Eigen::Vector3d(0.001, 0.002, 0.002);
  const BoxError e = CompareBoxes(model, gt_);
  EXPECT_NEAR(e.size_m.x(), 0.002, 1e-12);
  EXPECT_NEAR(e.size_m.y(), -0.001, 1e-12);
  EXPECT_NEAR(e.size_m.z(), 0.003, 1e-12);
  EXPECT_NEAR(e.max_abs_size_m, 0.003, 1e-12);
  EXPECT_NEAR(e.rotation_deg, 5.0, 1e-6);
  EXPECT_NEAR(e.center_m, 0.003, 1e-12);
}

TEST_F(eval_BoxErrors, RotationIsTakenModuloAxisRelabelling) {
  core::Box model = gt_;
  // 50 degrees about z: the nearest relabelling is 40 degrees the other way, with x and y swapped.
  model.rotation = Rot(50.0, Eigen::Vector3d::UnitZ()) * gt_.rotation;
  BoxError e = CompareBoxes(model, gt_);
  EXPECT_NEAR(e.rotation_deg, 40.0, 1e-6);
  EXPECT_NEAR(e.size_m.x(), 0.10 - 0.20, 1e-12);
  EXPECT_NEAR(e.size_m.y(), 0.20 - 0.10, 1e-12);
  EXPECT_NEAR(e.size_m.z(), 0.0, 1e-12);
  EXPECT_NEAR(e.max_abs_size_m, 0.10, 1e-12);

  // Random orientations never exceed the cube group's largest minimal angle, 62.8 degrees.
  core::Rng rng(3);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    // Drawn last first (GCC's order as arguments, unspecified in C++): the same data under clang.
    const double z = rng.Normal(), y = rng.Normal(), x = rng.Normal(), w = rng.Normal();
    const Eigen::Quaterniond q(w, x, y, z);
    model.rotation = q.normalized().toRotationMatrix();
    worst = std::max(worst, CompareBoxes(model, gt_).rotation_deg);
  }
  EXPECT_LE(worst, 62.81);
  EXPECT_GE(worst, 50.0);
}

TEST_F(eval_BoxErrors, NonOrthonormalRotationThrows) {
  core::Box model = gt_;
  model.rotation(0, 0) *= 1.01;
  EXPECT_THROW(CompareBoxes(model, gt_), core::Error);
}

TEST(eval_PrimitiveErrors, Sphere) {
  core::Sphere gt{Eigen::Vector3d(0.0, 0.0, 0.8), 0.04};
  core::Sphere model{Eigen::Vector3d(0.0, 0.006, 0.808), 0.038};
  const SphereError e = CompareSpheres(model, gt);
  EXPECT_NEAR(e.radius_m, -0.002, 1e-12);
  EXPECT_NEAR(e.center_m, 0.010, 1e-12);
}

// A bowl-like profile against itself, against a copy 2 mm wider everywhere, and a cylinder of its
// rim radius against it (the errors of a cylinder model of a lathe).
TEST(eval_PrimitiveErrors, ProfilesOfSurfacesOfRevolution) {
  core::Rotational gt;
  gt.base = {0.1, 0.0, 0.75};
  gt.profile = {{0.0, 0.0}, {0.045, 0.0}, {0.07, 0.035}, {0.08, 0.06}};
  EXPECT_NEAR(CompareProfiles(gt, gt).rms_m, 0.0, 1e-12);
  EXPECT_NEAR(OuterRadiusAt(gt, 0.035), 0.07, 1e-12);
  EXPECT_NEAR(OuterRadiusAt(gt, 0.0475), 0.075, 1e-12);
  EXPECT_EQ(OuterRadiusAt(gt, 0.07), 0.0);  // above the rim
  core::Rotational wider = gt;
  for (auto& q : wider.profile)
    if (q.x() > 0) q.x() += 0.002;
  wider.base.x() += 0.001;
  const ProfileError e = CompareProfiles(wider, gt);
  EXPECT_NEAR(e.rms_m, 0.002, 1e-12);
  EXPECT_NEAR(e.max_m, 0.002, 1e-12);
  EXPECT_NEAR(e.axis_offset_m, 0.001, 1e-12);
  EXPECT_NEAR(e.axis_angle_deg, 0.0, 1e-6);
  core::Cylinder rim;
  rim.center = gt.base + Eigen::Vector3d(0, 0, 0.03);
  rim.radius = 0.08;
  rim.height = 0.06;
  const ProfileError c = CompareProfiles(AsRotational(rim), gt);
  // |0.08 - r(h)| over the profile: 35 mm at the bottom, 0 at the rim.
  EXPECT_GT(c.rms_m, 0.01);
  EXPECT_NEAR(c.max_m, 0.08 - (0.045 + 0.025 * 0.0006 / 0.035), 1e-9);  // at the first height, 0.6 mm up
}

}  // namespace
}  // namespace s2g::eval
