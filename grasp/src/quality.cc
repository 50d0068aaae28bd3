#include "s2g/grasp/quality.h"

#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include "qhull_util.h"

namespace s2g::grasp {
namespace {

using internal::ComputeHull3Facets;
using internal::Hull3Facets;

/// Latitude of the soft contact's two off-equator rings on the friction ellipsoid.
constexpr double kSoftRingLatitudeRad = M_PI / 4;
/// Below this fraction of the largest singular value the two soft contacts' 6 x 6 map is treated
/// as singular (antiparallel normals share the torsion direction).
constexpr double kSingularRatio = 1e-9;

/// The soft contact's primitives on the unit friction ellipsoid, in coordinates s = (s1, s2, s3):
/// tangential force μ (s1 t1 + s2 t2), torsion γ s3 about the normal (quality.h, kSoft).
Eigen::Matrix3Xd SoftTemplate(int cone_edges) {
  const int ring = cone_edges / 2 + 2;
  Eigen::Matrix3Xd s(3, cone_edges + 2 * ring + 2);
  int col = 0;
  for (int j = 0; j < cone_edges; ++j) {
    const double theta = 2.0 * M_PI * j / cone_edges;
    s.col(col++) << std::cos(theta), std::sin(theta), 0.0;
  }
  const double cl = std::cos(kSoftRingLatitudeRad), sl = std::sin(kSoftRingLatitudeRad);
  for (int j = 0; j < ring; ++j) {
    // The upper ring is turned half a step so its edges fall between the lower ring's.
    const double up = M_PI / ring + 2.0 * M_PI * j / ring, down = 2.0 * M_PI * j / ring;
    s.col(col++) << cl * std::cos(up), cl * std::sin(up), sl;
    s.col(col++) << cl * std::cos(down), cl * std::sin(down), -sl;
  }
  s.col(col++) << 0.0, 0.0, 1.0;
  s.col(col++) << 0.0, 0.0, -1.0;
  return s;
}

/// A soft contact's primitives are the affine image w = origin + map · s of the template.
struct SoftMap {
  Eigen::Matrix<double, 6, 1> origin;
  Eigen::Matrix<double, 6, 3> map;
};
SoftMap MakeSoftMap(const Contact& c, const Eigen::Vector3d& center, double torque_scale_m, double mu) {
  const Eigen::Vector3d n = c.normal, t1 = core::AnyOrthogonal(n), t2 = n.cross(t1);
  const Eigen::Vector3d r = c.position - center;
  const double gamma = SoftContactTorsionalFriction(mu, c.patch_radius_m);
  SoftMap m;
  m.origin << n, r.cross(n) / torque_scale_m;
  m.map.col(0) << mu * t1, mu * r.cross(t1) / torque_scale_m;
  m.map.col(1) << mu * t2, mu * r.cross(t2) / torque_scale_m;
  m.map.col(2) << Eigen::Vector3d::Zero(), gamma * n / torque_scale_m;
  return m;
}

/// The template's facets, computed once per cone-edge count.
const Hull3Facets& SoftTemplateFacets(int cone_edges) {
  static std::mutex mutex;
  static std::map<int, Hull3Facets> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(cone_edges);
  if (it == cache.end()) {
    Hull3Facets f = ComputeHull3Facets(SoftTemplate(cone_edges));
    if (!f.status.ok()) throw core::Error("soft-contact template hull: " + f.status.message());
    it = cache.emplace(cone_edges, std::move(f)).first;
  }
  return it->second;
}

void CheckContact(const Contact& c) {
  const double norm = c.normal.norm();
  if (!(std::abs(norm - 1.0) < 1e-6))
    throw core::Error("FerrariCannyL1: contact normal is not unit (norm " + std::to_string(norm) + ")");
  if (!(c.patch_radius_m >= 0)) throw core::Error("FerrariCannyL1: negative patch_radius_m");
}

void CheckArguments(const std::vector<Contact>& contacts, double torque_scale_m, const QualityOptions& options) {
  if (auto st = options.Validate(); !st.ok()) throw core::Error(st.message());
  if (!(torque_scale_m > 0))
    throw core::Error("FerrariCannyL1: torque_scale_m must be > 0 (got " + std::to_string(torque_scale_m) + ")");
  if (contacts.empty()) throw core::Error("FerrariCannyL1: no contacts");
}

/// ε of two soft contacts without a 6-D hull. Their primitive sets W_A, W_B are affine images
/// (origin O + map M · s) of one 3-D template S, so every facet of conv(W_A ∪ W_B) is a hyperplane
/// H = {w : u·w = o} that supports both, and is one of:
///  (2,2) through a facet F of W_A and a facet G of W_B;
///  (3,1) containing all of W_A and an edge of W_B (between facets G1, G2), or (1,3) the mirror.
/// With M = [M_A M_B] (6 x 6), H supports W_A at F iff M_Aᵀu = λ ν_F and o - u·O_A = λ δ_F with
/// λ >= 0 (S's facet: ν·s <= δ), likewise W_B at G with κ >= 0. Then u = λ P_F + κ Q_G + t z, where
/// P_F = (M⁺)ᵀ [ν_F; 0], Q_G = (M⁺)ᵀ [0; ν_G] and z spans null(Mᵀ) (only when M is singular: the
/// normals are antiparallel, so both torsions lie along one direction). The remaining condition,
/// u·O_A + λ δ_F = u·O_B + κ δ_G, and (singular M) the range condition λ V_A·ν_F + κ V_B·ν_G = 0
/// (V spans null(M)), fix λ : κ and t; the pair is a facet iff λ, κ >= 0. Each facet's inward
/// distance o/|u| then costs a few flops, and ε is their minimum: the same as the hull's.
/// Returns nothing when the set is not full-dimensional (the caller's general path decides).
std::optional<double> TwoSoftContactsEpsilon(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                                             double torque_scale_m, const QualityOptions& options) {
  const Hull3Facets& tmpl = SoftTemplateFacets(options.cone_edges);
  const SoftMap A = MakeSoftMap(contacts[0], center, torque_scale_m, options.friction);
  const SoftMap B = MakeSoftMap(contacts[1], center, torque_scale_m, options.friction);
  Eigen::Matrix<double, 6, 6> M;
  M << A.map, B.map;
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix<double, 6, 1> sigma = svd.singularValues();
  if (!(sigma(0) > 0) || sigma(4) < kSingularRatio * sigma(0)) return std::nullopt;
  const bool singular = sigma(5) < kSingularRatio * sigma(0);
  const Eigen::Matrix<double, 6, 1> z = svd.matrixU().col(5);
  const Eigen::Matrix<double, 6, 1> v = svd.matrixV().col(5);
  const Eigen::Matrix<double, 6, 1> D = A.origin - B.origin;
  const double zD = z.dot(D), zO = z.dot(A.origin);
  if (singular && std::abs(zD) < kSingularRatio) return std::nullopt;  // flat: rank < 6
  Eigen::Matrix<double, 6, 1> inv_sigma;
  for (int i = 0; i < 6; ++i) inv_sigma(i) = (singular && i == 5) ? 0.0 : 1.0 / sigma(i);
  // (M⁺)ᵀ = U Σ⁺ Vᵀ
  const Eigen::Matrix<double, 6, 6> pinv_t = svd.matrixU() * inv_sigma.asDiagonal() * svd.matrixV().transpose();

  // Per facet f of S, for either contact: its vector (P or Q), the offset-condition coefficient
  // (p = P·D + δ, q = Q·D - δ), the range coefficient (V·ν), and its part of o.
  struct Side {
    Eigen::Matrix<double, 6, 1> vec;
    double offset_coef, range_coef, o_coef, norm2;
  };
  const std::size_t nf = tmpl.normals.size();
  std::vector<Side> fa(nf), gb(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const Eigen::Vector3d& nu = tmpl.normals[f];
    const double delta = tmpl.offsets[f];
    fa[f].vec = pinv_t.leftCols<3>() * nu;
    fa[f].offset_coef = fa[f].vec.dot(D) + delta;
    fa[f].range_coef = v.head<3>().dot(nu);
    fa[f].o_coef = fa[f].vec.dot(A.origin) + delta;
    fa[f].norm2 = fa[f].vec.squaredNorm();
    gb[f].vec = pinv_t.rightCols<3>() * nu;
    gb[f].offset_coef = gb[f].vec.dot(D) - delta;
    gb[f].range_coef = v.tail<3>().dot(nu);
    gb[f].o_coef = gb[f].vec.dot(A.origin);
    gb[f].norm2 = gb[f].vec.squaredNorm();
  }
  // The coefficient whose sign change decides λ : κ.
  auto ratio_coef = [&](const Side& s) { return singular ? s.range_coef : s.offset_coef; };
  double eps = std::numeric_limits<double>::infinity();
  // A facet u = a·X + b·Y + t z, X, Y in span(U_1..5) (orthogonal to z); a, b >= 0.
  auto consider = [&](const Side& x, const Side& y, double a, double b, double dot_xy) {
    const double t = singular ? -(a * x.offset_coef + b * y.offset_coef) / zD : 0.0;
    const double o = a * x.o_coef + b * y.o_coef + t * zO;
    const double norm2 = a * a * x.norm2 + b * b * y.norm2 + 2 * a * b * dot_xy + t * t;
    if (norm2 > 0) eps = std::min(eps, o / std::sqrt(norm2));
  };
  // (2,2): λ ratio(F) + κ ratio(G) = 0 with λ, κ > 0.
  for (std::size_t f = 0; f < nf; ++f) {
    const double rf = ratio_coef(fa[f]);
    for (std::size_t g = 0; g < nf; ++g) {
      const double rg = ratio_coef(gb[g]);
      if (!(rf * rg < 0)) continue;
      consider(fa[f], gb[g], std::abs(rg), std::abs(rf), fa[f].vec.dot(gb[g].vec));
    }
  }
  // (3,1) and (1,3): one multiplier is 0 and the other side's normal lies in an edge's normal cone,
  // β1 ν_1 + β2 ν_2 with β1 ratio(1) + β2 ratio(2) = 0.
  for (const std::vector<Side>* side : {&fa, &gb}) {
    for (const auto& [e1, e2] : tmpl.edges) {
      const Side& x = (*side)[static_cast<std::size_t>(e1)];
      const Side& y = (*side)[static_cast<std::size_t>(e2)];
      const double r1 = ratio_coef(x), r2 = ratio_coef(y);
      if (!(r1 * r2 <= 0) || (r1 == 0 && r2 == 0)) continue;
      consider(x, y, std::abs(r2), std::abs(r1), x.vec.dot(y.vec));
    }
  }
  return eps;
}

}  // namespace

double SoftContactTorsionalFriction(double friction, double radius_m) {
  return 2.0 / 3.0 * friction * radius_m;
}

core::Status QualityOptions::Validate() const {
  std::ostringstream err;
  if (!(friction >= 0) || !std::isfinite(friction))
    err << "friction must be finite and >= 0 (got " << friction << "); ";
  if (cone_edges < 3) err << "cone_edges must be >= 3 (got " << cone_edges << "); ";
  if (model == ContactModel::kPad && pad_points < 1)
    err << "pad_points must be >= 1 (got " << pad_points << "); ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("QualityOptions: " + s);
}

Eigen::MatrixXd PrimitiveWrenches(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                                  double torque_scale_m, const QualityOptions& options) {
  CheckArguments(contacts, torque_scale_m, options);

  const double mu = options.friction;
  const Eigen::Matrix3Xd soft = options.model == ContactModel::kSoft ? SoftTemplate(options.cone_edges) : Eigen::Matrix3Xd();
  const Eigen::Index per_contact = options.model == ContactModel::kSoft ? soft.cols()
                                  : options.model == ContactModel::kPad ? options.pad_points * options.cone_edges
                                                                        : options.cone_edges;
  Eigen::MatrixXd wrenches(6, per_contact * static_cast<Eigen::Index>(contacts.size()));
  int col = 0;
  for (const Contact& c : contacts) {
    CheckContact(c);
    const Eigen::Vector3d n = c.normal;
    const Eigen::Vector3d t1 = core::AnyOrthogonal(n);
    const Eigen::Vector3d t2 = n.cross(t1);
    auto tangent = [&](double theta) { return std::cos(theta) * t1 + std::sin(theta) * t2; };
    // The friction cone's edges at point p, unit normal force.
    auto cone = [&](const Eigen::Vector3d& p) {
      for (int j = 0; j < options.cone_edges; ++j) {
        const Eigen::Vector3d f = n + mu * tangent(2.0 * M_PI * j / options.cone_edges);
        wrenches.col(col).head<3>() = f;
        wrenches.col(col++).tail<3>() = (p - center).cross(f) / torque_scale_m;
      }
    };
    switch (options.model) {
      case ContactModel::kPoint:
        cone(c.position);
        break;
      case ContactModel::kSoft: {
        const SoftMap m = MakeSoftMap(c, center, torque_scale_m, mu);
        for (Eigen::Index j = 0; j < soft.cols(); ++j) wrenches.col(col++) = m.origin + m.map * soft.col(j);
        break;
      }
      case ContactModel::kPad:
        for (int k = 0; k < options.pad_points; ++k)
          cone(c.position + c.patch_radius_m * tangent(2.0 * M_PI * k / options.pad_points));
        break;
    }
  }
  return wrenches;
}

GraspQuality FerrariCannyL1(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                            double torque_scale_m, const QualityOptions& options) {
  CheckArguments(contacts, torque_scale_m, options);
  for (const Contact& c : contacts) CheckContact(c);
  if (options.model == ContactModel::kSoft && contacts.size() == 2 && !options.volume && !options.use_qhull &&
      options.friction > 0 && contacts[0].patch_radius_m > 0 && contacts[1].patch_radius_m > 0) {
    if (const auto eps = TwoSoftContactsEpsilon(contacts, center, torque_scale_m, options)) {
      GraspQuality q;
      q.rank = 6;
      if (*eps > 0) {
        q.epsilon = *eps;
        q.force_closed = true;
      }
      return q;
    }
  }
  const Eigen::MatrixXd wrenches = PrimitiveWrenches(contacts, center, torque_scale_m, options);
  GraspQuality q;
  // A wrench set of rank < 6 spans a flat hull: the origin cannot be interior, ε = 0. Checking
  // the rank first also keeps Qhull away from its "initial simplex is flat" error.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(wrenches);
  svd.setThreshold(1e-9);
  q.rank = static_cast<int>(svd.rank());
  if (q.rank < 6) return q;

  const internal::HullSummary hull = internal::ComputeHull(wrenches, options.volume);
  if (!hull.status.ok()) {
    q.status = hull.status;
    return q;
  }
  q.volume = hull.volume;
  if (hull.min_inner_distance > 0) {
    q.epsilon = hull.min_inner_distance;
    q.force_closed = true;
  }
  return q;
}

std::vector<double> MinFrictionLadder() {
  std::vector<double> ladder;
  for (int i = 2; i <= 12; ++i) ladder.push_back(0.1 * i);
  return ladder;
}

double MinForceClosureFriction(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                               double torque_scale_m, const QualityOptions& options) {
  QualityOptions o = options;
  o.volume = false;
  for (double mu : MinFrictionLadder()) {
    o.friction = mu;
    if (FerrariCannyL1(contacts, center, torque_scale_m, o).force_closed) return mu;
  }
  return -1.0;
}

}  // namespace s2g::grasp
