#include "s2g/eval/results_store.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace s2g::eval {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class eval_ResultsStore : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        fs::temp_directory_path() / ("s2g_eval_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "results.sqlite").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  static RunRow Run() {
    const std::string config = R"({"scenes": ["box_can"], "note": "it's \"quoted\"; DROP TABLE runs;"})";
    return {"run-1", "2024-05-01T12:34:56Z", "sweep_kinect", "v0.1-3-gabcdef", config, ConfigHash(config)};
  }
  static TrialRow Trial(std::int64_t id, std::uint64_t seed) {
    TrialRow t;
    t.run_id = "run-1";
    t.trial_id = id;
    t.scene = "box_can";
    t.sensor = "kinect_v1";
    t.seed = seed;
    t.method = "autonomous";
    t.scan_points = 201345;
    t.model_objects = 3;
    t.mean_chamfer_mm = 1.25;
    t.mean_fscore = 0.875;
    t.grasp_trials = 4;
    t.grasp_successes = 3;
    t.grasp_success_ci95_lo = 0.3006;
    t.grasp_success_ci95_hi = 0.9544;
    t.mean_epsilon_on_gt = 0.0125;
    t.mean_contact_error_mm = 0.75;
    t.seconds_scan = 0.5;
    t.seconds_model = 2.25;
    t.seconds_grasp = 7.0;
    t.seconds_eval = 0.125;
    return t;
  }
  static ObjectRow Object(std::int64_t trial_id, const std::string& name) {
    ObjectRow o;
    o.run_id = "run-1";
    o.trial_id = trial_id;
    o.object_name = name;
    o.gt_type = "cylinder";
    o.model_type = "cylinder";
    o.chamfer_mm = 0.75;
    o.hausdorff_mm = 4.5;
    o.fscore = 0.9375;
    o.precision = 0.96;
    o.recall = 0.915;
    o.radius_error_mm = -0.4;
    o.height_error_mm = 1.5;
    o.axis_error_deg = 0.8;
    o.center_error_mm = 2.0;
    o.profile_rms_mm = 1.25;
    o.grasp_success = true;
    return o;
  }

  fs::path dir_;
  std::string path_;
};

