#pragma once
// Levenberg-Marquardt with a forward-difference Jacobian (internal to modeling): the surface-of-revolution
// axis (the single-view modeling paper, equation (4)) uses it; the cylinder refinement (fitting.cc) has
// its Jacobian in closed form and the same settings.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>

namespace s2g::modeling::internal {

/// Minimises |r(x)|^2 from x over P parameters. `residuals(x, r)` fills r (any length, the same on
/// every call). Stops after `iterations` steps, when ten damping increases find no descent, or when a
/// step gains less than 1e-14 of the cost.
template <int P, class Residuals>
Eigen::Matrix<double, P, 1> MinimizeLevenbergMarquardt(Residuals&& residuals, Eigen::Matrix<double, P, 1> x,
                                                       int iterations) {
  using Vec = Eigen::Matrix<double, P, 1>;
  using Mat = Eigen::Matrix<double, P, P>;
  Eigen::VectorXd r, r_new;
  residuals(x, r);
  double cost = r.squaredNorm(), lambda = 1e-3;
  Eigen::MatrixXd J(r.size(), P);
  constexpr double kStep = 1e-7;
  for (int it = 0; it < iterations; ++it) {
    for (int k = 0; k < P; ++k) {
      Vec xk = x;
      xk[k] += kStep;
      residuals(xk, r_new);
      J.col(k) = (r_new - r) / kStep;
    }
    const Mat JtJ = J.transpose() * J;
    const Vec g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Mat A = JtJ;
      A.diagonal() *= 1.0 + lambda;
      const Vec cand = x + A.ldlt().solve(-g);
      residuals(cand, r_new);
      if (r_new.squaredNorm() < cost) {
        const double old = cost;
        x = cand;
        r = r_new;
        cost = r.squaredNorm();
        lambda = std::max(1e-9, lambda / 10);
        improved = true;
        if (old - cost < 1e-14 * std::max(1.0, old)) return x;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return x;
}

}  // namespace s2g::modeling::internal
