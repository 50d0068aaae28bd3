#include "s2g/eval/results_store.h"

#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <mutex>
#include <utility>

namespace s2g::eval {
namespace {

constexpr int kSchemaVersion = 4;  // 2: object_metrics.profile_rms_mm; 3: grasp transfer figures; 4: runs.config_hash

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS runs(
  run_id TEXT PRIMARY KEY,
  started_utc TEXT NOT NULL,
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
  status TEXT NOT NULL,
  message TEXT NOT NULL,
  scan_points INTEGER,
  model_objects INTEGER,
  mean_chamfer_mm REAL,
  mean_fscore REAL,
  grasp_trials INTEGER,
  grasp_successes INTEGER,
  grasp_success_ci95_lo REAL,
  grasp_success_ci95_hi REAL,
  mean_epsilon_on_gt REAL,
  mean_contact_error_mm REAL,
  seconds_scan REAL,
  seconds_model REAL,
  seconds_grasp REAL,
  seconds_eval REAL,
  PRIMARY KEY(run_id, trial_id),
  UNIQUE(run_id, scene, sensor, seed, method));
CREATE TABLE IF NOT EXISTS object_metrics(
  run_id TEXT NOT NULL,
  trial_id INTEGER NOT NULL,
  object_name TEXT NOT NULL,
  gt_type TEXT NOT NULL,
  model_type TEXT NOT NULL,
  chamfer_mm REAL,
  hausdorff_mm REAL,
  fscore REAL,
  precision REAL,
  recall REAL,
  radius_error_mm REAL,
  height_error_mm REAL,
  axis_error_deg REAL,
  size_error_mm REAL,
  rotation_error_deg REAL,
  center_error_mm REAL,
  profile_rms_mm REAL,
  grasp_success INTEGER,
  PRIMARY KEY(run_id, trial_id, object_name),
  FOREIGN KEY(run_id, trial_id) REFERENCES trials(run_id, trial_id));
CREATE TABLE IF NOT EXISTS grasp_trials(
  run_id TEXT NOT NULL,
  trial_id INTEGER NOT NULL,
  object_name TEXT NOT NULL,
  grasp_index INTEGER NOT NULL,
  epsilon REAL,
  success INTEGER NOT NULL,
  lift_m REAL,
  epsilon_on_gt REAL,
  contact_error_mm REAL,
  outcome TEXT,
  PRIMARY KEY(run_id, trial_id, object_name, grasp_index),
  FOREIGN KEY(run_id, trial_id) REFERENCES trials(run_id, trial_id));
)sql";

constexpr const char* kInsertRun =
    "INSERT INTO runs(run_id, started_utc, experiment, git_describe, config_json, config_hash) "
    "VALUES(?, ?, ?, ?, ?, ?)";
constexpr const char* kInsertTrial =
    "INSERT INTO trials(run_id, trial_id, scene, sensor, seed, method, status, message, "
    "scan_points, model_objects, mean_chamfer_mm, mean_fscore, grasp_trials, grasp_successes, "
    "grasp_success_ci95_lo, grasp_success_ci95_hi, mean_epsilon_on_gt, mean_contact_error_mm, "
    "seconds_scan, seconds_model, seconds_grasp, seconds_eval) "
    "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";
constexpr const char* kInsertObject =
    "INSERT INTO object_metrics(run_id, trial_id, object_name, gt_type, model_type, chamfer_mm, "
    "hausdorff_mm, fscore, precision, recall, radius_error_mm, height_error_mm, axis_error_deg, "
    "size_error_mm, rotation_error_deg, center_error_mm, profile_rms_mm, grasp_success) "
    "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";
constexpr const char* kInsertGrasp =
    "INSERT INTO grasp_trials(run_id, trial_id, object_name, grasp_index, epsilon, success, "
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

