// The free-space verification (issue 6, step 6): a model lying where the sensor saw through is found
// out, and the pipeline rejects it for a plausible alternative.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "s2g/core/mesh.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/modeling/free_space.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/multi_view.h"
#include "s2g/sim/sensor.h"
#include "concave_panel.h"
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

// The objects' points (labels 2..) and `margin` round them.
Eigen::AlignedBox3d ObjectRegion(const core::PointCloud& cloud, double margin) {
  Eigen::AlignedBox3d roi;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.label[i] >= core::kFirstObjectLabel) roi.extend(cloud.xyz.col(static_cast<Eigen::Index>(i)).cast<double>());
  return Eigen::AlignedBox3d(roi.min() - Eigen::Vector3d::Constant(margin), roi.max() + Eigen::Vector3d::Constant(margin));
}

// The share in free space (1 cm margin) of the cylinder over the bowl of tabletop/mixed: the bowl
// rim's radius, its height.
double CylinderOverTheBowl(const scenes::Scene& mixed, const FreeSpace& fs) {
  for (const auto& gt : mixed.objects) {
    if (gt.name != "bowl") continue;
    const auto& bowl = std::get<core::Rotational>(gt.primitive);
    core::Cylinder over;
    over.axis = bowl.axis;
    over.radius = bowl.profile.back().x();
    over.height = bowl.profile.back().y();
    over.center = bowl.base + 0.5 * over.height * over.axis;
    core::Rng rng(2, 0);
    const double f = fs.Test(core::MakeCylinderMesh(over, 64), 0.01, 2000, rng).free_fraction();
    std::cout << "cylinder over the bowl: " << f << " in free space\n";
    return f;
  }
  ADD_FAILURE() << "no bowl in the scene";
  return 0.0;
}

// The model object holding most of the ground-truth object's points (failing the test when none).
const ModeledObject* ModelOf(const scenes::SceneObject& gt, const core::PointCloud& cloud, const ModelingResult& r) {
  std::map<std::uint32_t, std::size_t> votes;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.label[i] == gt.label) ++votes[r.segments.label[i]];
  const auto best = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  const ModeledObject* m = best == votes.end() ? nullptr : r.world.FindObject(best->first);
  EXPECT_NE(m, nullptr) << gt.name;
  return m;
}

TEST(modeling_FreeSpace, UnorganizedCloudsNeedARegion) {
  core::PointCloud c = core::PointCloud::Unorganized(500);
  c.xyz.setRandom();
  const FreeSpace fs(c);
  EXPECT_FALSE(fs.status().ok());
  EXPECT_NE(fs.status().message().find("not organized"), std::string::npos);
  EXPECT_EQ(fs.grid(), nullptr);
}

// The unorganized copy of the same scan is checked in an occupancy grid (the objects' points and
// 30 cm round them, to take in the moved can), with the image test's verdicts on the same meshes.
TEST(modeling_FreeSpace, UnorganizedScanIsCheckedInAnOccupancyGrid) {
  const auto [scene, organized] = ScanBoxCan();
  const core::PointCloud cloud = testing::Unorganized(organized);
  ASSERT_FALSE(cloud.organized());
  const Eigen::AlignedBox3d roi = ObjectRegion(cloud, 0.3);
  const FreeSpace grid(cloud, roi), image(organized, roi);
  ASSERT_TRUE(grid.status().ok()) << grid.status().message();
  ASSERT_NE(grid.grid(), nullptr);
  EXPECT_EQ(image.grid(), nullptr);  // organized: the image test, whatever the region
  EXPECT_EQ(grid.grid()->rays(), cloud.size());
  core::Cylinder can = std::get<core::Cylinder>(scene.objects[0].primitive);
  auto test = [&](const FreeSpace& fs, const core::Cylinder& c) {
    core::Rng rng(1, 0);
    return fs.Test(core::MakeCylinderMesh(c, 64), 0.01, 2000, rng);
  };
  const auto at_can = test(grid, can), at_can_image = test(image, can);
  std::cout << "the can: " << at_can.free << " of " << at_can.samples << " samples in free space (image test: "
            << at_can_image.free << " of " << at_can_image.samples << ")\n";
  EXPECT_EQ(at_can.samples, 2000u);  // all inside the region
  EXPECT_LT(at_can.free_fraction(), 0.005);  // 0 measured
  can.center.x() += 0.2;  // onto bare table that the sensor saw
  const auto moved = test(grid, can), moved_image = test(image, can);
  std::cout << "moved: " << moved.free << " of " << moved.samples << " samples in free space (image test: " << moved_image.free
            << " of " << moved_image.samples << ")\n";
  EXPECT_GT(moved.free_fraction(), 0.8);
  EXPECT_NEAR(moved.free_fraction(), moved_image.free_fraction(), 0.01);  // 0.837 vs 0.834 measured
}

