// An emulator of the UR5e controller and the Robotiq 2F-85 URCap, on loopback, backed by a
// Bullet world: the dashboard server (29999), the secondary interface that takes URScript
// (30002), RTDE (30004) and the gripper socket (63352), as ../shared/design/robot.md describes
// them. It moves the tool kinematically through the movel programs it receives, turns a low
// horizontal move into a push of the simulated blocks and a gripper close at depth into a
// physics grasp, streams the state at the negotiated rate, and injects faults on request.
// Everything it receives is recorded, so tests can check what a client sent.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim/scene.h"
#include "sim/sim_config.h"
#include "sim/state.h"

namespace robot {

/// Faults to inject. Times are emulated seconds; negative: never.
struct FaultSpec {
  double protective_stop = -1;  ///< after the first motion starts: a protective stop
  double drop = -1;             ///< after an RTDE client starts streaming: its connection is closed
  double slow = 0;              ///< every answer on every port is delayed this long (wall s)
  double gripper_fault = -1;    ///< after the gripper is activated: a fault (FLT 14, OBJ/STA unreadable)
};
/// "pstop=T,drop=T,slow=S,gripper=T" (any subset, comma-separated); a bad item is
/// std::invalid_argument naming it.
FaultSpec parseFaults(const std::string& spec);

struct EmulatorConfig {
  /// -1: the controller's own ports (29999, 30002, 30004, 63352); 0: any free ports; P: P,
  /// P + 1, P + 2, P + 3 for dashboard, URScript, RTDE and gripper.
  int port_base = 0;
  double time_scale = 1.0;     ///< emulated seconds per wall second (> 1 runs motions faster)
  double table_z = 0.0;        ///< z of the table surface in the robot's base frame, m
  double contact_height = 0.03;///< fingertips below this over the table push what they meet, m
  bool ready = false;          ///< start powered on with the brakes released (else power off)
  FaultSpec faults;
  sim::SimConfig sim;
};

struct EmulatorPorts {
  int dashboard = 0, script = 0, rtde = 0, gripper = 0;
};

/// What the emulator saw and did (a copy).
struct EmulatorLog {
  std::vector<std::string> programs;   ///< every URScript program received, as text
  int programs_run = 0;                ///< of which were executed (not refused)
  std::vector<std::string> dashboard;  ///< dashboard command lines
  std::vector<std::string> gripper;    ///< gripper command lines
  int rtde_sessions = 0;               ///< RTDE connections accepted
  int pushes = 0, grasps = 0;          ///< physics actions acted out
  bool target_held = false;            ///< a grasp holds the target
  bool protective_stop = false;        ///< a protective stop happened
};

class ControllerEmulator {
 public:
  /// Loads the scene and starts serving; throws if a port cannot be bound.
  ControllerEmulator(std::shared_ptr<const sim::Scene> scene, const EmulatorConfig& cfg);
  ~ControllerEmulator();  ///< stops serving and closes every connection
  ControllerEmulator(const ControllerEmulator&) = delete;
  ControllerEmulator& operator=(const ControllerEmulator&) = delete;

  const EmulatorPorts& ports() const;
  EmulatorLog log() const;
  /// The simulated scene's current state (what a simulated camera should render).
  sim::State state() const;
  /// The tool's pose (x, y, z, rx, ry, rz) in the base frame.
  std::array<double, 6> toolPose() const;
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace robot
