#include "s2g/eval/primitive_errors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "s2g/core/status.h"

namespace s2g::eval {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kOrthonormalTolerance = 1e-6;

std::string Str(const Eigen::MatrixXd& m) {
  std::ostringstream s;
  s << m.format(
      Eigen::IOFormat(Eigen::StreamPrecision, Eigen::DontAlignCols, ", ", "; ", "", "", "[", "]"));
  return s.str();
}

Eigen::Vector3d UnitAxis(const Eigen::Vector3d& axis, const char* what) {
  const double n = axis.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw core::Error(std::string(what) + " axis " + Str(axis.transpose()) +
                      " is zero or not finite");
  }
  return axis / n;
}

void CheckBox(const core::Box& box, const char* what) {
  const double err = (box.rotation.transpose() * box.rotation - Eigen::Matrix3d::Identity()).norm();
  if (!(err <= kOrthonormalTolerance)) {
    throw core::Error(std::string("CompareBoxes: ") + what + " rotation " + Str(box.rotation) +
                      " is not orthonormal (|R^T R - I| = " + std::to_string(err) + ")");
  }
  if (!box.size.allFinite() || !box.center.allFinite()) {
    throw core::Error(std::string("CompareBoxes: ") + what + " box has a non-finite size " +
                      Str(box.size.transpose()) + " or centre " + Str(box.center.transpose()));
  }
}

// Rotation angle of a proper rotation matrix, robust near 0 and 180 degrees.
double RotationAngleDeg(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle() * kRadToDeg;
}

}  // namespace

CylinderError CompareCylinders(const core::Cylinder& model, const core::Cylinder& gt) {
  const Eigen::Vector3d a = UnitAxis(model.axis, "CompareCylinders: model");
  const Eigen::Vector3d b = UnitAxis(gt.axis, "CompareCylinders: ground-truth");
  CylinderError e;
  e.radius_m = model.radius - gt.radius;
  e.height_m = model.height - gt.height;
  // atan2 of |a x b| and |a . b| is accurate at small angles, where acos is not.
  e.axis_angle_deg = std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * kRadToDeg;
  e.center_m = (model.center - gt.center).norm();
  return e;
}

BoxError CompareBoxes(const core::Box& model, const core::Box& gt) {
  CheckBox(model, "model");
  CheckBox(gt, "ground-truth");
  static constexpr std::array<std::array<int, 3>, 6> kPermutations = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  BoxError best;
  best.rotation_deg = std::numeric_limits<double>::infinity();
  best.max_abs_size_m = std::numeric_limits<double>::infinity();
  for (const auto& perm : kPermutations) {
    for (int signs = 0; signs < 8; ++signs) {
      // Relabelled model frame: gt axis j is matched with ±(model axis perm[j]).
      Eigen::Matrix3d relabelled;
      Eigen::Vector3d size;
      for (int j = 0; j < 3; ++j) {
        const double sign = (signs >> j) & 1 ? -1.0 : 1.0;
        relabelled.col(j) = sign * model.rotation.col(perm[static_cast<std::size_t>(j)]);
        size[j] = model.size[perm[static_cast<std::size_t>(j)]];
      }
      const Eigen::Matrix3d relative = gt.rotation.transpose() * relabelled;
      if (relative.determinant() < 0.0) continue;  // a reflection, not a rotation
      const double angle = RotationAngleDeg(relative);
      const Eigen::Vector3d size_error = size - gt.size;
      const double max_abs = size_error.cwiseAbs().maxCoeff();
      // Smallest angle first; among (numerically) equal angles, e.g. exactly 45 degrees, the
      // labelling with the smaller size error.
      constexpr double kAngleTieDeg = 1e-9;
      if (angle < best.rotation_deg - kAngleTieDeg ||
          (angle <= best.rotation_deg + kAngleTieDeg && max_abs < best.max_abs_size_m)) {
        best.rotation_deg = angle;
        best.size_m = size_error;
        best.max_abs_size_m = max_abs;
      }
    }
  }
  best.center_m = (model.center - gt.center).norm();
  return best;
}

SphereError CompareSpheres(const core::Sphere& model, const core::Sphere& gt) {
  SphereError e;
  e.radius_m = model.radius - gt.radius;
  e.center_m = (model.center - gt.center).norm();
  return e;
}

double OuterRadiusAt(const core::Rotational& shape, double h) {
  const auto& p = shape.profile;
  double r = 0.0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const Eigen::Vector2d a = p[i], b = p[i + 1];
    if (h < std::min(a.y(), b.y()) || h > std::max(a.y(), b.y())) continue;
    if (a.y() == b.y()) {
      r = std::max({r, a.x(), b.x()});
    } else {
      r = std::max(r, a.x() + (b.x() - a.x()) * (h - a.y()) / (b.y() - a.y()));
    }
  }
  return r;
}

core::Rotational AsRotational(const core::Cylinder& c) {
  core::Rotational r;
  r.axis = c.axis.normalized();
  r.base = c.center - 0.5 * c.height * r.axis;
  r.profile = {{c.radius, 0.0}, {c.radius, c.height}};
  return r;
}

ProfileError CompareProfiles(const core::Rotational& model, const core::Rotational& gt) {
  if (model.profile.empty() || gt.profile.empty()) throw core::Error("CompareProfiles: empty profile");
  constexpr int kProfileHeights = 50;
  double top = 0.0;
  for (const auto& q : gt.profile) top = std::max(top, q.y());
  ProfileError e;
  double ss = 0.0;
  for (int k = 0; k < kProfileHeights; ++k) {
    const double h = top * (k + 0.5) / kProfileHeights;
    const double d = OuterRadiusAt(model, h) - OuterRadiusAt(gt, h);
    ss += d * d;
    e.max_m = std::max(e.max_m, std::abs(d));
  }
  e.rms_m = std::sqrt(ss / kProfileHeights);
  const Eigen::Vector3d ua = UnitAxis(model.axis, "CompareProfiles: model"), ub = UnitAxis(gt.axis, "CompareProfiles: ground-truth");
  e.axis_angle_deg = std::acos(std::clamp(std::abs(ua.dot(ub)), 0.0, 1.0)) * 180.0 / M_PI;
  const Eigen::Vector3d mid = gt.base + 0.5 * top * ub, d = mid - model.base;
  e.axis_offset_m = (d - d.dot(ua) * ua).norm();
  return e;
}

}  // namespace s2g::eval
