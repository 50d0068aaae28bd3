// s2g model, s2g eval.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <optional>
#include <utility>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "s2g/core/io.h"
#include "s2g/eval/measurements.h"
#include "s2g/eval/scene_eval.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/modeling/supervised.h"

namespace s2g::cli {

namespace {
// s2g model --seeds: the supervised method.
void ModelSupervised(const core::PointCloud& cloud, const std::string& scan, const std::string& seeds_path,
                     const std::string& out, int mesh_segments) {
  const auto seeds = Take(modeling::ReadSeedFile(seeds_path));
  modeling::SupervisedOptions o;
  o.mesh_segments = mesh_segments;
  const auto r = modeling::ModelSupervised(cloud, seeds, o);
  core::PointCloud segments = cloud;
  segments.label = r.segment;
  Check(modeling::WriteWorldModel(out, r.world, segments));
  std::size_t failed = 0;
  std::cout << "model " << scan << " (supervised, " << seeds_path << "): " << r.world.objects.size() << " objects\n";
  for (const auto& st : r.steps) {
    if (st.status.ok())
      std::cout << "  " << st.op << " '" << st.id << "': " << st.summary << ", " << st.points << " points, rms "
                << st.rms_m * 1000 << " mm\n";
    else
      std::cerr << "  failed: " << st.status.message() << "\n", ++failed;
  }
  std::cout << "-> " << out << (failed ? " (" + std::to_string(failed) + " operation(s) failed)" : "") << "\n";
}
}  // namespace

void AddModelCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("model", "Model a scan (autonomous method, or supervised with --seeds): writes world.json, model.ply, objects/, segments.pcd");
  struct Args {
    std::string scan, out, seeds;
    std::uint64_t seed = 0;
    std::vector<double> up;
    bool timings = false, mls = false;
    double jump_edge_deg = 0.0;
    int mesh_segments = modeling::AutonomousOptions().mesh_segments;
    int freeform_stride = modeling::AutonomousOptions().freeform_stride;
  };
  static Args a;
  cmd->add_option("SCAN", a.scan, "input PCD (x y z [label]; s2g scans are in the world frame)")->required();
  cmd->add_option("--up", a.up, "up direction in the cloud's frame (0 0 1 for s2g scans, 0 -1 0 for a level camera); default: detected, the dominant plane below the sensor")
      ->expected(3);
  cmd->add_option("-o,--output", a.out, "output model folder (replaced if it exists)")->required();
  cmd->add_option("--seed", a.seed, "seed of the sample-consensus fits")->default_val(0);
  cmd->add_option("--seeds", a.seeds,
                  "supervised modeling (the Sandia method): a seed file (YAML, s2g-seeds/1) of operations plane, cylinder, "
                  "random_surface, intersect, corner, cylinder_on_plane, box_from_planes; see the README");
  cmd->add_flag("--timings", a.timings, "print the time of each stage of the pipeline");
  cmd->add_flag("--mls", a.mls,
                "smooth each cluster by moving least squares (3rd-order polynomial, normals from its quadratic) "
                "before the fits; off by default");
  cmd->add_option("--jump-edge-deg", a.jump_edge_deg,
                  "drop veiling points at jump edges of organized scans: returns whose image neighbours lie within "
                  "this angle of the ray (10 suits scanning lasers and ToF cameras); 0 keeps them")
      ->default_val(0.0);
  cmd->add_option("--mesh-segments", a.mesh_segments,
                  "mesh density: segments around the axis of cylinders and surfaces of revolution (at least 3)")
      ->default_val(a.mesh_segments)
      ->check(CLI::Range(3, 4096));
  cmd->add_option("--freeform-stride", a.freeform_stride,
                  "mesh density of triangulated surfaces (unexplained objects, handles, spouts): every n-th pixel (at least 1)")
      ->default_val(a.freeform_stride)
      ->check(CLI::Range(1, 64));
  OnRun(cmd, [] {
    auto cloud = Take(core::ReadPcd(a.scan));
    if (!a.seeds.empty()) return ModelSupervised(cloud, a.scan, a.seeds, a.out, a.mesh_segments);
    modeling::AutonomousOptions o;
    o.mesh_segments = a.mesh_segments;
    o.freeform_stride = a.freeform_stride;
    o.seed = a.seed;
    o.clean.mls = a.mls;
    if (!(a.jump_edge_deg >= 0 && a.jump_edge_deg < 90))
      Check(core::Status::Fail("--jump-edge-deg must be in [0, 90), got " + std::to_string(a.jump_edge_deg)));
    o.jump_edge_max_angle_deg = a.jump_edge_deg;
    if (!a.up.empty()) o.up = Eigen::Vector3d(a.up[0], a.up[1], a.up[2]);
    Check(o.Validate());
    const auto r = modeling::ModelScan(std::move(cloud), o);
    Check(r.status.ok() ? r.status : core::Status::Fail(a.scan + ": " + r.status.message()));
    Check(modeling::WriteWorldModel(a.out, r.world, r.segments));
    if (!r.world.empty_reason.empty()) {
      std::cout << "model " << a.scan << ": empty, " << r.world.empty_reason << "\n-> " << a.out << "\n";
      return;
    }
    const auto& sp = r.world.support_planes[0].plane.plane;
    std::cout << "model " << a.scan << ": up [" << r.world.derived.up.transpose() << "] (" << r.world.derived.up_source << ", "
              << r.world.derived.up_from_image_up_deg << " deg from the image's up), support plane normal ["
              << sp.normal.transpose() << "], d = " << sp.d << " m";
    for (std::size_t k = 1; k < r.world.support_planes.size(); ++k)
      std::cout << (k == 1 ? " (shelves at d = " : ", ") << r.world.support_planes[k].plane.plane.d << (k + 1 == r.world.support_planes.size() ? " m)" : "");
    std::cout << ", " << r.world.objects.size() << " objects (noise " << r.world.derived.noise_sigma_m * 1000 << " mm, " << r.seconds << " s)\n";
    for (const auto& obj : r.world.objects) {
      std::cout << "  label " << obj.label << "  " << obj.type() << "  " << obj.segment_points << " points, fit rms "
                << obj.fit_rms_m * 1000 << " mm, visible " << obj.visible_fraction << ", " << obj.mesh.num_faces() << " faces";
      if (!obj.remainder.empty())
        std::cout << ", " << obj.remainder.size() << " remainder part(s) " << (obj.RemainderOpen() ? "left open" : "mirrored");
      std::cout << "\n";
    }
    if (a.timings)
      for (const auto& [stage, seconds] : r.timings) std::cout << "  time " << stage << ": " << seconds * 1000 << " ms\n";
    std::cout << "-> " << a.out << "\n";
  });
}

