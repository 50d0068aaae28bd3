// Primitive meshes (closed, oriented, with the volumes of their polyhedra), surface sampling and the
// AABB tree's closest-point, ray and inside queries against independent computations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "s2g/core/status.h"

namespace s2g::core {
namespace {

// Area factor of a regular n-gon inscribed in a circle of radius r: area = k(n) r^2.
double PolygonFactor(int n) { return 0.5 * n * std::sin(2.0 * M_PI / n); }

// Volume of a closed (radius, height) loop revolved with n segments, as the sum over its edges of
// signed frustums of regular n-gonal pyramids (each band between two aligned rings is exactly one).
double RevolvedLoopVolume(const std::vector<Eigen::Vector2d>& loop, int n) {
  double v = 0.0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector2d& a = loop[i];
    const Eigen::Vector2d& b = loop[(i + 1) % loop.size()];
    v += (b.y() - a.y()) / 3.0 * (a.x() * a.x() + a.x() * b.x() + b.x() * b.x());
  }
  return std::abs(PolygonFactor(n) * v);
}

// The inward offset of an open polyline by t: each segment's line moved by t to its left, consecutive
// lines intersected; the end points moved along their segment's normal.
std::vector<Eigen::Vector2d> OffsetPolyline(const std::vector<Eigen::Vector2d>& p, double t) {
  const std::size_t n = p.size();
  std::vector<Eigen::Vector2d> normal(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d d = (p[i + 1] - p[i]).normalized();
    normal[i] = Eigen::Vector2d(-d.y(), d.x());
  }
  std::vector<Eigen::Vector2d> out(n);
  out[0] = p[0] + t * normal[0];
  out[n - 1] = p[n - 1] + t * normal[n - 2];
  for (std::size_t i = 1; i + 1 < n; ++i) {
    // Lines q = p[i] + t n_a + s d_a and q = p[i] + t n_b + r d_b.
    const Eigen::Vector2d da = p[i] - p[i - 1], db = p[i + 1] - p[i];
    Eigen::Matrix2d A;
    A << da, -db;
    const Eigen::Vector2d st = A.colPivHouseholderQr().solve(t * (normal[i] - normal[i - 1]));
    out[i] = p[i] + t * normal[i - 1] + st[0] * da;
  }
  return out;
}

Box TestBox() {
  Box b;
  b.center = Eigen::Vector3d(0.1, 0.2, 0.3);
  b.size = Eigen::Vector3d(0.4, 0.6, 0.8);
  b.rotation = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return b;
}

const std::vector<Eigen::Vector2d> kMugProfile = {{0.0, 0.0}, {0.04, 0.0}, {0.042, 0.05}, {0.043, 0.10}};
constexpr double kMugThickness = 0.004;

// ------------------------------------------------------------------------------------ primitives

TEST(core_Primitives, BoxIsClosedWithExactVolumeAndArea) {
  const Box b = TestBox();
  const TriangleMesh m = MakeBoxMesh(b);
  EXPECT_EQ(m.num_vertices(), 8u);
  EXPECT_EQ(m.num_faces(), 12u);
  EXPECT_TRUE(m.IsWatertight());
  EXPECT_NEAR(m.Volume(), 0.4 * 0.6 * 0.8, 1e-15);
  EXPECT_NEAR(m.SurfaceArea(), 2 * (0.4 * 0.6 + 0.6 * 0.8 + 0.4 * 0.8), 1e-14);
  // Every vertex is a corner centre +- half sizes along the box axes.
  for (Eigen::Index i = 0; i < 8; ++i) {
    const Eigen::Vector3d local = b.rotation.transpose() * (m.vertices.col(i) - b.center);
    EXPECT_NEAR(local.cwiseAbs().cwiseQuotient(b.size).maxCoeff(), 0.5, 1e-12);
    EXPECT_NEAR(local.cwiseAbs().cwiseQuotient(b.size).minCoeff(), 0.5, 1e-12);
  }
  // A mirrored frame still gives an outward mesh.
  Box mirrored = b;
  mirrored.rotation.col(0) *= -1.0;
  const TriangleMesh mm = MakeBoxMesh(mirrored);
  EXPECT_TRUE(mm.IsWatertight());
  EXPECT_NEAR(mm.Volume(), 0.4 * 0.6 * 0.8, 1e-15);
}

TEST(core_Primitives, CylinderVolumeAndAreaAreThoseOfTheInscribedPrism) {
  for (int n : {3, 7, 64, 96}) {
    SCOPED_TRACE(n);
    Cylinder c;
    c.center = Eigen::Vector3d(0.3, -0.1, 0.9);
    c.axis = Eigen::Vector3d(1, 1, 2).normalized();
    c.radius = 0.033;
    c.height = 0.12;
    const TriangleMesh m = MakeCylinderMesh(c, n);
    EXPECT_TRUE(m.IsWatertight());
    const double k = PolygonFactor(n);
    EXPECT_NEAR(m.Volume(), k * c.radius * c.radius * c.height, 1e-14);
    const double side = 2.0 * c.radius * std::sin(M_PI / n);
    EXPECT_NEAR(m.SurfaceArea(), 2.0 * k * c.radius * c.radius + n * side * c.height, 1e-13);
    // The polygonisation error against the true cylinder, and its extent along the axis.
    const double exact = M_PI * c.radius * c.radius * c.height;
    EXPECT_LT(m.Volume(), exact);  // inscribed
    double lo = 1e9, hi = -1e9;
    for (Eigen::Index i = 0; i < m.vertices.cols(); ++i) {
      const Eigen::Vector3d d = m.vertices.col(i) - c.center;
      const double along = d.dot(c.axis);
      lo = std::min(lo, along);
      hi = std::max(hi, along);
      const double radial = (d - along * c.axis).norm();
      EXPECT_TRUE(radial < 1e-12 || std::abs(radial - c.radius) < 1e-12) << radial;
    }
    EXPECT_NEAR(lo, -0.06, 1e-12);
    EXPECT_NEAR(hi, 0.06, 1e-12);
  }
  // 96 segments (as scenes use) is within 0.08% of the true volume.
  EXPECT_LT(1.0 - PolygonFactor(96) / M_PI, 8e-4);
}

TEST(core_Primitives, SphereVolumeIsThatOfItsPolyhedron) {
  for (auto [seg, rings] : {std::pair{48, 24}, std::pair{64, 32}, std::pair{5, 3}}) {
    SCOPED_TRACE(seg);
    Sphere s;
    s.center = Eigen::Vector3d(-0.2, 0.1, 0.8);
    s.radius = 0.05;
    const TriangleMesh m = MakeSphereMesh(s, seg, rings);
    EXPECT_TRUE(m.IsWatertight());
    EXPECT_EQ(m.num_vertices(), static_cast<std::size_t>(seg * (rings - 1) + 2));
    std::vector<Eigen::Vector2d> loop;  // the meridian, pole to pole
    for (int i = 0; i <= rings; ++i) {
      const double phi = -M_PI / 2 + M_PI * i / rings;
      loop.emplace_back(i == 0 || i == rings ? 0.0 : s.radius * std::cos(phi), s.radius * std::sin(phi));
    }
    const double poly = RevolvedLoopVolume(loop, seg);
    EXPECT_NEAR(m.Volume(), poly, 1e-14);
    const double exact = 4.0 / 3.0 * M_PI * std::pow(s.radius, 3);
    EXPECT_LT(m.Volume(), exact);  // inscribed
    if (seg >= 48) {
      EXPECT_GT(m.Volume(), 0.98 * exact);
    }
    for (Eigen::Index i = 0; i < m.vertices.cols(); ++i)
      EXPECT_NEAR((m.vertices.col(i) - s.center).norm(), s.radius, 1e-12);
  }
}

TEST(core_Primitives, SolidLatheVolumeIsTheRevolvedProfile) {
  Rotational r;
  r.base = Eigen::Vector3d(0.5, 0.5, 0.75);
  r.axis = Eigen::Vector3d::UnitZ();
  r.profile = kMugProfile;
  const int n = 64;
  const TriangleMesh m = MakeRotationalMesh(r, 0.0, n);
  EXPECT_TRUE(m.IsWatertight());
  // Closed to the axis at the top: profile + (0, 0.10).
  std::vector<Eigen::Vector2d> loop = kMugProfile;
  loop.emplace_back(0.0, 0.10);
  const double poly = RevolvedLoopVolume(loop, n);
  EXPECT_NEAR(m.Volume(), poly, 1e-15);
  // Hand-computed frustums: pi/3 h (a^2 + ab + b^2) over the two side bands.
  const double exact = M_PI / 3 * 0.05 * (0.04 * 0.04 + 0.04 * 0.042 + 0.042 * 0.042) +
                       M_PI / 3 * 0.05 * (0.042 * 0.042 + 0.042 * 0.043 + 0.043 * 0.043);
  EXPECT_NEAR(m.Volume(), exact * PolygonFactor(n) / M_PI, 1e-15);
  const auto bounds = m.Bounds();
  EXPECT_NEAR(bounds.min().z(), 0.75, 1e-12);
  EXPECT_NEAR(bounds.max().z(), 0.85, 1e-12);
  EXPECT_NEAR(bounds.max().x(), 0.543, 1e-12);

  // A cone (profile from the rim to the apex) and a tilted axis.
  Rotational cone;
  cone.axis = Eigen::Vector3d(0, 1, 1).normalized();
  cone.profile = {{0.05, 0.0}, {0.0, 0.1}};
  const TriangleMesh cm = MakeRotationalMesh(cone, 0.0, 32);
  EXPECT_TRUE(cm.IsWatertight());
  EXPECT_NEAR(cm.Volume(), PolygonFactor(32) * 0.05 * 0.05 * 0.1 / 3.0, 1e-15);
}

TEST(core_Primitives, ThinWalledLatheIsAClosedShellOfTheRightVolume) {
  Rotational r;
  r.profile = kMugProfile;
  const int n = 64;
  const TriangleMesh m = MakeRotationalMesh(r, kMugThickness, n);
  EXPECT_TRUE(m.IsWatertight());
  ASSERT_GT(m.Volume(), 0.0);
  // The shell between the profile and its offset polyline (computed here by intersecting offset lines).
  std::vector<Eigen::Vector2d> loop = kMugProfile;
  const auto inner = OffsetPolyline(kMugProfile, kMugThickness);
  EXPECT_NEAR(inner[0].x(), 0.0, 1e-15);
  EXPECT_NEAR(inner[0].y(), kMugThickness, 1e-15);
  loop.insert(loop.end(), inner.rbegin(), inner.rend());
  EXPECT_NEAR(m.Volume(), RevolvedLoopVolume(loop, n), 1e-12 * m.Volume());
  // Sanity: about thickness x the profile's surface area, and far less than the solid.
  const double area = M_PI * 0.04 * 0.04 + M_PI * (0.04 + 0.042) * std::hypot(0.002, 0.05) +
                      M_PI * (0.042 + 0.043) * std::hypot(0.001, 0.05);
  EXPECT_NEAR(m.Volume(), kMugThickness * area, 0.1 * kMugThickness * area);
  EXPECT_LT(m.Volume(), 0.25 * MakeRotationalMesh(r, 0.0, n).Volume());
}

TEST(core_Primitives, TubeIsClosedAndKeepsItsRadiusThroughBends) {
  // Straight: the prism over the inscribed polygon, exactly.
  const int n = 16;
  const TriangleMesh straight = MakeTubeMesh({{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}}, {0.01}, n);
  EXPECT_TRUE(straight.IsWatertight());
  EXPECT_NEAR(straight.Volume(), PolygonFactor(n) * 0.01 * 0.01 * 0.2, 1e-15);
  // A half torus (a handle): Pappus' volume pi r^2 x the centreline's length, with the polygon's
  // factor; chords of 7.5 deg shorten the centreline by 0.07% and the bisecting rings keep the radius.
  std::vector<Eigen::Vector3d> arc;
  const double R = 0.04, r = 0.008;
  for (int k = 0; k <= 24; ++k) arc.emplace_back(R * std::cos(M_PI * k / 24), 0.0, R * std::sin(M_PI * k / 24));
  const TriangleMesh handle = MakeTubeMesh(arc, {r}, n);
  EXPECT_TRUE(handle.IsWatertight());
  const double pappus = PolygonFactor(n) * r * r * M_PI * R;
  EXPECT_NEAR(handle.Volume(), pappus, 0.003 * pappus);
  // Every ring vertex is r from the centreline (the bend's circle), within 0.5%.
  for (Eigen::Index i = 0; i + 2 < handle.vertices.cols(); ++i) {
    const Eigen::Vector3d p = handle.vertices.col(i);
    const double from_circle = std::hypot(std::hypot(p.x(), p.z()) - R, p.y());
    EXPECT_NEAR(from_circle, r, 0.005 * r) << "vertex " << i;
  }
  // Tapered (a spout): a frustum, pi/3 h (a^2 + ab + b^2) with the polygon's factor.
  const TriangleMesh spout = MakeTubeMesh({{0, 0, 0}, {0, 0, 0.08}}, {0.012, 0.006}, n);
  EXPECT_TRUE(spout.IsWatertight());
  EXPECT_NEAR(spout.Volume(), PolygonFactor(n) / 3 * 0.08 * (0.012 * 0.012 + 0.012 * 0.006 + 0.006 * 0.006), 1e-15);
  EXPECT_THROW(MakeTubeMesh({{0, 0, 0}}, {0.01}), Error);
  EXPECT_THROW(MakeTubeMesh({{0, 0, 0}, {0, 0, 0}}, {0.01}), Error);
  EXPECT_THROW(MakeTubeMesh({{0, 0, 0}, {0, 0, 1}}, {0.01, 0.0}), Error);
  EXPECT_THROW(MakeTubeMesh({{0, 0, 0}, {0, 0, 1}}, {0.01, 0.01, 0.01}), Error);
}

TEST(core_Primitives, MisuseThrows) {
  Rotational r;
  r.profile = {{0.1, 0.0}};
  EXPECT_THROW(MakeRotationalMesh(r), Error);
  Cylinder c;
  c.radius = 0.1;
  c.height = 0.1;
  EXPECT_THROW(MakeCylinderMesh(c, 2), Error);
  TriangleMesh bad = MakeBoxMesh(Box());
  bad.faces(2, 5) = 8;
  EXPECT_THROW(bad.CheckConsistent(), Error);
  EXPECT_THROW(AabbTree{bad}, Error);
  EXPECT_THROW(AabbTree{TriangleMesh()}, Error);
  Rng rng(1);
  EXPECT_THROW(SampleSurface(TriangleMesh(), 10, rng), Error);
}

TEST(core_Primitives, WatertightDetectsHolesAndFlips) {
  TriangleMesh m = MakeBoxMesh(Box());
  EXPECT_TRUE(m.IsWatertight());
  TriangleMesh hole = m;
  hole.faces.conservativeResize(3, 11);
  EXPECT_FALSE(hole.IsWatertight());
  TriangleMesh flipped = m;
  flipped.faces.col(3).tail<2>().reverseInPlace();
  EXPECT_FALSE(flipped.IsWatertight());
  EXPECT_FALSE(TriangleMesh().IsWatertight());
  // Two disjoint closed meshes are still watertight; transforming keeps volume.
  TriangleMesh two = m;
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(3, 0, 0);
  X.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  two.Append(m.Transformed(X));
  EXPECT_TRUE(two.IsWatertight());
  EXPECT_NEAR(two.Volume(), 2.0, 1e-12);
  EXPECT_NEAR(two.Bounds().max().x(), 3.0 + 0.5 * (std::cos(1.0) + std::sin(1.0)), 1e-12);
}

// ------------------------------------------------------------------------------------ sampling

TEST(core_SampleSurface, UniformByAreaAndOnTheSurface) {
  Box b;
  b.size = Eigen::Vector3d(1.0, 2.0, 3.0);  // face areas 6 (x faces), 3 (y), 2 (z); total 22
  const TriangleMesh m = MakeBoxMesh(b);
  const std::size_t n = 66000;
  Rng rng(42);
  const Eigen::Matrix3Xd s = SampleSurface(m, n, rng);
  ASSERT_EQ(s.cols(), static_cast<Eigen::Index>(n));
  // Count per face (axis, sign); the sample must lie on exactly that face.
  int count[3][2] = {{0, 0}, {0, 0}, {0, 0}};
  int upper_triangle = 0;  // on the +x face: above its diagonal
  for (Eigen::Index i = 0; i < s.cols(); ++i) {
    const Eigen::Vector3d q = s.col(i).cwiseQuotient(b.size);  // in [-0.5, 0.5]^3
    int axis = -1;
    for (int k = 0; k < 3; ++k)
      if (std::abs(std::abs(q[k]) - 0.5) < 1e-12) axis = k;
    ASSERT_GE(axis, 0) << "sample off the surface: " << s.col(i).transpose();
    ASSERT_LE(q.cwiseAbs().maxCoeff(), 0.5 + 1e-12);
    const int side = q[axis] > 0 ? 1 : 0;
    ++count[axis][side];
    if (axis == 0 && side == 1 && q.y() > q.z()) ++upper_triangle;
  }
  const double area[3] = {6.0, 3.0, 2.0};
  for (int k = 0; k < 3; ++k)
    for (int side = 0; side < 2; ++side) {
      const double p = area[k] / 22.0;
      const double sigma = std::sqrt(p * (1 - p) / static_cast<double>(n));
      EXPECT_NEAR(count[k][side] / static_cast<double>(n), p, 3 * sigma) << "axis " << k << " side " << side;
    }
  // Within a face: each half (triangle) of the +x face gets half of its samples.
  const int on_face = count[0][1];
  EXPECT_NEAR(upper_triangle / static_cast<double>(on_face), 0.5, 3 * std::sqrt(0.25 / on_face));
}

TEST(core_SampleSurface, UniformWithinATriangle) {
  // A single right triangle: the sample's barycentric coordinates are uniform, so the fraction
  // within the corner triangle of half the legs is 1/4, and the mean is the centroid.
  TriangleMesh m;
  m.vertices.resize(3, 3);
  m.vertices << 0, 2, 0, 0, 0, 1, 0, 0, 0;
  m.faces.resize(3, 1);
  m.faces << 0, 1, 2;
  Rng rng(9);
  const std::size_t n = 40000;
  const Eigen::Matrix3Xd s = SampleSurface(m, n, rng);
  int corner = 0;
  for (Eigen::Index i = 0; i < s.cols(); ++i) {
    const double u = s(0, i) / 2.0, v = s(1, i);
    ASSERT_GE(u, -1e-15);
    ASSERT_GE(v, -1e-15);
    ASSERT_LE(u + v, 1.0 + 1e-12);
    if (u + v < 0.5) ++corner;
  }
  EXPECT_NEAR(corner / static_cast<double>(n), 0.25, 3 * std::sqrt(0.25 * 0.75 / n));
  const Eigen::Vector3d mean = s.rowwise().mean();
  // Var of u for a uniform triangle is 1/18; the mean's standard error is sqrt(1/18/n).
  EXPECT_NEAR(mean.x(), 2.0 / 3.0, 4 * 2.0 * std::sqrt(1.0 / 18 / n));
  EXPECT_NEAR(mean.y(), 1.0 / 3.0, 4 * std::sqrt(1.0 / 18 / n));
}

TEST(core_SampleSurface, DeterministicForASeed) {
  const TriangleMesh m = MakeSphereMesh(Sphere{Eigen::Vector3d(0, 0, 1), 0.1});
  Rng a(123), b(123), c(124);
  const Eigen::Matrix3Xd sa = SampleSurface(m, 500, a), sb = SampleSurface(m, 500, b),
                         sc = SampleSurface(m, 500, c);
  EXPECT_EQ(sa, sb);
  EXPECT_GT((sa - sc).cwiseAbs().maxCoeff(), 1e-3);
}

// ------------------------------------------------------------------------------------ AABB tree

// Closest point on a triangle, computed independently of the library: the projection onto the
// plane if it falls inside (barycentric test), otherwise the best clamped projection onto an edge.
Eigen::Vector3d BruteClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (n.squaredNorm() > 0) {
    const Eigen::Vector3d q = p - n.dot(p - a) / n.squaredNorm() * n;
    const double wa = (b - q).cross(c - q).dot(n), wb = (c - q).cross(a - q).dot(n), wc = (a - q).cross(b - q).dot(n);
    if (wa >= 0 && wb >= 0 && wc >= 0) return q;
  }
  auto on_segment = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& e) -> Eigen::Vector3d {
    const Eigen::Vector3d d = e - s;
    const double t = d.squaredNorm() > 0 ? std::clamp((p - s).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return s + t * d;
  };
  Eigen::Vector3d best = on_segment(a, b);
  for (const Eigen::Vector3d& q : {on_segment(b, c), on_segment(c, a)})
    if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
  return best;
}

