// Planners: observation and state in, action out, with statistics. Plain MCTS and MORE are one
// SearchPlanner with different rules; the PPN policy acts from the network alone.
#pragma once

#include <memory>
#include <string>

#include "engine/search.h"
#include "robot/executor.h"

namespace engine {

struct PlanStats {
  double seconds = 0;
  SearchStats search;        ///< the PPN policy: only the pushes it simulated and rejected (search.ppn_valid_pushes)
  int grasp_evals = 0;       ///< states evaluated by GPN for this decision (root included)
  int push_evals = 0;        ///< states evaluated by PPN
};

struct Plan {
  bool stuck = false;        ///< no action found (no valid push and no grasp)
  robot::Action action;
  nets::GraspResult root_grasp;  ///< GPN's view of the observed state
  PushCandidate push;        ///< the chosen push (when the action is a push)
  double score = 0;          ///< its final score or PPN value
  PlanStats stats;
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual Plan plan(const robot::Observed& obs) = 0;
  virtual std::string name() const = 0;
  /// The search tree of the last decision, or nullptr (PPN policy, or a grasp at the root).
  virtual const Tree* lastTree() const { return nullptr; }
  virtual const SearchRules* rules() const { return nullptr; }
};

/// The grasp at GPN's best pixel and orientation.
sim::Grasp graspFromResult(const nets::GraspResult& g, const sim::Workspace& ws);

/// Plain MCTS or MORE, depending on cfg.method. `seed` is the master seed; each decision
/// derives its own from it and the step number.
std::unique_ptr<Planner> makePlanner(const SearchConfig& cfg, const SearchContext& ctx,
                                     uint64_t seed);

}  // namespace engine