namespace {
/// The seed a scan was taken with, from its JSON sidecar (`<stem>.json`, DESIGN.md); 0 when the
/// sidecar or its `seed` is missing (a scan from elsewhere).
std::uint64_t ScanSeed(const std::string& pcd) {
  const auto text = core::ReadTextFile(std::filesystem::path(pcd).replace_extension(".json"));
  if (!text.ok()) return 0;
  const auto j = nlohmann::json::parse(text.value(), nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("seed") && j["seed"].is_number_unsigned() ? j["seed"].get<std::uint64_t>() : 0;
}
}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Score a world model against the scene's ground truth; writes metrics JSON");
  struct Args {
    std::string scene, model, scan, out;
    std::size_t samples = 20000;
    std::optional<std::uint64_t> seed;
  };
  static Args a;
  cmd->add_option("--scene", a.scene, "built-in scene name, generated/tabletop-<seed>, or scene file")->required();
  cmd->add_option("--model", a.model, "model folder written by `s2g model`")->required();
  cmd->add_option("--scan", a.scan, "the scan the model came from (its labels give the segmentation score)");
  cmd->add_option("--samples", a.samples, "surface samples per mesh for the distances")->default_val(20000);
  cmd->add_option("--seed", a.seed,
                  "seed of the distances' surface sampling (default: the scan's seed, from its JSON sidecar, as `s2g run` "
                  "samples with the trial's seed; 0 without --scan)");
  cmd->add_option("-o,--output", a.out, "output metrics JSON")->required();
  OnRun(cmd, [] {
    const auto scene = Take(scenes::CompileScene(Take(scenes::LoadSceneSpec(a.scene))));
    const auto world = Take(modeling::ReadWorldModel(a.model));
    eval::SceneEvalOptions o;
    o.distances.samples = a.samples;
    std::optional<core::PointCloud> scan, segments;
    if (!a.scan.empty()) {
      scan = Take(core::ReadPcd(a.scan));
      segments = Take(core::ReadPcd(std::filesystem::path(a.model) / "segments.pcd"));
    }
    o.distances.seed = a.seed ? *a.seed : a.scan.empty() ? 0 : ScanSeed(a.scan);
    const auto t0 = std::chrono::steady_clock::now();
    auto m = eval::EvaluateWorld(scene, world, scan ? &*scan : nullptr, segments ? &*segments : nullptr, o);
    m.timing_s = {{"eval", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
    Check(m.status);
    Check(core::WriteTextFile(a.out, eval::MetricsToJson(m)));
    Check(core::WriteTextFile(eval::TimingsPath(a.out), eval::TimingsToJson(m.timing_s)));
    for (const auto& obj : m.objects) {
      std::cout << "  " << obj.name << " (" << obj.gt_type << ") -> " << obj.model_type;
      if (obj.distances)
        std::cout << "  chamfer " << obj.distances->chamfer_m * 1000 << " mm, hausdorff " << obj.distances->hausdorff_m * 1000
                  << " mm, F@5mm " << obj.distances->fscore;
      std::cout << "\n";
    }
    std::cout << "-> " << a.out << "\n";
  });
}

}  // namespace s2g::cli
