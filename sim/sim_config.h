// Configuration of the physics world, the push and grasp primitives and the renderer.
// Defaults are the paper's / published code's values (configs/paper.json repeats them).
#pragma once

#include <string>

#include "sim/workspace.h"

namespace sim {

struct SimConfig {
  // Physics.
  double time_step = 1.0 / 240.0;  ///< seconds per step, (0, 0.02]
  int solver_iterations = 10;      ///< sequential-impulse iterations per step, [1, 200]
  double gravity = 9.81;           ///< m/s^2, [0, 20]
  double object_mass = 0.1;        ///< kg per block, (0, 10]
  double object_friction = 0.5;    ///< lateral friction of blocks, [0, 2]
  double table_friction = 1.0;     ///< lateral friction of the table (combined by product), [0, 2]
  double rolling_friction = 0.0;  ///< rolling and spinning friction of blocks (published: 0.001), [0, 1]
  /// "computed": inertia of a uniform block; "unit": the published diag(1, 1, 1) kg m^2.
  std::string inertia = "computed";

  // Push primitive.
  double tip_radius = 0.015;     ///< closed-fingertip push tip radius, m, [0.001, 0.05]
  double tip_height = 0.01;      ///< height of the tip's bottom above the table, m, [0, 0.04]
  double tip_friction = 0.5;     ///< lateral friction of the tip, [0, 2]
  double push_speed = 0.6;       ///< cruise speed of the tip, m/s, (0, 2]
  double push_accel = 4.5;       ///< tip acceleration and deceleration, m/s^2, (0, 50]
  double max_push_force = 50.0;  ///< abort a push above this contact force on the tip, N, (0, 1e4]
  int settle_max_steps = 120;    ///< cap on steps after the tip stops, [0, 10000]
  double rest_linear = 0.01;     ///< an object rests below this speed, m/s, (0, 1]
  double rest_angular = 0.1;     ///< and below this angular speed, rad/s, (0, 10]
  double moved_distance = 0.001; ///< an object "moved" if its origin moved more, m, (0, 0.1]
  double moved_angle = 0.02;     ///< or it turned more, rad, (0, 1]

  // Grasp primitive: the Robotiq 2F-85 as the published code models it (inner distance of the
  // open fingers 0.07 m, outer 0.125 m, finger width 0.022 m). The hardware's full stroke is
  // 0.085 m (gripper_opening = 0.085, finger_thickness = 0.02 keeps the outer 0.125 m).
  double gripper_opening = 0.07;     ///< inner distance of the open fingers, m, [0.02, 0.2]
  double finger_thickness = 0.0275;  ///< finger thickness along the closing axis, m, (0, 0.05]
  double finger_width = 0.022;       ///< finger width across the closing axis, m, (0, 0.05]
  double finger_length = 0.06;       ///< vertical length of a finger pad, m (reaching above
                                     ///< the target: pad and block tops must not meet), (0, 0.1]
  double grasp_depth = 0.04;         ///< fingertips go this far below the target's top, m, [0, 0.1]
  double grasp_force = 20.0;         ///< closing force per finger (2F-85: 20 to 235 N), N, (0, 500]
  double grasp_close_speed = 0.1;    ///< finger closing speed, m/s, (0, 1]
  double grasp_lift = 0.2;           ///< lift height, m, (0, 1]
  double grasp_lift_speed = 0.2;     ///< lift speed, m/s, (0, 2]
  double finger_friction = 1.0;      ///< lateral friction of the finger pads, [0, 2]
  /// Spinning friction of the pads (Bullet's: the most torque about the contact normal per
  /// newton of contact force, m, combined with the block's friction): the torsion a pad's
  /// contact patch takes, so that a block held at one contact point on each side does not
  /// swing out about the closing axis. Applied only where the rolling friction is not 0
  /// (rolling 0 gives the pads of the sessions before 23). [0, 0.1]
  double finger_spinning_friction = 0.02;
  /// Rolling friction of the pads (the same, about the contact's tangent directions; small, so
  /// that a block squeezed at its corners still turns flat against the pads). [0, 0.1]
  double finger_rolling_friction = 0.002;

  // Scene load.
  int load_settle_steps = 240;  ///< cap on steps to let a loaded case come to rest, [0, 10000]

  Workspace workspace;  ///< the workspace square and image grid (fixed by the paper)
};

}  // namespace sim
