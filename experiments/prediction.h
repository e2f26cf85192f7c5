// What the networks say about one observation, as `moretree nets predict` writes it
// (prediction.json): the best grasp, per-orientation maxima and sampled map values, and the
// values of the sampled pushes. Also the reference the cross-version checkpoint test compares
// against (tests/nets/data).
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/push_sampler.h"
#include "experiments/config.h"
#include "nets/torch_evaluator.h"

namespace experiments {

struct Prediction {
  uint64_t observation_hash = 0;  ///< of colour, height and mask (inputs must match to compare)
  std::string device;             ///< "cpu fp32", ...
  bool gating = true;
  int window = 0;                 ///< nets.window of the grasp map (absent in older files: 0, the whole frame)
  bool clipped = true;            ///< push values clipped to [0, eta]
  bool has_grasp = false;
  nets::GraspResult grasp;         ///< the best grasp (map not kept)
  std::vector<float> angle_max;    ///< max R per orientation over the target
  struct Sample {
    int angle = 0, row = 0, col = 0;
    float value = 0;
  };
  std::vector<Sample> grasp_samples;  ///< map values at spread target pixels and orientations
  std::vector<nets::PushPoint> pushes;
  std::vector<float> push_values;

  nlohmann::json toJson() const;
  /// Parses prediction.json; a missing or mistyped field is an error naming `where` and it.
  static Prediction fromJson(const nlohmann::json& j, const std::string& where);
};

/// FNV-1a over the observation's colour, height (as stored) and mask.
uint64_t observationHash(const sim::Observation& obs);

/// Runs the loaded networks of `ev` on `obs` (the GPN with its full map, the PPN on the pushes
/// sampled with cfg.seed); `grasp` and `pushes` receive the full results when not null.
Prediction predict(nets::TorchEvaluator& ev, const std::shared_ptr<const sim::Observation>& obs,
                   bool run_gpn, bool run_ppn, const Config& cfg, nets::GraspResult* grasp = nullptr,
                   std::vector<engine::PushCandidate>* pushes = nullptr);

}  // namespace experiments
