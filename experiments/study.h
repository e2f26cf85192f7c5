// The result store of a study: one SQLite database (WAL mode) holding the runs that wrote to
// it, their episodes and each episode's steps. Every episode is written in one transaction, so
// a killed sweep loses at most the episodes in flight, and the same command run again skips
// the finished ones (an episode's key is unique). The schema is in docs/experiments.md.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace experiments {

/// Version 2 added each step's max R and outcome (steps.max_r, steps.outcome). A version-1
/// study is read as it is (those fields unknown) and migrated in place by its first write.
inline constexpr int kStudySchemaVersion = 2;

/// What identifies an episode of a study: the same key is never written twice.
struct EpisodeKey {
  std::string case_name;   ///< the case's folder and file, e.g. hard/test04.txt
  std::string method;      ///< mcts | more | ppn
  int budget = 0;          ///< N_max (0 for the PPN policy)
  std::string data_size;   ///< the PPN checkpoint's label ("" for none)
  int threads = 1;         ///< tree threads
  int trial = 0;
  auto tie() const { return std::tie(case_name, method, budget, data_size, threads, trial); }
  bool operator<(const EpisodeKey& o) const { return tie() < o.tie(); }
  bool operator==(const EpisodeKey& o) const { return tie() == o.tie(); }
};

struct StepRow {
  int step = 0;
  std::string action;      ///< push | grasp | none
  double planning_s = 0;
  long long iterations = 0;
  long long evaluations = 0;  ///< GPN + PPN states evaluated for the decision
  double mean_batch = 0;      ///< mean batch of the evaluations that decision waited on
  /// GPN's max R of the state the decision was planned from (NaN: not recorded, a version-1
  /// study).
  double max_r = std::numeric_limits<double>::quiet_NaN();
  /// What executing it did: a grasp's "success", "collision", "empty" or "wrong-object";
  /// "target-lost" for a push that lost the target; "refused" or "fault" when the executor did
  /// not carry it out; "" for a push that kept the target (and for every step of a version-1
  /// study).
  std::string outcome;
};

struct EpisodeRow {
  EpisodeKey key;
  int64_t run_id = 0;
  uint64_t seed = 0;
  int actions = 0, pushes = 0, grasps = 0;
  bool success = false;
  std::string end;
  double planning_s = 0, execution_s = 0;
  long long iterations = 0, simulated = 0, grasp_evals = 0, push_evals = 0;
  double mean_batch = 0;
  std::vector<StepRow> steps;  ///< filled by episodes(true)
};

struct RunInfo {
  std::string config_json;  ///< the resolved configuration
  std::string git_commit, host, device;
  int threads = 1;
  uint64_t seed = 0;
  std::string command;      ///< the command line
  int rank = 0, ranks = 1;  ///< MPI rank of the writer
};

/// One study database. Not thread-safe: one writer per process (an MPI rank writes its own
/// shard, merged afterwards).
class StudyDb {
 public:
  /// Opens or creates `path`. A database of another schema version, or a file that is not a
  /// study, is an error naming the file (and nothing in it is changed).
  explicit StudyDb(const std::string& path);
  ~StudyDb();
  StudyDb(const StudyDb&) = delete;
  StudyDb& operator=(const StudyDb&) = delete;

  int64_t beginRun(const RunInfo& info);
  void endRun(int64_t run_id);
  /// The keys already written.
  std::set<EpisodeKey> finished() const;
  /// Writes an episode and its steps in one transaction; false (and nothing written) when its
  /// key is already there.
  bool addEpisode(const EpisodeRow& e);
  /// Brings a version-1 study to this version (steps.max_r and steps.outcome added, NULL and
  /// ''); addEpisode calls it, and it does nothing to a current one.
  void migrate();
  std::vector<EpisodeRow> episodes(bool with_steps = false) const;
  int64_t countRuns() const;
  /// Copies every episode (with its steps and its run) of `other` that is not here yet, by
  /// episode key, each in its own transaction; returns the episodes added.
  int merge(const std::string& other);
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

}  // namespace experiments
