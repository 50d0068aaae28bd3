// The MeshLab cross-check (issue 9): on a few mesh pairs our symmetric Hausdorff distance
// (CompareMeshes) agrees with MeshLab's "Hausdorff Distance" filter within 1%. MeshLab is Debian's
// 2020.09 `meshlab` package, run headless as `xvfb-run meshlabserver` with a filter script
// (scripts/install-deps.sh installs meshlab, xvfb and xauth; the test fails, not skips, without
// them). Both numbers are printed. Its OBJ reader aborts on every file in that build, so every mesh
// is handed over as PLY, written by core::WriteMesh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "s2g/eval/mesh_metrics.h"
#include "temp_dir.h"
#include "test_paths.h"

namespace s2g::eval {
namespace {
namespace fs = std::filesystem;

constexpr int kMeshLabSamples = 200000;  // face samples per direction (MeshLab's SampleNum)
constexpr std::size_t kOurSamples = 100000;

std::string Filter(int sampled, int target) {
  std::ostringstream f;
  f << " <filter name=\"Hausdorff Distance\">\n"
    << "  <Param type=\"RichMesh\" value=\"" << sampled << "\" name=\"SampledMesh\"/>\n"
    << "  <Param type=\"RichMesh\" value=\"" << target << "\" name=\"TargetMesh\"/>\n"
    << "  <Param type=\"RichBool\" value=\"false\" name=\"SaveSample\"/>\n"
    << "  <Param type=\"RichBool\" value=\"true\" name=\"SampleVert\"/>\n"
    << "  <Param type=\"RichBool\" value=\"true\" name=\"SampleEdge\"/>\n"
    << "  <Param type=\"RichBool\" value=\"false\" name=\"SampleFauxEdge\"/>\n"
    << "  <Param type=\"RichBool\" value=\"true\" name=\"SampleFace\"/>\n"
    << "  <Param type=\"RichInt\" value=\"" << kMeshLabSamples << "\" name=\"SampleNum\"/>\n"
    << "  <Param type=\"RichAbsPerc\" value=\"1\" min=\"0\" max=\"1\" name=\"MaxDist\"/>\n"
    << " </filter>\n";
  return f.str();
}

// MeshLab's symmetric Hausdorff distance of two PLY files: the larger of its two directed maxima,
// read from the "max" of each filter's log lines on its output.
double MeshLabHausdorff(const fs::path& a, const fs::path& b, const fs::path& work) {
  std::ofstream(work / "h.mlx") << "<!DOCTYPE FilterScript>\n<FilterScript>\n" << Filter(0, 1) << Filter(1, 0) << "</FilterScript>\n";
  fs::create_directories(work / "xdg");
  fs::permissions(work / "xdg", fs::perms::owner_all);
  const std::string cmd = "XDG_RUNTIME_DIR='" + (work / "xdg").string() + "' xvfb-run -a meshlabserver -i '" + a.string() + "' -i '" +
                          b.string() + "' -s '" + (work / "h.mlx").string() + "' > '" + (work / "out.txt").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(work / "out.txt");
  const std::string out((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (rc != 0) throw core::Error("meshlabserver failed (" + std::to_string(rc) + "): " + out);
  // "LOG: 2      min : 0.000000   max 0.003000   mean : ..." once per filter; the next, relative
  // to the diagonal, lines follow "Values w.r.t. BBox Diag" and are skipped.
  const std::regex line(R"(LOG: 2\s+min : [0-9.]+\s+max ([0-9.]+)\s+mean)");
  std::vector<double> maxima;
  bool relative = false;
  std::istringstream lines(out);
  for (std::string l; std::getline(lines, l);) {
    if (l.find("w.r.t. BBox Diag") != std::string::npos) relative = true;
    std::smatch m;
    if (std::regex_search(l, m, line)) {
      if (!relative) maxima.push_back(std::stod(m[1]));
      relative = false;
    }
  }
  if (maxima.size() != 2) throw core::Error("meshlabserver: expected two Hausdorff results in:\n" + out);
  return std::max(maxima[0], maxima[1]);
}

struct Pair {
  std::string name;
  core::TriangleMesh a, b;
};

core::TriangleMesh Shifted(core::TriangleMesh m, const Eigen::Vector3d& by) {
  m.vertices.colwise() += by;
  return m;
}

TEST(eval_MeshLabCrossCheck, HausdorffAgreesWithMeshLabWithinOnePercent) {
  const testing::TempDir tmp("meshlab");
  std::vector<Pair> pairs;
  core::Sphere sphere;
  sphere.center = Eigen::Vector3d(0.1, -0.2, 0.8);
  sphere.radius = 0.05;
  const core::TriangleMesh ball = core::MakeSphereMesh(sphere, 128, 64);
  pairs.push_back({"sphere r 50 mm vs shifted 3 mm", ball, Shifted(ball, {0.003, 0, 0})});
  core::Box box;
  box.size = Eigen::Vector3d(0.10, 0.08, 0.06);
  box.center = Eigen::Vector3d(0.05, 0.04, 0.03);
  core::Box moved = box;
  moved.center.x() += 0.003;
  pairs.push_back({"box 100x80x60 mm vs shifted 3 mm", core::MakeBoxMesh(box), core::MakeBoxMesh(moved)});
  // A can and a model of it as the Kinect scans give (radius 1.1 mm over, 0.8 degrees tilted, 2 mm
  // shorter, 1 mm off): the largest distance is at a rim, not on a face.
  core::Cylinder can;
  can.center = Eigen::Vector3d(0.05, -0.10, 0.81);
  can.radius = 0.033;
  can.height = 0.12;
  core::Cylinder model = can;
  model.radius += 0.0011;
  model.height -= 0.002;
  model.center += Eigen::Vector3d(0.001, 0, 0);
  model.axis = Eigen::AngleAxisd(0.8 * M_PI / 180, Eigen::Vector3d::UnitX()) * can.axis;
  pairs.push_back({"can vs its cylinder model", core::MakeCylinderMesh(can, 128), core::MakeCylinderMesh(model, 128)});
  // A scanned YCB mesh (not watertight) against the cylinder that fits it, when the data is there.
  const fs::path ycb = fs::path(S2G_SHARED_DIR) / "data" / "ycb" / "tomato_soup_can.obj";
  if (fs::exists(ycb)) {
    const core::TriangleMesh soup = core::ReadMesh(ycb).value();
    const Eigen::Vector3d lo = soup.vertices.rowwise().minCoeff(), hi = soup.vertices.rowwise().maxCoeff();
    core::Cylinder fit;
    fit.center = 0.5 * (lo + hi);
    fit.radius = 0.25 * ((hi - lo).x() + (hi - lo).y());
    fit.height = (hi - lo).z();
    pairs.push_back({"YCB tomato soup can vs its bounding cylinder", soup, core::MakeCylinderMesh(fit, 128)});
  } else {
    std::cout << "(no " << ycb << ": the YCB pair is left out)\n";
  }
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const fs::path a = tmp / ("a" + std::to_string(i) + ".ply"), b = tmp / ("b" + std::to_string(i) + ".ply");
    ASSERT_TRUE(core::WriteMesh(a, pairs[i].a).ok());
    ASSERT_TRUE(core::WriteMesh(b, pairs[i].b).ok());
    MeshDistanceOptions o;
    o.samples = kOurSamples;
    const MeshDistances ours = CompareMeshes(pairs[i].a, pairs[i].b, o);
    ASSERT_TRUE(ours.status.ok()) << ours.status.message();
    const double meshlab = MeshLabHausdorff(a, b, tmp.path());
    std::printf("%-48s s2g %.4f mm  MeshLab %.4f mm  (%+.2f%%)\n", pairs[i].name.c_str(), ours.hausdorff_m * 1e3, meshlab * 1e3,
                100.0 * (ours.hausdorff_m - meshlab) / meshlab);
    EXPECT_NEAR(ours.hausdorff_m, meshlab, 0.01 * meshlab) << pairs[i].name;
  }
}

}  // namespace
}  // namespace s2g::eval
