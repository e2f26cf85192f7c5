// The real-robot executor: the UR5e and 2F-85 through UrArm, the scene through an RGB-D
// camera (heightmap, then scene estimation) loaded into a simulated world for the planner,
// as the paper does on its robot. A stopped arm (protective stop, e-stop, lost connection,
// timeout) makes every later action a fault that ends the episode; nothing moves again until
// the operator resets the arm.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robot/camera.h"
#include "robot/executor.h"
#include "robot/scene_estimation.h"
#include "robot/ur_arm.h"
#include "sim/renderer.h"
#include "sim/world.h"

namespace robot {

struct UrExecutorConfig {
  CameraPose camera_pose;        ///< calibrated camera-to-base transform
  double depth_scale = 1.0;      ///< the calibration's depth correction
  EstimationConfig estimation;
  double table_z = 0.0;          ///< table z in the base frame, m
  sim::SimConfig sim;            ///< the world the perceived scene is loaded into
};

class UrExecutor : public Executor {
 public:
  UrExecutor(UrArm& arm, RgbdCamera& camera, UrExecutorConfig cfg);
  Outcome execute(const Action& action) override;
  Observed observe() override;
  std::string name() const override { return "UR5e + 2F-85 + " + camera_.name(); }
  /// The last frame, heightmap and estimated scene (for the run log).
  const RgbdFrame& lastFrame() const { return frame_; }
  const Heightmap& lastHeightmap() const { return heightmap_; }
  const sim::Scene& lastScene() const { return *scene_; }

 private:
  UrArm& arm_;
  RgbdCamera& camera_;
  UrExecutorConfig cfg_;
  sim::World world_;
  sim::Renderer renderer_;
  RgbdFrame frame_;
  Heightmap heightmap_;
  std::shared_ptr<sim::Scene> scene_;
  double target_top_ = 0;
};

}  // namespace robot
