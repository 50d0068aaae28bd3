// Test suites are named eval_* so that `ctest -R eval` selects them.
#include "s2g/eval/mesh_metrics.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>

#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "s2g/core/status.h"

namespace s2g::eval {
namespace {

core::TriangleMesh FineSphere(double radius) {
  core::Sphere s;
  s.center = Eigen::Vector3d(0.1, -0.2, 0.8);
  s.radius = radius;
  return core::MakeSphereMesh(s, 128, 64);
}

// Box [0, a] x [0, b] x [0, c], optionally shifted along x.
constexpr double kA = 0.10, kB = 0.08, kC = 0.06;
core::TriangleMesh TestBox(double shift_x) {
  core::Box box;
  box.size = Eigen::Vector3d(kA, kB, kC);
  box.center = Eigen::Vector3d(0.5 * kA + shift_x, 0.5 * kB, 0.5 * kC);
  return core::MakeBoxMesh(box);
}

TEST(eval_MeshMetrics, MeshWithItselfIsZeroAndFscoreOne) {
  for (const core::TriangleMesh& mesh : {FineSphere(0.05), TestBox(0.0)}) {
    const MeshDistances d = CompareMeshes(mesh, mesh, MeshDistanceOptions{});
    ASSERT_TRUE(d.status.ok()) << d.status.message();
    EXPECT_LE(d.chamfer_m, 1e-9);
    EXPECT_LE(d.hausdorff_m, 1e-9);
    EXPECT_DOUBLE_EQ(d.fscore, 1.0);
    EXPECT_DOUBLE_EQ(d.precision, 1.0);
    EXPECT_DOUBLE_EQ(d.recall, 1.0);
    EXPECT_EQ(d.samples, 20000u);
  }
}

TEST(eval_MeshMetrics, SpheresOneMillimetreApart) {
  // The 51 mm sphere mesh is the 50 mm one scaled by 1.02 about the centre, so each facet's plane
  // is 0.02 h further out (h <= 50 mm its distance from the centre): every distance is just under 1
  // mm.
  const MeshDistances d =
      CompareMeshes(FineSphere(0.050), FineSphere(0.051), MeshDistanceOptions{});
  ASSERT_TRUE(d.status.ok()) << d.status.message();
  EXPECT_NEAR(d.chamfer_m, 0.001, 0.00005);
  EXPECT_NEAR(d.hausdorff_m, 0.001, 0.00005);
  EXPECT_NEAR(d.model_to_gt_mean_m, 0.001, 0.00005);
  EXPECT_NEAR(d.gt_to_model_mean_m, 0.001, 0.00005);
  EXPECT_DOUBLE_EQ(d.fscore, 1.0);  // all within 5 mm
}

// A sphere of radius r against the same sphere shifted by d along x. A point at angle θ from +x lies
// s = sqrt(r² + d² − 2rd cos θ) from the other centre, |r − s| from the other surface. Uniform on the
// sphere cos θ is uniform on [−1, 1], and ds = −rd/s dcosθ, so the mean of |r − s|^k is
// 1/(2rd) ∫_{r−d}^{r+d} |r − s|^k s ds: k = 1 gives d/2, k = 2 gives d²/3. So the L1 Chamfer
// distance is d/2 = 1.5 mm, the L2 (RMS) one d/√3 = 1.732 mm, the Hausdorff distance d = 3 mm (at
// θ = 0 and π), in both directions. Split into the half x > centre ("seen") and the rest, the two
// halves hold half the samples each and their means average to d/2.
TEST(eval_MeshMetrics, SphereShiftedThreeMillimetresMatchesTheIntegrals) {
  constexpr double r = 0.050, d = 0.003;
  core::TriangleMesh shifted = FineSphere(r);
  shifted.vertices.row(0).array() += d;
  const Eigen::Vector3d centre(0.1, -0.2, 0.8);
  const SeenTest front = [&](const Eigen::Vector3d& p) { return p.x() > centre.x(); };
  const MeshDistances m = CompareMeshes(shifted, FineSphere(r), MeshDistanceOptions{}, front);
  ASSERT_TRUE(m.status.ok()) << m.status.message();
  // Tessellation (128 x 64 facets, chords 1.2 mm) and 20000 samples: within 0.02 mm here.
  EXPECT_NEAR(m.model_to_gt_mean_m, d / 2, 0.00002);
  EXPECT_NEAR(m.gt_to_model_mean_m, d / 2, 0.00002);
  EXPECT_NEAR(m.chamfer_m, d / 2, 0.00002);
  EXPECT_NEAR(m.chamfer_l2_m, d / std::sqrt(3.0), 0.00002);
  EXPECT_NEAR(m.hausdorff_m, d, 0.00002);
  EXPECT_GT(m.normal_consistency, 0.998);  // the normals at closest points differ by < asin(d/r)
  EXPECT_EQ(m.recall, 1.0);  // every distance within 5 mm
  ASSERT_TRUE(m.split.has_value());
  EXPECT_NEAR(m.split->seen_fraction, 0.5, 0.01);
  ASSERT_TRUE(m.split->seen_to_model_mean_m && m.split->unseen_to_model_mean_m);
  EXPECT_NEAR(0.5 * (*m.split->seen_to_model_mean_m + *m.split->unseen_to_model_mean_m), d / 2, 0.00003);
  EXPECT_EQ(m.split->recall_seen, std::optional<double>(1.0));
  // Scored on the seen half only (a wall's patch in view): the same, since the sphere's halves are
  // alike by symmetry, and the Hausdorff distance still d (at θ = 0, in view).
  MeshDistanceOptions seen_only;
  seen_only.gt_seen_only = true;
  const MeshDistances h = CompareMeshes(shifted, FineSphere(r), seen_only, front);
  EXPECT_NEAR(h.gt_to_model_mean_m, *m.split->seen_to_model_mean_m, 1e-12);
  EXPECT_NEAR(h.hausdorff_m, d, 0.00002);
}

// Spheres 3 mm apart (every distance just under 3 mm): no sample is within 2 mm or within 1% of the
// ground truth's bounding-box diagonal (0.01 x 106 mm x sqrt 3 = 1.84 mm), all are within 5 and 10.
TEST(eval_MeshMetrics, FscoresAtTheUsualThresholds) {
  const MeshDistances d = CompareMeshes(FineSphere(0.050), FineSphere(0.053), MeshDistanceOptions{});
  ASSERT_TRUE(d.status.ok()) << d.status.message();
  ASSERT_EQ(d.fscores.size(), 4u);
  EXPECT_EQ(d.fscores[0].name, "1%diag");
  EXPECT_NEAR(d.fscores[0].threshold_m, 0.01 * 0.106 * std::sqrt(3.0), 1e-4);
  EXPECT_DOUBLE_EQ(d.fscores[0].fscore, 0.0);
  EXPECT_EQ(d.fscores[1].name, "2mm");
  EXPECT_DOUBLE_EQ(d.fscores[1].fscore, 0.0);
  EXPECT_EQ(d.fscores[2].name, "5mm");
  EXPECT_DOUBLE_EQ(d.fscores[2].fscore, 1.0);
  EXPECT_DOUBLE_EQ(d.fscores[2].fscore, d.fscore);  // the default threshold's
  EXPECT_EQ(d.fscores[3].name, "10mm");
  EXPECT_DOUBLE_EQ(d.fscores[3].fscore, 1.0);
}

TEST(eval_MeshMetrics, FscoreOfSphereTenMillimetresLargerIsZero) {
  const MeshDistances d =
      CompareMeshes(FineSphere(0.050), FineSphere(0.060), MeshDistanceOptions{});
  ASSERT_TRUE(d.status.ok()) << d.status.message();
  EXPECT_LE(d.fscore, 1e-3);
  EXPECT_LE(d.precision, 1e-3);
  EXPECT_LE(d.recall, 1e-3);
  EXPECT_NEAR(d.chamfer_m, 0.010, 0.0002);
}

// Box A = [0,a]x[0,b]x[0,c] against B = A shifted by d = 3 mm along x (d < a/2, d < b/2, d < c/2).
// Distance from each face of A to the surface of B:
//   x = 0 face (area bc): outside B, distance d everywhere.
//   x = a face (area bc): inside B; distance min(d, t) with t the distance to the face's border
//     (B's y/z faces pass through that border). Integral = int_0^d area{t >= s} ds
//     = int_0^d (b-2s)(c-2s) ds = bcd - (b+c)d^2 + 4d^3/3.
//   y = 0, y = b faces (area ac each): the part x >= d lies on B's face (0); for x < d the distance
//     is d - x. Integral c d^2/2 each. z faces likewise b d^2/2 each.
// Sum = 2bcd + 4d^3/3; dividing by the area S = 2(ab+bc+ca) gives the mean, the same both ways
// (x -> a+d-x swaps A and B), hence the Chamfer distance. Hausdorff = d (the x = 0 face).
// Within tau = 2 mm < d: x = a face bc - (b-2tau)(c-2tau), y and z faces (a-d+tau) per unit width,
// x = 0 face none: P = R = [bc - (b-2tau)(c-2tau) + 2(b+c)(a-d+tau)] / S.
TEST(eval_MeshMetrics, BoxShiftedThreeMillimetresMatchesHandComputation) {
  constexpr double d = 0.003, tau = 0.002;
  const double area = 2 * (kA * kB + kB * kC + kC * kA);
  const double chamfer = (2 * kB * kC * d + 4.0 / 3.0 * d * d * d) / area;
  const double p =
      (kB * kC - (kB - 2 * tau) * (kC - 2 * tau) + 2 * (kB + kC) * (kA - d + tau)) / area;
  EXPECT_NEAR(chamfer, 0.00076691, 1e-8);  // the closed form, evaluated by hand
  EXPECT_NEAR(p, 0.75170, 1e-5);

  MeshDistanceOptions options;
  options.fscore_threshold_m = tau;
  const MeshDistances m = CompareMeshes(TestBox(0.0), TestBox(d), options);
  ASSERT_TRUE(m.status.ok()) << m.status.message();
  // Sampling error with 20000 samples: ~0.009 mm on the means, ~0.003 on the fractions.
  EXPECT_NEAR(m.model_to_gt_mean_m, chamfer, 0.00004);
  EXPECT_NEAR(m.gt_to_model_mean_m, chamfer, 0.00004);
  EXPECT_NEAR(m.chamfer_m, chamfer, 0.00003);
  EXPECT_NEAR(m.hausdorff_m, d, 1e-9);
  EXPECT_NEAR(m.precision, p, 0.015);
  EXPECT_NEAR(m.recall, p, 0.015);
  EXPECT_NEAR(m.fscore, p, 0.015);

  // At the default 5 mm every distance (<= 3 mm) is within the threshold.
  const MeshDistances at5 = CompareMeshes(TestBox(0.0), TestBox(d), MeshDistanceOptions{});
  EXPECT_DOUBLE_EQ(at5.fscore, 1.0);
}

TEST(eval_MeshMetrics, SameSeedSameNumbersWhateverTheThreadCount) {
  MeshDistanceOptions options;
  options.seed = 7;
  options.fscore_threshold_m = 0.002;
  const MeshDistances a = CompareMeshes(TestBox(0.0), TestBox(0.003), options);
  MeshDistances b;
  tbb::task_arena one_thread(1);
  one_thread.execute([&] { b = CompareMeshes(TestBox(0.0), TestBox(0.003), options); });
  EXPECT_EQ(a.chamfer_m, b.chamfer_m);
  EXPECT_EQ(a.hausdorff_m, b.hausdorff_m);
  EXPECT_EQ(a.fscore, b.fscore);
  EXPECT_EQ(a.model_to_gt_mean_m, b.model_to_gt_mean_m);
  EXPECT_EQ(a.gt_to_model_mean_m, b.gt_to_model_mean_m);

  options.seed = 8;
  const MeshDistances c = CompareMeshes(TestBox(0.0), TestBox(0.003), options);
  EXPECT_NE(a.chamfer_m, c.chamfer_m);             // other samples...
  EXPECT_NEAR(a.chamfer_m, c.chamfer_m, 0.00003);  // ...close to the same value
  EXPECT_NEAR(a.fscore, c.fscore, 0.02);
}

// Two 10 x 8 x 6 cm boxes, one shifted half its length along x: the intersection is half a box,
// the union one and a half, IoU 1/3 (100,000 points: binomial error about 0.003).
TEST(eval_VolumetricIoU, BoxesOverlappingByHalfHaveAThird) {
  const VolumeOverlap v = VolumetricIoU(TestBox(0.0), TestBox(0.5 * kA), 100000, 3);
  EXPECT_NEAR(v.iou, 1.0 / 3.0, 0.01);
  EXPECT_NEAR(v.volume_a_m3, kA * kB * kC, 0.02 * kA * kB * kC);
  EXPECT_NEAR(v.intersection_m3, 0.5 * kA * kB * kC, 0.02 * kA * kB * kC);
  // Two 100 mm cubes, one shifted 50 mm along x and along y: a quarter of a cube in common,
  // IoU (1/4) / (2 - 1/4) = 1/7.
  core::Box cube;
  cube.size = Eigen::Vector3d::Constant(0.1);
  core::Box moved = cube;
  moved.center = Eigen::Vector3d(0.05, 0.05, 0.0);
  EXPECT_NEAR(VolumetricIoU(core::MakeBoxMesh(cube), core::MakeBoxMesh(moved), 100000, 5).iou, 1.0 / 7.0, 0.005);
  EXPECT_EQ(VolumetricIoU(TestBox(0.0), TestBox(0.0), 20000, 3).iou, 1.0);
  EXPECT_EQ(VolumetricIoU(TestBox(0.0), TestBox(2.0 * kA), 20000, 3).iou, 0.0);
  // Same seed, same bytes, whatever the thread count.
  tbb::task_arena one(1);
  double serial = 0.0;
  one.execute([&] { serial = VolumetricIoU(TestBox(0.0), TestBox(0.5 * kA), 30000, 9).iou; });
  EXPECT_EQ(serial, VolumetricIoU(TestBox(0.0), TestBox(0.5 * kA), 30000, 9).iou);
  EXPECT_THROW(VolumetricIoU(TestBox(0.0), core::TriangleMesh{}, 100, 1), core::Error);
  EXPECT_THROW(VolumetricIoU(TestBox(0.0), TestBox(0.0), 0, 1), core::Error);
}

// A sphere with a hole (its faces within 25° of one of the vote's directions removed) against the
// whole sphere: the three-ray vote keeps the IoU near 1, where one ray's parity, fooled by every
// ray that leaves through the hole, misses a quarter of the inside.
TEST(eval_VolumetricIoU, AHoleFoolsOneRayButNotTheVote) {
  const core::TriangleMesh whole = FineSphere(0.05);
  const Eigen::Vector3d c(0.1, -0.2, 0.8), d = Eigen::Vector3d(0.5773, 0.5917, 0.5636).normalized();
  core::TriangleMesh holed = whole;
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < whole.faces.cols(); ++f) {
    const Eigen::Vector3d centre = (whole.vertices.col(whole.faces(0, f)) + whole.vertices.col(whole.faces(1, f)) +
                                    whole.vertices.col(whole.faces(2, f))) / 3.0;
    if ((centre - c).normalized().dot(d) < std::cos(25.0 * M_PI / 180.0)) keep.push_back(static_cast<int>(f));
  }
  holed.faces.resize(3, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) holed.faces.col(static_cast<Eigen::Index>(k)) = whole.faces.col(keep[k]);
  ASSERT_LT(holed.faces.cols(), whole.faces.cols());
  const double vote = VolumetricIoU(holed, whole, 50000, 4).iou;
  // One ray along d: the fraction of the sphere's points inside by parity.
  const core::AabbTree tree(holed);
  core::Rng rng(4);
  int inside = 0, total = 0;
  while (total < 20000) {
    const double z = rng.Uniform(-1, 1), y = rng.Uniform(-1, 1), x = rng.Uniform(-1, 1);  // z first: as GCC drew them
    const Eigen::Vector3d p = c + 0.05 * Eigen::Vector3d(x, y, z);
    if ((p - c).norm() >= 0.05) continue;
    ++total;
    int crossings = 0;
    for (double t = 0.0; const auto hit = tree.Raycast(p, d, t);) ++crossings, t = hit->t + 1e-9;
    inside += crossings % 2;
  }
  const double one_ray = static_cast<double>(inside) / total;
  std::printf("holed sphere: IoU by the vote %.4f, one ray finds %.4f of the inside\n", vote, one_ray);
  // Measured: 0.9839 by the vote; one ray along d finds 0.7437 of the inside.
  EXPECT_NEAR(vote, 0.984, 0.005);
  EXPECT_NEAR(one_ray, 0.744, 0.01);
}

TEST(eval_MeshMetrics, InvalidOptionsThrowAndEmptyMeshFails) {
  MeshDistanceOptions options;
  options.samples = 0;
  EXPECT_FALSE(options.Validate().ok());
  EXPECT_THROW(CompareMeshes(TestBox(0.0), TestBox(0.0), options), core::Error);
  options = MeshDistanceOptions{};
  options.fscore_threshold_m = -1.0;
  EXPECT_NE(options.Validate().message().find("fscore_threshold_m"), std::string::npos);
  EXPECT_THROW(CompareMeshes(TestBox(0.0), TestBox(0.0), options), core::Error);

  const MeshDistances d = CompareMeshes(core::TriangleMesh{}, TestBox(0.0), MeshDistanceOptions{});
  EXPECT_FALSE(d.status.ok());
  EXPECT_NE(d.status.message().find("model mesh has no faces"), std::string::npos);
  EXPECT_TRUE(std::isnan(d.chamfer_m));
}

}  // namespace
}  // namespace s2g::eval
