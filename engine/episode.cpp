#include "engine/episode.h"

namespace engine {

EpisodeResult runEpisode(Planner& planner, robot::Executor& executor, const EpisodeRules& rules,
                         const StepCallback& on_step) {
  EpisodeResult ep;
  ep.end = "action-cap";
  for (int step = 1; step <= rules.action_cap; ++step) {
    const robot::Observed before = executor.observe();
    StepRecord rec;
    rec.step = step;
    rec.plan = planner.plan(before);
    rec.plan_seconds = rec.plan.stats.seconds;
    ep.planning_seconds += rec.plan_seconds;
    ep.iterations += rec.plan.stats.search.iterations;
    ep.simulated += rec.plan.stats.search.simulated;
    ep.grasp_evals += rec.plan.stats.grasp_evals;
    ep.push_evals += rec.plan.stats.push_evals;
    if (rec.plan.stuck) {
      ep.end = "stuck";
      if (on_step) on_step(rec, before, planner);
      ep.steps.push_back(std::move(rec));
      break;
    }
    rec.outcome = executor.execute(rec.plan.action);
    rec.exec_seconds = rec.outcome.seconds;
    ep.execution_seconds += rec.exec_seconds;
    ++ep.actions;
    const bool grasp = rec.plan.action.kind == robot::Action::Kind::Grasp;
    grasp ? ++ep.grasps : ++ep.pushes;
    bool over = false;
    if (rec.outcome.fault || (!rec.outcome.executed && !rec.outcome.error.empty() && grasp)) {
      ep.end = "fault", over = true;
    } else if (grasp && rec.outcome.target_held) {
      ep.success = true;
      ep.end = "retrieved", over = true;
    } else if (rec.outcome.target_lost) {
      ep.end = "target-lost", over = true;
    } else if (grasp && (!rules.retry_grasps || rec.outcome.unchanged)) {
      // A failed grasp that ends it: by the rules, or since the scene is as it was (the fingers
      // stopped on an object on the way down), so the next decision would be this one again.
      ep.end = "grasp-failed", over = true;
    }
    if (on_step) on_step(rec, before, planner);
    ep.steps.push_back(std::move(rec));
    if (over) break;
  }
  return ep;
}

}  // namespace engine
