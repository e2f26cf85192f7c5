// Generator of tightly packed, adversarial arrangements: the target cannot be grasped
// without a collision (checked with the grasp primitive) before something is pushed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/grasp_check.h"
#include "sim/scene.h"
#include "sim/sim_config.h"

namespace sim {

struct CaseGeneratorConfig {
  int min_objects = 5;     ///< objects per case, target included, [2, 30]
  int max_objects = 11;    ///< [min_objects, 30]
  double gap = 0.001;      ///< clearance between placed footprints, m, [0, 0.01]
  int max_attempts = 400;  ///< arrangements tried per case before giving up, [1, 100000]
  double gather_accel = 6.0;  ///< pull towards the target that packs a case, m/s^2, [0, 50]
  int gather_steps = 160;     ///< steps of that pull, [0, 10000]
  GraspSearch grasp_search;
  bool adversarial = true;    ///< keep only arrangements whose target cannot be grasped yet
};

struct GeneratedCase {
  Scene scene;       ///< the settled arrangement
  int attempts = 0;  ///< arrangements tried
  GraspSearchResult check;  ///< the adversarial check of the accepted arrangement
};

/// Generates case `index` of a set made from `seed` (each case has its own random stream, so
/// a set can be made in any order). Throws std::runtime_error after max_attempts.
GeneratedCase generateCase(uint64_t seed, int index, const CaseGeneratorConfig& gen,
                           const SimConfig& sim);

/// Roll, pitch, yaw (Rz * Ry * Rx) of a unit quaternion.
std::array<double, 3> quatToRpy(double qx, double qy, double qz, double qw);

}  // namespace sim