TEST_F(eval_ResultsStore, RowsSurviveReopening) {
  const std::uint64_t big_seed = std::numeric_limits<std::uint64_t>::max() - 5;  // > INT64_MAX
  TrialRow failed = Trial(2, 12);
  failed.status = "model_failed";
  failed.message = "no cylinder: 12 inliers < 50";
  failed.mean_chamfer_mm.reset();
  failed.mean_fscore.reset();
  failed.seconds_grasp = std::numeric_limits<double>::quiet_NaN();
  failed.grasp_success_ci95_lo.reset();
  failed.mean_contact_error_mm.reset();
  ObjectRow missed = Object(2, "box");
  missed.model_type = "none";
  missed.gt_type = "box";
  missed.chamfer_mm.reset();
  missed.radius_error_mm.reset();
  missed.size_error_mm = 3.5;
  missed.grasp_success = std::nullopt;
  const GraspRow grasp{"run-1", 1, "can", 0, 0.0123, true, 0.1, 0.0118, 0.5, "held"};
  const GraspRow dropped{"run-1", 1, "can", 1, 0.004, false, 0.0, 0.0, std::nullopt, "dropped"};
  {
    auto store = ResultsStore::Open(path_);
    ASSERT_TRUE(store.ok()) << store.status().message();
    ASSERT_TRUE(store.value().InsertRun(Run()).ok());
    const auto s1 =
        store.value().InsertTrial(Trial(1, big_seed), {Object(1, "can")}, {grasp, dropped});
    ASSERT_TRUE(s1.ok()) << s1.message();
    const auto s2 = store.value().InsertTrial(failed, {missed});
    ASSERT_TRUE(s2.ok()) << s2.message();
  }
  auto reopened = ResultsStore::Open(path_);
  ASSERT_TRUE(reopened.ok()) << reopened.status().message();
  const ResultsStore& store = reopened.value();

  const auto runs = store.Runs();
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  ASSERT_EQ(runs.value().size(), 1u);
  EXPECT_EQ(runs.value()[0].run_id, "run-1");
  EXPECT_EQ(runs.value()[0].started_utc, "2024-05-01T12:34:56Z");
  EXPECT_EQ(runs.value()[0].experiment, "sweep_kinect");
  EXPECT_EQ(runs.value()[0].git_describe, "v0.1-3-gabcdef");
  EXPECT_EQ(runs.value()[0].config_json, Run().config_json);
  EXPECT_EQ(runs.value()[0].config_hash, Run().config_hash);

  const auto trials = store.Trials("run-1");
  ASSERT_TRUE(trials.ok()) << trials.status().message();
  ASSERT_EQ(trials.value().size(), 2u);
  const TrialRow& t = trials.value()[0];
  EXPECT_EQ(t.trial_id, 1);
  EXPECT_EQ(t.scene, "box_can");
  EXPECT_EQ(t.sensor, "kinect_v1");
  EXPECT_EQ(t.seed, big_seed);
  EXPECT_EQ(t.method, "autonomous");
  EXPECT_EQ(t.status, "ok");
  EXPECT_EQ(t.message, "");
  EXPECT_EQ(t.scan_points, 201345);
  EXPECT_EQ(t.model_objects, 3);
  EXPECT_EQ(t.mean_chamfer_mm, std::optional<double>(1.25));
  EXPECT_EQ(t.mean_fscore, std::optional<double>(0.875));
  EXPECT_EQ(t.grasp_trials, 4);
  EXPECT_EQ(t.grasp_successes, 3);
  EXPECT_EQ(t.grasp_success_ci95_lo, std::optional<double>(0.3006));
  EXPECT_EQ(t.grasp_success_ci95_hi, std::optional<double>(0.9544));
  EXPECT_EQ(t.mean_epsilon_on_gt, std::optional<double>(0.0125));
  EXPECT_EQ(t.mean_contact_error_mm, std::optional<double>(0.75));
  EXPECT_EQ(t.seconds_scan, 0.5);
  EXPECT_EQ(t.seconds_model, 2.25);
  EXPECT_EQ(t.seconds_grasp, 7.0);
  EXPECT_EQ(t.seconds_eval, 0.125);
  const TrialRow& f = trials.value()[1];
  EXPECT_EQ(f.trial_id, 2);
  EXPECT_EQ(f.seed, 12u);
  EXPECT_EQ(f.status, "model_failed");
  EXPECT_EQ(f.message, "no cylinder: 12 inliers < 50");
  EXPECT_FALSE(f.mean_chamfer_mm.has_value());
  EXPECT_FALSE(f.mean_fscore.has_value());
  EXPECT_TRUE(std::isnan(f.seconds_grasp));
  EXPECT_FALSE(f.grasp_success_ci95_lo.has_value());
  EXPECT_FALSE(f.mean_contact_error_mm.has_value());

  const auto objects = store.Objects("run-1");
  ASSERT_TRUE(objects.ok()) << objects.status().message();
  ASSERT_EQ(objects.value().size(), 2u);
  const ObjectRow& o = objects.value()[0];
  const ObjectRow expected = Object(1, "can");
  EXPECT_EQ(o.trial_id, 1);
  EXPECT_EQ(o.object_name, "can");
  EXPECT_EQ(o.gt_type, "cylinder");
  EXPECT_EQ(o.model_type, "cylinder");
  EXPECT_EQ(o.chamfer_mm, expected.chamfer_mm);
  EXPECT_EQ(o.hausdorff_mm, expected.hausdorff_mm);
  EXPECT_EQ(o.fscore, expected.fscore);
  EXPECT_EQ(o.precision, expected.precision);
  EXPECT_EQ(o.recall, expected.recall);
  EXPECT_EQ(o.radius_error_mm, expected.radius_error_mm);
  EXPECT_EQ(o.height_error_mm, expected.height_error_mm);
  EXPECT_EQ(o.axis_error_deg, expected.axis_error_deg);
  EXPECT_FALSE(o.size_error_mm.has_value());
  EXPECT_FALSE(o.rotation_error_deg.has_value());
  EXPECT_EQ(o.center_error_mm, expected.center_error_mm);
  EXPECT_EQ(o.profile_rms_mm, expected.profile_rms_mm);
  EXPECT_EQ(o.grasp_success, std::optional<bool>(true));
  const ObjectRow& m = objects.value()[1];
  EXPECT_EQ(m.trial_id, 2);
  EXPECT_EQ(m.object_name, "box");
  EXPECT_EQ(m.model_type, "none");
  EXPECT_FALSE(m.chamfer_mm.has_value());
  EXPECT_FALSE(m.radius_error_mm.has_value());
  EXPECT_EQ(m.size_error_mm, std::optional<double>(3.5));
  EXPECT_FALSE(m.grasp_success.has_value());

  const auto grasps = store.Grasps("run-1");
  ASSERT_TRUE(grasps.ok()) << grasps.status().message();
  ASSERT_EQ(grasps.value().size(), 2u);
  EXPECT_EQ(grasps.value()[0].object_name, "can");
  EXPECT_EQ(grasps.value()[0].grasp_index, 0);
  EXPECT_EQ(grasps.value()[0].epsilon, 0.0123);
  EXPECT_TRUE(grasps.value()[0].success);
  EXPECT_EQ(grasps.value()[0].lift_m, 0.1);
  EXPECT_EQ(grasps.value()[0].epsilon_on_gt, std::optional<double>(0.0118));
  EXPECT_EQ(grasps.value()[0].contact_error_mm, std::optional<double>(0.5));
  EXPECT_EQ(grasps.value()[0].outcome, "held");
  EXPECT_FALSE(grasps.value()[1].contact_error_mm.has_value());
  EXPECT_EQ(grasps.value()[1].outcome, "dropped");
  EXPECT_EQ(grasps.value()[1].grasp_index, 1);
  EXPECT_EQ(grasps.value()[1].epsilon, 0.004);
  EXPECT_FALSE(grasps.value()[1].success);

  // Resuming: the stored keys are found, others are not.
  EXPECT_TRUE(store.HasRun("run-1").value());
  EXPECT_FALSE(store.HasRun("run-2").value());
  EXPECT_TRUE(store.HasTrial("run-1", Trial(1, big_seed).key()).value());
  EXPECT_TRUE(store.HasTrial("run-1", failed.key()).value());
  EXPECT_FALSE(store.HasTrial("run-1", Trial(1, 13).key()).value());
  EXPECT_FALSE(store.HasTrial("run-2", Trial(1, big_seed).key()).value());
  EXPECT_TRUE(store.Trials("run-2").value().empty());
}

