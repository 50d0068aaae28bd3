#include "mass_properties.h"

#include <string>

#include "s2g/core/status.h"

namespace s2g::grasp::internal {

MassProperties ComputeMassProperties(const core::TriangleMesh& mesh) {
  MassProperties mp;
  // Sum over the tetrahedra (0, a, b, c); translate first to a vertex-mean origin for accuracy.
  Eigen::Vector3d origin = mesh.vertices.rowwise().mean();
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // ∫ x xᵀ dV about `origin`
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)) - origin;
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f)) - origin;
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f)) - origin;
    const double det = a.dot(b.cross(c));
    volume += det / 6.0;
    first += det / 24.0 * (a + b + c);
    const Eigen::Vector3d s = a + b + c;
    second += det / 120.0 * (s * s.transpose() + a * a.transpose() + b * b.transpose() +
                             c * c.transpose());
  }
  if (!(volume > 0))
    throw core::Error("mesh volume is not positive (" + std::to_string(volume) +
                      "): need a closed, outward-oriented mesh");
  const Eigen::Vector3d com_local = first / volume;
  const Eigen::Matrix3d c_com = second - volume * com_local * com_local.transpose();
  mp.volume = volume;
  mp.centroid = origin + com_local;
  mp.inertia_per_density = c_com.trace() * Eigen::Matrix3d::Identity() - c_com;
  mp.max_radius = (mesh.vertices.colwise() - mp.centroid).colwise().norm().maxCoeff();
  return mp;
}

}  // namespace s2g::grasp::internal
