#include "robot/realsense_camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#ifdef MORE_HAVE_REALSENSE
#include <librealsense2/rs.hpp>
#endif

namespace robot {

RgbdFrame frameFromBuffers(const Intrinsics& k, const uint8_t* rgb, int rgb_stride_bytes, const uint16_t* depth,
                           int depth_stride_bytes) {
  if (k.width < 1 || k.height < 1)
    throw std::invalid_argument("camera frame: intrinsics give a " + std::to_string(k.width) + " x " +
                                std::to_string(k.height) + " image");
  if (!rgb || !depth) throw std::invalid_argument("camera frame: no colour or no depth data");
  if (rgb_stride_bytes < 3 * k.width || depth_stride_bytes < 2 * k.width)
    throw std::invalid_argument("camera frame: row stride " + std::to_string(rgb_stride_bytes) + " (colour) / " +
                                std::to_string(depth_stride_bytes) + " (depth) bytes is shorter than a row of " +
                                std::to_string(k.width) + " px");
  RgbdFrame f;
  f.intrinsics = k;
  const size_t w = static_cast<size_t>(k.width), h = static_cast<size_t>(k.height);
  f.color.resize(w * h * 3);
  f.depth.resize(w * h);
  const auto* rb = reinterpret_cast<const uint8_t*>(rgb);
  const auto* db = reinterpret_cast<const uint8_t*>(depth);
  for (size_t r = 0; r < h; ++r) {
    std::memcpy(f.color.data() + r * w * 3, rb + r * static_cast<size_t>(rgb_stride_bytes), w * 3);
    std::memcpy(f.depth.data() + r * w, db + r * static_cast<size_t>(depth_stride_bytes), w * 2);
  }
  return f;
}

std::vector<uint16_t> medianDepth(const std::vector<std::vector<uint16_t>>& frames) {
  if (frames.empty()) throw std::invalid_argument("medianDepth: no frames");
  const size_t n = frames[0].size();
  for (size_t i = 1; i < frames.size(); ++i)
    if (frames[i].size() != n)
      throw std::invalid_argument("medianDepth: frame " + std::to_string(i) + " has " +
                                  std::to_string(frames[i].size()) + " pixels, frame 0 has " + std::to_string(n));
  std::vector<uint16_t> out(n, 0), v;
  v.reserve(frames.size());
  for (size_t p = 0; p < n; ++p) {
    v.clear();
    for (const auto& f : frames)
      if (f[p] != 0) v.push_back(f[p]);
    if (v.empty() || 2 * v.size() < frames.size()) continue;  // mostly no data: leave it unknown
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    out[p] = v[v.size() / 2];
  }
  return out;
}

#ifdef MORE_HAVE_REALSENSE

namespace {

std::runtime_error rsError(const rs2::error& e) {
  return std::runtime_error("RealSense: " + e.get_failed_function() + "(" + e.get_failed_args() + "): " + e.what());
}

class RealSenseCamera : public RgbdCamera {
 public:
  explicit RealSenseCamera(const RealSenseConfig& c) : cfg_(c), align_(RS2_STREAM_COLOR) {
    rs2::config rc;
    if (!c.serial.empty()) rc.enable_device(c.serial);
    rc.enable_stream(RS2_STREAM_COLOR, c.width, c.height, RS2_FORMAT_RGB8, c.fps);
    rc.enable_stream(RS2_STREAM_DEPTH, c.width, c.height, RS2_FORMAT_Z16, c.fps);
    if (!rc.can_resolve(pipe_))
      throw std::runtime_error("RealSense: no camera" + (c.serial.empty() ? std::string() : " with serial " + c.serial) +
                               " offers colour RGB8 and depth Z16 at " + std::to_string(c.width) + " x " +
                               std::to_string(c.height) + " and " + std::to_string(c.fps) + " fps");
    const rs2::pipeline_profile prof = pipe_.start(rc);
    rs2::device dev = prof.get_device();
    name_ = std::string(dev.get_info(RS2_CAMERA_INFO_NAME)) + " " + dev.get_info(RS2_CAMERA_INFO_SERIAL_NUMBER);
    rs2::depth_sensor ds = dev.first<rs2::depth_sensor>();
    if (c.high_accuracy && ds.supports(RS2_OPTION_VISUAL_PRESET))
      ds.set_option(RS2_OPTION_VISUAL_PRESET, static_cast<float>(RS2_RS400_VISUAL_PRESET_HIGH_ACCURACY));
    // After rs2::align the depth image has the colour stream's geometry and intrinsics.
    const rs2_intrinsics in = prof.get_stream(RS2_STREAM_COLOR).as<rs2::video_stream_profile>().get_intrinsics();
    k_.width = in.width, k_.height = in.height;
    k_.fx = in.fx, k_.fy = in.fy, k_.cx = in.ppx, k_.cy = in.ppy;
    k_.depth_scale = ds.get_depth_scale();
    // The perception deprojects through a pinhole; say so when the stream reports distortion.
    double distortion = 0;
    for (float d : in.coeffs) distortion = std::max(distortion, static_cast<double>(std::abs(d)));
    if (distortion > 0.01)
      std::fprintf(stderr, "RealSense %s: colour distortion coefficients up to %.3f; the heightmap ignores them\n",
                   name_.c_str(), distortion);
    for (int i = 0; i < c.warmup_frames; ++i) next();
  }
  ~RealSenseCamera() override {
    try {
      pipe_.stop();
    } catch (...) {
    }
  }