TEST_F(eval_ResultsStore, FailedTrialInsertIsRolledBackAndNamesTheFile) {
  auto opened = ResultsStore::Open(path_);
  ASSERT_TRUE(opened.ok()) << opened.status().message();
  ResultsStore& store = opened.value();

  // No run yet: the foreign key refuses the trial.
  const core::Status orphan = store.InsertTrial(Trial(1, 1));
  EXPECT_FALSE(orphan.ok());
  EXPECT_NE(orphan.message().find(path_), std::string::npos) << orphan.message();
  EXPECT_NE(orphan.message().find("FOREIGN KEY"), std::string::npos) << orphan.message();

  ASSERT_TRUE(store.InsertRun(Run()).ok());
  EXPECT_FALSE(store.InsertRun(Run()).ok());  // duplicate run_id
  // The second object row repeats the first's key: the whole trial must be rolled back.
  const core::Status dup = store.InsertTrial(Trial(1, 1), {Object(1, "can"), Object(1, "can")});
  EXPECT_FALSE(dup.ok());
  EXPECT_NE(dup.message().find(path_), std::string::npos) << dup.message();
  EXPECT_NE(dup.message().find("UNIQUE"), std::string::npos) << dup.message();
  EXPECT_FALSE(store.HasTrial("run-1", Trial(1, 1).key()).value());
  EXPECT_TRUE(store.Objects("run-1").value().empty());

  // A row of another trial is refused before anything is written.
  EXPECT_FALSE(store.InsertTrial(Trial(1, 1), {Object(7, "can")}).ok());
  EXPECT_TRUE(store.Trials("run-1").value().empty());

  // The same key under another trial_id is refused too (a trial runs once per run).
  ASSERT_TRUE(store.InsertTrial(Trial(1, 1), {Object(1, "can")}).ok());
  EXPECT_FALSE(store.InsertTrial(Trial(2, 1)).ok());
  ASSERT_TRUE(store.InsertTrial(Trial(2, 2)).ok());
  ASSERT_TRUE(store.InsertObjects({Object(2, "can"), Object(2, "box")}).ok());
  ASSERT_TRUE(store.InsertGrasps({{"run-1", 2, "box", 0, 0.02, true, 0.1, 0.02, 0.3, "held"}}).ok());
  EXPECT_EQ(store.Trials("run-1").value().size(), 2u);
  EXPECT_EQ(store.Objects("run-1").value().size(), 3u);
  EXPECT_EQ(store.Grasps("run-1").value().size(), 1u);
}

// FNV-1a 64 of the configuration text: the published test vectors.
TEST(eval_ConfigHash, Fnv1a64OfTheText) {
  EXPECT_EQ(ConfigHash(""), "cbf29ce484222325");
  EXPECT_EQ(ConfigHash("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(ConfigHash("foobar"), "85944171f73967e8");
}

TEST_F(eval_ResultsStore, OpenFailuresNameThePath) {
  const std::string missing = (dir_ / "no_such_folder" / "results.sqlite").string();
  const auto r = ResultsStore::Open(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(missing), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("unable to open"), std::string::npos) << r.status().message();

  const std::string garbage = (dir_ / "not_a_db.sqlite").string();
  std::ofstream(garbage) << std::string(4096, 'x');
  const auto g = ResultsStore::Open(garbage);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.status().message().find(garbage), std::string::npos) << g.status().message();
  EXPECT_NE(g.status().message().find("not a database"), std::string::npos) << g.status().message();
}

TEST(eval_ResultsStoreTime, UtcTimestampShape) {
  const std::string ts = CurrentUtcTimestamp();
  ASSERT_EQ(ts.size(), 20u) << ts;
  EXPECT_EQ(ts[4], '-');
  EXPECT_EQ(ts[10], 'T');
  EXPECT_EQ(ts.back(), 'Z');
  EXPECT_GE(std::stoi(ts.substr(0, 4)), 2024);
}

}  // namespace
}  // namespace s2g::eval
