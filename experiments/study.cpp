#include "experiments/study.h"

#include <sqlite3.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace experiments {

namespace {

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
  id INTEGER PRIMARY KEY,
  config TEXT NOT NULL,
  git_commit TEXT NOT NULL,
  host TEXT NOT NULL,
  device TEXT NOT NULL,
  threads INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  command TEXT NOT NULL,
  rank INTEGER NOT NULL,
  ranks INTEGER NOT NULL,
  started TEXT NOT NULL,
  ended TEXT);
CREATE TABLE IF NOT EXISTS episodes (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id),
  case_name TEXT NOT NULL,
  method TEXT NOT NULL,
  budget INTEGER NOT NULL,
  data_size TEXT NOT NULL,
  threads INTEGER NOT NULL,
  trial INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  actions INTEGER NOT NULL,
  pushes INTEGER NOT NULL,
  grasps INTEGER NOT NULL,
  success INTEGER NOT NULL,
  end_reason TEXT NOT NULL,
  planning_s REAL NOT NULL,
  execution_s REAL NOT NULL,
  iterations INTEGER NOT NULL,
  simulated INTEGER NOT NULL,
  grasp_evals INTEGER NOT NULL,
  push_evals INTEGER NOT NULL,
  mean_batch REAL NOT NULL,
  written TEXT NOT NULL,
  UNIQUE (case_name, method, budget, data_size, threads, trial));
CREATE TABLE IF NOT EXISTS steps (
  episode_id INTEGER NOT NULL REFERENCES episodes(id),
  step INTEGER NOT NULL,
  action TEXT NOT NULL,
  planning_s REAL NOT NULL,
  iterations INTEGER NOT NULL,
  evaluations INTEGER NOT NULL,
  mean_batch REAL NOT NULL,
  max_r REAL,
  outcome TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (episode_id, step));
)sql";

std::string nowIso() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

struct StudyDb::Impl {
  sqlite3* db = nullptr;
  std::string path;
  int version = kStudySchemaVersion;  ///< of the file as opened (1: migrated by the first write)

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(path + ": " + what + (db ? std::string(": ") + sqlite3_errmsg(db) : ""));
  }
  void exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error(path + ": " + msg);
    }
  }

  /// A prepared statement, finalised on scope exit.
  class Stmt {
   public:
    Stmt(const Impl& o, const char* sql) : o_(o) {
      if (sqlite3_prepare_v2(o.db, sql, -1, &s_, nullptr) != SQLITE_OK) o.fail("cannot prepare a statement");
    }
    ~Stmt() { sqlite3_finalize(s_); }
    Stmt& bind(int i, int64_t v) { return check(sqlite3_bind_int64(s_, i, v)); }
    Stmt& bind(int i, double v) { return check(sqlite3_bind_double(s_, i, v)); }
    /// NaN as NULL.
    Stmt& bindOrNull(int i, double v) {
      return check(std::isnan(v) ? sqlite3_bind_null(s_, i) : sqlite3_bind_double(s_, i, v));
    }
    Stmt& bind(int i, const std::string& v) {
      return check(sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    }
    /// True while there is a row.
    bool step() {
      const int rc = sqlite3_step(s_);
      if (rc == SQLITE_ROW) return true;
      if (rc == SQLITE_DONE) return false;
      o_.fail("statement failed");
    }
    void reset() {
      sqlite3_reset(s_);
      sqlite3_clear_bindings(s_);
    }
    int64_t i64(int c) const { return sqlite3_column_int64(s_, c); }
    double f64(int c) const { return sqlite3_column_double(s_, c); }
    /// NULL as NaN.
    double f64OrNan(int c) const {
      return sqlite3_column_type(s_, c) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                       : sqlite3_column_double(s_, c);
    }
    std::string text(int c) const {
      const unsigned char* t = sqlite3_column_text(s_, c);
      return t ? reinterpret_cast<const char*>(t) : "";
    }

   private:
    Stmt& check(int rc) {
      if (rc != SQLITE_OK) o_.fail("cannot bind a value");
      return *this;
    }
    const Impl& o_;
    sqlite3_stmt* s_ = nullptr;
  };

  /// meta's schema_version ("" when it has none).
  std::string schemaVersion() const {
    Stmt q(*this, "SELECT value FROM meta WHERE key='schema_version'");
    return q.step() ? q.text(0) : "";
  }
};

