// The arm's motions over the clients: a push (approach above, descend, 0.10 m straight at
// 0.05 m/s, lift, home) and a grasp (open, above, descend, close, lift, check OBJ), as URScript
// programs confirmed from the RTDE stream. Safety first: every pose and speed of a motion is
// checked against the limits before anything is sent, and a protective stop, e-stop, lost
// connection or timeout stops the arm. Once stopped, nothing moves again until an operator
// resets it explicitly.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robot/ur_clients.h"
#include "robot/urscript.h"
#include "sim/world.h"

namespace robot {

struct SafetyLimits {
  double x_min = 0.25, x_max = 0.75;  ///< m, base frame
  double y_min = -0.25, y_max = 0.25; ///< m
  double z_min = 0.003;               ///< m above the table: the fingertips never go lower
  double z_max = 0.40;                ///< m above the table
  double v_max = 0.25;                ///< m/s
  double a_max = 1.2;                 ///< m/s^2
  /// Empty when the move is allowed, else the reason (naming the limit).
  std::string check(const urscript::Move& m, double table_z) const;
};

struct ArmConfig {
  std::string host = "127.0.0.1";
  int dashboard_port = 29999, script_port = 30002, rtde_port = 30004, gripper_port = 63352;
  double rtde_frequency = 125;
  double table_z = 0.0;           ///< z of the table in the base frame, m
  double approach_height = 0.10;  ///< above the table when moving between actions, m
  double push_height = 0.01;      ///< fingertips above the table during a push (sim.tip_height), m
  double travel_v = 0.25, travel_a = 1.2;  ///< free moves
  double push_v = 0.05, push_a = 0.5;      ///< descents and pushes
  double home_x = 0.5, home_y = 0.0, home_height = 0.30;
  double tolerance = 0.001;       ///< m: a move is done when the tool is this close and stopped
  double move_timeout = 30;       ///< s per program
  SafetyLimits limits;
};

struct MotionResult {
  bool ok = false;
  std::string error;  ///< why not
  bool held = false;  ///< a grasp: OBJ 2 after lifting
  double seconds = 0;
};

class UrArm {
 public:
  explicit UrArm(ArmConfig cfg);
  /// Connects the four clients, checks the robot is RUNNING and NORMAL, activates the gripper.
  void connect();
  MotionResult push(const sim::Push& p);
  /// Fingers closing along (cos theta, sin theta); `depth_z`: fingertip height above the table.
  MotionResult grasp(const sim::Grasp& g, double depth_z);
  MotionResult home();
  /// A free move of the tool to `pose` (checked against the limits like every motion).
  MotionResult moveTo(const urscript::Pose& pose);
  bool stopped() const { return !stop_reason_.empty(); }
  const std::string& stopReason() const { return stop_reason_; }
  /// The operator's explicit reset after a stop: unlocks a protective stop through the
  /// dashboard (only with confirmed = true) and reconnects the state stream.
  void operatorReset(bool confirmed);
  /// Every program sent, in order (the log of the run).
  const std::vector<std::string>& sent() const { return sent_; }
  RobotState state();

 private:
  urscript::Move move(double x, double y, double h, double theta, double v, double a) const;
  /// Empty when every move is within the limits, else the refusal naming the first that is not.
  std::string refusal(const std::string& name, const std::vector<urscript::Move>& moves) const;
  MotionResult run(const std::string& name, const std::vector<urscript::Move>& moves);
  MotionResult fail(const std::string& why);
  ArmConfig cfg_;
  RtdeClient rtde_;
  ScriptClient script_;
  DashboardClient dash_;
  GripperClient gripper_;
  std::string stop_reason_;
  std::vector<std::string> sent_;
};

}  // namespace robot
