#include "s2g/eval/results_store.h"

#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <map>
#include <mutex>
#include <utility>

namespace s2g::eval {
namespace {

// 2: object_metrics.profile_rms_mm; 3: grasp transfer figures; 4: runs.config_hash; 5: the trial
// record (objects, measurements, timings; trials.artifacts, trials.noise); 6: trials.gripper; 7: the
// timings and the runs' start times apart, in their own file.
constexpr int kSchemaVersion = 7;

// The timings' database, attached to the results' under this name: wall-clock values live apart
// from the results, which a seed reproduces byte for byte (TimingsPath).
#define S2G_TIMING "timing"

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS runs(
  run_id TEXT PRIMARY KEY,
  experiment TEXT NOT NULL,
  git_describe TEXT NOT NULL,
  config_json TEXT NOT NULL,
  config_hash TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trials(
  run_id TEXT NOT NULL REFERENCES runs(run_id),
  trial_id INTEGER NOT NULL,
  scene TEXT NOT NULL,
  sensor TEXT NOT NULL,
  seed INTEGER NOT NULL,
  method TEXT NOT NULL,
  gripper TEXT NOT NULL,
  noise REAL NOT NULL,
  status TEXT NOT NULL,
  message TEXT NOT NULL,
  artifacts TEXT NOT NULL,
  PRIMARY KEY(run_id, trial_id),
  UNIQUE(run_id, scene, sensor, noise, seed, method, gripper));
CREATE TABLE IF NOT EXISTS objects(
  run_id TEXT NOT NULL,
  trial_id INTEGER NOT NULL,
  object TEXT NOT NULL,
  gt_type TEXT NOT NULL,
  model_type TEXT NOT NULL,
  PRIMARY KEY(run_id, trial_id, object),
  FOREIGN KEY(run_id, trial_id) REFERENCES trials(run_id, trial_id));
CREATE TABLE IF NOT EXISTS measurements(
  run_id TEXT NOT NULL,
  trial_id INTEGER NOT NULL,
  object TEXT NOT NULL,
  metric TEXT NOT NULL,
  unit TEXT NOT NULL,
  value REAL,
  PRIMARY KEY(run_id, trial_id, object, metric),
  FOREIGN KEY(run_id, trial_id) REFERENCES trials(run_id, trial_id));
CREATE TABLE IF NOT EXISTS )sql" S2G_TIMING R"sql(.timings(
  run_id TEXT NOT NULL,
  trial_id INTEGER NOT NULL,
  stage TEXT NOT NULL,
  seconds REAL,
  PRIMARY KEY(run_id, trial_id, stage));
CREATE TABLE IF NOT EXISTS )sql" S2G_TIMING R"sql(.run_times(
  run_id TEXT PRIMARY KEY,
  started_utc TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS grasps(
  run_id TEXT NOT NULL,
  trial_id INTEGER NOT NULL,
  object TEXT NOT NULL,
  grasp_index INTEGER NOT NULL,
  epsilon REAL,
  success INTEGER NOT NULL,
  lift_m REAL,
  epsilon_on_gt REAL,
  contact_error_mm REAL,
  outcome TEXT,
  PRIMARY KEY(run_id, trial_id, object, grasp_index),
  FOREIGN KEY(run_id, trial_id) REFERENCES trials(run_id, trial_id));
)sql";

constexpr const char* kInsertRun =
    "INSERT INTO runs(run_id, experiment, git_describe, config_json, config_hash) VALUES(?, ?, ?, ?, ?)";
constexpr const char* kInsertRunTime = "INSERT OR REPLACE INTO " S2G_TIMING ".run_times(run_id, started_utc) VALUES(?, ?)";
constexpr const char* kInsertTrial =
    "INSERT INTO trials(run_id, trial_id, scene, sensor, seed, method, gripper, noise, status, message, artifacts) "
    "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";
constexpr const char* kInsertObject =
    "INSERT INTO objects(run_id, trial_id, object, gt_type, model_type) VALUES(?, ?, ?, ?, ?)";
constexpr const char* kInsertMeasurement =
    "INSERT INTO measurements(run_id, trial_id, object, metric, unit, value) VALUES(?, ?, ?, ?, ?, ?)";
// OR REPLACE: the two files commit apart, so a trial rerun after a crash may find its timings.
constexpr const char* kInsertTiming =
    "INSERT OR REPLACE INTO " S2G_TIMING ".timings(run_id, trial_id, stage, seconds) VALUES(?, ?, ?, ?)";
constexpr const char* kInsertGrasp =
    "INSERT INTO grasps(run_id, trial_id, object, grasp_index, epsilon, success, "
    "lift_m, epsilon_on_gt, contact_error_mm, outcome) "
    "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";

// A prepared statement; finalised on destruction.
class Statement {
 public:
  Statement() = default;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement() { Finalize(); }
  void Finalize() {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
  }

  int Prepare(sqlite3* db, const char* sql, const char** tail = nullptr) {
    Finalize();
    return sqlite3_prepare_v2(db, sql, -1, &stmt_, tail);
  }
  bool ReadOnly() const { return sqlite3_stmt_readonly(stmt_) != 0; }
  int Columns() const { return sqlite3_column_count(stmt_); }
  std::string ColumnName(int col) const { return sqlite3_column_name(stmt_, col); }
  void Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    next_ = 1;
    bind_rc_ = SQLITE_OK;
  }
  // Binders take the next parameter index. A failed bind is remembered and makes Step() fail, so
  // a row is never written with a parameter silently left NULL.
  void Bind(const std::string& v) {
    Check(
        sqlite3_bind_text(stmt_, next_++, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  void Bind(std::int64_t v) { Check(sqlite3_bind_int64(stmt_, next_++, v)); }
  void Bind(double v) {
    // SQLite would store a NaN as NULL anyway; say so explicitly.
    Check(std::isnan(v) ? sqlite3_bind_null(stmt_, next_++)
                        : sqlite3_bind_double(stmt_, next_++, v));
  }
  void Bind(const std::optional<double>& v) {
    if (v) return Bind(*v);
    Check(sqlite3_bind_null(stmt_, next_++));
  }
  // The step's result code, or the first failed bind's.
  int Step() { return bind_rc_ != SQLITE_OK ? bind_rc_ : sqlite3_step(stmt_); }

  std::string Text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
             : std::string();
  }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const {
    return IsNull(col) ? std::numeric_limits<double>::quiet_NaN()
                       : sqlite3_column_double(stmt_, col);
  }
  std::optional<double> OptReal(int col) const {
    if (IsNull(col)) return std::nullopt;
    return sqlite3_column_double(stmt_, col);
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK && bind_rc_ == SQLITE_OK) bind_rc_ = rc;
  }

  sqlite3_stmt* stmt_ = nullptr;
  int next_ = 1;
  int bind_rc_ = SQLITE_OK;
};

std::int64_t SeedToSql(std::uint64_t seed) { return static_cast<std::int64_t>(seed); }
std::uint64_t SeedFromSql(std::int64_t seed) { return static_cast<std::uint64_t>(seed); }

}  // namespace

std::string CurrentUtcTimestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buf;
}

struct ResultsStore::Impl {
  std::string path;
  sqlite3* db = nullptr;
  mutable std::mutex mutex;
  Statement insert_run, insert_run_time, insert_trial, insert_object, insert_measurement, insert_timing, insert_grasp;

