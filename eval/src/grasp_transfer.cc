#include "s2g/eval/grasp_transfer.h"

#include <cmath>
#include <map>
#include <sstream>

#include "s2g/eval/experiment.h"
#include "s2g/grasp/convex_hull.h"
#include "s2g/grasp/planner.h"
#include "s2g/grasp/trial.h"

namespace s2g::eval {
namespace {

const char* const kPlanners[] = {"gt", "model", "partial", "hull"};


}  // namespace

std::pair<double, double> WilsonInterval(int successes, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

core::TriangleMesh TriangulateAsSeen(const core::PointCloud& scan, std::uint32_t label, double max_edge_m) {
  core::TriangleMesh mesh;
  if (!scan.organized() || !scan.has_labels()) return mesh;
  const int w = scan.width, h = scan.height;
  std::vector<int> vertex(static_cast<std::size_t>(w) * h, -1);
  std::vector<Eigen::Vector3d> points;
  auto at = [&](int r, int c) -> int {
    const std::size_t i = static_cast<std::size_t>(r) * w + c;
    if (scan.label[i] != label || !scan.valid(i)) return -1;
    if (vertex[i] < 0) {
      vertex[i] = static_cast<int>(points.size());
      points.push_back(scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>());
    }
    return vertex[i];
  };
  const Eigen::Vector3d eye = scan.X_WS.translation();
  std::vector<Eigen::Vector3i> faces;
  auto add = [&](int a, int b, int c) {
    if (a < 0 || b < 0 || c < 0) return;
    const Eigen::Vector3d &pa = points[a], &pb = points[b], &pc = points[c];
    if ((pa - pb).norm() > max_edge_m || (pb - pc).norm() > max_edge_m || (pc - pa).norm() > max_edge_m) return;
    // Counter-clockwise seen from the sensor: the outward normal faces it.
    if ((pb - pa).cross(pc - pa).dot(eye - pa) < 0) std::swap(b, c);
    faces.emplace_back(a, b, c);
  };
  for (int r = 0; r + 1 < h; ++r)
    for (int c = 0; c + 1 < w; ++c) {
      const int a = at(r, c), b = at(r, c + 1), d = at(r + 1, c), e = at(r + 1, c + 1);
      add(a, b, d);
      add(b, e, d);
    }
  // Keep only the vertices some face uses.
  std::vector<int> used(points.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (auto& f : faces)
    for (int k = 0; k < 3; ++k) {
      if (used[static_cast<std::size_t>(f[k])] < 0) {
        used[static_cast<std::size_t>(f[k])] = static_cast<int>(kept.size());
        kept.push_back(points[static_cast<std::size_t>(f[k])]);
      }
      f[k] = used[static_cast<std::size_t>(f[k])];
    }
  mesh.vertices.resize(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) mesh.vertices.col(static_cast<Eigen::Index>(i)) = kept[i];
  mesh.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t f = 0; f < faces.size(); ++f) mesh.faces.col(static_cast<Eigen::Index>(f)) = faces[f];
  return mesh;
}

core::Status GraspTransferOptions::Validate() const {
  std::ostringstream err;
  if (seeds < 1) err << "seeds must be >= 1 (got " << seeds << "); ";
  if (top_k < 1) err << "top_k must be >= 1 (got " << top_k << "); ";
  if (method != "autonomous" && method != "supervised") err << "method must be autonomous or supervised (got '" << method << "'); ";
  if (min_visible_points < 4) err << "min_visible_points must be >= 4; ";
  if (!(max_edge_m > 0)) err << "max_edge_m must be > 0; ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("grasp-transfer: " + s);
}

std::string TransferRow::Line() const {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << "planner=" << planner << " success=" << success_rate << " ci95=" << ci_lo << "-" << ci_hi;
  o.precision(5);
  o << " eps_on_gt=" << eps_on_gt;
  o.precision(1);
  o << " contact_error_mm=";
  if (contact_error_mm >= 0) o << contact_error_mm;
  else o << "none";
  o << " held=" << successes << "/" << attempts << " planned=" << planned;
  return o.str();
}

GraspTransferResult BenchGraspTransfer(const std::string& scene_name, const GraspTransferOptions& options) {
  if (auto st = options.Validate(); !st.ok()) throw core::Error(st.message());
  const auto gripper_file = grasp::LoadGripper(options.gripper);
  if (!gripper_file.ok()) throw core::Error(gripper_file.status().message());
  GraspRunOptions run;
  run.gripper = gripper_file.value();
  run.grasps_per_object = options.top_k;
  run.plan.approach_m = run.trial.pre_grasp_m;
  ExperimentSpec experiment;
  experiment.grasps_per_object = options.top_k;
  experiment.grasp_trial = run.trial;
  GraspTransferResult result;
  result.scene = scene_name;

  for (int s = 1; s <= options.seeds; ++s) {
    const auto seed = static_cast<std::uint64_t>(s);
    const TrialOutcome trial = RunTrial({scene_name, options.sensor, seed, options.method, options.gripper}, experiment);
    if (!trial.status.ok()) throw core::Error(scene_name + " seed " + std::to_string(s) + ": " + trial.status.message());
    const scenes::Scene& scene = trial.scene;
    // The objects the scan sees, their partial views and hulls.
    std::map<std::uint32_t, Eigen::Matrix3Xd> seen;
    {
      std::map<std::uint32_t, std::vector<Eigen::Vector3d>> pts;
      const core::PointCloud& cloud = trial.scan.cloud;
      for (std::size_t i = 0; i < cloud.size() && cloud.has_labels(); ++i)
        if (cloud.valid(i)) pts[cloud.label[i]].push_back(cloud.xyz.col(static_cast<Eigen::Index>(i)).cast<double>());
      for (const scenes::SceneObject& o : scene.objects) {
        const auto it = pts.find(o.label);
        if (o.shape == scenes::Shape::kTerrain || it == pts.end() ||
            static_cast<int>(it->second.size()) < options.min_visible_points)
          continue;
        Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(it->second.size()));
        for (std::size_t k = 0; k < it->second.size(); ++k) m.col(static_cast<Eigen::Index>(k)) = it->second[k];
        seen[o.label] = std::move(m);
      }
    }
    std::map<std::uint32_t, core::TriangleMesh> partial, hull;
    for (const auto& [label, points] : seen) {
      partial[label] = TriangulateAsSeen(trial.scan.cloud, label, options.max_edge_m);
      if (auto h = grasp::ConvexHullMesh(points); h.ok()) hull[label] = h.value();
    }
    auto planning_mesh = [&](const std::string& planner, const scenes::SceneObject& o) -> const core::TriangleMesh* {
      if (planner == "gt") return &o.mesh;
      auto& meshes = planner == "partial" ? partial : hull;
      const auto it = meshes.find(o.label);
      return it == meshes.end() || it->second.empty() ? nullptr : &it->second;
    };

    for (const scenes::SceneObject& o : scene.objects) {
      if (!seen.count(o.label)) continue;
      const grasp::TrialScene world = GroundTruthTrialScene(scene, o.label);
      for (const char* planner : kPlanners) {
        // The model's grasps, as the experiment planned, ran and scored them; the other planners'
        // planned, run and scored here in the same way.
        std::vector<GraspOutcome> runs;
        if (std::string(planner) == "model") {
          for (const GraspOutcome& g : trial.grasps.outcomes)
            if (g.object_name == o.name && static_cast<int>(runs.size()) < options.top_k) runs.push_back(g);
        } else if (const core::TriangleMesh* mesh = planning_mesh(planner, o)) {
          std::vector<const core::TriangleMesh*> others;
          for (const scenes::SceneObject& other : scene.objects)
            if (other.label != o.label)
              if (const core::TriangleMesh* m = planning_mesh(planner, other)) others.push_back(m);
          core::Rng rng(seed, 2000 + o.label);
          const grasp::GraspPlan plan = grasp::PlanGrasps(*mesh, o.stands_on, others, run.gripper, run.plan, rng);
          std::vector<grasp::Grasp> grasps;
          std::vector<std::uint64_t> seeds;
          for (std::size_t r = 0; r < plan.grasps.size() && static_cast<int>(grasps.size()) < options.top_k; ++r) {
            if (!plan.grasps[r].collision_free || plan.grasps[r].epsilon <= 0) break;
            grasps.push_back(plan.grasps[r]);
            seeds.push_back(GraspTrialSeed(seed, o.label, r));
          }
          const auto trials = grasp::RunGraspTrials(world, run.gripper, grasps, run.trial, seeds);
          for (std::size_t r = 0; r < grasps.size(); ++r) {
            GraspOutcome g;
            g.grasp = grasps[r];
            g.trial = trials[r];
            g.eps_on_gt = grasp::EpsilonOn(o.mesh, grasps[r], run.gripper, run.plan);
            g.contact_error_m = PlannedContactError(grasps[r], trials[r]);
            runs.push_back(g);
          }
        }
        for (int r = 0; r < options.top_k; ++r) {
          TransferAttempt a;
          a.planner = planner;
          a.object = o.name;
          a.seed = seed;
          a.rank = r;
          a.outcome = "no grasp planned";
          if (r < static_cast<int>(runs.size())) {
            const GraspOutcome& g = runs[static_cast<std::size_t>(r)];
            a.planned = true;
            a.success = g.trial.success;
            a.outcome = grasp::TrialFailureName(g.trial.failure);
            a.message = g.trial.message;
            a.eps_on_gt = g.eps_on_gt;
            a.contact_error_m = g.contact_error_m.value_or(-1.0);
          }
          result.attempts.push_back(a);
        }
      }
    }
  }

  for (const char* planner : kPlanners) {
    TransferRow row;
    row.planner = planner;
    double eps = 0.0, contact = 0.0;
    int touched = 0;
    for (const TransferAttempt& a : result.attempts) {
      if (a.planner != planner) continue;
      ++row.attempts;
      row.successes += a.success;
      if (!a.planned) continue;
      ++row.planned;
      eps += a.eps_on_gt;
      if (a.contact_error_m >= 0) {
        contact += a.contact_error_m;
        ++touched;
      }
    }
    row.success_rate = row.attempts ? static_cast<double>(row.successes) / row.attempts : 0.0;
    std::tie(row.ci_lo, row.ci_hi) = WilsonInterval(row.successes, row.attempts);
    row.eps_on_gt = row.planned ? eps / row.planned : 0.0;
    row.contact_error_mm = touched ? 1e3 * contact / touched : -1.0;
    result.rows.push_back(row);
  }
  return result;
}

}  // namespace s2g::eval