double BruteDistance(const TriangleMesh& m, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < m.faces.cols(); ++f) {
    const Eigen::Vector3d q = BruteClosestOnTriangle(p, m.vertices.col(m.faces(0, f)), m.vertices.col(m.faces(1, f)),
                                                     m.vertices.col(m.faces(2, f)));
    best = std::min(best, (q - p).norm());
  }
  return best;
}

TEST(core_AabbTree, ClosestPointMatchesBruteForce) {
  Rotational mug;
  mug.base = Eigen::Vector3d(0.1, 0.0, 0.75);
  mug.profile = kMugProfile;
  const std::vector<TriangleMesh> meshes = {MakeBoxMesh(TestBox()),
                                            MakeSphereMesh(Sphere{Eigen::Vector3d(0.0, 0.1, 0.2), 0.3}, 24, 12),
                                            MakeRotationalMesh(mug, kMugThickness, 32)};
  Rng rng(5);
  for (std::size_t mi = 0; mi < meshes.size(); ++mi) {
    SCOPED_TRACE("mesh " + std::to_string(mi));
    const TriangleMesh& m = meshes[mi];
    const AabbTree tree(m);
    Eigen::AlignedBox3d box = m.Bounds();
    const Eigen::Vector3d pad = 0.3 * box.sizes();
    for (int q = 0; q < 300; ++q) {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = rng.Uniform(box.min()[k] - pad[k], box.max()[k] + pad[k]);
      const auto c = tree.ClosestPoint(p);
      const double brute = BruteDistance(m, p);
      ASSERT_NEAR(c.distance, brute, 1e-12) << "query " << p.transpose();
      EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-12);
      ASSERT_GE(c.face, 0);
      ASSERT_LT(c.face, static_cast<int>(m.num_faces()));
      // The returned point lies on the returned face.
      const Eigen::Vector3d a = m.vertices.col(m.faces(0, c.face)), b = m.vertices.col(m.faces(1, c.face)),
                            cc = m.vertices.col(m.faces(2, c.face));
      EXPECT_LT((BruteClosestOnTriangle(c.point, a, b, cc) - c.point).norm(), 1e-12);
    }
    // A vertex is its own closest point.
    const auto v = tree.ClosestPoint(m.vertices.col(3));
    EXPECT_LT(v.distance, 1e-15);
  }
}