  RgbdFrame capture() override {
    try {
      RgbdFrame out;
      std::vector<std::vector<uint16_t>> depths;
      for (int i = 0; i < std::max(1, cfg_.average_frames); ++i) {
        rs2::frameset fs = align_.process(next());
        const rs2::video_frame c = fs.get_color_frame();
        const rs2::depth_frame d = fs.get_depth_frame();
        if (!c || !d) throw std::runtime_error("RealSense " + name_ + ": a frame set without colour or depth");
        if (c.get_width() != k_.width || c.get_height() != k_.height || d.get_width() != k_.width ||
            d.get_height() != k_.height)
          throw std::runtime_error("RealSense " + name_ + ": frames of an unexpected size");
        RgbdFrame f = frameFromBuffers(k_, static_cast<const uint8_t*>(c.get_data()), c.get_stride_in_bytes(),
                                       static_cast<const uint16_t*>(d.get_data()), d.get_stride_in_bytes());
        depths.push_back(f.depth);
        if (i == 0) out = std::move(f);
      }
      if (depths.size() > 1) out.depth = medianDepth(depths);
      return out;
    } catch (const rs2::error& e) {
      throw rsError(e);
    }
  }
  std::string name() const override { return name_; }

 private:
  rs2::frameset next() {
    rs2::frameset fs;
    if (!pipe_.try_wait_for_frames(&fs, static_cast<unsigned>(cfg_.timeout_ms)))
      throw std::runtime_error("RealSense " + name_ + ": no frames within " + std::to_string(cfg_.timeout_ms) + " ms");
    return fs;
  }

  RealSenseConfig cfg_;
  rs2::pipeline pipe_;
  rs2::align align_;
  Intrinsics k_;
  std::string name_ = "RealSense";
};

}  // namespace

bool realSenseAvailable() { return true; }

std::unique_ptr<RgbdCamera> openRealSense(const RealSenseConfig& cfg) {
  try {
    return std::make_unique<RealSenseCamera>(cfg);
  } catch (const rs2::error& e) {
    throw rsError(e);
  }
}

#else

bool realSenseAvailable() { return false; }

std::unique_ptr<RgbdCamera> openRealSense(const RealSenseConfig&) {
  throw std::runtime_error(
      "RealSense: this build has no librealsense2 (Debian 12 does not ship it). Install librealsense2-dev, "
      "reconfigure (CMake finds realsense2 and prints 'RealSense: ... found') and rebuild; docs/robot.md");
}

#endif

}  // namespace robot
