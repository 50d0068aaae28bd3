// s2g supervise: the simulated supervisor of supervised modeling (eval/supervisor.h).
#include <iostream>

#include "commands.h"
#include "s2g/core/io.h"
#include "s2g/eval/supervisor.h"
#include "web_view.h"

namespace s2g::cli {

void AddSuperviseCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("supervise",
                                 "Simulated supervisor: write the seed file for `s2g model --seeds` from a scene's ground truth and "
                                 "the scan's label and part fields; or, with --serve, the web view where a person does it");
  struct Args {
    std::string scene, scan, out, layout = "even";
    int plane_seeds = eval::SupervisorOptions().plane_seeds, cylinder_seeds = eval::SupervisorOptions().cylinder_seeds;
    double pick_error_mm = 0.0;
    std::uint64_t seed = 0;
    std::size_t min_points = eval::SupervisorOptions().min_points;
    bool no_build = false;
    int port = 8765;
  };
  static Args a;
  cmd->add_option("SCENE", a.scene, "built-in scene name or scene file (the one scanned); with --serve: the scan");
  cmd->add_option("SCAN", a.scan, "its scan (PCD with label and part fields, as `s2g scan` writes)");
  cmd->add_option("-o,--output", a.out, "output seed file (YAML); with --serve, default seeds.yaml beside the scan");
  auto* serve = cmd->add_option("--serve", a.port,
                                "serve the supervisor's web view of SCAN on http://127.0.0.1:PORT/ (click seeds, run operations, "
                                "save the seed file): `s2g supervise SCAN --serve [PORT] [-o seeds.yaml]`")
                    ->expected(0, 1)
                    ->default_val(a.port);
  cmd->add_option("--plane-seeds", a.plane_seeds, "seeds per plane: 1 (the one-seed method) or at least 3")->default_val(a.plane_seeds);
  cmd->add_option("--cylinder-seeds", a.cylinder_seeds, "seeds per cylinder: 1 or 4")->default_val(a.cylinder_seeds);
  cmd->add_option("--layout", a.layout, "even (spread around the visible surface) or clustered (close together near its middle)")
      ->default_val(a.layout)
      ->check(CLI::IsMember({"even", "clustered"}));
  cmd->add_option("--pick-error-mm", a.pick_error_mm, "sigma of each pick's error per world axis, mm, before it snaps to the scan")
      ->default_val(0.0);
  cmd->add_option("--seed", a.seed, "seed of the pick errors")->default_val(0);
  cmd->add_option("--min-points", a.min_points, "a surface gets seeds with at least this many scan points")->default_val(a.min_points);
  cmd->add_flag("--no-build", a.no_build, "only the primitives: no corners, intersections, cylinders on planes or boxes from planes");
  OnRun(cmd, [serve] {
    if (serve->count()) {
      if (a.scene.empty() || !a.scan.empty()) throw Failure("supervise --serve takes one input, the scan: s2g supervise SCAN --serve [PORT] [-o seeds.yaml]");
      return ServeSupervisor(a.scene, a.port, a.out);
    }
    if (a.scan.empty() || a.out.empty())
      throw Failure("supervise needs a scene, its scan and -o: s2g supervise SCENE SCAN -o seeds.yaml (or SCAN --serve [PORT] for the web view)");
    const auto scene = Take(scenes::CompileScene(Take(scenes::LoadSceneSpec(a.scene))));
    const auto scan = Take(core::ReadPcd(a.scan));
    eval::SupervisorOptions o;
    o.plane_seeds = a.plane_seeds;
    o.cylinder_seeds = a.cylinder_seeds;
    o.layout = a.layout == "even" ? eval::SeedLayout::kEven : eval::SeedLayout::kClustered;
    o.pick_error_m = a.pick_error_mm * 1e-3;
    o.seed = a.seed;
    o.min_points = a.min_points;
    o.build = !a.no_build;
    const auto sup = Take(eval::Supervise(scene, scan, o));
    Check(modeling::WriteSeedFile(a.out, sup.seeds));
    std::cout << "supervise " << a.scan << ": " << sup.targets.size() << " surfaces, " << sup.seeds.ops.size() << " operations\n";
    for (const auto& t : sup.targets) std::cout << "  " << t.id << ": " << t.points << " scan points\n";
    std::cout << "-> " << a.out << "\n";
  });
}

}  // namespace s2g::cli
