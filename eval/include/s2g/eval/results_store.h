#pragma once
/// The results database of experiments (SQLite, WAL). Tables: `runs` (one per invocation of an
/// experiment), `trials` (a scene × sensor × seed × method run), `objects` (a trial's ground-truth
/// objects and their model types), `measurements` (the long table of the trial record:
/// run_id, trial_id, object, metric, unit, value; measurements.h) and `grasps` (one per executed
/// grasp). The wall-clock values live apart, in the timings database beside it (TimingsPath:
/// results.timings.sqlite), attached as `timing`: `timings` (seconds per trial and stage) and
/// `run_times` (each run's start), so the results file is the same, byte for byte, for a seed.
/// Queries (Select) see both files' tables.
/// Conventions: lengths are in millimetres where the column name says `_mm`, metres where it says
/// `_m`, and as the unit column says in `measurements`; a NaN double is stored as NULL and read back
/// as NaN; an empty std::optional is stored as NULL. Seeds are stored as the 64-bit two's-complement
/// INTEGER of the uint64.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/eval/measurements.h"

namespace s2g::eval {

/// One experiment run (an invocation of an experiment file).
struct RunRow {
  std::string run_id;        ///< unique name of the run (RunExperiment: `<experiment>-<k>`)
  std::string started_utc;   ///< ISO 8601 UTC, e.g. from CurrentUtcTimestamp() (kept with the timings)
  std::string experiment;    ///< experiment name or file
  std::string git_describe;  ///< `git describe --always --dirty --tags` of the code that ran (at its build)
  std::string config_json;   ///< the resolved experiment configuration
  std::string config_hash;   ///< ConfigHash(config_json): runs of one configuration share it
};

/// 64-bit FNV-1a of a configuration's JSON text, as 16 hex digits.
std::string ConfigHash(const std::string& config_json);

/// What identifies a trial within a run (used to resume a run).
/// One trial: a scene scanned by a sensor with a seed, modelled by a method, grasped and scored.
struct TrialRow {
  std::string run_id;
  std::int64_t trial_id = 0;  ///< unique within the run: the trial's index in the experiment's sweep
  std::string scene;
  std::string sensor;
  std::uint64_t seed = 0;
  std::string method;
  std::string gripper = "panda";  ///< the gripper's name (a built-in one, or a gripper file's stem)
  double noise = 1.0;         ///< the sensor's noise multiplier
  std::string status = "ok";  ///< "ok" or "failed"
  std::string message;        ///< human-readable detail (empty when ok)
  std::string artifacts;      ///< the trial's artifact folder, relative to the database's folder
};

/// A ground-truth object of a trial and what the model made of it.
struct ObjectRow {
  std::string object_name;  ///< ground-truth object name (scene file)
  std::string gt_type;      ///< world.json type of the ground truth, e.g. "cylinder"
  std::string model_type;   ///< type of the matched model object, or "none"
};

/// One executed grasp.
struct GraspRow {
  std::string object_name;
  std::int64_t grasp_index = 0;  ///< 0, 1, ... over the grasps executed on this object in the trial
  double epsilon = 0.0;          ///< grasp quality (epsilon metric) as planned
  bool success = false;
  double lift_m = 0.0;  ///< height the object was lifted (metres)
  std::optional<double> epsilon_on_gt;     ///< ε of the planned grasp re-closed on the ground truth
  std::optional<double> contact_error_mm;  ///< planned contacts to where the pads first touched
  std::string outcome;                     ///< grasp::TrialFailureName
};

/// Everything the store keeps of one trial (measurements.h): its row, its objects, its
/// measurements, its timings (seconds per stage, kept apart: they are not reproducible) and its
/// executed grasps.
struct TrialRecord {
  TrialRow trial;
  std::vector<ObjectRow> objects;
  std::vector<Measurement> measurements;
  std::vector<std::pair<std::string, double>> timings;
  std::vector<GraspRow> grasps;
  /// The measurement of `metric` for `object` ("" the trial), if recorded.
  std::optional<double> Value(const std::string& object, const std::string& metric) const;
};

/// Current time as ISO 8601 UTC with seconds, e.g. "2024-05-01T12:34:56Z".
std::string CurrentUtcTimestamp();

/// An open results database. Move-only; its methods are safe to call from several threads (they
/// serialise on an internal mutex). Every write runs in an explicit transaction; InsertTrial writes
/// a trial's whole record atomically, so a trial that Trials lists is complete.
/// Failures come back as a Status naming the database file and SQLite's message.
class ResultsStore {
 public:
  /// Opens (creating it and its schema when absent) the database file at `path`.
  static core::Result<ResultsStore> Open(const std::string& path);

  ~ResultsStore();
  ResultsStore(ResultsStore&&) noexcept;
  ResultsStore& operator=(ResultsStore&&) noexcept;

  /// The path the store was opened with.
  const std::string& path() const;

  /// Adds a run; fails when the run_id exists.
  core::Status InsertRun(const RunRow& run);
  /// Adds a trial with its objects, measurements, timings and grasps in one transaction (all or
  /// nothing). The run must exist; fails when the trial_id or the trial key already exists in the
  /// run.
  core::Status InsertTrial(const TrialRecord& record);

  core::Result<bool> HasRun(const std::string& run_id) const;

  /// All runs, in insertion order.
  core::Result<std::vector<RunRow>> Runs() const;
  /// The run's trial rows, by trial_id.
  core::Result<std::vector<TrialRow>> Trials(const std::string& run_id) const;
  /// The result of a read-only SQL statement, every value as text (NULL as ""), for printing.
  struct Table {
    std::vector<std::string> columns;
    std::vector<std::vector<std::string>> rows;
  };
  /// Runs one read-only SQL statement (SELECT ...); refuses one that would write, naming it.
  core::Result<Table> Select(const std::string& sql) const;
  /// The run's whole trial records, by trial_id (objects, measurements and grasps in insertion
  /// order).
  core::Result<std::vector<TrialRecord>> Records(const std::string& run_id) const;

 private:
  struct Impl;
  explicit ResultsStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace s2g::eval