  ~Impl() {
    // Statements must be finalised before the connection closes.
    for (Statement* st : {&insert_run, &insert_run_time, &insert_trial, &insert_object, &insert_measurement, &insert_timing, &insert_grasp})
      st->Finalize();
    sqlite3_close(db);
  }

  core::Status Fail(const std::string& what) const {
    return core::Status::Fail("results database '" + path + "': " + what + ": " +
                              (db ? sqlite3_errmsg(db) : "out of memory"));
  }
  // As above, for a result code that may come from a bind (which sets no connection message).
  core::Status Fail(const std::string& what, int rc) const {
    if (db && sqlite3_extended_errcode(db) == rc) return Fail(what);
    return core::Status::Fail("results database '" + path + "': " + what + ": " +
                              sqlite3_errstr(rc));
  }
  core::Status Exec(const char* sql, const std::string& what) const {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(db);
      sqlite3_free(err);
      return core::Status::Fail("results database '" + path + "': " + what + ": " + msg);
    }
    return core::Status::Ok();
  }

  // Runs `body` inside BEGIN IMMEDIATE ... COMMIT, rolling back when it fails.
  template <class Body>
  core::Status Transaction(const std::string& what, Body&& body) {
    if (auto s = Exec("BEGIN IMMEDIATE", what + " (begin)"); !s.ok()) return s;
    core::Status s = body();
    if (s.ok()) s = Exec("COMMIT", what + " (commit)");
    if (!s.ok()) Exec("ROLLBACK", what + " (rollback)");
    return s;
  }

  // Finishes a bound insert statement.
  core::Status StepDone(Statement& st, const std::string& what) {
    const int rc = st.Step();
    core::Status s = rc == SQLITE_DONE ? core::Status::Ok() : Fail(what, rc);
    st.Reset();
    return s;
  }

