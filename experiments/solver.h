// One planning set-up (worlds, renderer, caches, evaluators, planner) that runs episodes on
// cases: shared by `solve`, `bench search` and `collect mcts`.
#pragma once

#include <functional>

#include <memory>
#include <nlohmann/json.hpp>

#include "engine/episode.h"
#include "engine/planner.h"
#include "experiments/config.h"
#include "experiments/eval_setup.h"
#include "sim/renderer.h"
#include "sim/sim_pool.h"

namespace experiments {

class Solver {
 public:
  Solver(const Config& cfg, EvalStack& evals);
  /// One episode on `scene` (a simulated executor stands for the real scene).
  engine::EpisodeResult solve(std::shared_ptr<const sim::Scene> scene, uint64_t seed,
                              const engine::StepCallback& on_step = {});
  /// One episode acting on `executor` (the robot, or a simulated world).
  engine::EpisodeResult solveOn(robot::Executor& executor, uint64_t seed,
                                const engine::StepCallback& on_step = {});
  const Config& config() const { return cfg_; }
  const sim::Renderer& renderer() const { return renderer_; }
  EvalStack& evals() { return evals_; }

 private:
  Config cfg_;
  EvalStack& evals_;
  sim::SimPool pool_;
  sim::Renderer renderer_;
};

/// --case FILE, or (when empty) case 0 generated from the configuration's seed.
std::shared_ptr<const sim::Scene> caseOrGenerated(const std::string& file, const Config& cfg);

/// Applies --method, --budget and --threads (when given) on top of the configuration.
void applySearchFlags(const cxxopts::ParseResult& args, Config& cfg);

/// Runs one episode of `scene` and writes case.txt, episode.json, stepN.png (the observation
/// with the chosen push's arrow or the grasp drawn) and stepN_tree.dot into `out` (which
/// exists); prints a line per step and a summary starting with `label`. With `executor` the
/// episode acts on it instead of a simulated copy of `scene`, and `extra` adds to each step's
/// record (the robot's log).
engine::EpisodeResult solveIntoFolder(const Config& cfg, std::shared_ptr<const sim::Scene> scene,
                                      const EvalOptions& eo, const std::string& out,
                                      const char* label, robot::Executor* executor = nullptr,
                                      const std::function<void(const engine::StepRecord&, nlohmann::json&)>& extra = {});

/// The JSON record of a plan and its outcome.
nlohmann::json stepJson(const engine::StepRecord& r, const sim::Workspace& ws);
/// Metrics of an episode (no steps).
nlohmann::json episodeSummaryJson(const engine::EpisodeResult& e);

}  // namespace experiments
