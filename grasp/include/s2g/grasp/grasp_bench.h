#pragma once
/// The grasp benchmark (`s2g bench grasp`, issue 8 "Speed"):
/// - ε evaluations per second on one core for two-contact soft grasps (the closed form over facet
///   pairs, quality.cc), beside the 6-D Qhull hull on the same contacts (the peer: Dex-Net and
///   GraspIt compute ε from such a hull);
/// - Bullet trials per second, in parallel (one world per trial, TBB), of the best planned grasps.
/// The object is a YCB mesh when one is given (it stands on a table at z = 0), else a can-sized
/// cylinder. Speed is measured here, never in tests.
#include <cstdint>
#include <string>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::grasp {

struct GraspBenchOptions {
  int contact_pairs = 1000;     ///< two-contact grasps the ε rates are measured on
  int qhull_pairs = 100;        ///< of them, the ones Qhull is timed on (it is ~700x slower)
  double min_seconds = 1.0;     ///< the fast path repeats the pairs for at least this long
  int trials = 40;              ///< Bullet trials
  int threads = 0;              ///< TBB threads for the trials (0 = all cores)
  double object_mass_kg = 0.35; ///< the YCB tomato soup can weighs 349 g
  std::uint64_t seed = 1;
  core::Status Validate() const;
};

struct GraspBenchResult {
  std::string object;           ///< mesh file, or "cylinder r 33 mm h 102 mm"
  int pairs = 0;                ///< contact pairs found by closing the jaws
  double eps_evals_per_s = 0.0;         ///< closed form, one thread
  double qhull_eps_evals_per_s = 0.0;   ///< Qhull hull, one thread
  double max_abs_difference = 0.0;      ///< largest |ε closed form - ε Qhull| on the Qhull pairs
  int trials = 0, held = 0, threads = 0;
  double trials_per_s = 0.0;
  /// `eps_evals_per_s_per_core=<x> trials_per_s=<y>` and the peer's figures.
  std::string Line() const;
};

/// Runs the benchmark on `mesh_file` (empty: the built-in cylinder). Throws core::Error on invalid
/// options or an unreadable mesh.
GraspBenchResult BenchGrasp(const std::string& mesh_file, const GraspBenchOptions& options);

}  // namespace s2g::grasp
