#include "experiments/solver.h"

#include "experiments/reports.h"
#include "robot/sim_executor.h"

namespace experiments {

Solver::Solver(const Config& cfg, EvalStack& evals)
    : cfg_(cfg), evals_(evals), pool_(cfg.search.threads, cfg.sim), renderer_(cfg.sim.workspace) {}

engine::EpisodeResult Solver::solve(std::shared_ptr<const sim::Scene> scene, uint64_t seed,
                                    const engine::StepCallback& on_step) {
  robot::SimExecutor executor(scene, cfg_.sim);
  return solveOn(executor, seed, on_step);
}

engine::EpisodeResult Solver::solveOn(robot::Executor& executor, uint64_t seed,
                                      const engine::StepCallback& on_step) {
  engine::TransitionCache transitions;
  engine::GraspCache grasps;
  engine::SearchContext ctx;
  ctx.pool = &pool_;
  ctx.renderer = &renderer_;
  ctx.gpn = &evals_.gpn();
  ctx.ppn = &evals_.ppn();
  ctx.transitions = &transitions;
  ctx.grasps = &grasps;
  auto planner = engine::makePlanner(cfg_.search, ctx, seed);
  return engine::runEpisode(*planner, executor, {cfg_.search.action_cap, cfg_.search.retry_grasps}, on_step);
}

nlohmann::json stepJson(const engine::StepRecord& r, const sim::Workspace& ws) {
  nlohmann::json j;
  j["step"] = r.step;
  const engine::Plan& p = r.plan;
  j["root_grasp"] = {{"value", p.root_grasp.value}, {"row", p.root_grasp.row},
                     {"col", p.root_grasp.col}, {"angle", p.root_grasp.angle}};
  if (p.stuck) {
    j["action"] = "none";
  } else if (p.action.kind == robot::Action::Kind::Push) {
    j["action"] = "push";
    j["push"] = pushJson(p.action.push, r.outcome.push);
    j["push"]["object"] = p.push.object;
    j["push"]["start_pixel"] = {p.push.start.row, p.push.start.col};
    j["push"]["score"] = p.score;
  } else {
    j["action"] = "grasp";
    j["grasp"] = graspJson(p.action.grasp, r.outcome.grasp);
  }
  j["executed"] = r.outcome.executed;
  if (!r.outcome.error.empty()) j["error"] = r.outcome.error;
  j["target_held"] = r.outcome.target_held;
  j["target_lost"] = r.outcome.target_lost;
  const engine::SearchStats& s = p.stats.search;
  j["planning_seconds"] = r.plan_seconds;
  j["execution_seconds"] = r.exec_seconds;
  j["search"] = {{"iterations", s.iterations},       {"expansions", s.expansions},
                 {"rejected", s.rejected},           {"rollout_steps", s.rollout_steps},
                 {"simulated", s.simulated},         {"transition_hits", s.cache_hits},
                 {"grasp_evals", p.stats.grasp_evals}, {"grasp_cache_hits", s.grasp_cache_hits},
                 {"push_evals", p.stats.push_evals}, {"pushes_valued", s.pushes_valued},
                 {"stalls", s.stalls},               {"nodes", s.nodes},
                 {"max_depth", s.max_depth},         {"early_stop", s.early_stop},
                 {"pondered", s.pondered},           {"pondered_grasps", s.pondered_grasps}};
  (void)ws;
  return j;
}

nlohmann::json episodeSummaryJson(const engine::EpisodeResult& e) {
  return {{"actions", e.actions},
          {"pushes", e.pushes},
          {"grasps", e.grasps},
          {"success", e.success},
          {"end", e.end},
          {"planning_seconds", e.planning_seconds},
          {"execution_seconds", e.execution_seconds},
          {"iterations", e.iterations},
          {"simulated", e.simulated},
          {"grasp_evals", e.grasp_evals},
          {"push_evals", e.push_evals}};
}

}  // namespace experiments