  core::Status DoInsertRecord(const TrialRecord& r) {
    const TrialRow& t = r.trial;
    const std::string of = " of trial " + std::to_string(t.trial_id) + " of run '" + t.run_id + "'";
    auto keyed = [&](Statement& st) {
      st.Reset();
      st.Bind(t.run_id);
      st.Bind(t.trial_id);
    };
    keyed(insert_trial);
    insert_trial.Bind(t.scene);
    insert_trial.Bind(t.sensor);
    insert_trial.Bind(SeedToSql(t.seed));
    insert_trial.Bind(t.method);
    insert_trial.Bind(t.gripper);
    insert_trial.Bind(t.noise);
    insert_trial.Bind(t.status);
    insert_trial.Bind(t.message);
    insert_trial.Bind(t.artifacts);
    if (auto s = StepDone(insert_trial, "insert trial " + std::to_string(t.trial_id) + " of run '" + t.run_id + "'"); !s) return s;
    for (const ObjectRow& o : r.objects) {
      keyed(insert_object);
      insert_object.Bind(o.object_name);
      insert_object.Bind(o.gt_type);
      insert_object.Bind(o.model_type);
      if (auto s = StepDone(insert_object, "insert object '" + o.object_name + "'" + of); !s) return s;
    }
    for (const Measurement& m : r.measurements) {
      keyed(insert_measurement);
      insert_measurement.Bind(m.object);
      insert_measurement.Bind(m.metric);
      insert_measurement.Bind(m.unit);
      insert_measurement.Bind(m.value);
      if (auto s = StepDone(insert_measurement, "insert measurement '" + m.metric + "' of '" + m.object + "'" + of); !s) return s;
    }
    for (const auto& [stage, seconds] : r.timings) {
      keyed(insert_timing);
      insert_timing.Bind(stage);
      insert_timing.Bind(seconds);
      if (auto s = StepDone(insert_timing, "insert timing '" + stage + "'" + of); !s) return s;
    }
    for (const GraspRow& g : r.grasps) {
      Statement& st = insert_grasp;
      keyed(st);
      st.Bind(g.object_name);
      st.Bind(g.grasp_index);
      st.Bind(g.epsilon);
      st.Bind(std::int64_t{g.success ? 1 : 0});
      st.Bind(g.lift_m);
      st.Bind(g.epsilon_on_gt);
      st.Bind(g.contact_error_mm);
      st.Bind(g.outcome);
      if (auto s = StepDone(st, "insert grasp " + std::to_string(g.grasp_index) + " of object '" + g.object_name + "'" + of); !s)
        return s;
    }
    return core::Status::Ok();
  }

  // Prepares `sql`, binds the parameters with `bind(Statement&)` and calls `row(Statement&)` per
  // result row.
  template <class BindFn, class RowFn>
  core::Status Query(const char* sql, const std::string& what, BindFn&& bind, RowFn&& row) const {
    Statement st;
    if (st.Prepare(db, sql) != SQLITE_OK) return Fail(what);
    bind(st);
    for (;;) {
      const int rc = st.Step();
      if (rc == SQLITE_DONE) return core::Status::Ok();
      if (rc != SQLITE_ROW) return Fail(what, rc);
      row(st);
    }
  }
};

