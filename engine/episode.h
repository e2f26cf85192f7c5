// Episodes: the planner proposes an action, an Executor (a separate simulated world, or the
// robot) carries it out, it observes, and the loop repeats until the target is held, the target
// is lost, or the action cap is hit. A failed grasp is one more action, as in the paper's
// metrics (completion = trials retrieved, grasp success = grasps held / grasp attempts), unless
// the rules say a failed grasp ends the episode or the grasp left the scene as it was (the
// next decision would repeat it).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine/planner.h"
#include "robot/executor.h"

namespace engine {

struct StepRecord {
  int step = 0;               ///< 1-based
  Plan plan;
  robot::Outcome outcome;
  double plan_seconds = 0;
  double exec_seconds = 0;
};

struct EpisodeResult {
  std::vector<StepRecord> steps;
  int actions = 0, pushes = 0, grasps = 0;
  bool success = false;       ///< the target was retrieved
  std::string end;            ///< "retrieved", "grasp-failed" (a failed grasp ended it),
                              ///< "target-lost", "action-cap", "stuck" or "fault"
  double planning_seconds = 0, execution_seconds = 0;
  long long iterations = 0, simulated = 0;
  long long grasp_evals = 0, push_evals = 0;
};

/// Called after each step with the observation it was planned from.
using StepCallback =
    std::function<void(const StepRecord&, const robot::Observed& before, const Planner&)>;

struct EpisodeRules {
  int action_cap = 16;
  /// After a failed grasp the episode goes on (false: it ends there, "grasp-failed").
  bool retry_grasps = true;
};

EpisodeResult runEpisode(Planner& planner, robot::Executor& executor, const EpisodeRules& rules,
                         const StepCallback& on_step = {});

}  // namespace engine
