// The RealSense camera's plain parts: strided buffers into a frame, the depth median over
// frames, and the error of a build without librealsense2.
#include <gtest/gtest.h>

#include <stdexcept>

#include "robot/realsense_camera.h"

namespace robot {
namespace {

TEST(RealSense, StridedBuffersBecomeATightFrame) {
  Intrinsics k;
  k.width = 3, k.height = 2, k.depth_scale = 0.0001;
  // Rows padded to 12 bytes of colour and 8 bytes of depth, padding filled with 0xEE.
  std::vector<uint8_t> rgb(2 * 12, 0xEE);
  std::vector<uint16_t> depth(2 * 4, 0xEEEE);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) {
      for (int ch = 0; ch < 3; ++ch) rgb[r * 12 + 3 * c + ch] = static_cast<uint8_t>(10 * r + 3 * c + ch);
      depth[r * 4 + c] = static_cast<uint16_t>(1000 + 10 * r + c);
    }
  const RgbdFrame f = frameFromBuffers(k, rgb.data(), 12, depth.data(), 8);
  ASSERT_EQ(f.color.size(), 18u);
  ASSERT_EQ(f.depth.size(), 6u);
  EXPECT_EQ(f.intrinsics.depth_scale, 0.0001);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(f.depth[r * 3 + c], 1000 + 10 * r + c);
      for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(f.color[(r * 3 + c) * 3 + ch], 10 * r + 3 * c + ch);
    }
}

TEST(RealSense, ShortStridesAndMissingDataAreErrors) {
  Intrinsics k;
  k.width = 4, k.height = 1;
  std::vector<uint8_t> rgb(12);
  std::vector<uint16_t> depth(4);
  EXPECT_THROW(frameFromBuffers(k, rgb.data(), 11, depth.data(), 8), std::invalid_argument);
  EXPECT_THROW(frameFromBuffers(k, rgb.data(), 12, depth.data(), 7), std::invalid_argument);
  EXPECT_THROW(frameFromBuffers(k, nullptr, 12, depth.data(), 8), std::invalid_argument);
  k.width = 0;
  EXPECT_THROW(frameFromBuffers(k, rgb.data(), 12, depth.data(), 8), std::invalid_argument);
}

TEST(RealSense, DepthMedianIgnoresHolesAndOutliers) {
  // Pixel 0: an outlier among five; pixel 1: two holes of five (median of the other three);
  // pixel 2: three holes of five (mostly no data: stays 0); pixel 3: no data at all.
  const std::vector<std::vector<uint16_t>> frames = {
      {500, 0, 0, 0}, {501, 700, 0, 0}, {9000, 0, 0, 0}, {499, 720, 800, 0}, {502, 710, 810, 0}};
  const std::vector<uint16_t> m = medianDepth(frames);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0], 501);
  EXPECT_EQ(m[1], 710);
  EXPECT_EQ(m[2], 0);
  EXPECT_EQ(m[3], 0);
  EXPECT_THROW(medianDepth({}), std::invalid_argument);
  EXPECT_THROW(medianDepth({{1, 2}, {1}}), std::invalid_argument);
}

TEST(RealSense, OpeningWithoutTheLibraryOrACameraIsAClearError) {
  // Without librealsense2 the message says how to get it; with it, on a machine without a
  // camera, librealsense's own error comes back (either way no crash and no camera).
  try {
    openRealSense(RealSenseConfig{});
    if (!realSenseAvailable()) FAIL() << "opened a camera without the library";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("RealSense"), std::string::npos) << e.what();
    if (!realSenseAvailable()) {
      EXPECT_NE(std::string(e.what()).find("librealsense2"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace robot
