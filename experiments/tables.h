// The paper's metrics over a study's episodes, grouped, each a mean with a 95% interval over
// trials, and the tables that print them (Markdown, LaTeX, CSV), with the paper's numbers as
// reference rows where a group holds the published cases.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "experiments/study.h"

namespace experiments {

/// A mean over trials and the half width of its 95% interval (Student t; 0 for one trial).
struct Interval {
  double mean = 0;
  double half = 0;
  int n = 0;  ///< trials that define it
};

/// Interval of `xs` (NaNs skipped).
Interval interval95(const std::vector<double>& xs);

/// The fields a table may group by: set (the case's folder, e.g. hard), method, budget, data,
/// threads, case.
std::vector<std::string> parseGroup(const std::string& text);

/// The main tables' grouping (eval, tables, the export notebook; sweep adds threads): one row per
/// case set, method, budget and PPN data size.
inline const std::vector<std::string>& defaultGroup() {
  static const std::vector<std::string> g = {"set", "method", "budget", "data"};
  return g;
}
/// defaultGroup() as `moretree tables --group` spells it.
std::string defaultGroupText();

struct GroupSummary {
  std::vector<std::string> key;  ///< the group's values, in the order of the group fields
  std::string method;            ///< and the ones the reference rows need
  int budget = 0;
  std::string case_set;          ///< "hard" / "simple" when the group holds exactly those published cases
  int episodes = 0, cases = 0, trials = 0;
  // Per trial (the metrics of method.md, from the published evaluation script): actions per
  // case = all actions / successful retrievals; time per case = mean planning + execution
  // time; completion = trials with the target retrieved / trials; grasp success = successful
  // grasps / grasp attempts. Then mean and 95% interval over the trials.
  Interval actions, time_s, completion, grasp_success, planning_s;
};

std::vector<GroupSummary> summarize(const std::vector<EpisodeRow>& eps,
                                    const std::vector<std::string>& group);

/// The paper's row for a group (Tables I and II, Fig. 8), if it has one.
struct PaperRow {
  double actions = 0, time_s = 0;
  std::optional<double> completion, grasp_success;  ///< in [0, 1]
  std::string source;
};
std::optional<PaperRow> paperReference(const std::string& case_set, const std::string& method, int budget);

/// The table of `groups` in format md | latex | csv.
std::string formatTable(const std::vector<GroupSummary>& groups, const std::vector<std::string>& group,
                        const std::string& format, bool references = true);

/// What failed in a group's episodes: every failed grasp, of episodes that went on after it too,
/// by its outcome in the executing world (a version-1 study did not record it), with the max R
/// GPN gave the state it grasped in; and how the episodes that did not retrieve the target
/// ended.
struct FailureSummary {
  std::vector<std::string> key;
  int episodes = 0, not_retrieved = 0;
  int collision = 0, empty = 0, wrong_object = 0, cause_unrecorded = 0;  ///< failed grasps
  std::vector<double> failed_max_r;  ///< of the recorded failed grasps
  int grasp_failed = 0;              ///< episodes that ended at a failed grasp
  int target_lost = 0, action_cap = 0, other = 0;  ///< other: stuck or fault
};

/// Needs the steps (StudyDb::episodes(true)).
std::vector<FailureSummary> summarizeFailures(const std::vector<EpisodeRow>& eps,
                                              const std::vector<std::string>& group);

/// The failures table in format md | csv.
std::string formatFailures(const std::vector<FailureSummary>& rows, const std::vector<std::string>& group,
                           const std::string& format);

}  // namespace experiments
