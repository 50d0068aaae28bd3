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
  static TrialRecord Trial(std::int64_t id, std::uint64_t seed) {
    TrialRecord r;
    r.trial = {"run-1", id, "box_can", "kinect_v1", seed, "autonomous", "panda", 1.0, "ok", "", "trials/box_can/kinect_v1_seed" + std::to_string(seed)};
    r.objects = {{"can", "cylinder", "cylinder"}, {"box", "box", "none"}};
    r.measurements = {{"can", "chamfer", "mm", 0.75},  {"can", "fscore", "1", 0.9375}, {"can", "radius_error", "mm", -0.4},
                      {"box", "fscore", "1", 0.0},     {"", "scan_points", "count", 201345}, {"", "mean_chamfer", "mm", 1.25},
                      {"", "grasp_success_ci95_lo", "1", 0.3006}};
    r.timings = {{"scan", 0.5}, {"model", 2.25}, {"grasp", 7.0}, {"eval", 0.125}};
    r.grasps = {{"can", 0, 0.0123, true, 0.1, 0.0118, 0.5, "held"}, {"can", 1, 0.004, false, 0.0, 0.0, std::nullopt, "dropped"}};
    return r;
  }

  fs::path dir_;
  std::string path_;
};

TEST_F(eval_ResultsStore, RecordsSurviveReopening) {
  const std::uint64_t big_seed = std::numeric_limits<std::uint64_t>::max() - 5;  // > INT64_MAX
  TrialRecord failed = Trial(2, 12);
  failed.trial.status = "failed";
  failed.trial.message = "no cylinder: 12 inliers < 50";
  failed.trial.gripper = "robotiq_2f85";
  failed.measurements = {{"", "scan_points", "count", 17}, {"", "mean_chamfer", "mm", std::numeric_limits<double>::quiet_NaN()}};
  failed.timings = {{"scan", 0.25}, {"model", std::numeric_limits<double>::quiet_NaN()}};
  failed.grasps.clear();
  {
    auto store = ResultsStore::Open(path_);
    ASSERT_TRUE(store.ok()) << store.status().message();
    ASSERT_TRUE(store.value().InsertRun(Run()).ok());
    const auto s1 = store.value().InsertTrial(Trial(1, big_seed));
    ASSERT_TRUE(s1.ok()) << s1.message();
    const auto s2 = store.value().InsertTrial(failed);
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

  const auto records = store.Records("run-1");
  ASSERT_TRUE(records.ok()) << records.status().message();
  ASSERT_EQ(records.value().size(), 2u);
  const TrialRecord& r = records.value()[0];
  const TrialRecord expected = Trial(1, big_seed);
  EXPECT_EQ(r.trial.trial_id, 1);
  EXPECT_EQ(r.trial.scene, "box_can");
  EXPECT_EQ(r.trial.sensor, "kinect_v1");
  EXPECT_EQ(r.trial.seed, big_seed);
  EXPECT_EQ(r.trial.method, "autonomous");
  EXPECT_EQ(r.trial.status, "ok");
  EXPECT_EQ(r.trial.message, "");
  EXPECT_EQ(r.trial.artifacts, expected.trial.artifacts);
  ASSERT_EQ(r.objects.size(), 2u);
  EXPECT_EQ(r.objects[1].object_name, "box");
  EXPECT_EQ(r.objects[1].gt_type, "box");
  EXPECT_EQ(r.objects[1].model_type, "none");
  ASSERT_EQ(r.measurements.size(), expected.measurements.size());
  for (std::size_t i = 0; i < r.measurements.size(); ++i) {
    EXPECT_EQ(r.measurements[i].object, expected.measurements[i].object) << i;
    EXPECT_EQ(r.measurements[i].metric, expected.measurements[i].metric) << i;
    EXPECT_EQ(r.measurements[i].unit, expected.measurements[i].unit) << i;
    EXPECT_EQ(r.measurements[i].value, expected.measurements[i].value) << i;
  }
  EXPECT_EQ(r.Value("can", "radius_error"), std::optional<double>(-0.4));
  EXPECT_EQ(r.Value("", "scan_points"), std::optional<double>(201345));
  EXPECT_FALSE(r.Value("box", "radius_error").has_value());
  EXPECT_EQ(r.timings, expected.timings);
  ASSERT_EQ(r.grasps.size(), 2u);
  EXPECT_EQ(r.grasps[0].object_name, "can");
  EXPECT_EQ(r.grasps[0].grasp_index, 0);
  EXPECT_EQ(r.grasps[0].epsilon, 0.0123);
  EXPECT_TRUE(r.grasps[0].success);
  EXPECT_EQ(r.grasps[0].lift_m, 0.1);
  EXPECT_EQ(r.grasps[0].epsilon_on_gt, std::optional<double>(0.0118));
  EXPECT_EQ(r.grasps[0].contact_error_mm, std::optional<double>(0.5));
  EXPECT_EQ(r.grasps[0].outcome, "held");
  EXPECT_FALSE(r.grasps[1].contact_error_mm.has_value());
  EXPECT_EQ(r.grasps[1].outcome, "dropped");
  EXPECT_FALSE(r.grasps[1].success);

  const TrialRecord& f = records.value()[1];
  EXPECT_EQ(f.trial.seed, 12u);
  EXPECT_EQ(f.trial.status, "failed");
  EXPECT_EQ(f.trial.gripper, "robotiq_2f85");
  EXPECT_EQ(r.trial.gripper, "panda");
  EXPECT_EQ(f.trial.message, "no cylinder: 12 inliers < 50");
  ASSERT_EQ(f.measurements.size(), 2u);
  EXPECT_TRUE(std::isnan(f.measurements[1].value));  // NaN stored as NULL, read back as NaN
  ASSERT_EQ(f.timings.size(), 2u);
  EXPECT_TRUE(std::isnan(f.timings[1].second));
  EXPECT_TRUE(f.grasps.empty());

  // Resuming: the stored runs and trials are found, others are not.
  EXPECT_TRUE(store.HasRun("run-1").value());
  EXPECT_FALSE(store.HasRun("run-2").value());
  EXPECT_TRUE(store.Trials("run-2").value().empty());
  EXPECT_EQ(store.Trials("run-1").value().size(), 2u);
}

// A database of another schema version is refused, naming the file and both versions; SQLite keeps
// the version in the file header's user_version (offset 60, big-endian).
TEST_F(eval_ResultsStore, OtherSchemaVersionsAreRefused) {
  ASSERT_TRUE(ResultsStore::Open(path_).ok());  // closed again: the WAL is checkpointed into the file
  for (const int version : {6, 99}) {
    {
      std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(60);
      const char be[4] = {0, 0, 0, static_cast<char>(version)};
      f.write(be, 4);
    }
    const auto opened = ResultsStore::Open(path_);
    ASSERT_FALSE(opened.ok());
    const std::string& m = opened.status().message();
    EXPECT_NE(m.find(path_), std::string::npos) << m;
    EXPECT_NE(m.find("schema version " + std::to_string(version) + " is " + (version == 6 ? "older" : "newer") + " than this program's (7)"),
              std::string::npos)
        << m;
  }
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
  // The last measurement repeats the first's key: the whole trial must be rolled back.
  TrialRecord dup = Trial(1, 1);
  dup.measurements.push_back(dup.measurements.front());
  const core::Status bad = store.InsertTrial(dup);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find(path_), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("UNIQUE"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("measurement 'chamfer' of 'can'"), std::string::npos) << bad.message();
  EXPECT_TRUE(store.Trials("run-1").value().empty());
  EXPECT_EQ(store.Select("SELECT COUNT(*) FROM measurements").value().rows[0][0], "0");
  EXPECT_EQ(store.Select("SELECT COUNT(*) FROM grasps").value().rows[0][0], "0");

  // The same key under another trial_id is refused too (a trial runs once per run).
  ASSERT_TRUE(store.InsertTrial(Trial(1, 1)).ok());
  TrialRecord again = Trial(2, 1);
  EXPECT_FALSE(store.InsertTrial(again).ok());
  ASSERT_TRUE(store.InsertTrial(Trial(2, 2)).ok());
  EXPECT_EQ(store.Records("run-1").value().size(), 2u);
  EXPECT_EQ(store.Select("SELECT COUNT(*) FROM measurements").value().rows[0][0], std::to_string(2 * Trial(1, 1).measurements.size()));
}

// Read-only SQL for `s2g results query`: one SELECT runs (NULL as ""); a write or two statements
// are refused by name.
TEST_F(eval_ResultsStore, SelectReadsButDoesNotWrite) {
  auto opened = ResultsStore::Open(path_);
  ASSERT_TRUE(opened.ok());
  ResultsStore& store = opened.value();
  ASSERT_TRUE(store.InsertRun(Run()).ok());
  ASSERT_TRUE(store.InsertTrial(Trial(1, 3)).ok());
  const auto t = store.Select("SELECT object, metric, value FROM measurements WHERE object = 'can' ORDER BY metric");
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t.value().columns, (std::vector<std::string>{"object", "metric", "value"}));
  ASSERT_EQ(t.value().rows.size(), 3u);
  EXPECT_EQ(t.value().rows[0], (std::vector<std::string>{"can", "chamfer", "0.75"}));
  EXPECT_EQ(t.value().rows[2], (std::vector<std::string>{"can", "radius_error", "-0.4"}));
  EXPECT_EQ(store.Select("SELECT contact_error_mm FROM grasps ORDER BY grasp_index").value().rows[1][0], "");
  const auto write = store.Select("DELETE FROM measurements");
  ASSERT_FALSE(write.ok());
  EXPECT_NE(write.status().message().find("would write"), std::string::npos) << write.status().message();
  EXPECT_FALSE(store.Select("SELECT 1; DELETE FROM runs").ok());
  EXPECT_FALSE(store.Select("SELEKT 1").ok());
  EXPECT_EQ(store.Select("SELECT COUNT(*) FROM measurements").value().rows[0][0], std::to_string(Trial(1, 3).measurements.size()));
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
