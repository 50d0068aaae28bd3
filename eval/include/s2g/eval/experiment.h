#pragma once
/// Experiments: scene x sensor x seed sweeps of scan -> model -> grasp -> eval against ground truth,
/// with every trial's results stored in SQLite and its artifacts (scan, model, grasps, metrics) on disk.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "s2g/eval/results_store.h"
#include "s2g/eval/scene_eval.h"
#include "s2g/grasp/planner.h"
#include "s2g/grasp/trial.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/sim/sensor.h"

namespace s2g::eval {

struct TrialSpec {
  std::string scene;   ///< built-in scene name or scene file
  std::string sensor;  ///< sensor model; empty = the scene's own
  std::uint64_t seed = 0;
  std::string method = "autonomous";
  std::string gripper = "panda";  ///< a built-in gripper's name or a gripper file (grasp::LoadGripper)
  double noise = 1.0;  ///< the sensor's noise magnitudes multiplied by this (sim::Params::ScaleNoise)
};
/// A gripper's name in the results (the trials table, folder names, reports): a built-in gripper's
/// name, or a gripper file's stem.
std::string GripperLabel(const std::string& gripper);

struct ExperimentSpec {
  std::string name = "default";
  std::vector<std::string> scenes;
  std::vector<std::string> sensors = {"kinect_v1"};
  std::vector<std::uint64_t> seeds = {1, 2, 3};
  /// Noise multipliers: every sensor's noise magnitudes (its sigmas, sim::Params::AddNoise) scaled
  /// by each in turn, 1 being the sensor as shipped.
  std::vector<double> noise = {1.0};
  /// "autonomous" (modeling/autonomous.h) and/or "supervised" (modeling/supervised.h, with the seeds
  /// of the simulated supervisor, eval/supervisor.h): every trial runs once per method, on the same scan.
  std::vector<std::string> methods = {"autonomous"};
  /// How each scene is scanned: "first" (one view, the scene's sensor pose) or "scene" (the scene's
  /// `sensor.views`, overlaid with the default registration error of sim/multi_view.h, as the
  /// supervised-modeling paper's scans are; a scene without views is scanned from its one pose).
  std::string views = "first";
  int grasps_per_object = 2;          ///< best planned grasps executed in Bullet per object
  /// The grippers, each a trial dimension: built-in names (grasp/grippers/: barrett_bh8, panda,
  /// robotiq_2f85) or gripper files (a relative path is read against the experiment file's folder).
  std::vector<std::string> grippers = {"panda"};
  /// How the grasps are executed in Bullet (the experiment file's `grasp:` mapping; grasp/trial.h).
  grasp::TrialOptions grasp_trial;
  std::size_t metric_samples = 20000;  ///< surface samples per mesh for the distances
  /// The scene that the report's sensor page scans with every sensor preset (built-in name or file).
  std::string sensor_page_scene = "tabletop/mixed";
  core::Status Validate() const;
  /// The sweep, scene-major: scenes x sensors x noise x seeds x methods x grippers.
  std::vector<TrialSpec> Trials() const;
};

/// The default experiment: the three built-in scenes x seeds 1, 2, 3 with the Kinect v1, each
/// modeled by both methods.
ExperimentSpec DefaultExperiment();
/// Reads an experiment file (YAML: name, scenes, sensors, noise, seeds, method or methods, views,
/// grasps_per_object, gripper or grippers, grasp, metric_samples, sensor_page_scene).
core::Result<ExperimentSpec> LoadExperiment(const std::filesystem::path& path);

/// One executed grasp: planned on the model, run on the ground truth.
struct GraspOutcome {
  std::string object_name;    ///< the ground-truth object it was run on
  std::uint32_t model_label = 0;
  int rank = 0;               ///< 0 = the planner's best
  grasp::Grasp grasp;
  grasp::TrialResult trial;
  double eps_on_gt = 0.0;  ///< ε of the grasp re-closed on the ground-truth object (grasp::EpsilonOn)
  std::optional<double> contact_error_m;  ///< PlannedContactError
};

/// The planning world of the model's object `i` besides its support: every other modelled object,
/// and the modelled planes (walls, shelf boards) as the slabs the model exports them as
/// (modeling::PlaneSlab), except the one it stands on (the support, which the planner takes as a
/// half-space).
std::vector<core::TriangleMesh> PlanningObstacles(const modeling::WorldModel& world, std::size_t i);

/// Mean distance from a grasp's planned contacts to where the two jaws' pad centres first touched
/// the object in its trial; empty when one did not touch, and for a hand (its fingers touch
/// anywhere along their links, not at a pad centre).
std::optional<double> PlannedContactError(const grasp::Grasp& g, const grasp::TrialResult& t);
/// Per model object: how planning went.
struct GraspPlanSummary {
  std::uint32_t model_label = 0;
  std::string object_name;  ///< matched ground-truth object ("" if none)
  int sampled = 0, collision_free = 0, force_closed = 0;
  /// The spread of the robust ε over the collision-free, force-closed grasps: 10th, 50th and 90th
  /// percentiles (0 when there are none).
  double robust_epsilon_p10 = 0.0, robust_epsilon_p50 = 0.0, robust_epsilon_p90 = 0.0;
  std::string status;
};

struct GraspRunOptions {
  int grasps_per_object = 2;
  grasp::GripperModel gripper = grasp::GripperModel::Panda();
  grasp::GraspPlanOptions plan;
  grasp::TrialOptions trial;
  std::uint64_t seed = 0;
  int threads = 0;  ///< threads of the parallel trials (0 = all cores); the results do not depend on it
};
struct GraspRun {
  std::string gripper;  ///< its name
  std::vector<GraspPlanSummary> plans;
  std::vector<GraspOutcome> outcomes;
};
/// The seed of the Bullet trial of the rank-th grasp on the object labelled `label` in a run of
/// seed `seed` (PlanAndRunGrasps and the grasp-transfer benchmark draw the same).
std::uint64_t GraspTrialSeed(std::uint64_t seed, std::uint32_t label, std::size_t rank);
/// The ground-truth world a grasp on object `target_label` runs in: every object of the scene
/// (terrains static, the rest dynamic with their masses), the support and shelves as static boxes
/// of their real extent, and, when the target stands on no board (placed freely), a 4 m ground slab
/// under its plane. Throws core::Error when no object has that label.
grasp::TrialScene GroundTruthTrialScene(const scenes::Scene& scene, std::uint32_t target_label);
/// Plans grasps on every modeled object matched to a ground-truth object (planes excepted) and runs
/// the best `grasps_per_object` of each in Bullet, on the ground-truth object in the whole
/// ground-truth scene (GroundTruthTrialScene), the trials in parallel.
GraspRun PlanAndRunGrasps(const scenes::Scene& scene, const modeling::WorldModel& world,
                          const GraspRunOptions& options);
/// The grasp-transfer figures of a run of grasps (SceneMetrics::grasps).
GraspRunFigures SummarizeGrasps(const GraspRun& run);

/// grasps.json: plans and executed grasps (world frame, metres).
std::string GraspRunToJson(const GraspRun& run);

struct TrialOutcome {
  TrialSpec spec;
  scenes::Scene scene;
  sim::Scan scan;
  modeling::ModelingResult model;
  GraspRun grasps;
  SceneMetrics metrics;
  double seconds_scan = 0, seconds_model = 0, seconds_grasp = 0, seconds_eval = 0;
  core::Status status;
};
/// A trial's artifacts folder below the experiment folder:
/// trials/<scene>/<sensor>[_noise<k>]_seed<N>[_<method>][_<gripper>] (method when not autonomous,
/// gripper when not panda), names made file-system safe.
std::filesystem::path TrialDir(const TrialSpec& trial, const std::string& sensor);

/// Runs one trial in memory.
TrialOutcome RunTrial(const TrialSpec& trial, const ExperimentSpec& experiment);
/// Writes a trial's artifacts into `dir`: scan.pcd + scan.json, model/, grasps.json, metrics.json.
core::Status WriteTrialArtifacts(const std::filesystem::path& dir, const TrialOutcome& outcome);
/// Adds a run of grasps' figures to the trial's metrics (SceneMetrics::grasps, and per object the
/// grasps tried and held).
void AddGraspResults(const GraspRun& run, SceneMetrics& metrics);
/// The record the results store keeps of a trial (its artifact folder `artifacts`, relative to the
/// database's folder).
TrialRecord MakeTrialRecord(const TrialOutcome& outcome, const std::string& run_id, std::int64_t trial_id,
                            const std::string& artifacts);

/// A deterministic slice of a sweep: the trials whose index i in ExperimentSpec::Trials() has
/// i mod count = index.
struct Shard {
  std::size_t index = 0, count = 1;
};
/// Parses "i/N" (0 <= i < N); the message names --shard and the text.
core::Result<Shard> ParseShard(const std::string& text);

struct RunOptions {
  Shard shard;
  int threads = 0;  ///< trials run at once (0 = all cores); the results do not depend on it
};
/// The resolved configuration of an experiment as JSON (the runs table's config_json; hashed into
/// config_hash).
std::string ConfigJson(const ExperimentSpec& spec);

struct ExperimentResult {
  std::string run_id;
  std::size_t total = 0;    ///< trials of the sweep (of this shard)
  std::size_t resumed = 0;  ///< trials of an earlier, unfinished invocation that were kept, not rerun
  std::size_t ran = 0;      ///< trials run by this invocation
  std::filesystem::path database;
  double seconds = 0.0;
  core::Status status;
};
/// Runs every trial of the experiment (of options.shard) into `out_dir` (results.sqlite, trials/...),
/// options.threads trials at a time. `progress` is called after each trial with (trials finished
/// before it, count, outcome), one call at a time. Resumes: when the database's latest run of
/// the same configuration (config_hash) and code (git_describe) has fewer trials than the experiment
/// (an invocation killed part-way), this one continues it, skipping its finished trials (a trial's
/// rows are written in one transaction, so a killed one left none), instead of starting a new run.
ExperimentResult RunExperiment(const ExperimentSpec& spec, const std::filesystem::path& out_dir,
                               const std::function<void(std::size_t, std::size_t, const TrialOutcome&)>& progress,
                               const RunOptions& options = {});

/// Merges the results databases `inputs` (each a results.sqlite or the folder holding one, with the
/// trials' artifact folders beside it, as `s2g run` writes them) into `out_dir`: runs of one
/// configuration and code revision (shards of one sweep) become one run, their trials and artifacts
/// copied over. Fails, naming both inputs, when a trial is in two of them; writes nothing then (the
/// folder is built aside and renamed into place). `out_dir` must not exist.
core::Status MergeResults(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& out_dir);

}  // namespace s2g::eval
