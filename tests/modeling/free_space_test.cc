// The free-space verification (issue 6, step 6): a model lying where the sensor saw through is found
// out, and the pipeline rejects it for a plausible alternative.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "s2g/core/mesh.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/modeling/free_space.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/sensor.h"
#include "kinect_scan.h"

namespace s2g::modeling {
namespace {

struct Scanned {
  scenes::Scene scene;
  core::PointCloud cloud;
};
Scanned ScanBoxCan() {
  auto scene = testing::BuiltInScene("tabletop/box_can");
  auto cloud = testing::KinectScan(scene, 3);
  return {std::move(scene), std::move(cloud)};
}

TEST(modeling_FreeSpace, RecoversThePinholeAndFindsACylinderInFreeSpace) {
  const auto [scene, cloud] = ScanBoxCan();
  const FreeSpace fs(cloud);
  ASSERT_TRUE(fs.status().ok()) << fs.status().message();
  // The kinect_v1 preset: fx = fy = 580, principal point (319.5, 239.5).
  EXPECT_NEAR(fs.fx(), 580.0, 1.0);
  EXPECT_NEAR(fs.fy(), 580.0, 1.0);
  EXPECT_NEAR(fs.cx(), 319.5, 0.5);
  EXPECT_NEAR(fs.cy(), 239.5, 0.5);
  // The can itself: its front is where the sensor measured, its back behind it.
  core::Cylinder can = std::get<core::Cylinder>(scene.objects[0].primitive);
  core::Rng rng(1, 0);
  const auto at_can = fs.Test(core::MakeCylinderMesh(can, 64), 0.01, 2000, rng);
  std::cout << "the can: " << at_can.free << " of " << at_can.samples << " samples in free space\n";
  EXPECT_GT(at_can.samples, 1000u);
  EXPECT_LT(at_can.free_fraction(), 0.01);
  // The same cylinder moved 0.2 m sideways, onto bare table that the sensor saw.
  can.center.x() += 0.2;
  const auto moved = fs.Test(core::MakeCylinderMesh(can, 64), 0.01, 2000, rng);
  std::cout << "moved: " << moved.free << " of " << moved.samples << " samples in free space\n";
  EXPECT_GT(moved.free_fraction(), 0.75);
}

TEST(modeling_FreeSpace, UnorganizedCloudsCannotBeChecked) {
  core::PointCloud c = core::PointCloud::Unorganized(500);
  c.xyz.setRandom();
  const FreeSpace fs(c);
  EXPECT_FALSE(fs.status().ok());
  EXPECT_NE(fs.status().message().find("not organized"), std::string::npos);
}

// The pipeline: the objects of box_can are plausible (their models leave the seen free space
// alone), and every model it outputs reports its plausibility.
TEST(modeling_FreeSpace, PipelineModelsOfBoxCanArePlausible) {
  const auto [scene, cloud] = ScanBoxCan();
  AutonomousOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  const ModelingResult r = ModelScan(cloud, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.world.objects.size(), 2u);
  for (const auto& obj : r.world.objects) {
    std::cout << obj.type() << ": plausibility " << obj.plausibility << "\n";
    EXPECT_GT(obj.plausibility, 0.98) << obj.type();
  }
}

// The lathes of tabletop/mixed have cavities that the sensor sees into. A cylinder over the bowl
// (its rim's radius, its height) lies largely in that free space; the surfaces of revolution the
// pipeline models them with (open shells) do not, and neither do the box's and the can's models.
TEST(modeling_FreeSpace, CavitiesAreFreeSpaceForCylindersNotForTheShells) {
  const auto scene = testing::BuiltInScene("tabletop/mixed");
  const core::PointCloud cloud = testing::KinectScan(scene, 1);
  const FreeSpace fs(cloud);
  ASSERT_TRUE(fs.status().ok()) << fs.status().message();
  for (const auto& gt : scene.objects) {
    if (gt.name != "bowl") continue;
    const auto& bowl = std::get<core::Rotational>(gt.primitive);
    core::Cylinder over;
    over.axis = bowl.axis;
    over.radius = bowl.profile.back().x();
    over.height = bowl.profile.back().y();
    over.center = bowl.base + 0.5 * over.height * over.axis;
    core::Rng rng(2, 0);
    const auto t = fs.Test(core::MakeCylinderMesh(over, 64), 0.01, 2000, rng);
    std::cout << "cylinder over the bowl: " << t.free_fraction() << " in free space\n";
    EXPECT_GT(t.free_fraction(), 0.34);  // 0.363 measured
  }
  AutonomousOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  const ModelingResult r = ModelScan(cloud, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  for (const auto& gt : scene.objects) {
    // The model object holding most of the object's points.
    std::map<std::uint32_t, std::size_t> votes;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud.label[i] == gt.label) ++votes[r.segments.label[i]];
    const auto best = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    ASSERT_NE(best, votes.end()) << gt.name;
    const ModeledObject* m = r.world.FindObject(best->first);
    ASSERT_NE(m, nullptr) << gt.name;
    std::cout << gt.name << ": " << m->type() << ", plausibility " << m->plausibility << "\n";
    EXPECT_GT(m->plausibility, 0.95) << gt.name;  // 0.961 (bowl) to 0.996 measured
  }
}

}  // namespace
}  // namespace s2g::modeling
