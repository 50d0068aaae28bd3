#include "visible_fraction.h"

#include <vector>

#include "point_grid.h"
#include "s2g/core/rng.h"

namespace s2g::modeling::internal {

double VisibleFraction(const core::TriangleMesh& mesh, const Eigen::Matrix3Xd& observed, double radius, std::uint64_t seed) {
  if (mesh.empty() || observed.cols() == 0) return 0.0;
  std::vector<int> all(static_cast<std::size_t>(observed.cols()));
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const PointGrid grid(observed, all, radius);
  core::Rng rng(seed, 0x5EE);
  const Eigen::Matrix3Xd s = core::SampleSurface(mesh, 2000, rng);
  int seen = 0;
  for (Eigen::Index i = 0; i < s.cols(); ++i) {
    bool near = false;
    grid.ForCube(grid.Key(s.col(i)), 1, [&](int c) {
      for (int m : grid.members[static_cast<std::size_t>(c)])
        near = near || (observed.col(m) - s.col(i)).squaredNorm() < radius * radius;
    });
    seen += near;
  }
  return static_cast<double>(seen) / static_cast<double>(s.cols());
}

}  // namespace s2g::modeling::internal