// The pipeline (up given) on a scan of box_can: its models, printed with their plausibility.
std::vector<ModeledObject> ModelBoxCan(const core::PointCloud& cloud, const std::string& what) {
  AutonomousOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  const ModelingResult r = ModelScan(cloud, o);
  EXPECT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.world.objects.size(), 2u) << what;
  for (const auto& obj : r.world.objects) std::cout << what << ": " << obj.type() << ", plausibility " << obj.plausibility << "\n";
  return r.world.objects;
}

// The pipeline: the objects of box_can are plausible (their models leave the seen free space
// alone), and every model it outputs reports its plausibility.
TEST(modeling_FreeSpace, PipelineModelsOfBoxCanArePlausible) {
  for (const auto& obj : ModelBoxCan(ScanBoxCan().cloud, "box_can")) EXPECT_GT(obj.plausibility, 0.98) << obj.type();
}

// The pipeline on unorganized scans: the verification runs in the occupancy grid. The models of
// box_can stay plausible, and the cylinder that the concave panel's points lie on, whose near half
// fills the space the sensor saw through, is found out as in the organized scan (rotational_test:
// rejected at plausibility 0.55 there, and the panel triangulated in the image).
TEST(modeling_FreeSpace, PipelineVerifiesUnorganizedScans) {
  for (const auto& obj : ModelBoxCan(testing::Unorganized(ScanBoxCan().cloud), "box_can, unorganized"))
    EXPECT_GT(obj.plausibility, 0.98) << obj.type();
  AutonomousOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  const auto panel = testing::ConcavePanelScene(std::filesystem::path(::testing::TempDir()) / "s2g_unorganized_panel");
  ASSERT_TRUE(panel.ok()) << panel.status().message();
  const ModelingResult r = ModelScan(testing::Unorganized(testing::KinectScan(panel.value(), 1)), o);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.world.objects.size(), 1u);
  const ModeledObject& m = r.world.objects[0];
  std::cout << "panel, unorganized: " << m.type() << ", plausibility " << m.plausibility << "\n";
  for (const auto& rej : m.rejected) std::cout << "  rejected " << rej.type << ": plausibility " << rej.plausibility << "\n";
  // As in the image: the cylinder is rejected (below the rule's limit, 40% in free space) and the
  // points triangulated, here by greedy projection (TriangulatePoints). Before that, an unorganized
  // scan had no triangulation, and the cylinder stayed, flagged by its plausibility.
  EXPECT_EQ(m.type(), "freeform");
  EXPECT_GT(m.mesh.num_faces(), 100u);
  const auto cyl = std::find_if(m.rejected.begin(), m.rejected.end(), [](const RejectedModel& x) { return x.type == "cylinder"; });
  ASSERT_NE(cyl, m.rejected.end());
  EXPECT_NEAR(cyl->plausibility, 0.53, 0.03);  // 0.528 measured
}

