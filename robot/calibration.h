// Camera-to-robot calibration: a checkerboard on the tool visits a grid of poses; its inner
// corners are found in each colour image (OpenCV), deprojected with the aligned depth, and the
// transform camera -> base is fitted to the corners' known base-frame positions (Umeyama:
// rotation, translation and a depth-scale correction, by SVD with Eigen).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "robot/camera.h"

namespace robot {

struct CalibrationSample {
  RgbdFrame frame;
  std::array<double, 6> tool_pose{};  ///< where the robot says the tool was (RTDE actual_TCP_pose)
};

struct CalibrationResult {
  CameraPose pose;            ///< camera-to-base
  double depth_scale = 1.0;   ///< multiply the camera's depth by this
  double rms = 0;             ///< m, residual over the corners used
  int corners = 0, samples = 0;
};

/// The board's inner corners in a colour image (sub-pixel), row-major by (j, i); false when
/// the board is not fully seen.
bool findCorners(const RgbdFrame& f, const Checkerboard& b, std::vector<std::array<double, 2>>& uv);

/// Fits the camera pose; std::runtime_error when fewer than 3 samples show the board.
CalibrationResult calibrate(const std::vector<CalibrationSample>& samples, const Checkerboard& b);

/// The result as JSON text, and back (a bad file names the field).
std::string calibrationToJson(const CalibrationResult& r);
CalibrationResult calibrationFromJson(const std::string& text, const std::string& source);

}  // namespace robot
