#include "robot/sim_executor.h"

#include <chrono>

namespace robot {

const char* actionKindName(Action::Kind k) { return k == Action::Kind::Push ? "push" : "grasp"; }

SimExecutor::SimExecutor(std::shared_ptr<const sim::Scene> scene, const sim::SimConfig& cfg)
    : world_(cfg), renderer_(cfg.workspace) {
  state_ = world_.load(std::move(scene));
}

Outcome SimExecutor::execute(const Action& action) {
  const auto t0 = std::chrono::steady_clock::now();
  Outcome out;
  world_.restore(state_);
  if (action.kind == Action::Kind::Push) {
    out.push = world_.push(action.push);
    state_ = world_.state();
    out.executed = !out.push.start_blocked;
    if (out.push.start_blocked) out.error = "the push start overlaps an object";
    out.target_lost = out.push.target_left;
  } else {
    sim::State after;
    out.grasp = world_.grasp(action.grasp, &after);
    out.executed = true;
    out.target_held = out.grasp.success();
    // The scene goes on as the grasp left it: what the hand lifted is set down outside the
    // workspace, so a failed grasp that lifted the target with a neighbour loses it.
    state_ = after;
    out.unchanged = out.grasp.moved.empty();
    const sim::Pose t = state_.pose(0);
    out.target_lost = !out.target_held && !world_.config().workspace.contains(t.x, t.y);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

Observed SimExecutor::observe() { return {renderer_.render(state_), state_}; }

}  // namespace robot