// A merged multi-view scan (box_can from 3 views over 90 degrees): the cloud keeps view 0's pose
// only, so the pipeline traces view 0's rays and the other views' returns only mark their voxels
// occupied. Given every view's registered origin the grid sees more free space; with exact
// registration the true can is still not in it, with the drawn registration errors (2 mm, 0.2 deg)
// a crescent of it is: the can as view k registered it is shifted from the true one by a few mm.
TEST(modeling_FreeSpace, MultiViewScans) {
  const auto scene = testing::BuiltInScene("tabletop/box_can");
  const sim::SceneRaycaster rc(scene);
  const core::TriangleMesh can = core::MakeCylinderMesh(std::get<core::Cylinder>(scene.objects[0].primitive), 64);
  auto can_free = [&](const core::PointCloud& cloud, const OccupancyOptions& o) {
    const auto g = OccupancyGrid::Build(cloud, o);
    EXPECT_TRUE(g.ok()) << g.status().message();
    core::Rng rng(1, 0);
    const auto t = g.value().Test(can, 0.01, 2000, rng);
    std::cout << "the can, " << o.view_origins.size() << " view origins given: " << t.free << " of " << t.samples
              << " samples in free space; " << g.value().Count(OccupancyGrid::Label::kFree) << " free voxels\n";
    return std::pair{t.free_fraction(), g.value().Count(OccupancyGrid::Label::kFree)};
  };
  for (const bool exact : {true, false}) {
    sim::MultiViewOptions mv;
    for (const auto& v : sim::ViewsAround({scene.sensor.position, scene.sensor.look_at}, 3, 90.0))
      mv.views.push_back(sim::SensorPose(v));
    mv.scan.seed = 3;
    if (exact) mv.registration_sigma_m = mv.registration_sigma_deg = 0.0;
    const core::PointCloud cloud = sim::ScanViews(scene, rc, *sim::MakeSensor("kinect_v1").value(), mv).cloud;
    const auto errors = sim::RegistrationErrors(mv);
    OccupancyOptions one, all;
    one.roi = all.roi = ObjectRegion(cloud, 0.1);
    for (std::size_t k = 0; k < mv.views.size(); ++k)
      all.view_origins.push_back(errors[k].Transform(mv.views[k]) * mv.views[k].translation());
    std::cout << (exact ? "exact registration\n" : "registration errors drawn\n");
    const auto [f1, free1] = can_free(cloud, one);
    const auto [f3, free3] = can_free(cloud, all);
    EXPECT_EQ(f1, 0.0);
    EXPECT_GT(static_cast<double>(free3), 1.4 * static_cast<double>(free1));  // 1.44 measured
    if (exact) {
      EXPECT_EQ(f3, 0.0);
      continue;
    }
    EXPECT_NEAR(f3, 0.047, 0.01);  // 0.047 measured
    // The pipeline (view 0's rays): the can's cylinder is plausible; the box, modeled as a surface
    // of revolution from the merged views with or without the verification, is flagged a little
    // (0.958 measured, 1 unverified).
    for (const auto& obj : ModelBoxCan(cloud, "box_can, 3 views"))
      EXPECT_GT(obj.plausibility, obj.type() == "cylinder" ? 0.98 : 0.93) << obj.type();
  }
}

// The cavities of tabletop/mixed in its unorganized copy: the grid finds the cylinder over the bowl
// largely in free space, as the image test does (0.363 there), and the pipeline's models, the
// lathes' shells among them, stay plausible, of the types the organized scan gives.
TEST(modeling_FreeSpace, CavitiesOfAnUnorganizedScan) {
  const auto scene = testing::BuiltInScene("tabletop/mixed");
  const core::PointCloud cloud = testing::Unorganized(testing::KinectScan(scene, 1));
  const FreeSpace fs(cloud, ObjectRegion(cloud, 0.1));
  ASSERT_TRUE(fs.status().ok()) << fs.status().message();
  EXPECT_NEAR(CylinderOverTheBowl(scene, fs), 0.30, 0.03);  // 0.301 measured
  AutonomousOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  const ModelingResult r = ModelScan(cloud, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const std::map<std::string, std::string> expected_type = {
      {"box", "box"}, {"can", "cylinder"}, {"mug", "rotational"}, {"bowl", "rotational"}};
  for (const auto& gt : scene.objects) {
    const ModeledObject* m = ModelOf(gt, cloud, r);
    if (!m) continue;
    std::cout << gt.name << ", unorganized: " << m->type() << ", plausibility " << m->plausibility << "\n";
    EXPECT_EQ(m->type(), expected_type.at(gt.name));
    EXPECT_GT(m->plausibility, 0.98) << gt.name;  // 0.997 (bowl) to 1 measured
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
  EXPECT_GT(CylinderOverTheBowl(scene, fs), 0.34);  // 0.363 measured
  AutonomousOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  const ModelingResult r = ModelScan(cloud, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  for (const auto& gt : scene.objects) {
    const ModeledObject* m = ModelOf(gt, cloud, r);
    if (!m) continue;
    std::cout << gt.name << ": " << m->type() << ", plausibility " << m->plausibility << "\n";
    EXPECT_GT(m->plausibility, 0.93) << gt.name;  // 0.945 (bowl) to 0.997 measured (0.961 before the supports' RANSAC with normals)
  }
}

}  // namespace
}  // namespace s2g::modeling
