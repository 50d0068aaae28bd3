// s2g run, and what reads its results: s2g report, s2g merge, s2g results query.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

#include "commands.h"
#include "s2g/eval/experiment.h"
#include "s2g/reports/experiment_report.h"

namespace s2g::cli {
namespace fs = std::filesystem;

namespace {
// Progress of a run: on a terminal, one line redrawn with a bar and the time left; otherwise one
// plain line per trial.
class Progress {
 public:
  Progress() : tty_(::isatty(STDOUT_FILENO) != 0), t0_(std::chrono::steady_clock::now()) {}
  void Trial(std::size_t done_before, std::size_t n, const eval::TrialOutcome& t) {
    if (!resumed_) resumed_ = done_before;  // the trials an earlier invocation finished
    const std::size_t done = done_before + 1;
    const auto& m = t.metrics;
    char line[512];
    std::snprintf(line, sizeof line, "%s %s seed %llu%s: %zu objects, mean chamfer %.2f mm, F@5mm %.3f, grasps %d/%d, %.1f s%s",
                  t.spec.scene.c_str(), t.scan.sensor.name.c_str(), static_cast<unsigned long long>(t.spec.seed),
                  t.spec.method == "autonomous" ? "" : (" " + t.spec.method).c_str(), t.model.world.objects.size(),
                  m.mean_chamfer_m.value_or(NAN) * 1000, m.mean_fscore.value_or(NAN), m.grasps ? m.grasps->successes : 0,
                  m.grasps ? m.grasps->trials : 0, t.seconds_scan + t.seconds_model + t.seconds_grasp + t.seconds_eval,
                  t.status.ok() ? "" : ("  FAILED: " + t.status.message()).c_str());
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double per_trial = elapsed / static_cast<double>(done - *resumed_);
    const double left = per_trial * static_cast<double>(n - done);
    if (tty_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(n, 1));
      std::printf("\r\033[K%s\n[%s%s] %zu/%zu, %.0f s, about %.0f s left", line, std::string(filled, '#').c_str(),
                  std::string(kWidth - filled, '.').c_str(), done, n, elapsed, left);
      if (done == n) std::printf("\n");
    } else {
      std::printf("[%zu/%zu] %s (about %.0f s left)\n", done, n, line, left);
    }
    std::fflush(stdout);
  }

 private:
  bool tty_;
  std::optional<std::size_t> resumed_;
  std::chrono::steady_clock::time_point t0_;
};

// A result database argument: a results.sqlite or the folder holding one.
fs::path Database(const std::string& arg) { return fs::is_directory(arg) ? fs::path(arg) / "results.sqlite" : fs::path(arg); }

std::string Csv(const std::string& cell) {
  if (cell.find_first_of(",\"\n") == std::string::npos) return cell;
  std::string out = "\"";
  for (char c : cell) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void PrintTable(const eval::ResultsStore::Table& t, bool csv) {
  if (csv) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) std::cout << (c ? "," : "") << Csv(t.columns[c]);
    std::cout << "\n";
    for (const auto& row : t.rows) {
      for (std::size_t c = 0; c < row.size(); ++c) std::cout << (c ? "," : "") << Csv(row[c]);
      std::cout << "\n";
    }
    return;
  }
  std::vector<std::size_t> width(t.columns.size());
  for (std::size_t c = 0; c < t.columns.size(); ++c) width[c] = t.columns[c].size();
  for (const auto& row : t.rows)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c)
      std::cout << (c ? "  " : "") << cells[c] << std::string(width[c] - cells[c].size(), ' ');
    std::cout << "\n";
  };
  line(t.columns);
  for (const auto& row : t.rows) line(row);
}

std::string SqlText(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}
}  // namespace

void AddRunCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "run", "Run an experiment: scan -> model -> grasp -> eval for every scene x sensor x seed x method, into a results database and an HTML report");
  struct Args {
    std::string experiment, out = "out", shard = "0/1";
    bool no_report = false;
  };
  static Args a;
  cmd->add_option("EXPERIMENT", a.experiment,
                  "experiment file (YAML: name, scenes, sensors, noise, seeds, methods, views, grippers, grasps_per_object, grasp, metric_samples, sensor_page_scene; the README's Experiments section); default: the three built-in scenes x seeds 1-3");
  cmd->add_option("-o,--output", a.out, "output folder (results.sqlite, trials/, report/)")->default_val("out");
  cmd->add_option("--shard", a.shard, "run only the slice i/N of the sweep (trials whose index mod N is i), for s2g merge")->default_val("0/1");
  cmd->add_flag("--no-report", a.no_report, "write no report (a shard's; report the merged database with s2g report)");
  OnRun(cmd, [] {
    const eval::ExperimentSpec spec = a.experiment.empty() ? eval::DefaultExperiment() : Take(eval::LoadExperiment(a.experiment));
    eval::RunOptions ro;
    ro.shard = Take(eval::ParseShard(a.shard));
    std::cout << "experiment " << spec.name << ": " << spec.Trials().size() << " trials"
              << (ro.shard.count > 1 ? ", shard " + a.shard : "") << " -> " << a.out << "\n";
    Progress progress;
    const auto result = eval::RunExperiment(
        spec, a.out, [&](std::size_t i, std::size_t n, const eval::TrialOutcome& t) { progress.Trial(i, n, t); }, ro);
    Check(result.status, 1);
    if (result.resumed > 0)
      std::cout << "resumed run " << result.run_id << ": " << result.resumed << " of " << result.total
                << " trials were done before it was stopped\n";
    std::cout << "results: " << result.database.string() << "\n";
    if (a.no_report) return;
    const fs::path report = fs::path(a.out) / "report";
    Check(reports::WriteRunReport(report, result.database, result.run_id), 1);
    std::cout << "report: " << (report / "index.html").string() << "\n";
  });
}

