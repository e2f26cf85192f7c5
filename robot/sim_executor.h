// The simulated executor: a Bullet world standing for the real scene.
#pragma once

#include <memory>

#include "robot/executor.h"
#include "sim/renderer.h"
#include "sim/scene.h"

namespace robot {

class SimExecutor : public Executor {
 public:
  /// Loads the scene into a world of its own (the scene comes to rest first).
  SimExecutor(std::shared_ptr<const sim::Scene> scene, const sim::SimConfig& cfg);
  Outcome execute(const Action& action) override;
  Observed observe() override;
  std::string name() const override { return "simulation"; }
  const sim::State& state() const { return state_; }

 private:
  sim::World world_;
  sim::Renderer renderer_;
  sim::State state_;
};

}  // namespace robot
