#include "sim/grasp_check.h"

#include <cmath>

namespace sim {

GraspSearchResult searchTargetGrasps(World& world, const Observation& obs,
                                     const GraspSearch& search, bool first_only) {
  GraspSearchResult res;
  const Workspace& ws = world.config().workspace;
  const double kPi = 3.14159265358979323846;
  for (int r = 0; r < obs.size; r += search.stride) {
    for (int c = 0; c < obs.size; c += search.stride) {
      if (obs.maskAt(r, c) != 1) continue;
      double x, y;
      pixelToWorld(ws, {r, c}, x, y);
      for (int a = 0; a < search.angles; ++a) {
        Grasp g{x, y, 2 * kPi * a / search.angles};
        ++res.tried;
        if (world.graspDescentCollision(g) >= 0) continue;
        ++res.collision_free;
        if (res.simulated >= search.max_candidates) {
          res.exhausted = false;
          return res;
        }
        ++res.simulated;
        if (world.grasp(g).success()) {
          res.successes.push_back(g);
          if (first_only) return res;
        }
      }
    }
  }
  return res;
}

}  // namespace sim
