// UR5e kinematics (the published DH parameters) with the gripper's tool centre point: forward
// kinematics, and a damped least-squares inverse from a seed (the emulator streams actual_q
// for the tool poses it moves through).
#pragma once

#include <array>

namespace robot {

using Joints = std::array<double, 6>;

/// The tool centre point of the 2F-85 fingertips, along the flange's z axis, m.
constexpr double kToolLength = 0.174;

/// A joint configuration with the tool pointing down above the workspace.
Joints homeJoints();
/// The tool pose (x, y, z, rotation vector) of q in the base frame.
std::array<double, 6> forwardKinematics(const Joints& q);
/// Joints that reach `pose`, found from `seed` (the nearest solution); the seed itself
/// when the pose is out of reach (check with forwardKinematics).
Joints inverseKinematics(const std::array<double, 6>& pose, const Joints& seed);

}  // namespace robot
