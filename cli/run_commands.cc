// s2g run.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "s2g/eval/experiment.h"
#include "s2g/reports/experiment_report.h"

namespace s2g::cli {

void AddRunCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "run", "Run an experiment: scan -> model -> grasp -> eval for every scene x sensor x seed x method, into a results database and an HTML report");
  struct Args {
    std::string experiment, out = "out";
  };
  static Args a;
  cmd->add_option("EXPERIMENT", a.experiment,
                  "experiment file (YAML: name, scenes, sensors, seeds, methods, views, grasps_per_object, metric_samples, sensor_page_scene); default: the three built-in scenes x seeds 1-3");
  cmd->add_option("-o,--output", a.out, "output folder (results.sqlite, trials/, report/)")->default_val("out");
  cmd->callback([] {
    const eval::ExperimentSpec spec = a.experiment.empty() ? eval::DefaultExperiment() : Take(eval::LoadExperiment(a.experiment));
    std::cout << "experiment " << spec.name << ": " << spec.Trials().size() << " trials -> " << a.out << "\n";
    const auto result = eval::RunExperiment(spec, a.out, [](std::size_t i, std::size_t n, const eval::TrialOutcome& t) {
      int ok = 0;
      for (const auto& g : t.grasps.outcomes) ok += g.trial.success;
      const auto& view = t.scan.cloud.view;
      const std::string views = view.empty() ? "" : " " + std::to_string(*std::max_element(view.begin(), view.end()) + 1) + " views";
      std::printf("[%zu/%zu] %s %s%s seed %llu%s: %zu objects, mean chamfer %.2f mm, F@5mm %.3f, grasps %d/%zu, %.1f s%s\n",
                  i + 1, n, t.spec.scene.c_str(), t.scan.sensor.name.c_str(), views.c_str(), static_cast<unsigned long long>(t.spec.seed),
                  t.spec.method == "autonomous" ? "" : (" " + t.spec.method).c_str(),
                  t.model.world.objects.size(), t.metrics.mean_chamfer_m.value_or(NAN) * 1000,
                  t.metrics.mean_fscore.value_or(NAN), ok, t.grasps.outcomes.size(),
                  t.seconds_scan + t.seconds_model + t.seconds_grasp + t.seconds_eval,
                  t.status.ok() ? "" : ("  FAILED: " + t.status.message()).c_str());
      std::fflush(stdout);
    });
    Check(result.status, 1);
    if (result.resumed > 0)
      std::cout << "resumed run " << result.run_id << ": " << result.resumed << " of " << spec.Trials().size()
                << " trials were done before it was stopped (the report shows the rest)\n";
    const std::filesystem::path report = std::filesystem::path(a.out) / "report";
    Check(reports::WriteExperimentReport(report, spec, result), 1);
    std::cout << "results: " << result.database.string() << "\nreport: " << (report / "index.html").string() << "\n";
  });
}

}  // namespace s2g::cli
