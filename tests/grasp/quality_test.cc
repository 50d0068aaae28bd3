#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <functional>
#include <limits>

#include "s2g/core/mesh.h"
#include "s2g/grasp/quality.h"
#include "s2g/grasp/robust.h"

namespace s2g::grasp {
namespace {

// A box of half-extents (a, b, h) centred at the origin, pinched at the centres of its ±x faces:
// contact A at (-a, 0, 0) pushing along +x, contact B at (a, 0, 0) pushing along -x. The torque
// scale is the box's max radius ρ = |(a, b, h)|.
constexpr double kA = 0.03, kB = 0.02, kH = 0.05;
const double kRho = std::sqrt(kA * kA + kB * kB + kH * kH);
constexpr double kPatch = 0.005;  // pad patch radius

std::vector<Contact> CentredPinch(double a = kA, double patch = kPatch) {
  return {{Eigen::Vector3d(-a, 0, 0), Eigen::Vector3d::UnitX(), patch},
          {Eigen::Vector3d(a, 0, 0), -Eigen::Vector3d::UnitX(), patch}};
}

QualityOptions Options(double mu, int edges, ContactModel model = ContactModel::kSoft) {
  QualityOptions o;
  o.friction = mu;
  o.cone_edges = edges;
  o.model = model;
  return o;
}

// The test's own primitive wrenches of a soft contact, written from the model's definition
// (quality.h) independently of PrimitiveWrenches: points of the friction ellipsoid at unit normal
// force, `edges` on the equator, edges/2 + 2 on the ±45° rings, and the two pure torsions.
void AddSoftContact(const Contact& c, double mu, int edges, double rho, std::vector<Eigen::Matrix<double, 6, 1>>& out) {
  const Eigen::Vector3d n = c.normal, t1 = core::AnyOrthogonal(n), t2 = n.cross(t1);
  const double gamma = 2.0 / 3.0 * mu * c.patch_radius_m;
  auto push = [&](double s1, double s2, double s3) {
    const Eigen::Vector3d f = n + mu * (s1 * t1 + s2 * t2);
    Eigen::Matrix<double, 6, 1> w;
    w << f, (c.position.cross(f) + gamma * s3 * n) / rho;
    out.push_back(w);
  };
  for (int j = 0; j < edges; ++j) push(std::cos(2 * M_PI * j / edges), std::sin(2 * M_PI * j / edges), 0);
  const int ring = edges / 2 + 2;
  const double c45 = std::sqrt(0.5);
  for (int j = 0; j < ring; ++j) {
    const double up = M_PI / ring + 2 * M_PI * j / ring, down = 2 * M_PI * j / ring;
    push(c45 * std::cos(up), c45 * std::sin(up), c45);
    push(c45 * std::cos(down), c45 * std::sin(down), -c45);
  }
  push(0, 0, 1);
  push(0, 0, -1);
}

// ε by brute force: every 6 of the points that span a hyperplane with all points on one side is a
// facet; ε is the smallest distance from the origin to a facet (negative: the origin is outside).
double BruteForceEpsilon(const std::vector<Eigen::Matrix<double, 6, 1>>& w) {
  const int m = static_cast<int>(w.size());
  double eps = std::numeric_limits<double>::infinity();
  int idx[6];
  std::function<void(int, int)> choose = [&](int start, int depth) {
    if (depth == 6) {
      Eigen::Matrix<double, 5, 6> d;
      for (int r = 0; r < 5; ++r) d.row(r) = (w[idx[r + 1]] - w[idx[0]]).transpose();
      const Eigen::FullPivLU<Eigen::Matrix<double, 5, 6>> lu(d);
      if (lu.rank() != 5) return;
      Eigen::Matrix<double, 6, 1> u = lu.kernel().col(0).normalized();
      const double c = u.dot(w[idx[0]]);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const auto& p : w) {
        lo = std::min(lo, u.dot(p) - c);
        hi = std::max(hi, u.dot(p) - c);
      }
      if (hi <= 1e-12) eps = std::min(eps, c);
      else if (lo >= -1e-12) eps = std::min(eps, -c);
      return;
    }
    for (int i = start; i <= m - (6 - depth); ++i) {
      idx[depth] = i;
      choose(i + 1, depth + 1);
    }
  };
  choose(0, 0);
  return eps;
}

TEST(grasp_FerrariCannyL1, SoftPinchOnABoxFaceCentreMatchesABruteForceHull) {
  // 4 cone edges keep the brute force small: 2 x 14 primitives, 28 choose 6 = 376,740 subsets.
  for (double mu : {0.3, 0.5, 1.0}) {
    const auto contacts = CentredPinch();
    std::vector<Eigen::Matrix<double, 6, 1>> w;
    for (const auto& c : contacts) AddSoftContact(c, mu, 4, kRho, w);
    const double expected = BruteForceEpsilon(w);
    const GraspQuality q = FerrariCannyL1(contacts, Eigen::Vector3d::Zero(), kRho, Options(mu, 4));
    ASSERT_TRUE(q.status.ok()) << q.status.message();
    EXPECT_EQ(q.rank, 6);
    EXPECT_TRUE(q.force_closed);
    EXPECT_GT(expected, 0.0);
    EXPECT_NEAR(q.epsilon, expected, 1e-9) << "mu " << mu;
    // Hand-computed bound: the hull holds no pure torsion about the grasp axis beyond the pads'
    // γ/ρ = (2/3) μ r / ρ, and the ellipsoid couples it with friction, so ε stays below it.
    EXPECT_LT(q.epsilon, 2.0 / 3.0 * mu * kPatch / kRho) << "mu " << mu;
  }
}

TEST(grasp_FerrariCannyL1, PinchAcrossACylinderMeshMatchesTheIdealContacts) {
  // A cylinder of radius 30 mm and height 100 mm (axis z), pinched across its axis at mid-height by
  // jaws closing along x: the contacts found on the 256-gon mesh are the ideal ones to the
  // faceting (normals within the 256-gon's half step, 0.7°). ε follows to 1.5% (measured 1.1%:
  // the tilted normal turns the linearised cone about itself).
  core::Cylinder cyl;
  cyl.radius = kA;
  cyl.height = 2 * kH;
  const core::AabbTree tree(core::MakeCylinderMesh(cyl, 256));
  const double rho = std::hypot(kA, kH);
  const auto jaws = CloseJaws(tree, core::Pose::Identity(), 0.08, kPatch);
  ASSERT_TRUE(jaws.has_value());
  EXPECT_NEAR((*jaws)[0].position.x(), -kA, 1e-4);
  EXPECT_NEAR((*jaws)[1].position.x(), kA, 1e-4);
  EXPECT_GT((*jaws)[0].normal.x(), std::cos(0.71 * M_PI / 180));
  EXPECT_LT((*jaws)[1].normal.x(), -std::cos(0.71 * M_PI / 180));
  const double ideal =
      FerrariCannyL1(CentredPinch(kA), Eigen::Vector3d::Zero(), rho, Options(0.5, 8)).epsilon;
  const GraspQuality q =
      FerrariCannyL1({(*jaws)[0], (*jaws)[1]}, Eigen::Vector3d::Zero(), rho, Options(0.5, 8));
  EXPECT_TRUE(q.force_closed);
  EXPECT_NEAR(q.epsilon, ideal, 0.015 * ideal);
  // Jaws closing along the axis meet the flat end caps.
  core::Pose X = core::Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto caps = CloseJaws(tree, X, 0.12, kPatch);
  ASSERT_TRUE(caps.has_value());
  EXPECT_NEAR(std::abs((*caps)[0].position.z()), kH, 1e-9);
}

TEST(grasp_FerrariCannyL1, ContactLineOutsideTheFrictionConeIsNotForceClosed) {
  // Contacts sheared along z so the line between them makes angle α with both normals. The
  // linearised cone's smallest half-angle is atan(μ cos(π/N)), between its edges: inside that the
  // soft pinch is force-closed, outside the full cone (α > atan μ) it is not. A pad reaches
  // further: the line between its rim points may still lie in the cones. With r = 5 mm at α = 28°
  // the rim points' line is at atan((2 · 30 tan 28° - 10) / 60) = 23.3° and holds; at 35° it is at
  // 27.9° > atan 0.5 = 26.6° and does not.
  const double mu = 0.5;
  auto sheared = [](double alpha_deg) {
    std::vector<Contact> c = CentredPinch();
    const double dz = kA * std::tan(alpha_deg * M_PI / 180);
    c[0].position.z() = -dz;
    c[1].position.z() = dz;
    return c;
  };
  for (double alpha_deg : {20.0, 28.0, 35.0}) {
    const GraspQuality q = FerrariCannyL1(sheared(alpha_deg), Eigen::Vector3d::Zero(), kRho, Options(mu, 8));
    const bool inside = std::tan(alpha_deg * M_PI / 180) < mu * std::cos(M_PI / 8);
    const bool outside = std::tan(alpha_deg * M_PI / 180) > mu;
    ASSERT_TRUE(inside || outside) << alpha_deg;  // the test's angles avoid the linearised band
    EXPECT_EQ(q.force_closed, inside) << "alpha " << alpha_deg;
    const GraspQuality pad =
        FerrariCannyL1(sheared(alpha_deg), Eigen::Vector3d::Zero(), kRho, Options(mu, 8, ContactModel::kPad));
    EXPECT_EQ(pad.force_closed, alpha_deg < 30) << "pad, alpha " << alpha_deg;
  }
  // The minimum-friction score finds the smallest μ of the ladder that holds: with tan α = 0.35,
  // μ = 0.3 is below it and μ = 0.4 (0.4 cos(π/8) = 0.37 at worst) above.
  std::vector<Contact> c = CentredPinch();
  c[0].position.z() = -0.35 * kA;
  c[1].position.z() = 0.35 * kA;
  EXPECT_DOUBLE_EQ(MinForceClosureFriction(c, Eigen::Vector3d::Zero(), kRho, Options(0.5, 8)), 0.4);
  EXPECT_DOUBLE_EQ(MinForceClosureFriction(CentredPinch(), Eigen::Vector3d::Zero(), kRho, Options(0.5, 8)), 0.2);
  c[0].position.z() = -2.0 * kA;  // tan α = 2 > 1.2: not at any μ of the ladder
  c[1].position.z() = 2.0 * kA;
  EXPECT_LT(MinForceClosureFriction(c, Eigen::Vector3d::Zero(), kRho, Options(0.5, 8)), 0.0);
}

TEST(grasp_FerrariCannyL1, EpsilonAndVolumeAreScaleInvariant) {
  // Scaling the object (contacts, patch and torque scale together) leaves ε and the wrench-space
  // volume unchanged: forces are per unit normal force, torques per max radius.
  QualityOptions o = Options(0.5, 8);
  o.volume = true;
  std::vector<Contact> c = CentredPinch();
  c[0].position += Eigen::Vector3d(0, 0.004, 0.011);
  c[1].position += Eigen::Vector3d(0, -0.002, 0.013);
  const GraspQuality base = FerrariCannyL1(c, Eigen::Vector3d::Zero(), kRho, o);
  ASSERT_TRUE(base.force_closed);
  EXPECT_GT(base.volume, 0.0);
  for (double s : {0.1, 3.0, 25.0}) {
    std::vector<Contact> scaled = c;
    for (auto& k : scaled) {
      k.position *= s;
      k.patch_radius_m *= s;
    }
    const GraspQuality q = FerrariCannyL1(scaled, Eigen::Vector3d::Zero(), s * kRho, o);
    EXPECT_NEAR(q.epsilon, base.epsilon, 1e-12 * s) << s;
    EXPECT_NEAR(q.volume, base.volume, 1e-9 * base.volume) << s;
  }
  // More friction, a larger wrench space.
  o.friction = 0.8;
  EXPECT_GT(FerrariCannyL1(c, Eigen::Vector3d::Zero(), kRho, o).volume, 1.5 * base.volume);
}

TEST(grasp_FerrariCannyL1, ContactModelsDifferAsTheirPhysics) {
  const double mu = 0.5;
  // Two point contacts cannot resist torsion about the line between them: a flat wrench set.
  const GraspQuality point =
      FerrariCannyL1(CentredPinch(), Eigen::Vector3d::Zero(), kRho, Options(mu, 8, ContactModel::kPoint));
  EXPECT_EQ(point.rank, 5);
  EXPECT_FALSE(point.force_closed);
  // Pads of four rim points resist it through the points' tangential forces; the soft contact
  // through its torsion. Both grow with the patch.
  for (ContactModel model : {ContactModel::kSoft, ContactModel::kPad}) {
    const double small =
        FerrariCannyL1(CentredPinch(kA, 0.003), Eigen::Vector3d::Zero(), kRho, Options(mu, 8, model)).epsilon;
    const double large =
        FerrariCannyL1(CentredPinch(kA, 0.008), Eigen::Vector3d::Zero(), kRho, Options(mu, 8, model)).epsilon;
    EXPECT_GT(small, 0.0);
    EXPECT_GT(large, 1.5 * small);
  }
  // Off-centre (both contacts 4 cm up the face): gravity-like forces make torques the pinch
  // resists worse. One contact alone is never force-closed.
  std::vector<Contact> off = CentredPinch();
  for (auto& c : off) c.position.z() += 0.04;
  EXPECT_LT(FerrariCannyL1(off, Eigen::Vector3d::Zero(), kRho, Options(mu, 8)).epsilon,
            FerrariCannyL1(CentredPinch(), Eigen::Vector3d::Zero(), kRho, Options(mu, 8)).epsilon);
  EXPECT_FALSE(FerrariCannyL1({CentredPinch()[0]}, Eigen::Vector3d::Zero(), kRho, Options(mu, 8)).force_closed);
}

TEST(grasp_RobustEpsilon, NoPerturbationGivesTheNominalEpsilonAndPerturbationsPunishEdges) {
  core::Box box;
  box.size = Eigen::Vector3d(2 * kA, 2 * kB, 2 * kH);
  const core::AabbTree tree(core::MakeBoxMesh(box));
  const QualityOptions q = Options(0.5, 8);
  RobustQualityOptions none;
  none.gripper_sigma_m = none.gripper_sigma_rad = none.object_sigma_m = none.object_sigma_rad = 0;
  none.friction_sigma = 0;
  core::Rng rng(1);
  const double nominal = FerrariCannyL1(CentredPinch(), Eigen::Vector3d::Zero(), kRho, q).epsilon;
  EXPECT_NEAR(RobustEpsilon(tree, Eigen::Vector3d::Zero(), kRho, core::Pose::Identity(), 0.08, kPatch, q, none, rng),
              nominal, 1e-12);
  // With Dex-Net's perturbations, a pinch 4 mm from the box's top edge loses its contacts in many
  // draws; the centred pinch keeps them.
  const RobustQualityOptions dexnet;
  core::Pose near_edge = core::Pose::Identity();
  near_edge.translation().z() = kH - 0.004;
  core::Rng r1(7), r2(7);
  const double centred =
      RobustEpsilon(tree, Eigen::Vector3d::Zero(), kRho, core::Pose::Identity(), 0.08, kPatch, q, dexnet, r1);
  const double edge = RobustEpsilon(tree, Eigen::Vector3d::Zero(), kRho, near_edge, 0.08, kPatch, q, dexnet, r2);
  std::printf("robust eps: nominal %.5f, centred %.5f, 4 mm from the edge %.5f\n", nominal, centred, edge);
  EXPECT_GT(centred, 0.0);
  EXPECT_LT(edge, 0.7 * centred);
  // Same seed, same value.
  core::Rng r3(7);
  EXPECT_EQ(RobustEpsilon(tree, Eigen::Vector3d::Zero(), kRho, core::Pose::Identity(), 0.08, kPatch, q, dexnet, r3),
            centred);
}

TEST(grasp_FerrariCannyL1, TwoSoftContactsClosedFormEqualsTheQhullHull) {
  // The closed form over facet pairs (quality.cc) against the 6-D Qhull hull on random contact
  // pairs: general ones, exactly antiparallel normals (the singular case every box face gives),
  // nearly antiparallel ones, ones outside the cone, and the centred pinch.
  core::Rng rng(3);
  auto unit = [&] {
  // Drawn z first (GCC's order as arguments, unspecified in C++): the same data under clang.
    const double z = rng.Normal(), y = rng.Normal(), x = rng.Normal();
    Eigen::Vector3d v(x, y, z);
    return Eigen::Vector3d(v.normalized());
  };
  int closed = 0, open = 0;
  for (int i = 0; i < 600; ++i) {
    const int kind = i % 4;
    const Eigen::Vector3d pa = 0.04 * unit(), pb = 0.04 * unit();
    Eigen::Vector3d na = (pb - pa).normalized(), nb;
    if (kind == 0) {
      na = (na + 0.4 * unit()).normalized();
      nb = (-na + 0.4 * unit()).normalized();
    } else if (kind == 1) {
      na = (na + 0.3 * unit()).normalized();
      nb = -na;
    } else if (kind == 2) {
      nb = (-na + 1e-7 * unit()).normalized();
    } else {
      na = unit();
      nb = unit();
    }
    std::vector<Contact> c = {{pa, na, 0.001 + 0.008 * rng.Uniform()}, {pb, nb, 0.001 + 0.008 * rng.Uniform()}};
    QualityOptions fast = Options(0.2 + 0.8 * rng.Uniform(), 8), hull = fast;
    hull.use_qhull = true;
    const GraspQuality a = FerrariCannyL1(c, Eigen::Vector3d::Zero(), 0.05, fast);
    const GraspQuality b = FerrariCannyL1(c, Eigen::Vector3d::Zero(), 0.05, hull);
    ASSERT_TRUE(b.status.ok()) << b.status.message();
    EXPECT_EQ(a.force_closed, b.force_closed) << "case " << i << " kind " << kind;
    EXPECT_NEAR(a.epsilon, b.epsilon, 1e-9) << "case " << i << " kind " << kind;
    (b.force_closed ? closed : open)++;
  }
  EXPECT_GT(closed, 150);
  EXPECT_GT(open, 150);
  QualityOptions hull = Options(0.5, 8);
  hull.use_qhull = true;
  EXPECT_NEAR(FerrariCannyL1(CentredPinch(), Eigen::Vector3d::Zero(), kRho, Options(0.5, 8)).epsilon,
              FerrariCannyL1(CentredPinch(), Eigen::Vector3d::Zero(), kRho, hull).epsilon, 1e-12);
}

TEST(grasp_FerrariCannyL1, RejectsMisuse) {
  EXPECT_THROW(FerrariCannyL1(CentredPinch(), Eigen::Vector3d::Zero(), 0.0, {}), core::Error);
  EXPECT_THROW(FerrariCannyL1({}, Eigen::Vector3d::Zero(), 1.0, {}), core::Error);
  EXPECT_THROW(FerrariCannyL1(CentredPinch(), Eigen::Vector3d::Zero(), 1.0, Options(0.5, 2)), core::Error);
  EXPECT_FALSE(Options(-0.1, 8).Validate().ok());
  RobustQualityOptions r;
  r.friction_min = 0.0;
  EXPECT_FALSE(r.Validate().ok());
}

}  // namespace
}  // namespace s2g::grasp
