// Searching a state for grasps of the target with the grasp primitive.
#pragma once

#include <vector>

#include "sim/observation.h"
#include "sim/world.h"

namespace sim {

struct GraspSearch {
  int stride = 2;            ///< grasp centres on every stride-th target pixel, [1, 16]
  int angles = 16;           ///< orientations over [0, 2 pi), [1, 64]
  int max_candidates = 24;   ///< collision-free descents tried with physics before giving up
};

struct GraspSearchResult {
  int tried = 0;                 ///< grasp poses checked for a collision-free descent
  int collision_free = 0;        ///< poses whose descent hit nothing
  int simulated = 0;             ///< of those, grasps run through physics
  std::vector<Grasp> successes;  ///< grasps that held the target alone
  bool exhausted = true;         ///< false if max_candidates cut the search short
};

/// Tries every grasp centred on the target's pixels (per `obs`, the render of the world's
/// current state) at every orientation; descents that hit nothing are run with physics.
/// Stops at the first success when `first_only`.
GraspSearchResult searchTargetGrasps(World& world, const Observation& obs,
                                     const GraspSearch& search = {}, bool first_only = true);

}  // namespace sim
