// Terrains (`shape: terrain`): a seeded rough surface as a height field, closed into a solid.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/scenes/scene.h"

namespace s2g::scenes {

int TerrainGridPoints(double extent_m, double grain_m) {
  constexpr double kRounding = 1e-9;  // so that an extent of a whole number of cells is not one more
  return std::max(2, static_cast<int>(std::ceil(extent_m * kTerrainSamplesPerGrain / grain_m - kRounding)) + 1);
}

namespace {
// A normalized Gaussian kernel of `sigma` cells, 3 sigma on either side.
std::vector<double> GaussianKernel(double sigma) {
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> k(static_cast<std::size_t>(2 * r + 1));
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[static_cast<std::size_t>(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& v : k) v /= sum;
  return k;
}
}  // namespace

HeightField TerrainHeights(const ObjectSpec& o) {
  if (o.shape != Shape::kTerrain || !(o.size.x() > 0 && o.size.y() > 0 && o.amplitude > 0 && o.grain > 0))
    throw core::Error("TerrainHeights: '" + o.name + "' is not a terrain with positive size, amplitude and grain");
  const int nx = TerrainGridPoints(o.size.x(), o.grain), ny = TerrainGridPoints(o.size.y(), o.grain);
  HeightField h;
  h.dx = o.size.x() / (nx - 1);
  h.dy = o.size.y() / (ny - 1);
  h.x0 = -0.5 * o.size.x();
  h.y0 = -0.5 * o.size.y();
  // White noise filtered by a Gaussian of sigma = grain / 2 has the correlation exp(-r^2 / grain^2):
  // 1/e at r = grain. The noise extends past the grid by the kernel's reach, so the edges are as
  // rough as the middle.
  const std::vector<double> kx = GaussianKernel(0.5 * o.grain / h.dx), ky = GaussianKernel(0.5 * o.grain / h.dy);
  const int rx = static_cast<int>(kx.size() / 2), ry = static_cast<int>(ky.size() / 2);
  core::Rng rng(o.seed);
  Eigen::MatrixXd white(nx + 2 * rx, ny + 2 * ry);
  for (Eigen::Index j = 0; j < white.cols(); ++j)
    for (Eigen::Index i = 0; i < white.rows(); ++i) white(i, j) = rng.Normal();
  Eigen::MatrixXd along_x = Eigen::MatrixXd::Zero(nx, white.cols());
  for (Eigen::Index j = 0; j < white.cols(); ++j)
    for (int i = 0; i < nx; ++i)
      for (int k = 0; k <= 2 * rx; ++k) along_x(i, j) += kx[static_cast<std::size_t>(k)] * white(i + k, j);
  h.z = Eigen::MatrixXd::Zero(nx, ny);
  for (int j = 0; j < ny; ++j)
    for (int k = 0; k <= 2 * ry; ++k) h.z.col(j) += ky[static_cast<std::size_t>(k)] * along_x.col(j + k);
  // Mean 0 and RMS `amplitude` over the footprint of the surface itself (the triangles of
  // TerrainMesh, all of the same footprint): over a triangle of linear z, the mean of z is
  // (z1 + z2 + z3) / 3 and that of z^2 is (z1^2 + z2^2 + z3^2 + z1 z2 + z2 z3 + z3 z1) / 6.
  auto footprint_mean = [&](auto&& f) {
    double sum = 0;
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const double z00 = h.z(i, j), z10 = h.z(i + 1, j), z01 = h.z(i, j + 1), z11 = h.z(i + 1, j + 1);
        sum += f(z00, z10, z11) + f(z00, z11, z01);
      }
    return sum / (2.0 * (nx - 1) * (ny - 1));
  };
  h.z.array() -= footprint_mean([](double a, double b, double c) { return (a + b + c) / 3; });
  const double mean_square =
      footprint_mean([](double a, double b, double c) { return (a * a + b * b + c * c + a * b + b * c + c * a) / 6; });
  h.z *= o.amplitude / std::sqrt(mean_square);
  return h;
}

double HeightField::At(double x, double y) const {
  const double fx = (x - x0) / dx, fy = (y - y0) / dy;
  constexpr double kEdge = 1e-9;  // cells of slack for points on the edge, rounded
  const auto nx = z.rows(), ny = z.cols();
  if (!(fx >= -kEdge && fy >= -kEdge && fx <= nx - 1 + kEdge && fy <= ny - 1 + kEdge))
    throw core::Error("HeightField::At: (" + std::to_string(x) + ", " + std::to_string(y) + ") lies outside the terrain");
  const auto i = std::clamp<Eigen::Index>(static_cast<Eigen::Index>(std::floor(fx)), 0, nx - 2);
  const auto j = std::clamp<Eigen::Index>(static_cast<Eigen::Index>(std::floor(fy)), 0, ny - 2);
  const double u = fx - static_cast<double>(i), v = fy - static_cast<double>(j);
  const double z00 = z(i, j), z10 = z(i + 1, j), z01 = z(i, j + 1), z11 = z(i + 1, j + 1);
  // Each cell is split along its diagonal (i, j)-(i+1, j+1), as TerrainMesh triangulates it.
  return u >= v ? z00 + u * (z10 - z00) + v * (z11 - z10) : z00 + v * (z01 - z00) + u * (z11 - z01);
}

core::TriangleMesh TerrainMesh(const HeightField& h) {
  const int nx = static_cast<int>(h.z.rows()), ny = static_cast<int>(h.z.cols());
  auto top = [&](int i, int j) { return i + j * nx; };
  // The edge of the grid, counter-clockwise seen from above.
  std::vector<int> rim;
  for (int i = 0; i < nx - 1; ++i) rim.push_back(top(i, 0));
  for (int j = 0; j < ny - 1; ++j) rim.push_back(top(nx - 1, j));
  for (int i = nx - 1; i > 0; --i) rim.push_back(top(i, ny - 1));
  for (int j = ny - 1; j > 0; --j) rim.push_back(top(0, j));
  const int n_rim = static_cast<int>(rim.size()), n_top = nx * ny;
  const double z_bottom = h.z.minCoeff() - kTerrainDepthM;
  core::TriangleMesh m;
  m.vertices.resize(3, n_top + n_rim + 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) m.vertices.col(top(i, j)) = Eigen::Vector3d(h.x0 + i * h.dx, h.y0 + j * h.dy, h.z(i, j));
  for (int k = 0; k < n_rim; ++k) {
    m.vertices.col(n_top + k) = m.vertices.col(rim[static_cast<std::size_t>(k)]);
    m.vertices(2, n_top + k) = z_bottom;
  }
  const int centre = n_top + n_rim;
  m.vertices.col(centre) = Eigen::Vector3d(h.x0 + 0.5 * (nx - 1) * h.dx, h.y0 + 0.5 * (ny - 1) * h.dy, z_bottom);
  std::vector<Eigen::Vector3i> f;
  f.reserve(static_cast<std::size_t>(2 * (nx - 1) * (ny - 1) + 3 * n_rim));
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      f.emplace_back(top(i, j), top(i + 1, j), top(i + 1, j + 1));
      f.emplace_back(top(i, j), top(i + 1, j + 1), top(i, j + 1));
    }
  for (int k = 0; k < n_rim; ++k) {
    const int k1 = (k + 1) % n_rim, a = rim[static_cast<std::size_t>(k)], b = rim[static_cast<std::size_t>(k1)];
    f.emplace_back(b, a, n_top + k);  // skirt, facing out
    f.emplace_back(b, n_top + k, n_top + k1);
    f.emplace_back(centre, n_top + k1, n_top + k);  // bottom, facing down
  }
  m.faces.resize(3, static_cast<Eigen::Index>(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) m.faces.col(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

}  // namespace s2g::scenes
