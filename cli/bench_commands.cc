// s2g bench scan: a sensor's full scan rate beside two bare Embree references (issue 5, "Speed").
// s2g bench fit-cylinder: the cylinder fit beside PCL's and CGAL's (issue 6, "Speed and accuracy").
// s2g bench grasp: ε evaluations beside Qhull's hull, and parallel Bullet trials (issue 8, "Speed").
#include <iostream>

#include "commands.h"
#include "s2g/bench/fit_cylinder.h"
#include "s2g/grasp/grasp_bench.h"
#include "s2g/sim/scan_bench.h"

namespace s2g::cli {

void AddBenchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Benchmarks (speed is measured here, never in tests)");
  cmd->require_subcommand(1);
  auto* scan = cmd->add_subcommand(
      "scan",
      "Pixels/s of full sensor scans (noise on) beside a per-pixel rtcIntersect1 loop and 4x4 "
      "coherent rtcIntersect16 packets on the same scene and camera rays; one line per sensor "
      "and scene");
  struct Args {
    std::vector<std::string> scenes, sensors;
    int repetitions = 15, threads = 0;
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
  scan->add_option("--threads", a.threads, "TBB threads (0 = all cores)")->default_val(0);
  scan->callback([] {
    sim::ScanBenchOptions options;
    options.repetitions = a.repetitions;
    options.threads = a.threads;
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
  fit->callback([] {
    Check(f.Validate());
    const auto rows = bench::BenchFitCylinder(f);
    for (const auto& r : rows) std::cout << r.Line() << std::endl;
    for (const auto& r : rows)
      if (r.method != "s2g")
        std::cout << "ratio " << r.method << "/" << r.config << " time / s2g time = " << r.ms / rows.front().ms << std::endl;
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
  grasp->add_option("--threads", g.threads, "TBB threads for the trials (0 = all cores)")->default_val(g.threads);
  grasp->add_option("--mass", g.object_mass_kg, "object mass, kg")->default_val(g.object_mass_kg);
  grasp->add_option("--seed", g.seed, "seed")->default_val(g.seed);
  grasp->callback([] {
    Check(g.Validate());
    std::cout << grasp::BenchGrasp(grasp_mesh, g).Line() << std::endl;
  });
}

}  // namespace s2g::cli
