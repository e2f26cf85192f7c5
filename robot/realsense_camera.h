// The RealSense D455 through librealsense2: colour and depth streams at one resolution, depth
// aligned to colour (rs2::align), intrinsics and depth scale read from the device. The library
// is optional (Debian 12 does not ship it): CMake builds the camera where find_package finds
// realsense2 and defines MORE_HAVE_REALSENSE; elsewhere openRealSense() throws a clear error.
// The frame conversion and the depth median are plain code, built and tested everywhere.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robot/camera.h"

namespace robot {

struct RealSenseConfig {
  std::string serial;          ///< empty: the first camera found
  int width = 1280, height = 720, fps = 30;
  int warmup_frames = 30;      ///< frames dropped after start while auto-exposure settles
  int average_frames = 1;      ///< each capture's depth is the per-pixel median of this many frames
  int timeout_ms = 5000;       ///< per frame
  bool high_accuracy = true;   ///< the D400 "High Accuracy" visual preset (fewer false depths)
};

/// Whether this build has librealsense2.
bool realSenseAvailable();

/// Opens and starts the camera; throws std::runtime_error naming what failed (no library in
/// this build, no device, a refused stream, a serial number not found).
std::unique_ptr<RgbdCamera> openRealSense(const RealSenseConfig& cfg);

/// One RgbdFrame from row-strided buffers (RGB8 colour, Z16 depth in the camera's units), with
/// the intrinsics of the colour stream and depth in `k.depth_scale` metres per unit.
RgbdFrame frameFromBuffers(const Intrinsics& k, const uint8_t* rgb, int rgb_stride_bytes, const uint16_t* depth,
                           int depth_stride_bytes);

/// Per-pixel median of several depth images of one size; 0 (no data) is left out, and a pixel
/// with no data in at least half of the frames stays 0.
std::vector<uint16_t> medianDepth(const std::vector<std::vector<uint16_t>>& frames);

}  // namespace robot