// Entry and exit distances of a ray through an oriented box (slab method in the box frame).
std::pair<double, double> RayBoxSlabs(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d lo = b.rotation.transpose() * (o - b.center), ld = b.rotation.transpose() * d;
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    double ta = (-0.5 * b.size[k] - lo[k]) / ld[k], tb = (0.5 * b.size[k] - lo[k]) / ld[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return {t0, t1};
}

TEST(core_AabbTree, RaycastOnABoxMatchesTheAnalyticDistance) {
  const Box b = TestBox();
  const AabbTree tree(MakeBoxMesh(b));
  // Axis-aligned case by hand: from 2 m in front of the +x face of an unrotated unit box.
  {
    const AabbTree unit(MakeBoxMesh(Box()));
    const auto h = unit.Raycast(Eigen::Vector3d(2.5, 0.1, -0.2), Eigen::Vector3d(-1, 0, 0));
    ASSERT_TRUE(h.has_value());
    EXPECT_NEAR(h->t, 2.0, 1e-14);
    EXPECT_TRUE(h->point.isApprox(Eigen::Vector3d(0.5, 0.1, -0.2), 1e-14));
    EXPECT_TRUE(h->normal.isApprox(Eigen::Vector3d::UnitX(), 1e-14));
    EXPECT_FALSE(unit.Raycast(Eigen::Vector3d(2.5, 0.1, -0.2), Eigen::Vector3d(1, 0, 0)).has_value());
    EXPECT_FALSE(unit.Raycast(Eigen::Vector3d(2.5, 0.1, -0.2), Eigen::Vector3d(-1, 0, 0), 0.0, 1.9).has_value());
    // t_min skips the first face: the exit through -x at t = 3.
    const auto back = unit.Raycast(Eigen::Vector3d(2.5, 0.1, -0.2), Eigen::Vector3d(-1, 0, 0), 2.5);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->t, 3.0, 1e-14);
  }
  Rng rng(77);
  int hits = 0;
  for (int i = 0; i < 400; ++i) {
    // From a random point on a sphere of radius 2 around the box, towards a random point inside it.
  // Drawn z first (GCC's order as arguments, unspecified in C++): the same data under clang.
    const double dz = rng.Normal(), dy = rng.Normal(), dx = rng.Normal();
    Eigen::Vector3d dir0(dx, dy, dz);
    const Eigen::Vector3d o = b.center + 2.0 * dir0.normalized();
    const double tz = rng.Uniform(-0.45, 0.45) * b.size.z(), ty = rng.Uniform(-0.45, 0.45) * b.size.y(),
                 tx = rng.Uniform(-0.45, 0.45) * b.size.x();
    const Eigen::Vector3d target = b.center + b.rotation * Eigen::Vector3d(tx, ty, tz);
    const Eigen::Vector3d d = (target - o).normalized();
    const auto [t0, t1] = RayBoxSlabs(b, o, d);
    ASSERT_LT(t0, t1);
    const auto h = tree.Raycast(o, d);
    ASSERT_TRUE(h.has_value()) << o.transpose() << " -> " << target.transpose();
    ++hits;
    EXPECT_NEAR(h->t, t0, 1e-12);
    EXPECT_TRUE(h->point.isApprox(o + t0 * d, 1e-12));
    EXPECT_LT(h->normal.dot(d), 0.0);  // outward normal faces the ray
    EXPECT_NEAR(h->normal.norm(), 1.0, 1e-12);
    // The normal is one of the box axes.
    EXPECT_NEAR((b.rotation.transpose() * h->normal).cwiseAbs().maxCoeff(), 1.0, 1e-12);
    // From inside (the target), the ray leaves through the far face.
    const auto out = tree.Raycast(target, d);
    ASSERT_TRUE(out.has_value());
    EXPECT_NEAR(out->t, t1 - (target - o).norm(), 1e-12);
    EXPECT_GT(out->normal.dot(d), 0.0);
  }
  EXPECT_EQ(hits, 400);
}

