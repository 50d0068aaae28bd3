// A tabletop demo: ground truth, a deliberately imperfect "model" and a ray-cast scan rendered from
// the default sensor pose of the scene contract, written with a metrics table into
// build/tests/reports/demo/index.html for a human to look at.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "s2g/reports/html_report.h"
#include "s2g/reports/render.h"

namespace fs = std::filesystem;
namespace r = s2g::reports;
namespace core = s2g::core;

namespace {

constexpr double kPi = 3.14159265358979323846;

core::Box StandingBox(double x, double y, const Eigen::Vector3d& size, double yaw_deg, double top) {
  core::Box b;
  b.size = size;
  b.rotation =
      Eigen::AngleAxisd(yaw_deg * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.center = {x, y, top + 0.5 * size.z()};
  return b;
}

core::Cylinder StandingCylinder(double x, double y, double radius, double height, double top) {
  core::Cylinder c;
  c.center = {x, y, top + 0.5 * height};
  c.radius = radius;
  c.height = height;
  return c;
}

/// Organized scan of `mesh` by ray casting every `step`-th pixel of the camera.
core::PointCloud RaycastScan(const core::TriangleMesh& mesh, const r::RenderCamera& camera,
                             int step) {
  const core::AabbTree tree(mesh);
  const int w = camera.width / step, h = camera.height / step;
  core::PointCloud cloud;
  cloud.xyz.resize(3, w * h);
  cloud.width = w;
  cloud.height = h;
  cloud.X_WS = camera.X_WC;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const double u = i * step, v = j * step;
      const Eigen::Vector3d d_C((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      const Eigen::Vector3d d_W = (camera.X_WC.linear() * d_C).normalized();
      const auto hit = tree.Raycast(camera.X_WC.translation(), d_W);
      cloud.xyz.col(j * w + i) = hit ? Eigen::Vector3f(hit->point.cast<float>())
                                     : Eigen::Vector3f::Constant(std::nanf(""));
    }
  return cloud;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace

TEST(reports_demo, TabletopGalleryAndReport) {
  const fs::path dir = S2G_REPORTS_DEMO_DIR;
  fs::create_directories(dir);
  const double top = 0.75;
  core::Box table;
  table.center = {0, 0, top - 0.025};
  table.size = {1.2, 0.8, 0.05};
  const core::Box box = StandingBox(-0.10, 0.05, {0.20, 0.10, 0.15}, 30.0, top);
  const core::Cylinder can = StandingCylinder(0.05, -0.10, 0.033, 0.12, top);
  const std::vector<core::TriangleMesh> ground_truth = {
      core::MakeBoxMesh(table), core::MakeBoxMesh(box), core::MakeCylinderMesh(can)};
  // An imperfect model: box 1 cm too tall and turned 4 degrees, can 3 mm too wide.
  const std::vector<core::TriangleMesh> model = {
      core::MakeBoxMesh(StandingBox(-0.10, 0.05, {0.20, 0.10, 0.16}, 34.0, top)),
      core::MakeCylinderMesh(StandingCylinder(0.05, -0.10, 0.036, 0.12, top))};

  const r::RenderCamera camera =
      r::LookAt({0.0, -0.9, 1.35}, {0.0, 0.0, 0.8}, {0, 0, 1}, 640, 480, 49.1);
  core::TriangleMesh all;
  for (const auto& m : ground_truth) all.Append(m);
  const core::PointCloud scan = RaycastScan(all, camera, 8);
  int valid = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) valid += scan.valid(i);
  EXPECT_GT(valid, 2000);  // 80 x 60 rays, the table fills most of the view

  r::RenderOptions options;
  options.supersample = 2;
  const r::RenderScene comparison = r::MakeComparisonScene(ground_truth, model, &scan);
  const r::Image image = r::Render(comparison, camera, options).value();
  ASSERT_TRUE(r::WritePng(dir / "comparison.png", image).ok());
  r::RenderScene gt_only = r::MakeComparisonScene(ground_truth, {}, nullptr);
  const r::Image gt_image = r::Render(gt_only, camera, options).value();
  ASSERT_TRUE(r::WritePng(dir / "ground_truth.png", gt_image).ok());
  r::ComparisonStyle wire;
  wire.model_alpha = 1.0f;
  wire.model_style = r::MeshStyle::kSolidAndWireframe;
  const r::RenderCamera side =
      r::LookAt({0.7, -0.5, 1.1}, {0.0, 0.0, 0.8}, {0, 0, 1}, 640, 480, 40.0);
  const r::Image wire_image =
      r::Render(r::MakeComparisonScene({ground_truth[0]}, model, nullptr, wire), side, options)
          .value();
  ASSERT_TRUE(r::WritePng(dir / "model_side.png", wire_image).ok());

  // What a reader would check by eye, as numbers.
  const auto at = [&](const r::Image& im, const Eigen::Vector3d& p_W) {
    const Eigen::Vector3d uv = r::Project(camera, p_W);
    return im.Pixel(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  };
  const auto bg = image.Pixel(0, 0);  // looks over the far table edge
  EXPECT_EQ(bg[0] + bg[1] + bg[2], 3 * 255);
  const auto table_px = at(gt_image, {0.4, 0.25, top});  // bare table: grey, lit, not background
  EXPECT_NEAR(table_px[0], table_px[1], 2);
  EXPECT_NEAR(table_px[1], table_px[2], 2);
  EXPECT_LT(table_px[0], 250);
  EXPECT_GT(table_px[0], 100);
  const auto can_top =
      at(image, can.center + Eigen::Vector3d(0, 0, 0.06));  // orange model over grey
  EXPECT_GT(can_top[0], can_top[2] + 60);
  const auto box_top = at(image, box.center + Eigen::Vector3d(0, 0, 0.08));  // blue model
  EXPECT_GT(box_top[2], box_top[0] + 40);
  // Up is up: the can's top rim is above its base in the image.
  EXPECT_LT(r::Project(camera, can.center + Eigen::Vector3d(0, 0, 0.06)).y(),
            r::Project(camera, can.center - Eigen::Vector3d(0, 0, 0.06)).y());
  EXPECT_EQ(r::ReadPng(dir / "comparison.png").value().rgba, image.rgba);

  r::Report report;
  report.title = "scan2grasp demo: box and can on a table";
  report.summary =
      "Ground truth in grey, the model in colour (80% opacity), ray-cast scan points in black.\n\n"
      "The model is deliberately wrong: the box is 1 cm too tall and turned 4 degrees, the can "
      "3 mm too wide.";
  r::ReportTable table_metrics;
  table_metrics.columns = {"object", "gt volume [cm^3]", "model volume [cm^3]", "volume error [%]"};
  const char* names[] = {"box", "can"};
  for (int i = 0; i < 2; ++i) {
    const double v_gt = ground_truth[i + 1].Volume() * 1e6, v_model = model[i].Volume() * 1e6;
    table_metrics.rows.push_back(
        {names[i], Fixed(v_gt, 1), Fixed(v_model, 1), Fixed(100.0 * (v_model - v_gt) / v_gt, 1)});
  }
  report.tables.push_back({"Volumes", table_metrics});
  report.gallery = {{"comparison.png", "Sensor view: ground truth, model, scan"},
                    {"ground_truth.png", "Sensor view: ground truth only"},
                    {"model_side.png", "Side view: model with edges"}};
  ASSERT_TRUE(r::WriteHtmlReport(dir / "index.html", report).ok());
  // Box volume +6.7% (0.16 / 0.15), can +19% ((36/33)^2).
  EXPECT_EQ(table_metrics.rows[0][3], "6.7");
  EXPECT_NEAR(std::stod(table_metrics.rows[1][3]), 100.0 * ((0.036 * 0.036) / (0.033 * 0.033) - 1),
              0.1);
  RecordProperty("demo_dir", dir.string());
}
