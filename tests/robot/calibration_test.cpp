// Calibration against the emulator: the tool carries a checkerboard through a grid of poses in
// front of a simulated D455 whose pose (and depth-scale error) the test knows.
#include "robot/calibration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "robot/emulator.h"
#include "robot/ur_arm.h"
#include "tests/sim/test_scenes.h"

namespace robot {
namespace {

TEST(Calibration, RecoversAKnownCameraPoseAndDepthScale) {
  EmulatorConfig ec;
  ec.port_base = 0;
  ec.time_scale = 20;
  ec.ready = true;
  ControllerEmulator emu(sim::testing::scene({sim::testing::object(sim::ShapeType::Cube, 0.62, 0.18)}), ec);
  ArmConfig ac;
  ac.dashboard_port = emu.ports().dashboard, ac.script_port = emu.ports().script;
  ac.rtde_port = emu.ports().rtde, ac.gripper_port = emu.ports().gripper;
  UrArm arm(ac);
  arm.connect();
  const CameraPose truth = CameraPose::lookAt({0.42, 0.06, 0.78}, {0.5, 0.0, 0.0});
  Intrinsics k;
  SimCamera cam(k, truth, [&] { return emu.state(); }, 0.0005, 0.0005, 5);
  cam.setDepthGain(1.012);  // the camera reads 1.2% long
  const Checkerboard board;
  cam.attachCheckerboard(board, [&] { return emu.toolPose(); });
  std::vector<CalibrationSample> samples;
  for (double h : {0.12, 0.25})
    for (double x : {0.42, 0.52})
      for (double y : {-0.08, 0.06}) {
        const MotionResult r = arm.moveTo(urscript::toolDown(x, y, h, 0.3 * (x - 0.47) / 0.05));
        ASSERT_TRUE(r.ok) << r.error;
        samples.push_back({cam.capture(), arm.state().tcp_pose});
      }
  const CalibrationResult c = calibrate(samples, board);
  EXPECT_EQ(c.samples, 8);
  double dt = 0;
  for (int i = 0; i < 3; ++i) dt += std::pow(c.pose.t[i] - truth.t[i], 2);
  // The angle of R_c R_t^T from its trace.
  double tr = 0;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) tr += c.pose.R[3 * r + k] * truth.R[3 * r + k];
  const double angle = std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
  std::printf("calibration: %d corners of %d views, rms %.2f mm; position error %.2f mm, rotation %.3f deg, depth scale %.4f\n",
              c.corners, c.samples, 1e3 * c.rms, 1e3 * std::sqrt(dt), angle, c.depth_scale);
  EXPECT_LT(std::sqrt(dt), 0.002);
  EXPECT_LT(angle, 0.5);
  EXPECT_NEAR(c.depth_scale, 1 / 1.012, 0.002);
  // The JSON round trip, and a bad file.
  const CalibrationResult back = calibrationFromJson(calibrationToJson(c), "calib.json");
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(back.pose.t[i], c.pose.t[i]);
  EXPECT_THROW(calibrationFromJson("{\"R\": [1, 0, 0], \"t\": [0, 0, 0]}", "bad.json"), std::invalid_argument);
  // Too few views of the board.
  EXPECT_THROW(calibrate({samples[0], samples[1]}, board), std::runtime_error);
}

}  // namespace
}  // namespace robot