core::Result<ResultsStore> ResultsStore::Open(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  const int rc =
      sqlite3_open_v2(path.c_str(), &impl->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (rc != SQLITE_OK) return impl->Fail("cannot open");
  sqlite3_extended_result_codes(impl->db, 1);
  sqlite3_busy_timeout(impl->db, 10000);  // other processes (shards) may be writing

  int version = 0;
  const core::Status read_version = impl->Query(
      "PRAGMA user_version", "read schema version", [](Statement&) {},
      [&](Statement& st) { version = static_cast<int>(st.Int(0)); });
  if (!read_version.ok()) return read_version;
  if (version > kSchemaVersion) {
    return core::Status::Fail("results database '" + path + "': schema version " +
                              std::to_string(version) + " is newer than this program's (" +
                              std::to_string(kSchemaVersion) + ")");
  }
  if (version != 0 && version < kSchemaVersion) {
    return core::Status::Fail("results database '" + path + "': schema version " + std::to_string(version) +
                              " is older than this program's (" + std::to_string(kSchemaVersion) +
                              "); write the run to another folder, or rerun it there");
  }
  {
    Statement attach;
    if (attach.Prepare(impl->db, "ATTACH DATABASE ? AS " S2G_TIMING) != SQLITE_OK) return impl->Fail("attach the timings");
    attach.Bind(TimingsPath(path).string());
    if (attach.Step() != SQLITE_DONE) return impl->Fail("attach the timings " + TimingsPath(path).string());
  }
  // WAL (both files) lets readers (reports) run while a run writes; where the file system cannot do
  // WAL, SQLite keeps its rollback journal, which is also fine.
  if (auto s = impl->Exec("PRAGMA journal_mode=WAL", "set journal mode"); !s.ok()) return s;
  if (auto s = impl->Exec("PRAGMA foreign_keys=ON", "enable foreign keys"); !s.ok()) return s;
  const std::string set_version = "PRAGMA user_version=" + std::to_string(kSchemaVersion);
  const core::Status created = impl->Transaction("create schema", [&] {
    if (auto s = impl->Exec(kSchema, "create schema"); !s.ok()) return s;
    return impl->Exec(set_version.c_str(), "set schema version");
  });
  if (!created.ok()) return created;

  if (impl->insert_run.Prepare(impl->db, kInsertRun) != SQLITE_OK ||
      impl->insert_run_time.Prepare(impl->db, kInsertRunTime) != SQLITE_OK ||
      impl->insert_trial.Prepare(impl->db, kInsertTrial) != SQLITE_OK ||
      impl->insert_object.Prepare(impl->db, kInsertObject) != SQLITE_OK ||
      impl->insert_measurement.Prepare(impl->db, kInsertMeasurement) != SQLITE_OK ||
      impl->insert_timing.Prepare(impl->db, kInsertTiming) != SQLITE_OK ||
      impl->insert_grasp.Prepare(impl->db, kInsertGrasp) != SQLITE_OK) {
    return impl->Fail("prepare insert statements");
  }
  return ResultsStore(std::move(impl));
}

ResultsStore::ResultsStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ResultsStore::~ResultsStore() = default;
ResultsStore::ResultsStore(ResultsStore&&) noexcept = default;
ResultsStore& ResultsStore::operator=(ResultsStore&&) noexcept = default;

namespace {
// (A template, since ResultsStore::Impl is private.)
template <class Impl>
Impl& Checked(const std::unique_ptr<Impl>& impl) {
  if (!impl) throw core::Error("ResultsStore used after it was moved from");
  return *impl;
}
}  // namespace

std::string ConfigHash(const std::string& config_json) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64: offset basis and prime
  for (const unsigned char c : config_json) h = (h ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

const std::string& ResultsStore::path() const { return Checked(impl_).path; }

core::Status ResultsStore::InsertRun(const RunRow& run) {
  Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  return im.Transaction("insert run '" + run.run_id + "'", [&] {
    Statement& st = im.insert_run;
    st.Reset();
    st.Bind(run.run_id);
    st.Bind(run.experiment);
    st.Bind(run.git_describe);
    st.Bind(run.config_json);
    st.Bind(run.config_hash);
    if (auto s = im.StepDone(st, "insert run '" + run.run_id + "'"); !s) return s;
    Statement& time = im.insert_run_time;
    time.Reset();
    time.Bind(run.run_id);
    time.Bind(run.started_utc);
    return im.StepDone(time, "insert the start of run '" + run.run_id + "'");
  });
}

core::Status ResultsStore::InsertTrial(const TrialRecord& record) {
  Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  return im.Transaction("insert trial " + std::to_string(record.trial.trial_id), [&] { return im.DoInsertRecord(record); });
}

core::Result<bool> ResultsStore::HasRun(const std::string& run_id) const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  bool found = false;
  const core::Status s = im.Query(
      "SELECT 1 FROM runs WHERE run_id = ?", "look up run '" + run_id + "'",
      [&](Statement& st) { st.Bind(run_id); }, [&](Statement&) { found = true; });
  if (!s.ok()) return s;
  return found;
}

core::Result<std::vector<RunRow>> ResultsStore::Runs() const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  std::vector<RunRow> rows;
  const core::Status s = im.Query(
      "SELECT r.run_id, COALESCE(t.started_utc, ''), r.experiment, r.git_describe, r.config_json, r.config_hash FROM runs r "
      "LEFT JOIN " S2G_TIMING ".run_times t ON t.run_id = r.run_id ORDER BY r.rowid",
      "read runs", [](Statement&) {},
      [&](Statement& st) {
        rows.push_back({st.Text(0), st.Text(1), st.Text(2), st.Text(3), st.Text(4), st.Text(5)});
      });
  if (!s.ok()) return s;
  return rows;
}

