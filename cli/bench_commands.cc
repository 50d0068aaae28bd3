// s2g bench scan: a sensor's full scan rate beside two bare Embree references (issue 5, "Speed").
// s2g bench fit-cylinder: the cylinder fit beside PCL's and CGAL's (issue 6, "Speed and accuracy").
// s2g bench chamfer: Chamfer/Hausdorff between two 1M-point samples beside PCL's kd-tree (issue 9, "Speed").
// s2g bench grasp: ε evaluations beside Qhull's hull, and parallel Bullet trials (issue 8, "Speed").
// s2g bench grasp-transfer: grasps planned on the ground truth, the model, the raw partial view and the
// visible points' hull, executed on the ground truth in Bullet (issue 8, "Grasp-transfer benchmark").
#include <iostream>

#include "commands.h"
#include "s2g/bench/chamfer.h"
#include "s2g/bench/fit_cylinder.h"
#include "s2g/core/io.h"
#include "s2g/eval/grasp_transfer.h"
#include "s2g/grasp/grasp_bench.h"
#include "s2g/sim/scan_bench.h"

namespace s2g::cli {

void AddBenchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Benchmarks (speed is measured here, never in tests)");
  cmd->require_subcommand(1);
  AddSweepBench(*cmd);
  AddModelScaleBench(*cmd);
  auto* scan = cmd->add_subcommand(
      "scan",
      "Pixels/s of full sensor scans (noise on) beside a per-pixel rtcIntersect1 loop and 4x4 "
      "coherent rtcIntersect16 packets on the same scene and camera rays; one line per sensor "
      "and scene");
  struct Args {
    std::vector<std::string> scenes, sensors;
    int repetitions = 15;
  };
  static Args a;
  scan->add_option(
          "SCENE", a.scenes,
          std::string(sim::kBenchSphereName) +
              " (160k-triangle sphere 2 m in front of the camera), a mesh file (.obj, .ply, .stl) "
              "or a scene (built-in name or file); several may be given")
      ->required();
  scan->add_option("--sensor", a.sensors, "sensor preset (repeatable; default: every preset)");
  scan->add_option("--repetitions", a.repetitions, "timed repetitions (medians are reported)")
      ->default_val(15);
  OnRun(scan, [] {
    sim::ScanBenchOptions options;
    options.repetitions = a.repetitions;
    options.threads = Threads();
    Check(options.Validate());
    std::vector<std::string> sensors = a.sensors;
    if (sensors.empty()) sensors = sim::SensorNames();
    for (const auto& name : sensors)
      Take(sim::MakeSensor(name));  // unknown names fail before any work
    for (const auto& scene_name : a.scenes) {
      const auto bench = Take(sim::LoadBenchScene(scene_name));
      const sim::SceneRaycaster raycaster(bench.scene);
      for (const auto& name : sensors) {
        const auto sensor = Take(sim::MakeSceneSensor(bench.scene, name));
        std::cout << sim::BenchScan(bench, raycaster, *sensor, options).Line() << std::endl;
      }
    }
  });

  auto* fit = cmd->add_subcommand(
      "fit-cylinder",
      "Cylinder fits on noisy half-views of a cylinder (r 40 mm, sigma 2 mm along the rays, ~1 m): ours, "
      "PCL's SACSegmentationFromNormals and CGAL's Efficient RANSAC on the same views (normals from the 30 nearest: PCL's for the peers, ours for ours); one "
      "line per method with median radius error, axis error and time (normals included)");
  static bench::FitCylinderBenchOptions f;
  fit->add_option("--trials", f.trials, "noisy views (medians are reported)")->default_val(f.trials);
  fit->add_option("--points", f.points, "points per view")->default_val(f.points);
  fit->add_option("--sigma", f.sigma_m, "noise along the rays, metres")->default_val(f.sigma_m);
  fit->add_option("--seed", f.seed, "seed of the views")->default_val(f.seed);
  OnRun(fit, [] {
    Check(f.Validate());
    const auto rows = bench::BenchFitCylinder(f);
    for (const auto& r : rows) std::cout << r.Line() << std::endl;
    for (const auto& r : rows)
      if (r.method != "s2g")
        std::cout << "ratio " << r.method << "/" << r.config << " time / s2g time = " << r.ms / rows.front().ms << std::endl;
  });