void AddResultsCommands(CLI::App& app) {
  {
    auto* cmd = app.add_subcommand("report", "Write the HTML report (and summary.md) of a run in a results database");
    struct Args {
      std::string database, out, run;
      bool no_sensor_page = false;
    };
    static Args a;
    cmd->add_option("DATABASE", a.database, "results.sqlite, or the folder holding it (with the trials' artifacts)")->required();
    cmd->add_option("-o,--output", a.out, "report folder (index.html, summary.md, img/)")->required();
    cmd->add_option("--run", a.run, "run id (default: the database's latest run)");
    cmd->add_flag("--no-sensor-page", a.no_sensor_page, "skip the sensor page (it scans a scene with every sensor preset)");
    OnRun(cmd, [] {
      reports::ExperimentReportOptions o;
      o.sensor_page = !a.no_sensor_page;
      Check(reports::WriteRunReport(a.out, Database(a.database), a.run, o));
      std::cout << "report: " << (fs::path(a.out) / "index.html").string() << "\n";
    });
  }
  {
    auto* cmd = app.add_subcommand("merge", "Merge results databases (the shards of one sweep) into one, with their trials' artifacts");
    struct Args {
      std::vector<std::string> inputs;
      std::string out;
    };
    static Args a;
    cmd->add_option("INPUTS", a.inputs, "results databases or their folders (s2g run -o ... --shard i/N)")->required();
    cmd->add_option("-o,--output", a.out, "new folder for the merged results.sqlite and trials/")->required();
    OnRun(cmd, [] {
      std::vector<fs::path> inputs(a.inputs.begin(), a.inputs.end());
      Check(eval::MergeResults(inputs, a.out));
      std::cout << "merged " << inputs.size() << " databases: " << (fs::path(a.out) / "results.sqlite").string() << "\n";
    });
  }
  {
    auto* results = app.add_subcommand("results", "Read a results database");
    results->require_subcommand(1);
    auto* cmd = results->add_subcommand("query", "Print a table of measurements per trial and object (or any read-only SQL), as text or CSV");
    struct Args {
      std::string database, run, sql;
      std::vector<std::string> metrics = {"chamfer", "fscore", "iou"};
      bool csv = false, trials = false;
    };
    static Args a;
    cmd->add_option("DATABASE", a.database, "results.sqlite, or the folder holding it")->required();
    cmd->add_option("--run", a.run, "run id (default: the latest run)");
    cmd->add_option("--metric", a.metrics, "metrics to show as columns (names as in the README's metrics section)")
        ->default_val(std::vector<std::string>{"chamfer", "fscore", "iou"});
    cmd->add_flag("--trials", a.trials, "one row per trial (trial metrics) instead of per object");
    cmd->add_option("--sql", a.sql, "instead, run this read-only SQL statement (tables: runs, trials, objects, measurements, grasps; the timings file's timings, run_times)");
    cmd->add_flag("--csv", a.csv, "print CSV");
    OnRun(cmd, [] {
      const fs::path db = Database(a.database);
      if (!fs::is_regular_file(db)) throw Failure(db.string() + ": no results database there");
      auto store = Take(eval::ResultsStore::Open(db.string()));
      std::string sql = a.sql;
      if (sql.empty()) {
        std::string run = a.run;
        if (run.empty()) {
          const auto runs = Take(store.Runs());
          if (runs.empty()) throw Failure(db.string() + ": holds no run");
          run = runs.back().run_id;
        }
        sql = "SELECT t.scene, t.sensor, t.seed, t.method" + std::string(a.trials ? "" : ", o.object, o.gt_type, o.model_type");
        for (const std::string& m : a.metrics) {
          const eval::MetricDefinition* d = eval::FindMetric(m);
          if (!d) throw Failure("--metric: unknown metric '" + m + "'");
          if (bool(d->of_object) == a.trials)
            throw Failure("--metric " + m + ": a " + (a.trials ? "per-object metric (drop --trials)" : "trial metric (add --trials)"));
          sql += ", (SELECT value FROM measurements m WHERE m.run_id = t.run_id AND m.trial_id = t.trial_id AND m.object = " +
                 std::string(a.trials ? "''" : "o.object") + " AND m.metric = " + SqlText(m) + ") AS " +
                 eval::MeasurementKey(d->name, d->unit);
        }
        sql += a.trials ? " FROM trials t" : " FROM trials t JOIN objects o ON o.run_id = t.run_id AND o.trial_id = t.trial_id";
        sql += " WHERE t.run_id = " + SqlText(run) + " ORDER BY t.trial_id" + (a.trials ? "" : ", o.rowid");
      }
      PrintTable(Take(store.Select(sql)), a.csv);
    });
  }
}

}  // namespace s2g::cli
