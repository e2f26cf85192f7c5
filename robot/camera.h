// RGB-D cameras behind one interface: a simulated RealSense D455 that renders the Bullet
// scene from the camera's pose through its intrinsics (with optional depth noise). Depth is
// aligned to colour, as rs2::align gives it on the real camera.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/state.h"

namespace robot {

struct Intrinsics {
  int width = 1280, height = 720;
  double fx = 645, fy = 645, cx = 640, cy = 360;  ///< pixels (a D455 at 1280 x 720)
  double depth_scale = 0.001;                     ///< metres per depth unit (the D455's 1 mm)
};

/// Camera-to-base transform: x_base = R x_cam + t; camera axes x right, y down, z forward.
struct CameraPose {
  std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major
  std::array<double, 3> t{};
  /// A camera at `eye` looking at `at` (base frame), its image's up towards -x of the base.
  static CameraPose lookAt(const std::array<double, 3>& eye, const std::array<double, 3>& at);
};

/// A checkerboard carried by the tool for calibration, in the tool's x-y plane, its printed
/// side facing away from the tool's z (up, when the tool points down).
struct Checkerboard {
  int cols = 8, rows = 6;   ///< inner corners
  double square = 0.02;     ///< m
  double margin = 0.02;     ///< white border around the squares, m
  double offset_z = 0.0;    ///< the board's plane along the tool's z from the tool centre point, m
  /// Inner corner (i, j), i < cols, j < rows, in the tool frame.
  std::array<double, 3> corner(int i, int j) const {
    return {(i - (cols - 1) / 2.0) * square, (j - (rows - 1) / 2.0) * square, offset_z};
  }
};

struct RgbdFrame {
  Intrinsics intrinsics;
  std::vector<uint8_t> color;   ///< RGB8, width * height * 3
  std::vector<uint16_t> depth;  ///< depth units along the optical axis, 0 = no data
};

class RgbdCamera {
 public:
  virtual ~RgbdCamera() = default;
  virtual RgbdFrame capture() = 0;
  virtual std::string name() const = 0;
};

/// Renders the state that `source` returns (the emulator's or an executor's world).
class SimCamera : public RgbdCamera {
 public:
  /// Depth noise: sigma = noise_a + noise_b z^2 (m); 0 and 0: exact depth (quantised).
  SimCamera(Intrinsics k, CameraPose pose, std::function<sim::State()> source, double noise_a = 0,
            double noise_b = 0, uint64_t seed = 1, double table_z = 0.0);
  RgbdFrame capture() override;
  std::string name() const override { return "simulated D455"; }
  const CameraPose& pose() const { return pose_; }
  /// Renders a checkerboard on the tool, at the pose `tool` returns (x, y, z, rotation vector).
  void attachCheckerboard(const Checkerboard& b, std::function<std::array<double, 6>()> tool);
  /// The measured depth is the true one times this (a miscalibrated depth scale).
  void setDepthGain(double g) { gain_ = g; }

 private:
  Intrinsics k_;
  CameraPose pose_;
  std::function<sim::State()> source_;
  double noise_a_, noise_b_, table_z_;
  uint64_t seed_, frames_ = 0;
  double gain_ = 1.0;
  bool board_on_ = false;
  Checkerboard board_;
  std::function<std::array<double, 6>()> tool_;
};

}  // namespace robot