  auto* chamfer = cmd->add_subcommand(
      "chamfer",
      "Chamfer, Hausdorff and F-score between two point sets (surface samples of a mesh and of the mesh moved "
      "along x): ours (eval::ComparePointSets, exact nearest neighbours in our kd-tree) beside PCL's KdTreeFLANN "
      "nearestKSearch (k = 1) both ways, both in parallel with TBB; one line with both median times, their ratio "
      "and both results");
  static bench::ChamferBenchOptions c;
  chamfer->add_option("MESH", c.mesh, "mesh file (.obj, .ply, .stl; e.g. a YCB mesh); default: a sphere of radius 5 cm");
  chamfer->add_option("--points", c.points, "samples per set")->default_val(c.points);
  chamfer->add_option("--shift", c.shift_m, "the second set's move along x, metres")->default_val(c.shift_m);
  chamfer->add_option("--repetitions", c.repetitions, "timed runs of each (medians are reported)")->default_val(c.repetitions);
  chamfer->add_option("--seed", c.seed, "seed of the samples")->default_val(c.seed);
  OnRun(chamfer, [] {
    c.threads = Threads();
    Check(c.Validate());
    if (!c.mesh.empty()) Take(core::ReadMesh(c.mesh));  // an unreadable mesh fails before any work
    std::cout << bench::BenchChamfer(c).Line() << std::endl;
  });

  auto* grasp = cmd->add_subcommand(
      "grasp",
      "Ferrari-Canny epsilon evaluations per second on one core for two soft contacts (our closed form "
      "beside the 6-D Qhull hull on the same contacts) and Bullet grasp trials per second in parallel; "
      "one line");
  static std::string grasp_mesh;
  static grasp::GraspBenchOptions g;
  grasp->add_option("MESH", grasp_mesh, "object mesh (.obj, .ply, .stl; e.g. a YCB mesh); default: a can-sized cylinder");
  grasp->add_option("--pairs", g.contact_pairs, "two-contact grasps to evaluate")->default_val(g.contact_pairs);
  grasp->add_option("--trials", g.trials, "Bullet trials")->default_val(g.trials);
  grasp->add_option("--mass", g.object_mass_kg, "object mass, kg")->default_val(g.object_mass_kg);
  grasp->add_option("--seed", g.seed, "seed")->default_val(g.seed);
  OnRun(grasp, [] {
    g.threads = Threads();
    Check(g.Validate());
    std::cout << grasp::BenchGrasp(grasp_mesh, g).Line() << std::endl;
  });

  auto* transfer = cmd->add_subcommand(
      "grasp-transfer",
      "Plan the top-k grasps of every object the scan sees on the ground-truth mesh, the model, the raw "
      "partial view (triangulated as seen) and the convex hull of the visible points; run each on the "
      "ground truth in Bullet in the whole scene; one line per planner: success rate with its Wilson 95% "
      "interval, the planned grasps' epsilon on the ground truth, planned-to-touched contact distance");
  static std::string transfer_scene;
  static eval::GraspTransferOptions t;
  static bool transfer_attempts = false;
  transfer->add_flag("--attempts", transfer_attempts, "also print one line per attempt (planner, seed, object, rank, outcome)");
  transfer->add_option("SCENE", transfer_scene, "scene (built-in name or scene file)")->required();
  transfer->add_option("--seeds", t.seeds, "seeds 1..N (one scan and model each)")->default_val(t.seeds);
  transfer->add_option("--top-k", t.top_k, "best grasps per planner and object")->default_val(t.top_k);
  transfer->add_option("--method", t.method, "modeling method of the model planner (autonomous, supervised)")->default_val(t.method);
  transfer->add_option("--sensor", t.sensor, "sensor preset")->default_val(t.sensor);
  transfer->add_option("--gripper", t.gripper, "gripper: built-in name or gripper file")->default_val(t.gripper);
  OnRun(transfer, [] {
    Check(t.Validate());
    Take(scenes::LoadSceneSpec(transfer_scene));  // an unknown scene fails before any work
    Take(grasp::LoadGripper(t.gripper));
    const auto r = eval::BenchGraspTransfer(transfer_scene, t);
    if (transfer_attempts)
      for (const auto& a : r.attempts)
        std::cout << "attempt planner=" << a.planner << " seed=" << a.seed << " object=" << a.object << " rank=" << a.rank
                  << " outcome=\"" << a.outcome << "\" eps_on_gt=" << a.eps_on_gt << " trial=\"" << a.message << "\"" << std::endl;
    for (const auto& row : r.rows) std::cout << row.Line() << std::endl;
  });
}

}  // namespace s2g::cli