namespace {
std::map<std::int64_t, std::size_t> IndexById(const std::vector<TrialRecord>& records) {
  std::map<std::int64_t, std::size_t> at;
  for (std::size_t i = 0; i < records.size(); ++i) at[records[i].trial.trial_id] = i;
  return at;
}
}  // namespace

std::optional<double> TrialRecord::Value(const std::string& object, const std::string& metric) const {
  for (const Measurement& m : measurements)
    if (m.object == object && m.metric == metric) return m.value;
  return std::nullopt;
}

core::Result<std::vector<TrialRow>> ResultsStore::Trials(const std::string& run_id) const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  std::vector<TrialRow> rows;
  const core::Status s = im.Query(
      "SELECT run_id, trial_id, scene, sensor, seed, method, gripper, noise, status, message, artifacts FROM trials WHERE run_id = ? "
      "ORDER BY trial_id",
      "read trials of run '" + run_id + "'", [&](Statement& st) { st.Bind(run_id); },
      [&](Statement& st) {
        rows.push_back({st.Text(0), st.Int(1), st.Text(2), st.Text(3), SeedFromSql(st.Int(4)), st.Text(5), st.Text(6),
                        st.Real(7), st.Text(8), st.Text(9), st.Text(10)});
      });
  if (!s.ok()) return s;
  return rows;
}

core::Result<ResultsStore::Table> ResultsStore::Select(const std::string& sql) const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  Statement st;
  const char* tail = nullptr;
  if (st.Prepare(im.db, sql.c_str(), &tail) != SQLITE_OK) return im.Fail("query '" + sql + "'");
  if (!st.ReadOnly()) return core::Status::Fail("results database '" + im.path + "': query '" + sql + "' would write; only reading is allowed");
  if (tail && std::string(tail).find_first_not_of(" \t\n;") != std::string::npos)
    return core::Status::Fail("results database '" + im.path + "': query '" + sql + "': give one statement");
  Table t;
  for (int c = 0; c < st.Columns(); ++c) t.columns.push_back(st.ColumnName(c));
  for (;;) {
    const int rc = st.Step();
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) return im.Fail("query '" + sql + "'", rc);
    std::vector<std::string> row;
    for (int c = 0; c < st.Columns(); ++c) row.push_back(st.Text(c));
    t.rows.push_back(std::move(row));
  }
  return t;
}

core::Result<std::vector<TrialRecord>> ResultsStore::Records(const std::string& run_id) const {
  auto trials = Trials(run_id);
  if (!trials.ok()) return trials.status();
  std::vector<TrialRecord> records;
  for (TrialRow& t : trials.value()) records.push_back({std::move(t), {}, {}, {}, {}});
  const auto at = IndexById(records);
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  const auto bind = [&](Statement& st) { st.Bind(run_id); };
  const auto record = [&](Statement& st) -> TrialRecord& { return records[at.at(st.Int(0))]; };
  if (auto s = im.Query("SELECT trial_id, object, gt_type, model_type FROM objects WHERE run_id = ? ORDER BY trial_id, rowid",
                        "read objects of run '" + run_id + "'", bind,
                        [&](Statement& st) { record(st).objects.push_back({st.Text(1), st.Text(2), st.Text(3)}); });
      !s)
    return s;
  if (auto s = im.Query("SELECT trial_id, object, metric, unit, value FROM measurements WHERE run_id = ? ORDER BY trial_id, rowid",
                        "read measurements of run '" + run_id + "'", bind,
                        [&](Statement& st) { record(st).measurements.push_back({st.Text(1), st.Text(2), st.Text(3), st.Real(4)}); });
      !s)
    return s;
  if (auto s = im.Query("SELECT trial_id, stage, seconds FROM " S2G_TIMING ".timings WHERE run_id = ? ORDER BY trial_id, rowid",
                        "read timings of run '" + run_id + "'", bind,
                        [&](Statement& st) { record(st).timings.emplace_back(st.Text(1), st.Real(2)); });
      !s)
    return s;
  if (auto s = im.Query(
          "SELECT trial_id, object, grasp_index, epsilon, success, lift_m, epsilon_on_gt, contact_error_mm, outcome FROM grasps "
          "WHERE run_id = ? ORDER BY trial_id, rowid",
          "read grasps of run '" + run_id + "'", bind,
          [&](Statement& st) {
            record(st).grasps.push_back({st.Text(1), st.Int(2), st.Real(3), st.Int(4) != 0, st.Real(5), st.OptReal(6),
                                         st.OptReal(7), st.Text(8)});
          });
      !s)
    return s;
  return records;
}

}  // namespace s2g::eval