  int Prepare(sqlite3* db, const char* sql) {
    Finalize();
    return sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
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
  void Bind(const std::optional<bool>& v) {
    if (v) return Bind(std::int64_t{*v ? 1 : 0});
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
  std::optional<bool> OptBool(int col) const {
    if (IsNull(col)) return std::nullopt;
    return sqlite3_column_int64(stmt_, col) != 0;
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
  Statement insert_run, insert_trial, insert_object, insert_grasp;

  ~Impl() {
    // Statements must be finalised before the connection closes.
    for (Statement* st : {&insert_run, &insert_trial, &insert_object, &insert_grasp})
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

  core::Status DoInsertTrial(const TrialRow& t) {
    Statement& st = insert_trial;
    st.Reset();
    st.Bind(t.run_id);
    st.Bind(t.trial_id);
    st.Bind(t.scene);
    st.Bind(t.sensor);
    st.Bind(SeedToSql(t.seed));
    st.Bind(t.method);
    st.Bind(t.status);
    st.Bind(t.message);
    st.Bind(t.scan_points);
    st.Bind(t.model_objects);
    st.Bind(t.mean_chamfer_mm);
    st.Bind(t.mean_fscore);
    st.Bind(t.grasp_trials);
    st.Bind(t.grasp_successes);
    st.Bind(t.grasp_success_ci95_lo);
    st.Bind(t.grasp_success_ci95_hi);
    st.Bind(t.mean_epsilon_on_gt);
    st.Bind(t.mean_contact_error_mm);
    st.Bind(t.seconds_scan);
    st.Bind(t.seconds_model);
    st.Bind(t.seconds_grasp);
    st.Bind(t.seconds_eval);
    return StepDone(st,
                    "insert trial " + std::to_string(t.trial_id) + " of run '" + t.run_id + "'");
  }

  core::Status DoInsertObject(const ObjectRow& o) {
    Statement& st = insert_object;
    st.Reset();
    st.Bind(o.run_id);
    st.Bind(o.trial_id);
    st.Bind(o.object_name);
    st.Bind(o.gt_type);
    st.Bind(o.model_type);
    st.Bind(o.chamfer_mm);
    st.Bind(o.hausdorff_mm);
    st.Bind(o.fscore);
    st.Bind(o.precision);
    st.Bind(o.recall);
    st.Bind(o.radius_error_mm);
    st.Bind(o.height_error_mm);
    st.Bind(o.axis_error_deg);
    st.Bind(o.size_error_mm);
    st.Bind(o.rotation_error_deg);
    st.Bind(o.center_error_mm);
    st.Bind(o.profile_rms_mm);
    st.Bind(o.grasp_success);
    return StepDone(st, "insert object '" + o.object_name + "' of trial " +
                            std::to_string(o.trial_id) + " of run '" + o.run_id + "'");
  }

  core::Status DoInsertGrasp(const GraspRow& g) {
    Statement& st = insert_grasp;
    st.Reset();
    st.Bind(g.run_id);
    st.Bind(g.trial_id);
    st.Bind(g.object_name);
    st.Bind(g.grasp_index);
    st.Bind(g.epsilon);
    st.Bind(std::int64_t{g.success ? 1 : 0});
    st.Bind(g.lift_m);
    st.Bind(g.epsilon_on_gt);
    st.Bind(g.contact_error_mm);
    st.Bind(g.outcome);
    return StepDone(st, "insert grasp " + std::to_string(g.grasp_index) + " of object '" +
                            g.object_name + "' in trial " + std::to_string(g.trial_id) +
                            " of run '" + g.run_id + "'");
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
  // WAL lets readers (reports) run while a run writes; where the file system cannot do WAL, SQLite
  // keeps its rollback journal, which is also fine.
  if (auto s = impl->Exec("PRAGMA journal_mode=WAL", "set journal mode"); !s.ok()) return s;
  if (auto s = impl->Exec("PRAGMA foreign_keys=ON", "enable foreign keys"); !s.ok()) return s;
  const std::string set_version = "PRAGMA user_version=" + std::to_string(kSchemaVersion);
  const core::Status created = impl->Transaction("create schema", [&] {
    if (auto s = impl->Exec(kSchema, "create schema"); !s.ok()) return s;
    return impl->Exec(set_version.c_str(), "set schema version");
  });
  if (!created.ok()) return created;

  if (impl->insert_run.Prepare(impl->db, kInsertRun) != SQLITE_OK ||
      impl->insert_trial.Prepare(impl->db, kInsertTrial) != SQLITE_OK ||
      impl->insert_object.Prepare(impl->db, kInsertObject) != SQLITE_OK ||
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
    st.Bind(run.started_utc);
    st.Bind(run.experiment);
    st.Bind(run.git_describe);
    st.Bind(run.config_json);
    st.Bind(run.config_hash);
    return im.StepDone(st, "insert run '" + run.run_id + "'");
  });
}

core::Status ResultsStore::InsertTrial(const TrialRow& trial, const std::vector<ObjectRow>& objects,
                                       const std::vector<GraspRow>& grasps) {
  Impl& im = Checked(impl_);
  auto mismatch = [&](const std::string& run_id, std::int64_t trial_id, const std::string& what) {
    return core::Status::Fail("results database '" + im.path + "': " + what + " belongs to trial " +
                              std::to_string(trial_id) + " of run '" + run_id +
                              "', not to the inserted trial " + std::to_string(trial.trial_id) +
                              " of run '" + trial.run_id + "'");
  };
  for (const ObjectRow& o : objects) {
    if (o.run_id != trial.run_id || o.trial_id != trial.trial_id) {
      return mismatch(o.run_id, o.trial_id, "object row '" + o.object_name + "'");
    }
  }
  for (const GraspRow& g : grasps) {
    if (g.run_id != trial.run_id || g.trial_id != trial.trial_id) {
      return mismatch(g.run_id, g.trial_id, "grasp row of '" + g.object_name + "'");
    }
  }
  std::lock_guard<std::mutex> lock(im.mutex);
  return im.Transaction("insert trial " + std::to_string(trial.trial_id), [&] {
    if (auto s = im.DoInsertTrial(trial); !s.ok()) return s;
    for (const ObjectRow& o : objects) {
      if (auto s = im.DoInsertObject(o); !s.ok()) return s;
    }
    for (const GraspRow& g : grasps) {
      if (auto s = im.DoInsertGrasp(g); !s.ok()) return s;
    }
    return core::Status::Ok();
  });
}

core::Status ResultsStore::InsertObjects(const std::vector<ObjectRow>& objects) {
  Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  return im.Transaction("insert object rows", [&] {
    for (const ObjectRow& o : objects) {
      if (auto s = im.DoInsertObject(o); !s.ok()) return s;
    }
    return core::Status::Ok();
  });
}

core::Status ResultsStore::InsertGrasps(const std::vector<GraspRow>& grasps) {
  Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  return im.Transaction("insert grasp rows", [&] {
    for (const GraspRow& g : grasps) {
      if (auto s = im.DoInsertGrasp(g); !s.ok()) return s;
    }
    return core::Status::Ok();
  });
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

core::Result<bool> ResultsStore::HasTrial(const std::string& run_id, const TrialKey& key) const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  bool found = false;
  const core::Status s = im.Query(
      "SELECT 1 FROM trials WHERE run_id = ? AND scene = ? AND sensor = ? AND seed = ? AND method "
      "= ?",
      "look up a trial of run '" + run_id + "'",
      [&](Statement& st) {
        st.Bind(run_id);
        st.Bind(key.scene);
        st.Bind(key.sensor);
        st.Bind(SeedToSql(key.seed));
        st.Bind(key.method);
      },
      [&](Statement&) { found = true; });
  if (!s.ok()) return s;
  return found;
}

core::Result<std::vector<RunRow>> ResultsStore::Runs() const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  std::vector<RunRow> rows;
  const core::Status s = im.Query(
      "SELECT run_id, started_utc, experiment, git_describe, config_json, config_hash FROM runs ORDER BY rowid",
      "read runs", [](Statement&) {},
      [&](Statement& st) {
        rows.push_back({st.Text(0), st.Text(1), st.Text(2), st.Text(3), st.Text(4), st.Text(5)});
      });
  if (!s.ok()) return s;
  return rows;
}

core::Result<std::vector<TrialRow>> ResultsStore::Trials(const std::string& run_id) const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  std::vector<TrialRow> rows;
  const core::Status s = im.Query(
      "SELECT run_id, trial_id, scene, sensor, seed, method, status, message, scan_points, "
      "model_objects, mean_chamfer_mm, mean_fscore, grasp_trials, grasp_successes, seconds_scan, "
      "seconds_model, seconds_grasp, seconds_eval, grasp_success_ci95_lo, grasp_success_ci95_hi, "
      "mean_epsilon_on_gt, mean_contact_error_mm FROM trials WHERE run_id = ? ORDER BY trial_id",
      "read trials of run '" + run_id + "'", [&](Statement& st) { st.Bind(run_id); },
      [&](Statement& st) {
        TrialRow t;
        t.run_id = st.Text(0);
        t.trial_id = st.Int(1);
        t.scene = st.Text(2);
        t.sensor = st.Text(3);
        t.seed = SeedFromSql(st.Int(4));
        t.method = st.Text(5);
        t.status = st.Text(6);
        t.message = st.Text(7);
        t.scan_points = st.Int(8);
        t.model_objects = st.Int(9);
        t.mean_chamfer_mm = st.OptReal(10);
        t.mean_fscore = st.OptReal(11);
        t.grasp_trials = st.Int(12);
        t.grasp_successes = st.Int(13);
        t.seconds_scan = st.Real(14);
        t.seconds_model = st.Real(15);
        t.seconds_grasp = st.Real(16);
        t.seconds_eval = st.Real(17);
        t.grasp_success_ci95_lo = st.OptReal(18);
        t.grasp_success_ci95_hi = st.OptReal(19);
        t.mean_epsilon_on_gt = st.OptReal(20);
        t.mean_contact_error_mm = st.OptReal(21);
        rows.push_back(std::move(t));
      });
  if (!s.ok()) return s;
  return rows;
}

core::Result<std::vector<ObjectRow>> ResultsStore::Objects(const std::string& run_id) const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  std::vector<ObjectRow> rows;
  const core::Status s = im.Query(
      "SELECT run_id, trial_id, object_name, gt_type, model_type, chamfer_mm, hausdorff_mm, "
      "fscore, "
      "precision, recall, radius_error_mm, height_error_mm, axis_error_deg, size_error_mm, "
      "rotation_error_deg, center_error_mm, profile_rms_mm, grasp_success FROM object_metrics WHERE run_id = ? "
      "ORDER BY trial_id, rowid",
      "read object metrics of run '" + run_id + "'", [&](Statement& st) { st.Bind(run_id); },
      [&](Statement& st) {
        ObjectRow o;
        o.run_id = st.Text(0);
        o.trial_id = st.Int(1);
        o.object_name = st.Text(2);
        o.gt_type = st.Text(3);
        o.model_type = st.Text(4);
        o.chamfer_mm = st.OptReal(5);
        o.hausdorff_mm = st.OptReal(6);
        o.fscore = st.OptReal(7);
        o.precision = st.OptReal(8);
        o.recall = st.OptReal(9);
        o.radius_error_mm = st.OptReal(10);
        o.height_error_mm = st.OptReal(11);
        o.axis_error_deg = st.OptReal(12);
        o.size_error_mm = st.OptReal(13);
        o.rotation_error_deg = st.OptReal(14);
        o.center_error_mm = st.OptReal(15);
        o.profile_rms_mm = st.OptReal(16);
        o.grasp_success = st.OptBool(17);
        rows.push_back(std::move(o));
      });
  if (!s.ok()) return s;
  return rows;
}

core::Result<std::vector<GraspRow>> ResultsStore::Grasps(const std::string& run_id) const {
  const Impl& im = Checked(impl_);
  std::lock_guard<std::mutex> lock(im.mutex);
  std::vector<GraspRow> rows;
  const core::Status s = im.Query(
      "SELECT run_id, trial_id, object_name, grasp_index, epsilon, success, lift_m, epsilon_on_gt, "
      "contact_error_mm, outcome FROM grasp_trials "
      "WHERE run_id = ? ORDER BY trial_id, rowid",
      "read grasp trials of run '" + run_id + "'", [&](Statement& st) { st.Bind(run_id); },
      [&](Statement& st) {
        GraspRow g;
        g.run_id = st.Text(0);
        g.trial_id = st.Int(1);
        g.object_name = st.Text(2);
        g.grasp_index = st.Int(3);
        g.epsilon = st.Real(4);
        g.success = st.Int(5) != 0;
        g.lift_m = st.Real(6);
        g.epsilon_on_gt = st.OptReal(7);
        g.contact_error_mm = st.OptReal(8);
        g.outcome = st.Text(9);
        rows.push_back(std::move(g));
      });
  if (!s.ok()) return s;
  return rows;
}

}  // namespace s2g::eval