TEST(core_AabbTree, ContainsBoxPointsAndNotTheLatheCavity) {
  const Box b = TestBox();
  const AabbTree tree(MakeBoxMesh(b));
  Rng rng(3);
  int inside = 0;
  for (int i = 0; i < 2000; ++i) {
    const double z = rng.Uniform(-0.8, 0.8), y = rng.Uniform(-0.8, 0.8), x = rng.Uniform(-0.8, 0.8);  // z first: as GCC drew them
    const Eigen::Vector3d local(x, y, z);
    const Eigen::Vector3d margin = (local.cwiseAbs() - 0.5 * Eigen::Vector3d::Ones()).cwiseAbs();
    if (margin.minCoeff() < 1e-6) continue;  // too near a face to be a fair test
    const bool expect = local.cwiseAbs().maxCoeff() < 0.5;
    inside += expect;
    EXPECT_EQ(tree.Contains(b.center + b.rotation * local.cwiseProduct(b.size)), expect) << local.transpose();
  }
  EXPECT_GT(inside, 300);

  Rotational mug;
  mug.base = Eigen::Vector3d(0.2, -0.1, 0.75);
  mug.profile = kMugProfile;
  const AabbTree lathe(MakeRotationalMesh(mug, kMugThickness, 64));
  const Eigen::Vector3d base = mug.base;
  EXPECT_FALSE(lathe.Contains(base + Eigen::Vector3d(0, 0, 0.06)));        // in the cavity, on the axis
  EXPECT_FALSE(lathe.Contains(base + Eigen::Vector3d(0.02, 0.01, 0.03)));  // in the cavity, off axis
  EXPECT_FALSE(lathe.Contains(base + Eigen::Vector3d(0, 0, 0.12)));        // above the rim
  EXPECT_FALSE(lathe.Contains(base + Eigen::Vector3d(0.06, 0, 0.05)));     // beside the wall
  EXPECT_FALSE(lathe.Contains(base + Eigen::Vector3d(0, 0, -0.01)));       // below the bottom
  EXPECT_TRUE(lathe.Contains(base + Eigen::Vector3d(0.01, 0.01, 0.002)));  // in the bottom slab
  EXPECT_TRUE(lathe.Contains(base + Eigen::Vector3d(0.0, 0.0398, 0.05)));  // in the side wall
  EXPECT_TRUE(lathe.Contains(base + Eigen::Vector3d(-0.0405, 0, 0.095)));  // in the wall near the rim
  // The cavity is open: a ray straight down from above the rim hits the inside of the bottom.
  const auto h = lathe.Raycast(base + Eigen::Vector3d(0.005, 0.002, 0.2), Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->point.z(), base.z() + kMugThickness, 1e-12);
  EXPECT_NEAR(h->normal.z(), 1.0, 1e-12);
}

TEST(core_AabbTree, MovedTreeAnswersQueries) {
  AabbTree a(MakeBoxMesh(Box()));
  AabbTree b(std::move(a));
  EXPECT_NEAR(b.ClosestPoint(Eigen::Vector3d(2, 0, 0)).distance, 1.5, 1e-14);
  AabbTree c(MakeSphereMesh(Sphere{Eigen::Vector3d::Zero(), 1.0}));
  c = std::move(b);
  EXPECT_TRUE(c.Contains(Eigen::Vector3d(0.4, 0.4, 0.4)));
  EXPECT_EQ(c.mesh().num_faces(), 12u);
  EXPECT_TRUE(c.FaceNormal(0).isApprox(-Eigen::Vector3d::UnitZ(), 1e-14));
}

}  // namespace
}  // namespace s2g::core
