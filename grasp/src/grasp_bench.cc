#include "s2g/grasp/grasp_bench.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "s2g/grasp/planner.h"
#include "s2g/grasp/robust.h"
#include "s2g/grasp/trial.h"

namespace s2g::grasp {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

constexpr int kBestGraspsTried = 8;  // the trials cycle over the plan's best grasps

}  // namespace

core::Status GraspBenchOptions::Validate() const {
  std::ostringstream err;
  if (contact_pairs < 1) err << "contact_pairs must be >= 1; ";
  if (qhull_pairs < 1) err << "qhull_pairs must be >= 1; ";
  if (!(min_seconds > 0)) err << "min_seconds must be > 0; ";
  if (trials < 1) err << "trials must be >= 1; ";
  if (threads < 0) err << "threads must be >= 0; ";
  if (!(object_mass_kg > 0)) err << "object_mass_kg must be > 0; ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("GraspBenchOptions: " + s);
}

std::string GraspBenchResult::Line() const {
  std::ostringstream o;
  o << "object=" << object << " pairs=" << pairs << " eps_evals_per_s_per_core=" << std::lround(eps_evals_per_s)
    << " qhull_eps_evals_per_s_per_core=" << std::lround(qhull_eps_evals_per_s)
    << " ratio=" << std::lround(eps_evals_per_s / qhull_eps_evals_per_s) << " max_eps_difference=" << max_abs_difference
    << " trials_per_s=" << trials_per_s << " threads=" << threads << " held=" << held << "/" << trials;
  return o.str();
}

GraspBenchResult BenchGrasp(const std::string& mesh_file, const GraspBenchOptions& options) {
  if (auto st = options.Validate(); !st.ok()) throw core::Error(st.message());
  GraspBenchResult result;
  core::TriangleMesh mesh;
  if (mesh_file.empty()) {
    core::Cylinder can;  // the YCB tomato soup can's size
    can.radius = 0.033;
    can.height = 0.102;
    mesh = core::MakeCylinderMesh(can, 64);
    result.object = "cylinder_r33mm_h102mm";
  } else {
    auto read = core::ReadMesh(mesh_file);
    if (!read.ok()) throw core::Error(read.status().message());
    mesh = read.value();
    result.object = mesh_file;
  }
  // Stand it on the table z = 0, centred on the z axis.
  const Eigen::Vector3d lo = mesh.vertices.rowwise().minCoeff(), hi = mesh.vertices.rowwise().maxCoeff();
  mesh.vertices.colwise() -= Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  const core::Plane table{Eigen::Vector3d::UnitZ(), 0.0};
  const core::MassProperties mass = core::ComputeMassProperties(mesh);
  const core::AabbTree tree(mesh);
  const GripperModel panda = GripperModel::Panda();
  const GraspPlanOptions plan_options;

  // Two-contact grasps: the jaws closed on the object from random horizontal-ish axes through
  // points near its centroid.
  core::Rng rng(options.seed);
  std::vector<std::vector<Contact>> pairs;
  for (int k = 0; k < 20 * options.contact_pairs && static_cast<int>(pairs.size()) < options.contact_pairs; ++k) {
    const double phi = 2 * M_PI * rng.Uniform(), tilt = 0.3 * (rng.Uniform() - 0.5);
    const Eigen::Vector3d x(std::cos(phi) * std::cos(tilt), std::sin(phi) * std::cos(tilt), std::sin(tilt));
    core::Pose X = core::Pose::Identity();
    X.linear().col(0) = x;
    X.linear().col(1) = core::AnyOrthogonal(x);
    X.linear().col(2) = x.cross(X.linear().col(1));
    const double dz = rng.Normal(), dy = rng.Normal(), dx = rng.Normal();  // z first: GCC's order as arguments
    X.translation() = mass.centroid + 0.01 * Eigen::Vector3d(dx, dy, dz);
    if (const auto c = CloseJaws(tree, X, panda.max_opening_m, plan_options.pad_contact_radius_m))
      pairs.push_back({(*c)[0], (*c)[1]});
  }
  if (pairs.empty()) throw core::Error("BenchGrasp: the jaws found no contacts on " + result.object);
  result.pairs = static_cast<int>(pairs.size());
  QualityOptions fast;
  fast.friction = plan_options.friction;
  QualityOptions hull = fast;
  hull.use_qhull = true;
  const int qhull_pairs = std::min(options.qhull_pairs, result.pairs);
  std::vector<double> fast_eps(pairs.size());
  long evals = 0;
  const auto t0 = Clock::now();
  do {
    for (std::size_t i = 0; i < pairs.size(); ++i)
      fast_eps[i] = FerrariCannyL1(pairs[i], mass.centroid, mass.max_radius, fast).epsilon;
    evals += result.pairs;
  } while (Seconds(t0) < options.min_seconds);
  result.eps_evals_per_s = evals / Seconds(t0);
  const auto t1 = Clock::now();
  for (int i = 0; i < qhull_pairs; ++i) {
    const double e = FerrariCannyL1(pairs[static_cast<std::size_t>(i)], mass.centroid, mass.max_radius, hull).epsilon;
    result.max_abs_difference = std::max(result.max_abs_difference, std::abs(e - fast_eps[static_cast<std::size_t>(i)]));
  }
  result.qhull_eps_evals_per_s = qhull_pairs / Seconds(t1);

  // Trials of the best planned grasps, in parallel.
  core::Rng plan_rng(options.seed);
  const GraspPlan plan = PlanGrasps(mesh, table, panda, plan_options, plan_rng);
  if (plan.force_closed == 0) throw core::Error("BenchGrasp: no grasp planned on " + result.object + ": " + plan.status.message());
  const int best = std::min(plan.force_closed, kBestGraspsTried);
  std::vector<char> held(static_cast<std::size_t>(options.trials), 0);
  std::unique_ptr<tbb::global_control> limit;
  if (options.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, options.threads);
  result.threads = static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  const TrialOptions trial;
  std::vector<Grasp> grasps;
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < options.trials; ++i) {
    grasps.push_back(plan.grasps[static_cast<std::size_t>(i % best)]);
    seeds.push_back(options.seed + static_cast<std::uint64_t>(i));
  }
  // As the experiment runs them: one scene prepared once, its trials in parallel.
  const auto t2 = Clock::now();
  const std::vector<TrialResult> results =
      RunGraspTrials(SingleObjectScene(mesh, options.object_mass_kg, table), panda, grasps, trial, seeds, options.threads);
  result.trials_per_s = options.trials / Seconds(t2);
  for (std::size_t i = 0; i < results.size(); ++i) held[i] = results[i].success;
  result.trials = options.trials;
  result.held = static_cast<int>(std::count(held.begin(), held.end(), 1));
  return result;
}

}  // namespace s2g::grasp