StudyDb::StudyDb(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  impl_->path = path;
  const bool existed = std::filesystem::exists(path);
  if (!existed && std::filesystem::path(path).has_parent_path())
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  if (sqlite3_open_v2(path.c_str(), &impl_->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string msg = impl_->db ? sqlite3_errmsg(impl_->db) : "cannot open";
    sqlite3_close(impl_->db);
    impl_->db = nullptr;
    throw std::runtime_error(path + ": " + msg);
  }
  sqlite3_busy_timeout(impl_->db, 10000);
  try {
    if (existed) {
      // Read before anything is written: a file that is not a study, or one of another schema
      // version, is left as it is.
      bool has_meta = false;
      {
        Impl::Stmt q(*impl_, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='meta'");
        has_meta = q.step() && q.i64(0) > 0;
      }
      if (!has_meta) {
        Impl::Stmt q(*impl_, "SELECT count(*) FROM sqlite_master");
        if (q.step() && q.i64(0) > 0) throw std::runtime_error(path + ": not a moretree study (no meta table)");
      } else {
        const std::string v = impl_->schemaVersion();
        if (v == "1")
          impl_->version = 1;  // read as it is; the first write migrates it
        else if (v != std::to_string(kStudySchemaVersion))
          throw std::runtime_error(path + ": study schema version " + (v.empty() ? "?" : v) +
                                   ", this build reads version " + std::to_string(kStudySchemaVersion) +
                                   " (and 1, which it migrates)");
      }
    }
    impl_->exec("PRAGMA journal_mode=WAL");
    impl_->exec("PRAGMA synchronous=NORMAL");
    impl_->exec("PRAGMA foreign_keys=ON");
    // IMMEDIATE: the write lock is taken (waiting through the busy timeout) before the schema
    // is read, never upgraded from a read lock, which SQLite refuses at once when another
    // connection wrote in between.
    impl_->exec("BEGIN IMMEDIATE");
    impl_->exec(kSchema);
    Impl::Stmt m(*impl_, "INSERT OR IGNORE INTO meta (key, value) VALUES ('schema_version', ?)");
    m.bind(1, std::to_string(kStudySchemaVersion)).step();
    impl_->exec("COMMIT");
  } catch (...) {
    sqlite3_close(impl_->db);
    impl_->db = nullptr;
    throw;
  }
}

StudyDb::~StudyDb() {
  if (impl_ && impl_->db) sqlite3_close(impl_->db);
}

int64_t StudyDb::beginRun(const RunInfo& r) {
  Impl::Stmt q(*impl_,
               "INSERT INTO runs (config, git_commit, host, device, threads, seed, command, rank, ranks, started) "
               "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  q.bind(1, r.config_json).bind(2, r.git_commit).bind(3, r.host).bind(4, r.device);
  q.bind(5, int64_t{r.threads}).bind(6, static_cast<int64_t>(r.seed)).bind(7, r.command);
  q.bind(8, int64_t{r.rank}).bind(9, int64_t{r.ranks}).bind(10, nowIso());
  q.step();
  return sqlite3_last_insert_rowid(impl_->db);
}

void StudyDb::endRun(int64_t run_id) {
  Impl::Stmt q(*impl_, "UPDATE runs SET ended = ? WHERE id = ?");
  q.bind(1, nowIso()).bind(2, run_id).step();
}

std::set<EpisodeKey> StudyDb::finished() const {
  std::set<EpisodeKey> out;
  Impl::Stmt q(*impl_, "SELECT case_name, method, budget, data_size, threads, trial FROM episodes");
  while (q.step())
    out.insert({q.text(0), q.text(1), static_cast<int>(q.i64(2)), q.text(3), static_cast<int>(q.i64(4)),
                static_cast<int>(q.i64(5))});
  return out;
}

void StudyDb::migrate() {
  if (impl_->version >= kStudySchemaVersion) return;
  impl_->exec("BEGIN IMMEDIATE");
  try {
    // Another writer may have migrated it since it was opened.
    if (impl_->schemaVersion() == "1") {
      impl_->exec("ALTER TABLE steps ADD COLUMN max_r REAL");
      impl_->exec("ALTER TABLE steps ADD COLUMN outcome TEXT NOT NULL DEFAULT ''");
      Impl::Stmt u(*impl_, "UPDATE meta SET value = ? WHERE key='schema_version'");
      u.bind(1, std::to_string(kStudySchemaVersion)).step();
    }
    impl_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  impl_->version = kStudySchemaVersion;
}

bool StudyDb::addEpisode(const EpisodeRow& e) {
  migrate();
  impl_->exec("BEGIN IMMEDIATE");
  try {
    Impl::Stmt q(*impl_,
                 "INSERT OR IGNORE INTO episodes (run_id, case_name, method, budget, data_size, threads, trial, "
                 "seed, actions, pushes, grasps, success, end_reason, planning_s, execution_s, iterations, "
                 "simulated, grasp_evals, push_evals, mean_batch, written) "
                 "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    q.bind(1, e.run_id).bind(2, e.key.case_name).bind(3, e.key.method).bind(4, int64_t{e.key.budget});
    q.bind(5, e.key.data_size).bind(6, int64_t{e.key.threads}).bind(7, int64_t{e.key.trial});
    q.bind(8, static_cast<int64_t>(e.seed));
    q.bind(9, int64_t{e.actions}).bind(10, int64_t{e.pushes}).bind(11, int64_t{e.grasps});
    q.bind(12, int64_t{e.success ? 1 : 0}).bind(13, e.end).bind(14, e.planning_s).bind(15, e.execution_s);
    q.bind(16, static_cast<int64_t>(e.iterations)).bind(17, static_cast<int64_t>(e.simulated));
    q.bind(18, static_cast<int64_t>(e.grasp_evals)).bind(19, static_cast<int64_t>(e.push_evals));
    q.bind(20, e.mean_batch).bind(21, nowIso());
    q.step();
    if (sqlite3_changes(impl_->db) == 0) {
      impl_->exec("ROLLBACK");
      return false;
    }
    const int64_t id = sqlite3_last_insert_rowid(impl_->db);
    Impl::Stmt s(*impl_,
                 "INSERT INTO steps (episode_id, step, action, planning_s, iterations, evaluations, mean_batch, "
                 "max_r, outcome) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const StepRow& r : e.steps) {
      s.bind(1, id).bind(2, int64_t{r.step}).bind(3, r.action).bind(4, r.planning_s);
      s.bind(5, static_cast<int64_t>(r.iterations)).bind(6, static_cast<int64_t>(r.evaluations)).bind(7, r.mean_batch);
      s.bindOrNull(8, r.max_r).bind(9, r.outcome);
      s.step();
      s.reset();
    }
    impl_->exec("COMMIT");
    return true;
  } catch (...) {
    sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<EpisodeRow> StudyDb::episodes(bool with_steps) const {
  std::vector<EpisodeRow> out;
  std::map<int64_t, size_t> by_id;
  Impl::Stmt q(*impl_,
               "SELECT id, run_id, case_name, method, budget, data_size, threads, trial, seed, actions, pushes, "
               "grasps, success, end_reason, planning_s, execution_s, iterations, simulated, grasp_evals, "
               "push_evals, mean_batch FROM episodes ORDER BY method, budget, data_size, threads, case_name, trial");
  while (q.step()) {
    EpisodeRow e;
    by_id[q.i64(0)] = out.size();
    e.run_id = q.i64(1);
    e.key = {q.text(2), q.text(3), static_cast<int>(q.i64(4)), q.text(5), static_cast<int>(q.i64(6)),
             static_cast<int>(q.i64(7))};
    e.seed = static_cast<uint64_t>(q.i64(8));
    e.actions = static_cast<int>(q.i64(9));
    e.pushes = static_cast<int>(q.i64(10));
    e.grasps = static_cast<int>(q.i64(11));
    e.success = q.i64(12) != 0;
    e.end = q.text(13);
    e.planning_s = q.f64(14);
    e.execution_s = q.f64(15);
    e.iterations = q.i64(16);
    e.simulated = q.i64(17);
    e.grasp_evals = q.i64(18);
    e.push_evals = q.i64(19);
    e.mean_batch = q.f64(20);
    out.push_back(std::move(e));
  }
  if (with_steps) {
    const bool v2 = impl_->version >= 2;
    Impl::Stmt s(*impl_, v2 ? "SELECT episode_id, step, action, planning_s, iterations, evaluations, mean_batch, "
                              "max_r, outcome FROM steps ORDER BY episode_id, step"
                            : "SELECT episode_id, step, action, planning_s, iterations, evaluations, mean_batch "
                              "FROM steps ORDER BY episode_id, step");
    while (s.step()) {
      auto it = by_id.find(s.i64(0));
      if (it == by_id.end()) continue;
      StepRow r;
      r.step = static_cast<int>(s.i64(1));
      r.action = s.text(2);
      r.planning_s = s.f64(3);
      r.iterations = s.i64(4);
      r.evaluations = s.i64(5);
      r.mean_batch = s.f64(6);
      if (v2) r.max_r = s.f64OrNan(7), r.outcome = s.text(8);
      out[it->second].steps.push_back(std::move(r));
    }
  }
  return out;
}

int64_t StudyDb::countRuns() const {
  Impl::Stmt q(*impl_, "SELECT count(*) FROM runs");
  return q.step() ? q.i64(0) : 0;
}

int StudyDb::merge(const std::string& other) {
  // Read the other study through its own handle (which checks its schema), then write here.
  StudyDb src(other);
  const std::vector<EpisodeRow> eps = src.episodes(true);
  std::map<int64_t, RunInfo> runs;
  {
    Impl::Stmt q(*src.impl_, "SELECT id, config, git_commit, host, device, threads, seed, command, rank, ranks FROM runs");
    while (q.step()) {
      RunInfo r;
      r.config_json = q.text(1);
      r.git_commit = q.text(2);
      r.host = q.text(3);
      r.device = q.text(4);
      r.threads = static_cast<int>(q.i64(5));
      r.seed = static_cast<uint64_t>(q.i64(6));
      r.command = q.text(7);
      r.rank = static_cast<int>(q.i64(8));
      r.ranks = static_cast<int>(q.i64(9));
      runs[q.i64(0)] = r;
    }
  }
  const std::set<EpisodeKey> have = finished();
  std::map<int64_t, int64_t> run_map;  // the other's run id -> ours
  int added = 0;
  for (EpisodeRow e : eps) {
    if (have.count(e.key)) continue;
    auto it = run_map.find(e.run_id);
    if (it == run_map.end()) {
      const int64_t id = beginRun(runs[e.run_id]);
      endRun(id);
      it = run_map.emplace(e.run_id, id).first;
    }
    e.run_id = it->second;
    added += addEpisode(e) ? 1 : 0;
  }
  return added;
}

}  // namespace experiments
