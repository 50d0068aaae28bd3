// The occupancy grid of issue 6 (Build item 6): an unorganized cloud's rays label voxels free,
// occupied or unknown, checked against analytic geometry (a plane, a sphere seen from one and from
// two origins), and the free-space test of meshes placed in front of, across and behind a surface.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "s2g/core/mesh.h"
#include "s2g/modeling/occupancy.h"

namespace s2g::modeling {
namespace {
using Label = OccupancyGrid::Label;

// The plane z = kPlaneZ seen from the origin (X_WS = identity): a return every kPlaneStepM over
// |x|, |y| <= kPlaneHalfM, as an unorganized cloud without NaN. kPlaneZ lies mid-voxel in the grid
// below (layer 20 of 5 mm voxels from z = 0.9).
constexpr double kPlaneZ = 1.0025;
constexpr double kPlaneHalfM = 0.3;
constexpr double kPlaneStepM = 0.002;
core::PointCloud PlaneCloud() {
  const int n = static_cast<int>(std::lround(2 * kPlaneHalfM / kPlaneStepM)) + 1;
  core::PointCloud c = core::PointCloud::Unorganized(static_cast<std::size_t>(n * n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      c.xyz.col(i * n + j) = Eigen::Vector3f(static_cast<float>(-kPlaneHalfM + i * kPlaneStepM),
                                             static_cast<float>(-kPlaneHalfM + j * kPlaneStepM), static_cast<float>(kPlaneZ));
  return c;
}
OccupancyOptions PlaneRoi() {
  OccupancyOptions o;
  o.roi = Eigen::AlignedBox3d(Eigen::Vector3d(-0.25, -0.25, 0.9), Eigen::Vector3d(0.25, 0.25, 1.3));
  return o;
}
OccupancyGrid Build(const core::PointCloud& c, const OccupancyOptions& o) {
  auto g = OccupancyGrid::Build(c, o);
  EXPECT_TRUE(g.ok()) << g.status().message();
  return std::move(g).value();
}
Eigen::Vector3d Centre(const OccupancyGrid& g, int x, int y, int z) {
  return g.roi().min() + (Eigen::Vector3d(x, y, z).array() + 0.5).matrix() * g.voxel_m();
}

TEST(modeling_Occupancy, PlaneFreeInFrontOccupiedOnItUnknownBehind) {
  const OccupancyGrid g = Build(PlaneCloud(), PlaneRoi());
  ASSERT_EQ(g.dims(), Eigen::Vector3i(100, 100, 80));
  EXPECT_EQ(g.rays(), 301u * 301u);
  // Every voxel of the grid: the rays fill the pyramid |x|, |y| <= 0.3 z / kPlaneZ up to the plane;
  // the grid (|x|, |y| <= 0.25 from z = 0.9) lies inside it, so every voxel in front of the plane's
  // layer is free, the layer occupied, everything behind unknown.
  const int plane_layer = static_cast<int>(std::floor((kPlaneZ - 0.9) / g.voxel_m()));
  ASSERT_EQ(plane_layer, 20);
  std::size_t wrong = 0;
  for (int z = 0; z < g.dims().z(); ++z)
    for (int y = 0; y < g.dims().y(); ++y)
      for (int x = 0; x < g.dims().x(); ++x) {
        const Label want = z < plane_layer ? Label::kFree : z == plane_layer ? Label::kOccupied : Label::kUnknown;
        wrong += g.At(Centre(g, x, y, z)) != want;
      }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(g.Count(Label::kFree), 100u * 100u * 20u);
  EXPECT_EQ(g.Count(Label::kOccupied), 100u * 100u);
  EXPECT_EQ(g.At(Eigen::Vector3d(0, 0, 0.8)), Label::kUnknown);  // outside the region
}

// A sphere seen from the origin: the rays to its front cap. The cone they fill is free up to the
// sphere, the front surface occupied, the inside and the space behind it unknown. Seen from a
// second origin beyond it, the space behind is free too when the views' origins are given; without
// them the second view's returns only mark their voxels (the cloud has no pose for that view).
constexpr double kSphereR = 0.1;
const Eigen::Vector3d kSphereC(0.0, 0.0, 1.0025);  // the front pole mid-voxel (z = 0.9025)
void AddSphereView(core::PointCloud& c, const Eigen::Vector3d& origin, std::uint32_t view) {
  // Directions over the cone that holds the sphere, 0.5 mrad apart (0.5 mm at 1 m).
  const Eigen::Vector3d axis = (kSphereC - origin).normalized();
  const Eigen::Vector3d u = core::AnyOrthogonal(axis).normalized(), w = axis.cross(u);
  const double half = std::asin(kSphereR / (kSphereC - origin).norm());
  std::vector<Eigen::Vector3d> hits;
  for (double a = -half; a <= half; a += 5e-4)
    for (double b = -half; b <= half; b += 5e-4) {
      const Eigen::Vector3d d = (axis + std::tan(a) * u + std::tan(b) * w).normalized();
      const Eigen::Vector3d oc = origin - kSphereC;
      const double p = d.dot(oc), disc = p * p - (oc.squaredNorm() - kSphereR * kSphereR);
      if (disc < 0) continue;
      hits.push_back(origin + (-p - std::sqrt(disc)) * d);
    }
  const Eigen::Index n0 = c.xyz.cols();
  c.xyz.conservativeResize(3, n0 + static_cast<Eigen::Index>(hits.size()));
  for (std::size_t k = 0; k < hits.size(); ++k) c.xyz.col(n0 + static_cast<Eigen::Index>(k)) = hits[k].cast<float>();
  c.view.resize(static_cast<std::size_t>(c.xyz.cols()), view);
  c.width = static_cast<int>(c.xyz.cols());
}
OccupancyOptions SphereRoi() {
  OccupancyOptions o;
  o.roi = Eigen::AlignedBox3d(Eigen::Vector3d(-0.15, -0.15, 0.8), Eigen::Vector3d(0.15, 0.15, 1.2));
  return o;
}

TEST(modeling_Occupancy, SphereFromOneOrigin) {
  core::PointCloud c;
  AddSphereView(c, Eigen::Vector3d::Zero(), 0);
  c.view.clear();  // a single-view cloud
  const OccupancyGrid g = Build(c, SphereRoi());
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), x = Eigen::Vector3d::UnitX();
  EXPECT_EQ(g.At(kSphereC - (kSphereR + 0.02) * z), Label::kFree);   // in front
  EXPECT_EQ(g.At(kSphereC - kSphereR * z), Label::kOccupied);         // the front pole
  EXPECT_EQ(g.At(kSphereC), Label::kUnknown);                         // inside
  EXPECT_EQ(g.At(kSphereC + (kSphereR + 0.02) * z), Label::kUnknown);  // behind
  EXPECT_EQ(g.At(kSphereC + 0.13 * x), Label::kUnknown);               // beside: no ray
  // Along the line of sight through the centre: free up to the front pole's voxel, occupied there,
  // unknown on (the pole at z = 0.9025 is in the line's voxel 20 from z = 0.8).
  int first_not_free = -1;
  for (int k = 0; k < g.dims().z(); ++k) {
    const Eigen::Vector3d p(1e-4, 1e-4, g.roi().min().z() + (k + 0.5) * g.voxel_m());
    const Label l = g.At(p);
    if (first_not_free < 0 && l != Label::kFree) {
      first_not_free = k;
      EXPECT_EQ(l, Label::kOccupied);
      EXPECT_NEAR(p.z(), kSphereC.z() - kSphereR, g.voxel_m());
    } else if (first_not_free >= 0) {
      EXPECT_EQ(l, Label::kUnknown) << p.transpose();
    }
  }
  EXPECT_EQ(first_not_free, 20);
  // Every occupied voxel holds part of the sphere's surface: its centre within half a voxel
  // diagonal of it.
  std::size_t off_surface = 0;
  for (int k = 0; k < g.dims().z(); ++k)
    for (int j = 0; j < g.dims().y(); ++j)
      for (int i = 0; i < g.dims().x(); ++i) {
        const Eigen::Vector3d p = Centre(g, i, j, k);
        if (g.At(p) == Label::kOccupied)
          off_surface += std::abs((p - kSphereC).norm() - kSphereR) > 0.5 * std::sqrt(3.0) * g.voxel_m();
      }
  EXPECT_EQ(off_surface, 0u);
  EXPECT_GT(g.Count(Label::kOccupied), 1000u);
  // The sphere itself is not in free space: its front holds the returns, and the rays through its
  // far side, also where its voxels straddle the silhouette, cross the front first.
  core::Rng rng(3, 0);
  const auto self = g.Test(core::MakeSphereMesh({kSphereC, kSphereR}, 96, 48), 0.0, 5000, rng);
  std::cout << "the sphere, no margin: " << self.free << " of " << self.samples << " samples free\n";
  EXPECT_EQ(self.samples, 5000u);
  EXPECT_EQ(self.free, 0u);
}

TEST(modeling_Occupancy, SecondViewTracedOnlyWithItsOrigin) {
  core::PointCloud c;
  const Eigen::Vector3d o0 = Eigen::Vector3d::Zero(), o1(0.0, 0.0, 2.0);
  AddSphereView(c, o0, 0);
  AddSphereView(c, o1, 1);
  const Eigen::Vector3d behind = kSphereC + (kSphereR + 0.05) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d back_pole = kSphereC + kSphereR * Eigen::Vector3d::UnitZ();
  OccupancyOptions o = SphereRoi();
  {
    const OccupancyGrid g = Build(c, o);  // no view origins: view 1's points mark occupied only
    EXPECT_EQ(g.At(behind), Label::kUnknown);
    EXPECT_EQ(g.At(back_pole), Label::kOccupied);
    EXPECT_EQ(g.At(kSphereC), Label::kUnknown);
  }
  // A small ball in the space between the sphere and the second origin: seen through only from
  // there.
  const core::TriangleMesh ball = core::MakeSphereMesh({kSphereC + 0.15 * Eigen::Vector3d::UnitZ(), 0.02});
  auto ball_free = [&](const OccupancyGrid& g) {
    core::Rng rng(4, 0);
    const auto t = g.Test(ball, 0.01, 2000, rng);
    EXPECT_EQ(t.samples, 2000u);
    return t.free_fraction();
  };
  {
    const OccupancyGrid g = Build(c, o);
    EXPECT_EQ(ball_free(g), 0.0);
  }
  o.view_origins = {o0, o1};
  {
    const OccupancyGrid g = Build(c, o);
    std::cout << "the ball seen through from the second origin: " << ball_free(g) << " free\n";
    EXPECT_GT(ball_free(g), 0.99);
    EXPECT_EQ(g.rays(), c.size());
    EXPECT_EQ(g.At(behind), Label::kFree);
    EXPECT_EQ(g.At(back_pole), Label::kOccupied);
    EXPECT_EQ(g.At(kSphereC), Label::kUnknown);  // inside: seen from neither side
  }
  o.view_origins = {o0};
  const auto missing = OccupancyGrid::Build(c, o);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("view 1"), std::string::npos) << missing.status().message();
}

// A cylinder (r 3 cm, 20 cm long, along x) in front of the plane, across it, and behind it. The
// test's samples are regenerated from the same seed, so that the expected count is the geometry's:
// a sample is free exactly when the point margin_m beyond it along its ray from the origin still
// lies in front of the plane's voxel layer (z < 1.0): all the voxels between are free.
TEST(modeling_Occupancy, CylinderFreeFractionInFrontAcrossAndBehindAPlane) {
  const OccupancyGrid g = Build(PlaneCloud(), PlaneRoi());
  constexpr std::size_t kN = 20000;
  auto test = [&](double centre_z, double margin_m, std::size_t* expected) {
    core::Cylinder cyl;
    cyl.center = Eigen::Vector3d(0.0, 0.0, centre_z);
    cyl.axis = Eigen::Vector3d::UnitX();
    cyl.radius = 0.03;
    cyl.height = 0.2;
    const core::TriangleMesh mesh = core::MakeCylinderMesh(cyl, 64);
    core::Rng rng(7, 0), same(7, 0);
    const Eigen::Matrix3Xd s = core::SampleSurface(mesh, kN, same);
    *expected = 0;
    for (Eigen::Index k = 0; k < s.cols(); ++k) *expected += (s.col(k) + margin_m * s.col(k).normalized()).z() < 1.0;
    return g.Test(mesh, margin_m, kN, rng);
  };
  std::size_t expected = 0;
  const auto front = test(0.94, 0.01, &expected);
  EXPECT_EQ(front.samples, kN);
  EXPECT_EQ(front.free, kN);
  EXPECT_EQ(front.free_fraction(), 1.0);
  const auto behind = test(1.1, 0.01, &expected);
  EXPECT_EQ(behind.samples, kN);
  EXPECT_EQ(behind.free, 0u);
  // Across the plane (axis 1 cm in front of it): without a margin every sample in front of the
  // plane's layer is free, with 1 cm only those 1 cm further out along their rays.
  const auto across0 = test(0.99, 0.0, &expected);
  std::cout << "across, no margin: " << across0.free << " of " << across0.samples << " free (" << expected << " expected)\n";
  EXPECT_EQ(across0.free, expected);
  // Analytically z < 1.0: cos(theta) < 1/3 on the side (60.8%) and 70.8% of the caps, 62.1% in all.
  EXPECT_NEAR(across0.free_fraction(), 0.621, 0.015);  // 0.622 measured
  const auto across1 = test(0.99, 0.01, &expected);
  std::cout << "across, 1 cm margin: " << across1.free << " of " << across1.samples << " free (" << expected << " expected)\n";
  EXPECT_EQ(across1.free, expected);
  EXPECT_NEAR(across1.free_fraction(), 0.5, 0.015);  // z < 0.99 (rays within 6 deg of z): the half in front of the axis; 0.499 measured
  // Outside the region nothing is judged.
  const auto outside = test(2.0, 0.01, &expected);
  EXPECT_EQ(outside.samples, 0u);
}

TEST(modeling_Occupancy, SameLabelsWhateverThePointOrder) {
  const core::PointCloud c = PlaneCloud();
  core::PointCloud reversed = c;
  reversed.xyz = c.xyz.rowwise().reverse();
  // Tilt the view so that rays cross voxels obliquely and halves of the cloud overlap.
  OccupancyOptions o = PlaneRoi();
  o.roi = Eigen::AlignedBox3d(Eigen::Vector3d(-0.3, -0.3, 0.6), Eigen::Vector3d(0.3, 0.3, 1.1));
  core::PointCloud a = c, b = reversed;
  a.X_WS.translation() = b.X_WS.translation() = Eigen::Vector3d(0.2, -0.1, 0.0);
  const OccupancyGrid ga = Build(a, o), gb = Build(b, o);
  std::size_t differ = 0;
  for (int z = 0; z < ga.dims().z(); ++z)
    for (int y = 0; y < ga.dims().y(); ++y)
      for (int x = 0; x < ga.dims().x(); ++x) differ += ga.At(Centre(ga, x, y, z)) != gb.At(Centre(gb, x, y, z));
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(ga.Count(Label::kFree), 100000u);
}

TEST(modeling_Occupancy, InvalidOptionsAndPointsWithoutReturn) {
  core::PointCloud c = PlaneCloud();
  OccupancyOptions o;
  auto empty = OccupancyGrid::Build(c, o);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("roi"), std::string::npos);
  o = PlaneRoi();
  o.voxel_m = 0.0;
  EXPECT_FALSE(OccupancyGrid::Build(c, o).ok());
  o = PlaneRoi();
  o.voxel_m = 0.0002;  // 2500 x 2500 x 2000 voxels
  const auto huge = OccupancyGrid::Build(c, o);
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message().find("max_voxels"), std::string::npos) << huge.status().message();
  // NaN points carry no ray.
  o = PlaneRoi();
  for (Eigen::Index i = 0; i < c.xyz.cols(); i += 2) c.xyz.col(i).setConstant(NAN);
  const OccupancyGrid g = Build(c, o);
  EXPECT_EQ(g.rays(), (301u * 301u - 1) / 2);
  EXPECT_EQ(g.Count(Label::kOccupied), 100u * 100u);
}

}  // namespace
}  // namespace s2g::modeling
