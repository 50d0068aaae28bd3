// s2g grasp.
#include <iostream>

#include "commands.h"
#include "s2g/core/io.h"
#include "s2g/eval/experiment.h"
#include "s2g/grasp/gripper.h"

namespace s2g::cli {

void AddGraspCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("grasp", "Plan grasps on a world model and run the best on the ground truth in Bullet, in the whole ground-truth scene");
  struct Args {
    std::string world, scene, out, gripper = "panda";
    int trials = 2;
    std::uint64_t seed = 0;
  };
  static Args a;
  cmd->add_option("WORLD", a.world, "world.json (or its model folder) written by `s2g model`")->required();
  cmd->add_option("--scene", a.scene, "the ground-truth scene (built-in name or scene file)")->required();
  cmd->add_option("--trials", a.trials, "best grasps per object to execute in Bullet")->default_val(2)->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", a.seed, "seed of grasp sampling and trials")->default_val(0);
  std::string builtin;
  for (const std::string& n : grasp::BuiltinGripperNames()) builtin += (builtin.empty() ? "" : ", ") + n;
  cmd->add_option("--gripper", a.gripper, "gripper: built-in name (" + builtin + ") or gripper file (YAML)")->default_val("panda");
  cmd->add_option("-o,--output", a.out, "output grasps JSON")->required();
  OnRun(cmd, [] {
    const grasp::GripperModel gripper = Take(grasp::LoadGripper(a.gripper));
    const auto world = Take(modeling::ReadWorldModel(a.world));
    const auto scene = Take(scenes::CompileScene(Take(scenes::LoadSceneSpec(a.scene))));
    eval::GraspRunOptions o;
    o.gripper = gripper;
    o.grasps_per_object = a.trials;
    o.seed = a.seed;
    const auto run = eval::PlanAndRunGrasps(scene, world, o);
    Check(core::WriteTextFile(a.out, eval::GraspRunToJson(run)));
    for (const auto& p : run.plans)
      std::cout << "  model label " << p.model_label << " (" << (p.object_name.empty() ? "unmatched" : p.object_name)
                << "): " << p.sampled << " sampled, " << p.collision_free << " collision-free, " << p.force_closed
                << " force-closed, robust eps 10/50/90% " << p.robust_epsilon_p10 << " / " << p.robust_epsilon_p50 << " / "
                << p.robust_epsilon_p90 << "\n";
    int ok = 0;
    for (const auto& g : run.outcomes) {
      ok += g.trial.success;
      std::cout << "  " << g.object_name << " grasp " << g.rank << ": eps " << g.grasp.epsilon << ", robust eps "
                << g.grasp.robust_epsilon << ", " << grasp::TrialFailureName(g.trial.failure) << " (lift "
                << g.trial.object_lift_m * 100 << " cm, slip " << g.trial.slip_m * 1e3 << " mm)\n";
    }
    std::cout << ok << " of " << run.outcomes.size() << " grasps succeeded -> " << a.out << "\n";
  });
}

}  // namespace s2g::cli
