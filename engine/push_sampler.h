// The push candidates every planner chooses from (method.md, "Push sampling"): for each
// object's contour, pushes that point at its centroid from its 4 principal directions and
// from contour points whose direction differs enough from those taken; each start is moved
// back until the tip's corridor clears the object, must lie in free space away from the
// border, and the list is shuffled with a seed. Each object is worked on within its bounding
// box (session 27: 0.18 ms a state against 0.59 over the whole image once an object; on 240
// generated states the same candidates in 236, and in the other 4, square objects whose
// principal axis is undefined, the same directions with starts a pixel apart).
#pragma once

#include <cstdint>
#include <vector>

#include "sim/observation.h"
#include "sim/world.h"
#include "sim/workspace.h"

namespace engine {

struct PushSamplerConfig {
  int min_object_pixels = 20;      ///< contours of fewer pixels are skipped, [0, 50176]
  double min_angle_gap = 0.75;     ///< a contour direction must differ this much from all taken, rad, (0, 3.15]
  int corridor_half_width = 8;     ///< half width of the tip's corridor, px, [1, 50]
  int clearance = 10;              ///< added once the corridor is clear, px, [0, 100]
  int border = 15;                 ///< a start keeps this distance from the image border, px, [0, 100]
  int tip_radius_px = 8;           ///< free disc around a start, px, [1, 50]
  std::vector<int> retreats = {5, 10};  ///< further back tries, px (1 cm and 2 cm)
  double push_length = 0.10;       ///< metres, (0, 0.3]
};

/// One candidate: a push in the world frame, the object it points at and its direction.
struct PushCandidate {
  sim::Push push;
  int object = -1;      ///< object index (0 = target)
  double angle = 0;     ///< direction of motion, rad, atan2(dy, dx) in the world frame
  sim::Pixel start;     ///< start pixel
};

/// The shuffled candidate pushes of an observation (deterministic for a given seed).
std::vector<PushCandidate> samplePushes(const sim::Observation& obs, const sim::Workspace& ws,
                                        uint64_t seed, const PushSamplerConfig& cfg = {});

}  // namespace engine
