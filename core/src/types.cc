#include "s2g/core/types.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <utility>

#include "s2g/core/status.h"

namespace s2g::core {

PointCloud PointCloud::Unorganized(std::size_t n) {
  PointCloud c;
  c.xyz.resize(3, static_cast<Eigen::Index>(n));
  c.width = static_cast<int>(n);
  c.height = 1;
  return c;
}

void PointCloud::CheckConsistent() const {
  const std::size_t n = size();
  if (static_cast<std::size_t>(width) * static_cast<std::size_t>(height) != n)
    throw Error("PointCloud: width " + std::to_string(width) + " x height " + std::to_string(height) +
                " != " + std::to_string(n) + " points");
  if (!label.empty() && label.size() != n)
    throw Error("PointCloud: " + std::to_string(label.size()) + " labels for " + std::to_string(n) + " points");
  if (!view.empty() && view.size() != n)
    throw Error("PointCloud: " + std::to_string(view.size()) + " view indices for " + std::to_string(n) + " points");
  if (!part.empty() && part.size() != n)
    throw Error("PointCloud: " + std::to_string(part.size()) + " part indices for " + std::to_string(n) + " points");
  if (normals.cols() != 0 && static_cast<std::size_t>(normals.cols()) != n)
    throw Error("PointCloud: " + std::to_string(normals.cols()) + " normals for " + std::to_string(n) + " points");
}

PointCloud PointCloud::Select(const std::vector<int>& indices) const {
  CheckConsistent();
  PointCloud out = Unorganized(indices.size());
  out.X_WS = X_WS;
  if (has_labels()) out.label.resize(indices.size());
  if (view.size() == size()) out.view.resize(indices.size());
  if (part.size() == size()) out.part.resize(indices.size());
  if (has_normals()) out.normals.resize(3, static_cast<Eigen::Index>(indices.size()));
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    if (i < 0 || static_cast<std::size_t>(i) >= size()) throw Error("PointCloud::Select: index " + std::to_string(i) + " out of range");
    out.xyz.col(static_cast<Eigen::Index>(k)) = xyz.col(i);
    if (!out.label.empty()) out.label[k] = label[static_cast<std::size_t>(i)];
    if (!out.view.empty()) out.view[k] = view[static_cast<std::size_t>(i)];
    if (!out.part.empty()) out.part[k] = part[static_cast<std::size_t>(i)];
    if (out.normals.cols() > 0) out.normals.col(static_cast<Eigen::Index>(k)) = normals.col(i);
  }
  return out;
}

void TriangleMesh::CheckConsistent() const {
  if (faces.size() == 0) return;
  if (faces.minCoeff() < 0 || faces.maxCoeff() >= vertices.cols())
    throw Error("TriangleMesh: face index out of range [0, " + std::to_string(vertices.cols()) + ")");
}

double TriangleMesh::SurfaceArea() const {
  double area = 0.0;
  for (Eigen::Index f = 0; f < faces.cols(); ++f) {
    const Eigen::Vector3d a = vertices.col(faces(0, f)), b = vertices.col(faces(1, f)), c = vertices.col(faces(2, f));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

double TriangleMesh::Volume() const {
  double v = 0.0;
  for (Eigen::Index f = 0; f < faces.cols(); ++f) {
    const Eigen::Vector3d a = vertices.col(faces(0, f)), b = vertices.col(faces(1, f)), c = vertices.col(faces(2, f));
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;
  for (Eigen::Index i = 0; i < vertices.cols(); ++i) box.extend(vertices.col(i));
  return box;
}

TriangleMesh TriangleMesh::Transformed(const Pose& X) const {
  TriangleMesh out = *this;
  out.vertices = (X.linear() * vertices).colwise() + X.translation();
  return out;
}

void TriangleMesh::Append(const TriangleMesh& other) {
  const Eigen::Index nv = vertices.cols(), nf = faces.cols();
  vertices.conservativeResize(3, nv + other.vertices.cols());
  vertices.rightCols(other.vertices.cols()) = other.vertices;
  faces.conservativeResize(3, nf + other.faces.cols());
  faces.rightCols(other.faces.cols()) = other.faces.array() + static_cast<int>(nv);
}

bool TriangleMesh::IsWatertight() const {
  if (faces.cols() == 0) return false;
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < faces.cols(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{faces(k, f), faces((k + 1) % 3, f)}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    auto it = directed.find({edge.second, edge.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

Pose LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = target - eye;
  if (!(forward.norm() > 0.0)) throw Error("LookAt: eye and target coincide");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d right = z.cross(up);
  if (!(right.norm() > 1e-9 * std::max(1.0, up.norm())))
    throw Error("LookAt: up (" + std::to_string(up.x()) + ", " + std::to_string(up.y()) + ", " +
                std::to_string(up.z()) + ") is zero or parallel to the viewing direction");
  const Eigen::Vector3d x = right.normalized();
  Pose X = Pose::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);  // image down
  X.linear().col(2) = z;
  X.translation() = eye;
  return X;
}

Eigen::Vector3d AnyOrthogonal(const Eigen::Vector3d& v) {
  const Eigen::Vector3d helper =
      std::abs(v.x()) < 0.9 * v.norm() ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return v.cross(helper).normalized();
}

bool IsRotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < kRotationTolerance &&
         std::abs(R.determinant() - 1.0) < kRotationTolerance;
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  if (!IsRotation(R)) {
    std::ostringstream m;
    m << "RpyFromRotation: not a rotation matrix:\n" << R;
    throw Error(m.str());
  }
  // R(1,0) = cos(pitch) sin(yaw), R(0,0) = cos(pitch) cos(yaw). Then M = Rz(-yaw) R = Ry(pitch) Rx(roll)
  // = [[cp, sp sr, sp cr], [0, cr, -sr], [-sp, cp sr, cp cr]]: roll from its second row and pitch from
  // its first column, which stay exact near the gimbal lock where yaw itself is poorly defined (roll
  // then absorbs yaw's error; at the lock, where R(1,0) = R(0,0) = 0, yaw is 0).
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const Eigen::Matrix3d M = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
  return {std::atan2(-M(1, 2), M(1, 1)), std::atan2(-M(2, 0), M(0, 0)), yaw};
}

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace s2g::core
