// The program's configuration: every module's config struct, loaded from JSON.
//
// Defaults live in the structs (they are the paper's values; configs/paper.json repeats them).
// A file given with --config and then --set section.key=value override them. An unknown key or
// a value out of range is an error naming it.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/search_config.h"
#include "nets/batching_server.h"
#include "nets/grasp_oracle.h"
#include "nets/torch_evaluator.h"
#include "sim/case_generator.h"
#include "robot/camera.h"
#include "robot/realsense_camera.h"
#include "robot/ur_arm.h"
#include "sim/sim_config.h"

namespace experiments {

/// The robot cell (`robot.*`): controller address and ports, motions and safety limits, and
/// the camera (intrinsics; its pose until calibrated).
struct RobotSetup {
  robot::ArmConfig arm;
  robot::Intrinsics intrinsics;
  std::array<double, 3> eye{0.45, 0.05, 0.75}, at{0.5, 0.0, 0.0};
  double depth_noise = 0.0005;
  robot::RealSenseConfig realsense;  ///< the real camera (its intrinsics come from the device)
  robot::CameraPose cameraPose() const { return robot::CameraPose::lookAt(eye, at); }
};

struct Config {
  uint64_t seed = 1;                ///< master seed; threads and worlds derive theirs from it
  sim::SimConfig sim;               ///< physics, push, grasp
  sim::CaseGeneratorConfig cases;   ///< `moretree cases generate`
  engine::SearchConfig search;      ///< planners and the parallel search
  nets::ServerConfig server;        ///< the batching inference server
  nets::OracleConfig oracle;        ///< the stand-in evaluator (its gripper comes from sim)
  nets::TorchEvalConfig nets;       ///< the networks' evaluation (gating, finger check, passes)
  RobotSetup robot;                 ///< `moretree robot ...`
};

/// The oracle's configuration with its gripper geometry taken from the simulator's.
nets::OracleConfig oracleConfig(const Config& cfg);

/// The networks' evaluation settings (nets.*) with the fingertip depth taken from the simulator.
nets::TorchEvalConfig torchEvalConfig(const Config& cfg);

/// A bad configuration: the message names the file and the key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Defaults, then `file` (if not empty), then each "section.key=value" of `sets`.
Config loadConfig(const std::string& file, const std::vector<std::string>& sets);

/// Applies a JSON document (text) on top of `cfg`; `source` names it in errors.
void applyJson(Config& cfg, const std::string& text, const std::string& source);

/// The resolved configuration as pretty JSON (every key, in the layout of configs/paper.json).
std::string configToJson(const Config& cfg);

/// Writes configToJson into `dir`/config.json.
void writeResolvedConfig(const Config& cfg, const std::string& dir);

/// One line per key: "section.key  default  doc", for --help texts.
std::string describeConfig();

}  // namespace experiments
