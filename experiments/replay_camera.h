// A camera that replays recorded RGB-D frames: a folder with intrinsics.json and pairs
// NAME_camera.png (RGB8) + NAME_depth.png (16-bit depth units), in name order (stepN numbers in
// numeric order), as `moretree robot run` records them.
#pragma once

#include <string>
#include <vector>

#include "robot/camera.h"

namespace experiments {

class ReplayCamera : public robot::RgbdCamera {
 public:
  /// Lists the frames; a folder without intrinsics.json or frames is an error naming it.
  explicit ReplayCamera(const std::string& dir);
  /// The next frame; std::out_of_range after the last.
  robot::RgbdFrame capture() override;
  std::string name() const override { return "replay of " + dir_; }
  size_t frames() const { return stems_.size(); }
  const std::string& lastStem() const { return last_; }

 private:
  std::string dir_, last_;
  robot::Intrinsics k_;
  std::vector<std::string> stems_;
  size_t next_ = 0;
};

/// intrinsics.json as written beside recorded frames.
std::string intrinsicsJson(const robot::Intrinsics& k);
robot::Intrinsics intrinsicsFromJson(const std::string& path);

}  // namespace experiments
