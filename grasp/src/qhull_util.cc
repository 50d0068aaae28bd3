#include "qhull_util.h"

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace s2g::grasp::internal {

HullSummary ComputeHull(const Eigen::MatrixXd& points) {
  HullSummary out;
  const int dim = static_cast<int>(points.rows());
  const int n = static_cast<int>(points.cols());
  if (dim < 2 || n < dim + 1) {
    out.status = core::Status::Fail("ComputeHull: need at least dim + 1 points");
    return out;
  }
  std::vector<coordT> coords(points.data(), points.data() + points.size());  // column-major = per point
  // Capture Qhull's messages instead of printing them (open_memstream is POSIX).
  char* err_buf = nullptr;
  std::size_t err_len = 0;
  FILE* err_file = open_memstream(&err_buf, &err_len);

  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, err_file);
  // Qt: triangulated output; FA: compute the total volume.
  char flags[] = "qhull Qt FA";
  const int exit_code = qh_new_qhull(qh, dim, n, coords.data(), False, flags, nullptr, err_file);
  if (exit_code == 0) {
    double min_dist = std::numeric_limits<double>::infinity();
    facetT* facet;
    FORALLfacets {
      min_dist = std::min(min_dist, -facet->offset);
      ++out.num_facets;
    }
    out.min_inner_distance = min_dist;
    out.volume = qh->totvol;
  }
  qh_freeqhull(qh, !qh_ALL);
  int cur_long = 0, tot_long = 0;
  qh_memfreeshort(qh, &cur_long, &tot_long);
  if (err_file) std::fclose(err_file);
  std::string message = err_buf ? std::string(err_buf, err_len) : std::string();
  std::free(err_buf);
  if (exit_code != 0) {
    out.status = core::Status::Fail("Qhull failed (exit code " + std::to_string(exit_code) +
                                    "): " + message.substr(0, 400));
  }
  return out;
}

}  // namespace s2g::grasp::internal
