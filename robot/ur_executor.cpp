#include "robot/ur_executor.h"

#include <chrono>

namespace robot {

UrExecutor::UrExecutor(UrArm& arm, RgbdCamera& camera, UrExecutorConfig cfg)
    : arm_(arm), camera_(camera), cfg_(std::move(cfg)), world_(cfg_.sim), renderer_(cfg_.sim.workspace),
      scene_(std::make_shared<sim::Scene>()) {}

Observed UrExecutor::observe() {
  frame_ = camera_.capture();
  heightmap_ = heightmapFromRgbd(frame_, cfg_.camera_pose, cfg_.sim.workspace, cfg_.table_z, cfg_.depth_scale);
  fillHoles(heightmap_);
  scene_ = std::make_shared<sim::Scene>(estimateScene(heightmap_, cfg_.sim.workspace, cfg_.estimation));
  const sim::State s = world_.load(scene_);
  target_top_ = world_.topHeight(0);
  return {renderer_.render(s), s};
}

Outcome UrExecutor::execute(const Action& a) {
  const auto t0 = std::chrono::steady_clock::now();
  Outcome out;
  MotionResult r;
  if (a.kind == Action::Kind::Push) {
    r = arm_.push(a.push);
  } else {
    // The fingertips go grasp_depth below the perceived target's top (at least 3 mm up).
    r = arm_.grasp(a.grasp, std::max(cfg_.sim.grasp_depth > 0 ? target_top_ - cfg_.sim.grasp_depth : target_top_, 0.005));
    out.target_held = r.ok && r.held;
  }
  out.executed = r.ok;
  out.error = r.error;
  out.fault = arm_.stopped();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace robot
