#include "s2g/reports/experiment_report.h"

#include <algorithm>

#include <tbb/parallel_for.h>
#include <cmath>
#include <iomanip>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "s2g/core/io.h"
#include "s2g/eval/measurements.h"
#include "s2g/eval/results_store.h"
#include "s2g/reports/html_report.h"
#include "s2g/eval/grasp_transfer.h"
#include "s2g/reports/sensor_page.h"
#include "s2g/reports/svg_plot.h"
#include "s2g/reports/trial_gallery.h"
#include "s2g/scenes/scene.h"

namespace s2g::reports {
namespace fs = std::filesystem;
using core::Status;
using eval::TrialRecord;

namespace {
// The object metrics the per-object summary averages over seeds, and the trial metrics of the
// method comparison (all registered in eval/measurements.cc).
const char* const kSummaryMetrics[] = {"chamfer", "hausdorff", "fscore", "iou", "normal_consistency", "completeness_unseen"};
const char* const kComparedMetrics[] = {"chamfer", "fscore"};

struct LoadedRun {
  eval::RunRow run;
  nlohmann::json config;
  std::vector<TrialRecord> trials;
  fs::path root;  // the database's folder: the trials' artifacts are below it
};

core::Result<LoadedRun> LoadRun(const fs::path& database, const std::string& run_id) {
  if (!fs::is_regular_file(database)) return Status::Fail(database.string() + ": no results database there");
  auto store = eval::ResultsStore::Open(database.string());
  if (!store.ok()) return store.status();
  const auto runs = store.value().Runs();
  if (!runs.ok()) return runs.status();
  LoadedRun out;
  bool found = false;
  for (const eval::RunRow& r : runs.value())
    if (run_id.empty() || r.run_id == run_id) {
      out.run = r;  // the latest when no id is given
      found = true;
    }
  if (!found)
    return Status::Fail(database.string() + (run_id.empty() ? ": holds no run" : ": no run '" + run_id + "'"));
  try {
    out.config = nlohmann::json::parse(out.run.config_json);
  } catch (const nlohmann::json::exception& e) {
    return Status::Fail(database.string() + ": run '" + out.run.run_id + "': config_json: " + e.what());
  }
  auto records = store.value().Records(out.run.run_id);
  if (!records.ok()) return records.status();
  out.trials = std::move(records).value();
  out.root = database.parent_path();
  return out;
}

// Decimals by unit: none for counts, 2 for mm and degrees, 3 for ratios (4 below 0.1: grasp ε).
int Digits(const std::string& unit, double v) {
  if (unit == "count" || unit == "bytes") return 0;
  if (unit == "1") return std::abs(v) < 0.1 && v != 0.0 ? 4 : 3;
  return 2;
}
std::string Cell(const std::optional<double>& v, const std::string& unit) { return v ? Fixed(*v, Digits(unit, *v)) : "–"; }
std::string Header(const eval::MetricDefinition& d) { return eval::MeasurementKey(d.name, d.unit); }
std::string ConfigList(const nlohmann::json& config, const char* key) {
  std::string out;
  if (config.contains(key))
    for (const auto& v : config[key]) out += (out.empty() ? "" : ", ") + (v.is_string() ? v.get<std::string>() : v.dump());
  return out;
}

// The registered metrics of one scope (objects or trials) that have a value in some trial.
std::vector<const eval::MetricDefinition*> PresentMetrics(const std::vector<TrialRecord>& trials, bool of_object) {
  std::set<std::string> present;
  for (const TrialRecord& t : trials)
    for (const eval::Measurement& m : t.measurements)
      if (m.object.empty() != of_object) present.insert(m.metric);
  std::vector<const eval::MetricDefinition*> out;
  for (const eval::MetricDefinition& d : eval::MetricRegistry())
    if (bool(d.of_object) == of_object && present.count(d.name)) out.push_back(&d);
  return out;
}

// A noise multiplier as the tables and plots show it: "x2", "x0.5".
std::string NoiseLabel(double k) {
  std::ostringstream s;
  s << "x" << k;
  return s.str();
}

// The columns that name a trial, and a trial's cells under them.
const std::vector<std::string> kTrialColumns = {"scene", "sensor", "noise", "seed", "method", "gripper"};
std::vector<std::string> TrialCells(const TrialRecord& r) {
  return {r.trial.scene, r.trial.sensor, NoiseLabel(r.trial.noise), std::to_string(r.trial.seed), r.trial.method, r.trial.gripper};
}

ReportTable TrialsTable(const std::vector<TrialRecord>& trials) {
  const auto metrics = PresentMetrics(trials, false);
  ReportTable t{kTrialColumns, {}};
  for (const auto* d : metrics) t.columns.push_back(Header(*d));
  t.columns.push_back("status");
  for (const TrialRecord& r : trials) {
    std::vector<std::string> row = TrialCells(r);
    for (const auto* d : metrics) row.push_back(Cell(r.Value("", d->name), d->unit));
    row.push_back(r.trial.message.empty() ? r.trial.status : r.trial.status + ": " + r.trial.message);
    t.rows.push_back(std::move(row));
  }
  return t;
}

ReportTable ObjectsTable(const std::vector<TrialRecord>& trials) {
  const auto metrics = PresentMetrics(trials, true);
  ReportTable t{kTrialColumns, {}};
  for (const char* c : {"object", "gt type", "model type"}) t.columns.push_back(c);
  for (const auto* d : metrics) t.columns.push_back(Header(*d));
  for (const TrialRecord& r : trials)
    for (const eval::ObjectRow& o : r.objects) {
      std::vector<std::string> row = TrialCells(r);
      for (const std::string& c : {o.object_name, o.gt_type, o.model_type}) row.push_back(c);
      for (const auto* d : metrics) row.push_back(Cell(r.Value(o.object_name, d->name), d->unit));
      t.rows.push_back(std::move(row));
    }
  return t;
}

// Per (scene, object, method, gripper): means over the trials of the summary metrics, the grasps summed.
struct ObjectSummary {
  std::string gt_type;
  int n = 0, modelled = 0;
  std::map<std::string, std::pair<double, int>> sums;  // metric -> (sum, count)
  double tried = 0, held = 0;
};
using SummaryKey = std::tuple<std::string, std::string, std::string, std::string>;
std::map<SummaryKey, ObjectSummary> SummarizeObjects(const std::vector<TrialRecord>& trials) {
  std::map<SummaryKey, ObjectSummary> out;
  for (const TrialRecord& r : trials)
    for (const eval::ObjectRow& o : r.objects) {
      ObjectSummary& s = out[{r.trial.scene, o.object_name, r.trial.method, r.trial.gripper}];
      s.gt_type = o.gt_type;
      ++s.n;
      s.modelled += o.model_type != "none";
      for (const char* m : kSummaryMetrics)
        if (const auto v = r.Value(o.object_name, m)) {
          s.sums[m].first += *v;
          ++s.sums[m].second;
        }
      s.tried += r.Value(o.object_name, "grasps_tried").value_or(0.0);
      s.held += r.Value(o.object_name, "grasps_held").value_or(0.0);
    }
  return out;
}
std::optional<double> Mean(const ObjectSummary& s, const std::string& metric) {
  const auto it = s.sums.find(metric);
  if (it == s.sums.end() || it->second.second == 0) return std::nullopt;
  return it->second.first / it->second.second;
}

ReportTable SummaryTable(const std::map<SummaryKey, ObjectSummary>& summary) {
  ReportTable t{{"scene", "object", "method", "gripper", "gt type", "modelled"}, {}};
  for (const char* m : kSummaryMetrics) t.columns.push_back("mean " + Header(*eval::FindMetric(m)));
  t.columns.push_back("grasps held/tried");
  for (const auto& [key, s] : summary) {
    std::vector<std::string> row = {std::get<0>(key), std::get<1>(key), std::get<2>(key), std::get<3>(key), s.gt_type,
                                    std::to_string(s.modelled) + "/" + std::to_string(s.n)};
    for (const char* m : kSummaryMetrics) row.push_back(Cell(Mean(s, m), eval::FindMetric(m)->unit));
    row.push_back(Fixed(s.held, 0) + "/" + Fixed(s.tried, 0));
    t.rows.push_back(std::move(row));
  }
  return t;
}

// Both methods on the same scans, per object side by side.
ReportTable ComparisonTable(const std::map<SummaryKey, ObjectSummary>& summary, const std::string& a, const std::string& b) {
  ReportTable t{{"scene", "object", "gripper", "gt type"}, {}};
  for (const char* m : kComparedMetrics)
    for (const std::string& method : {a, b}) t.columns.push_back(method + " " + Header(*eval::FindMetric(m)));
  for (const auto& [key, s] : summary) {
    if (std::get<2>(key) != a) continue;
    const auto other = summary.find({std::get<0>(key), std::get<1>(key), b, std::get<3>(key)});
    if (other == summary.end()) continue;
    std::vector<std::string> row = {std::get<0>(key), std::get<1>(key), std::get<3>(key), s.gt_type};
    for (const char* m : kComparedMetrics)
      for (const ObjectSummary* x : {&s, &other->second}) row.push_back(Cell(Mean(*x, m), eval::FindMetric(m)->unit));
    t.rows.push_back(std::move(row));
  }
  return t;
}

// Rows: ground-truth types; columns: the model types they were modelled as.
ReportTable ConfusionTable(const std::vector<TrialRecord>& trials) {
  std::map<std::pair<std::string, std::string>, int> count;
  std::set<std::string> gt_types, model_types;
  for (const TrialRecord& r : trials)
    for (const eval::ObjectRow& o : r.objects) {
      ++count[{o.gt_type, o.model_type}];
      gt_types.insert(o.gt_type);
      model_types.insert(o.model_type);
    }
  ReportTable t{{"gt type \\ model type"}, {}};
  for (const auto& m : model_types) t.columns.push_back(m);
  for (const auto& g : gt_types) {
    std::vector<std::string> row = {g};
    for (const auto& m : model_types) row.push_back(std::to_string(count[{g, m}]));
    t.rows.push_back(std::move(row));
  }
  return t;
}

// Per method, the grasps that held over all its trials, with the Wilson 95% interval; one series per
// gripper.
BarChart SuccessByMethod(const std::vector<TrialRecord>& trials, const std::vector<std::string>& methods,
                         const std::vector<std::string>& grippers) {
  BarChart c{"Grasp success by method (95% Wilson interval)", "success rate", methods, {}, 1.0};
  for (const std::string& g : grippers) {
    BarSeries b{grippers.size() > 1 ? g : "grasps held", {}, {}, {}};
    for (const std::string& m : methods) {
      double held = 0, tried = 0;
      for (const TrialRecord& t : trials)
        if (t.trial.method == m && t.trial.gripper == g) {
          held += t.Value("", "grasp_successes").value_or(0.0);
          tried += t.Value("", "grasp_trials").value_or(0.0);
        }
      if (tried == 0) {
        b.value.push_back(std::nan("")), b.lo.push_back(std::nan("")), b.hi.push_back(std::nan(""));
        continue;
      }
      const auto [lo, hi] = eval::WilsonInterval(static_cast<int>(held), static_cast<int>(tried));
      b.value.push_back(held / tried), b.lo.push_back(lo), b.hi.push_back(hi);
    }
    c.series.push_back(std::move(b));
  }
  return c;
}

// The stages the trials timed, in the order they first appear.
std::vector<std::string> Stages(const std::vector<TrialRecord>& trials) {
  std::vector<std::string> stages;
  for (const TrialRecord& t : trials)
    for (const auto& [stage, seconds] : t.timings)
      if (std::find(stages.begin(), stages.end(), stage) == stages.end()) stages.push_back(stage);
  return stages;
}

// Mean seconds per stage, one series per method.
BarChart TimePerStage(const std::vector<TrialRecord>& trials, const std::vector<std::string>& methods) {
  BarChart c{"Time per stage (mean over trials)", "seconds", Stages(trials), {}, std::nullopt};
  for (const std::string& m : methods) {
    BarSeries b{m, {}, {}, {}};
    for (const std::string& stage : c.categories) {
      double sum = 0;
      int n = 0;
      for (const TrialRecord& t : trials)
        for (const auto& [st, seconds] : t.timings)
          if (t.trial.method == m && st == stage && std::isfinite(seconds)) sum += seconds, ++n;
      b.value.push_back(n ? sum / n : std::nan(""));
    }
    c.series.push_back(std::move(b));
  }
  return c;
}

// The mean of the objects' Chamfer distances of the trials `take` admits, and the half width of its
// 95% interval (1.96 standard errors); NaN when there are none.
template <class Take>
std::pair<double, double> MeanChamfer(const std::vector<TrialRecord>& trials, Take take) {
  std::vector<double> v;
  for (const TrialRecord& t : trials)
    if (take(t))
      for (const eval::ObjectRow& o : t.objects)
        if (const auto x = t.Value(o.object_name, "chamfer")) v.push_back(*x);
  if (v.empty()) return {std::nan(""), std::nan("")};
  double sum = 0, sq = 0;
  for (double x : v) sum += x;
  const double mean = sum / static_cast<double>(v.size());
  for (double x : v) sq += (x - mean) * (x - mean);
  const double n = static_cast<double>(v.size());
  return {mean, v.size() > 1 ? 1.96 * std::sqrt(sq / (n - 1) / n) : 0.0};
}

// The model error (mean Chamfer distance, 95% interval of the mean): against the noise multiplier,
// one series per sensor, when the run has several; otherwise per sensor, one series per method.
BarChart ErrorPlot(const std::vector<TrialRecord>& trials, const std::vector<std::string>& methods) {
  std::vector<std::string> sensors;
  std::vector<double> noise;
  for (const TrialRecord& t : trials) {
    if (std::find(sensors.begin(), sensors.end(), t.trial.sensor) == sensors.end()) sensors.push_back(t.trial.sensor);
    if (std::find(noise.begin(), noise.end(), t.trial.noise) == noise.end()) noise.push_back(t.trial.noise);
  }
  std::sort(noise.begin(), noise.end());
  BarChart c{"", "mm", {}, {}, std::nullopt};
  const auto add = [&](BarSeries& b, std::pair<double, double> m) {
    b.value.push_back(m.first), b.lo.push_back(std::max(0.0, m.first - m.second)), b.hi.push_back(m.first + m.second);
  };
  if (noise.size() > 1) {
    c.title = "Model error against sensor noise (mean Chamfer distance, 95% interval of the mean)";
    for (double k : noise) c.categories.push_back("noise " + NoiseLabel(k));
    for (const std::string& sensor : sensors) {
      BarSeries b{sensor, {}, {}, {}};
      for (double k : noise) add(b, MeanChamfer(trials, [&](const TrialRecord& t) { return t.trial.sensor == sensor && t.trial.noise == k; }));
      c.series.push_back(std::move(b));
    }
    return c;
  }
  c.title = "Model error by sensor (mean Chamfer distance, 95% interval of the mean)";
  c.categories = sensors;
  for (const std::string& m : methods) {
    BarSeries b{m, {}, {}, {}};
    for (const std::string& sensor : sensors)
      add(b, MeanChamfer(trials, [&](const TrialRecord& t) { return t.trial.method == m && t.trial.sensor == sensor; }));
    c.series.push_back(std::move(b));
  }
  return c;
}

// The page of one trial: its measurements (per object and for the trial), grasps and its gallery
// images (the last `images` entries of the gallery). Its timings are on the timings page.
Status WriteTrialPage(const fs::path& dir, const std::string& file, const TrialRecord& r, const std::vector<GalleryEntry>& images,
                      const std::vector<ColourScale>& scales) {
  Report page;
  page.title = "Trial " + std::to_string(r.trial.trial_id) + ": " + r.trial.scene + ", " + r.trial.sensor + " noise " +
               NoiseLabel(r.trial.noise) + ", seed " +
               std::to_string(r.trial.seed) + ", " + r.trial.method + ", " + r.trial.gripper;
  page.links.push_back({"index.html", "← experiment report"});
  page.summary = "Status: " + (r.trial.message.empty() ? r.trial.status : r.trial.status + ": " + r.trial.message) +
                 ". Artifacts (scan, model, grasps, metrics): " + r.trial.artifacts + ", beside the results database.";
  std::vector<TrialRecord> one = {r};
  page.tables.push_back({"Objects", ObjectsTable(one)});
  ReportTable trial{{"metric", "unit", "value", "definition"}, {}};
  for (const eval::Measurement& m : r.measurements)
    if (m.object.empty()) trial.rows.push_back({m.metric, m.unit, Cell(m.value, m.unit), eval::FindMetric(m.metric) ? eval::FindMetric(m.metric)->definition : ""});
  page.tables.push_back({"The trial", trial});
  ReportTable grasps{{"object", "grasp", "ε planned", "ε on ground truth", "contact error mm", "lift m", "outcome"}, {}};
  for (const eval::GraspRow& g : r.grasps)
    grasps.rows.push_back({g.object_name, std::to_string(g.grasp_index), Fixed(g.epsilon, 4), g.epsilon_on_gt ? Fixed(*g.epsilon_on_gt, 4) : "–",
                           g.contact_error_mm ? Fixed(*g.contact_error_mm, 2) : "–", Fixed(g.lift_m, 3), g.outcome});
  page.tables.push_back({"Executed grasps", grasps});
  page.gallery = images;
  for (GalleryEntry& g : page.gallery) g.link.clear();
  page.colour_scales = scales;
  page.gallery_columns = 2;
  return WriteHtmlReport(dir / file, page);
}

// A trial's file-name stem: <scene>_<sensor>_seed<N>[_method], from its artifact folder.
std::string TrialStem(const TrialRecord& r) {
  const fs::path a(r.trial.artifacts);
  return a.parent_path().filename().string() + "_" + a.filename().string();
}

// The timings page: every wall-clock figure of the report, kept apart from the results, which a
// seed reproduces byte for byte: the run's start, seconds per trial and stage and their means per
// method, and the sensor page's build and scan times.
Status WriteTimingsPage(const fs::path& dir, const LoadedRun& run, const std::vector<std::string>& methods,
                        const std::optional<SensorPage>& sensors) {
  Report page;
  page.title = "Timings of run " + run.run.run_id;
  page.links.push_back({"index.html", "← experiment report"});
  double seconds = 0;
  for (const TrialRecord& t : run.trials)
    for (const auto& [stage, s] : t.timings) seconds += std::isfinite(s) ? s : 0.0;
  std::ostringstream sum;
  sum << "Run " << run.run.run_id << " started " << (run.run.started_utc.empty() ? "at a time not recorded" : run.run.started_utc) << ": "
      << Fixed(seconds, 1) << " s of trial stages (wall clock, summed over trials that ran at once).";
  if (sensors) sum << " The sensor page was built in " << Fixed(sensors->seconds, 1) << " s.";
  sum << "\n\nThese figures change from run to run and with the number of threads; the rest of the report does not.";
  page.summary = sum.str();
  const char* const plot = "plot_time_per_stage.svg";
  const BarChart chart = TimePerStage(run.trials, methods);
  if (Status s = core::WriteTextFile(dir / "img" / plot, BarChartSvg(chart)); !s) return s;
  page.figures.push_back({std::string("img/") + plot, chart.title, ""});
  const std::vector<std::string> stages = Stages(run.trials);
  ReportTable trials{kTrialColumns, {}};
  for (const std::string& s : stages) trials.columns.push_back(s + " s");
  for (const TrialRecord& r : run.trials) {
    std::vector<std::string> row = TrialCells(r);
    for (const std::string& s : stages) {
      std::optional<double> v;
      for (const auto& [stage, sec] : r.timings)
        if (stage == s) v = sec;
      row.push_back(v ? Fixed(*v, 3) : "–");
    }
    trials.rows.push_back(std::move(row));
  }
  page.tables.push_back({"Seconds per trial and stage", trials});
  if (sensors) {
    ReportTable scans{{"sensor", "scan ms"}, {}};
    for (const SensorPageRow& r : sensors->rows) scans.rows.push_back({r.sensor, r.status.ok() ? Fixed(r.scan_ms, 0) : "–"});
    page.tables.push_back({"Sensor page: the noisy scan of each preset", scans});
  }
  return WriteHtmlReport(dir / kTimingsPageFile, page);
}

std::string MarkdownTable(const ReportTable& t) {
  std::string out = "|";
  for (const auto& c : t.columns) out += " " + c + " |";
  out += "\n|";
  for (std::size_t i = 0; i < t.columns.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& row : t.rows) {
    out += "|";
    for (const auto& c : row) out += " " + c + " |";
    out += "\n";
  }
  return out;
}

}  // namespace

Status WriteRunReport(const fs::path& dir, const fs::path& database, const std::string& run_id, const ExperimentReportOptions& o) {
  auto loaded = LoadRun(database, run_id);
  if (!loaded.ok()) return loaded.status();
  const LoadedRun& run = loaded.value();
  std::error_code ec;
  fs::create_directories(dir / "img", ec);
  if (ec) return Status::Fail(dir.string() + ": cannot create: " + ec.message());
  Report rep;
  const std::string name = run.config.value("name", run.run.experiment);
  rep.title = "scan2grasp: experiment " + name;
  int failed = 0;
  double grasps = 0, held = 0;
  for (const TrialRecord& t : run.trials) {
    failed += t.trial.status != "ok";
    grasps += t.Value("", "grasp_trials").value_or(0.0);
    held += t.Value("", "grasp_successes").value_or(0.0);
  }
  const std::vector<std::string> methods = run.config.value("methods", std::vector<std::string>{});
  std::vector<std::string> run_methods = methods, grippers;
  for (const TrialRecord& t : run.trials) {
    if (std::find(run_methods.begin(), run_methods.end(), t.trial.method) == run_methods.end()) run_methods.push_back(t.trial.method);
    if (std::find(grippers.begin(), grippers.end(), t.trial.gripper) == grippers.end()) grippers.push_back(t.trial.gripper);
  }
  std::string gripper_names;
  for (const std::string& g : grippers) gripper_names += (gripper_names.empty() ? "" : ", ") + g;
  std::ostringstream sum;
  sum << "Run " << run.run.run_id << " (code " << run.run.git_describe << ", configuration " << run.run.config_hash
      << "): " << run.trials.size() << " trials, " << failed << " failed. Scenes: " << ConfigList(run.config, "scenes") << ". Sensors: " << ConfigList(run.config, "sensors")
      << ". Noise multipliers: " << ConfigList(run.config, "noise") << ". Seeds: " << ConfigList(run.config, "seeds") << ". Methods: " << ConfigList(run.config, "methods") << ".\n\n"
      << "Every trial scans the ground-truth scene with the simulated sensor, models the scan, plans "
      << gripper_names << " grasps on the model and executes the best "
      << run.config.value("grasps_per_object", 0) << " per object on the ground truth in Bullet. Grasps: " << Fixed(held, 0)
      << " of " << Fixed(grasps, 0) << " held.\n\n"
      << "Distances between uniform area-weighted surface samples (" << run.config.value("metric_samples", 0)
      << " per mesh, seeded by the trial) and the other surface; each ground-truth object is matched to at most one model "
         "object. The README defines every column. A dash means not applicable or not modelled.";
  rep.summary = sum.str();
  const auto summary = SummarizeObjects(run.trials);
  rep.tables.push_back({"Per object, mean over seeds", SummaryTable(summary)});
  if (methods.size() == 2)
    rep.tables.push_back({methods[0] + " vs " + methods[1] + ", per object (mean over the same seeds' scans)",
                          ComparisonTable(summary, methods[0], methods[1])});
  rep.tables.push_back({"Model types by ground-truth type (objects over all trials)", ConfusionTable(run.trials)});
  rep.tables.push_back({"Trials", TrialsTable(run.trials)});
  rep.tables.push_back({"Objects", ObjectsTable(run.trials)});
  TrialGalleryOptions go;
  go.image_width = o.image_width;
  go.image_height = o.image_height;
  rep.colour_scales.push_back(ModelErrorScale(go));
  rep.gallery_columns = 2;  // each trial's two views side by side
  // The trials' images and pages, in parallel (the renders themselves take turns); the gallery in
  // trial order.
  std::vector<std::vector<GalleryEntry>> images(run.trials.size());
  std::vector<Status> outcome(run.trials.size());
  tbb::parallel_for(std::size_t{0}, run.trials.size(), [&](std::size_t i) {
    const TrialRecord& t = run.trials[i];
    std::ostringstream caption;
    caption << t.trial.scene << ", " << t.trial.sensor << (t.trial.noise == 1.0 ? "" : " noise " + NoiseLabel(t.trial.noise)) << ", seed "
            << t.trial.seed << ", " << t.trial.method << ", " << t.trial.gripper;
    Status s = RenderTrialGallery(run.root / t.trial.artifacts, t.trial.scene, dir / "img", TrialStem(t), caption.str(), go, images[i]);
    if (!s) {
      outcome[i] = Status::Fail("report of trial " + std::to_string(t.trial.trial_id) + " (" + t.trial.artifacts + "): " + s.message());
      return;
    }
    const std::string page = "trial_" + std::to_string(t.trial.trial_id) + ".html";
    outcome[i] = WriteTrialPage(dir, page, t, images[i], rep.colour_scales);
    for (GalleryEntry& g : images[i]) g.link = page;
  });
  for (std::size_t i = 0; i < run.trials.size(); ++i) {
    if (!outcome[i]) return outcome[i];
    rep.gallery.insert(rep.gallery.end(), images[i].begin(), images[i].end());
  }
  // The plots, as SVG files beside the page.
  const std::pair<const char*, BarChart> plots[] = {{"plot_error.svg", ErrorPlot(run.trials, run_methods)},
                                                    {"plot_success_by_method.svg", SuccessByMethod(run.trials, run_methods, grippers)}};
  for (const auto& [file, chart] : plots) {
    if (Status s = core::WriteTextFile(dir / "img" / file, BarChartSvg(chart)); !s) return s;
    rep.figures.push_back({std::string("img/") + file, chart.title, ""});
  }
  std::optional<SensorPage> sensors;
  if (o.sensor_page) {
    SensorPageOptions po;
    po.scene = run.config.value("sensor_page_scene", std::string("tabletop/mixed"));
    po.image_width = o.image_width;
    po.image_height = o.image_height;
    po.back_link = "index.html";
    auto page = WriteSensorPage(dir, po);
    if (!page.ok()) return page.status();
    sensors = std::move(page).value();
    rep.links.push_back({kSensorPageFile, "Sensor page: scene " + sensors->scene + " scanned by every sensor preset (" +
                                              std::to_string(sensors->rows.size()) + ")"});
  }
  if (Status s = WriteTimingsPage(dir, run, run_methods, sensors); !s) return s;
  rep.links.push_back({kTimingsPageFile, "Timings: the run's start, seconds per trial and stage" +
                                             std::string(sensors ? ", the sensor page's scans" : "")});
  std::string md = "# " + rep.title + "\n\n" + rep.summary + "\n";
  for (std::size_t i = 0; i + 2 < rep.tables.size(); ++i)  // all but the long Trials and Objects tables
    md += "\n## " + rep.tables[i].first + "\n\n" + MarkdownTable(rep.tables[i].second);
  if (Status s = core::WriteTextFile(dir / "summary.md", md); !s) return s;
  return WriteHtmlReport(dir / "index.html", rep);
}

}  // namespace s2g::reports
