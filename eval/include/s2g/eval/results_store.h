#pragma once
/// The results database of experiments (SQLite). One row per run, one per trial (a scene × sensor ×
/// seed × method run), one per ground-truth object of a trial and one per executed grasp.
/// Conventions: lengths in the database are in millimetres where the column name says `_mm`, metres
/// where it says `_m`; a NaN double is stored as NULL and read back as NaN; an empty std::optional
/// is stored as NULL. Seeds are stored as the 64-bit two's-complement INTEGER of the uint64.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "s2g/core/status.h"

namespace s2g::eval {

/// One experiment run (an invocation of an experiment file).
struct RunRow {
  std::string run_id;        ///< unique name of the run
  std::string started_utc;   ///< ISO 8601 UTC, e.g. from CurrentUtcTimestamp()
  std::string experiment;    ///< experiment name or file
  std::string git_describe;  ///< `git describe --always --dirty --tags` of the code that ran (at its build)
  std::string config_json;   ///< the resolved experiment configuration
  std::string config_hash;   ///< ConfigHash(config_json): runs of one configuration share it
};

/// 64-bit FNV-1a of a configuration's JSON text, as 16 hex digits.
std::string ConfigHash(const std::string& config_json);

/// What identifies a trial within a run (used to resume a run).
struct TrialKey {
  std::string scene;
  std::string sensor;
  std::uint64_t seed = 0;
  std::string method;
};

/// One trial: a scene scanned by a sensor with a seed, modelled by a method, grasped and scored.
struct TrialRow {
  std::string run_id;
  std::int64_t trial_id = 0;  ///< unique within the run
  std::string scene;
  std::string sensor;
  std::uint64_t seed = 0;
  std::string method;
  std::string status = "ok";              ///< "ok" or a failure category
  std::string message;                    ///< human-readable detail (empty when ok)
  std::int64_t scan_points = 0;           ///< valid points in the scan
  std::int64_t model_objects = 0;         ///< objects in the world model
  std::optional<double> mean_chamfer_mm;  ///< over the ground-truth objects that were modelled
  std::optional<double> mean_fscore;
  std::int64_t grasp_trials = 0;
  std::int64_t grasp_successes = 0;
  /// The grasp-transfer figures of the trial's grasps (planned on the model, run on the ground
  /// truth): the Wilson 95% interval of their success rate, the mean ε of the planned grasps
  /// re-evaluated on the ground-truth objects, the mean planned-to-touched contact distance.
  std::optional<double> grasp_success_ci95_lo, grasp_success_ci95_hi;
  std::optional<double> mean_epsilon_on_gt;
  std::optional<double> mean_contact_error_mm;
  double seconds_scan = 0.0;  ///< wall-clock seconds per stage
  double seconds_model = 0.0;
  double seconds_grasp = 0.0;
  double seconds_eval = 0.0;

  TrialKey key() const { return {scene, sensor, seed, method}; }
};

/// Metrics of one ground-truth object within a trial. Metrics that do not apply (no model for the
/// object, a radius error for a box) are empty.
struct ObjectRow {
  std::string run_id;
  std::int64_t trial_id = 0;
  std::string object_name;  ///< ground-truth object name (scene file)
  std::string gt_type;      ///< world.json type of the ground truth, e.g. "cylinder"
  std::string model_type;   ///< type of the matched model object, or "none"
  std::optional<double> chamfer_mm;
  std::optional<double> hausdorff_mm;
  std::optional<double> fscore;
  std::optional<double> precision;
  std::optional<double> recall;
  std::optional<double> radius_error_mm;  ///< signed, model − gt
  std::optional<double> height_error_mm;  ///< signed, model − gt
  std::optional<double> axis_error_deg;
  std::optional<double> size_error_mm;  ///< max abs per-axis box size error
  std::optional<double> rotation_error_deg;
  std::optional<double> center_error_mm;
  std::optional<double> profile_rms_mm;  ///< outer-profile RMS of a surface of revolution (CompareProfiles)
  std::optional<bool> grasp_success;  ///< whether the object was grasped, when tried
};

/// One executed grasp.
struct GraspRow {
  std::string run_id;
  std::int64_t trial_id = 0;
  std::string object_name;
  std::int64_t grasp_index = 0;  ///< 0, 1, ... over the grasps executed on this object in the trial
  double epsilon = 0.0;          ///< grasp quality (epsilon metric) as planned
  bool success = false;
  double lift_m = 0.0;  ///< height the object was lifted (metres)
  std::optional<double> epsilon_on_gt;     ///< ε of the planned grasp re-closed on the ground truth
  std::optional<double> contact_error_mm;  ///< planned contacts to where the pads first touched
  std::string outcome;                     ///< grasp::TrialFailureName
};

/// Current time as ISO 8601 UTC with seconds, e.g. "2024-05-01T12:34:56Z".
std::string CurrentUtcTimestamp();

/// An open results database. Move-only; its methods are safe to call from several threads (they
/// serialise on an internal mutex). Every write runs in an explicit transaction; InsertTrial writes
/// a trial and its object and grasp rows atomically, so a trial that HasTrial reports is complete.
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
  /// Adds a trial with its object and grasp rows in one transaction (all or nothing). The run must
  /// exist; fails when the trial_id or the trial key already exists in the run, or when a row's
  /// run_id/trial_id differ from the trial's.
  core::Status InsertTrial(const TrialRow& trial, const std::vector<ObjectRow>& objects = {},
                           const std::vector<GraspRow>& grasps = {});
  /// Adds object rows (one transaction) to an existing trial.
  core::Status InsertObjects(const std::vector<ObjectRow>& objects);
  /// Adds grasp rows (one transaction) to an existing trial.
  core::Status InsertGrasps(const std::vector<GraspRow>& grasps);

  core::Result<bool> HasRun(const std::string& run_id) const;
  /// Whether the run already holds a trial with this key (to skip it when resuming).
  core::Result<bool> HasTrial(const std::string& run_id, const TrialKey& key) const;

  /// All runs, in insertion order.
  core::Result<std::vector<RunRow>> Runs() const;
  /// The run's trials, by trial_id.
  core::Result<std::vector<TrialRow>> Trials(const std::string& run_id) const;
  /// The run's object rows, by trial_id then insertion order.
  core::Result<std::vector<ObjectRow>> Objects(const std::string& run_id) const;
  /// The run's grasp rows, by trial_id then insertion order.
  core::Result<std::vector<GraspRow>> Grasps(const std::string& run_id) const;

 private:
  struct Impl;
  explicit ResultsStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace s2g::eval
