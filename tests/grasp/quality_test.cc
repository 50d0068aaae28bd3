#include <gtest/gtest.h>

#include <cmath>

#include "s2g/grasp/quality.h"

namespace s2g::grasp {
namespace {

// A box of half-extents (a, b, h) centred at the origin, pinched at the centres of its ±x faces:
// contact A at (-a, 0, 0) pushing along +x, contact B at (a, 0, 0) pushing along -x. The torque
// scale is the box's max radius ρ = |(a, b, h)|.
constexpr double kA = 0.03, kB = 0.02, kH = 0.05;
const double kRho = std::sqrt(kA * kA + kB * kB + kH * kH);

std::vector<Contact> CentredPinch(double torsional_friction_m) {
  return {{Eigen::Vector3d(-kA, 0, 0), Eigen::Vector3d::UnitX(), torsional_friction_m},
          {Eigen::Vector3d(kA, 0, 0), -Eigen::Vector3d::UnitX(), torsional_friction_m}};
}

// Analytic ε of the centred soft pinch.
//
// Wrench coordinates w = (fx, fy, fz, τx, τy, τz), torques divided by ρ; k = a/ρ, g = γ/ρ with γ the
// torsional friction. For both normals ±x the tangent basis is t1 = ±z, t2 = ∓y, so both cones
// have their N edges at the same directions d_j (angles 2πj/N) of the (y, z) plane. Writing
// u = (fy, fz) ∈ R² and Rot(u) = (u_z, -u_y) (an orthogonal map), the primitive wrenches are
//   A: fx = +1, τx = ±g, u = μ d_j, (τy, τz) = +k Rot(u)
//   B: fx = -1, τx = ±g, u = μ d_j, (τy, τz) = -k Rot(u).
// With the origin inside, ε = min over unit directions w of the support function h(w) = max_i w·w_i.
// Let w = (α, a, β, Rot(b)) (α: fx, a: force-tangential, β: τx, b: torque-tangential) and let
// P(q) = max_j d_j·q be the support function of the unit N-gon, cos(π/N)|q| <= P(q) <= |q|. Then
//   h(w) = |β| g + max(α + μ P(a + k b), -α + μ P(a - k b)).
// (1) Torsion and the rest add: h(cosψ w1 + sinψ w2) = cosψ h(w1) + sinψ h(w2) >= min(h(w1), h(w2)),
//     so ε = min(g, G) with g from w = e_τx and G the minimum with β = 0.
// (2) For fixed a, b the best α balances the two terms (h/|w| is unimodal with a maximum on each
//     branch), giving h = μ (P(s) + P(t)) / 2 with s = a + k b, t = a - k b and
//     |w|² = μ²(P(t) - P(s))²/4 + |s + t|²/4 + |s - t|²/(4k²).
//     Since k < 1 the last terms are largest for s, t antiparallel; P is smallest, cos(π/N)|·|, for
//     directions midway between cone edges (both s and -s are, the N-gon being centrally symmetric
//     for even N). With c = cos(π/N), t = -λ s, the ratio h/|w| grows with λ ∈ [0, 1) (its
//     derivative has the sign of 1 - λ), so the minimum is at t = 0, i.e. a = k b:
//       G = μ c k / sqrt((1 + μ² c²) k² + 1).
//   ε = min(γ/ρ, μ c k / sqrt((1 + μ² c²) k² + 1)).
double AnalyticPinchEpsilon(double mu, int edges, double gamma) {
  const double k = kA / kRho, c = std::cos(M_PI / edges);
  const double g = gamma / kRho;
  const double friction_limited = mu * c * k / std::sqrt((1 + mu * mu * c * c) * k * k + 1);
  return std::min(g, friction_limited);
}

TEST(grasp_FerrariCannyL1, CentredSoftPinchMatchesAnalyticTorsionLimited) {
  // Realistic pad: 5 mm contact radius, μ = 0.5 → γ = 1.67 mm, ε limited by torsion: ε = γ/ρ.
  const double mu = 0.5, gamma = SoftContactTorsionalFriction(mu, 0.005);
  const GraspQuality q = FerrariCannyL1(CentredPinch(gamma), Eigen::Vector3d::Zero(), kRho, {mu, 8});
  ASSERT_TRUE(q.status.ok()) << q.status.message();
  EXPECT_EQ(q.rank, 6);
  EXPECT_TRUE(q.force_closed);
  EXPECT_NEAR(gamma / kRho, 0.0270369, 1e-6);
  EXPECT_NEAR(q.epsilon, AnalyticPinchEpsilon(mu, 8, gamma), 1e-12);
}

TEST(grasp_FerrariCannyL1, CentredSoftPinchMatchesAnalyticFrictionLimited) {
  // A large torsional coefficient makes the tangential friction cone the limit.
  for (const auto& [mu, edges] : {std::pair{0.5, 8}, std::pair{0.3, 8}, std::pair{0.8, 4}}) {
    const double gamma = 0.05;
    const GraspQuality q =
        FerrariCannyL1(CentredPinch(gamma), Eigen::Vector3d::Zero(), kRho, {mu, edges});
    ASSERT_TRUE(q.status.ok()) << q.status.message();
    const double expected = AnalyticPinchEpsilon(mu, edges, gamma);
    EXPECT_LT(expected, gamma / kRho);  // really the friction-limited branch
    EXPECT_NEAR(q.epsilon, expected, 1e-12) << "mu " << mu << " edges " << edges;
  }
  // The value for μ = 0.5, 8 edges, spelled out: k = 0.486664, c = 0.923880,
  // μck = 0.224810, sqrt((1 + μ²c²)k² + 1) = sqrt(1.287382) = 1.134628 → 0.198135.
  const GraspQuality q = FerrariCannyL1(CentredPinch(0.05), Eigen::Vector3d::Zero(), kRho, {0.5, 8});
  EXPECT_NEAR(q.epsilon, 0.198135, 1e-6);
}

TEST(grasp_FerrariCannyL1, CentredPinchOnBoxFaceIsForceClosedOnlyWithSoftContacts) {
  const double mu = 0.5;
  const GraspQuality soft = FerrariCannyL1(
      CentredPinch(SoftContactTorsionalFriction(mu, 0.005)), Eigen::Vector3d::Zero(), kRho, {mu, 8});
  EXPECT_TRUE(soft.force_closed);
  EXPECT_GT(soft.epsilon, 0.0);
  // Two point contacts cannot resist torsion about the line between them: a flat wrench set.
  const GraspQuality point = FerrariCannyL1(CentredPinch(0.0), Eigen::Vector3d::Zero(), kRho, {mu, 8});
  EXPECT_EQ(point.rank, 5);
  EXPECT_FALSE(point.force_closed);
  EXPECT_EQ(point.epsilon, 0.0);
}

TEST(grasp_FerrariCannyL1, OffCentrePinchIsWeakerAndOneContactIsNotForceClosed) {
  const double mu = 0.5, gamma = SoftContactTorsionalFriction(mu, 0.005);
  const double centred =
      FerrariCannyL1(CentredPinch(gamma), Eigen::Vector3d::Zero(), kRho, {mu, 8}).epsilon;
  // Both contacts 4 cm up the face: gravity-like forces now create torques the pinch resists worse.
  std::vector<Contact> off = CentredPinch(gamma);
  for (auto& c : off) c.position.z() += 0.04;
  const GraspQuality q = FerrariCannyL1(off, Eigen::Vector3d::Zero(), kRho, {mu, 8});
  EXPECT_LT(q.epsilon, centred);
  // Contacts not opposite each other (outside each other's cones): not force-closed.
  std::vector<Contact> skew = CentredPinch(gamma);
  skew[0].position.z() = -kH;
  skew[1].position.z() = kH;
  EXPECT_FALSE(FerrariCannyL1(skew, Eigen::Vector3d::Zero(), kRho, {0.2, 8}).force_closed);
  const std::vector<Contact> one = {CentredPinch(gamma)[0]};
  EXPECT_FALSE(FerrariCannyL1(one, Eigen::Vector3d::Zero(), kRho, {mu, 8}).force_closed);
}

TEST(grasp_FerrariCannyL1, RejectsMisuse) {
  EXPECT_THROW(FerrariCannyL1(CentredPinch(0.001), Eigen::Vector3d::Zero(), 0.0, {}), core::Error);
  EXPECT_THROW(FerrariCannyL1({}, Eigen::Vector3d::Zero(), 1.0, {}), core::Error);
  EXPECT_THROW(FerrariCannyL1(CentredPinch(0.001), Eigen::Vector3d::Zero(), 1.0, {0.5, 2}),
               core::Error);
  EXPECT_FALSE((QualityOptions{-0.1, 8}.Validate().ok()));
}

}  // namespace
}  // namespace s2g::grasp
