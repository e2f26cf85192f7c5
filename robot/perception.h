// RGB-D to the planner's heightmap (../shared/design/robot.md): each pixel deprojected with the
// intrinsics, moved into the base frame by the calibrated camera pose, binned into the
// workspace grid at its resolution keeping the highest point, the table subtracted.
#pragma once

#include <vector>

#include "robot/camera.h"
#include "sim/observation.h"
#include "sim/workspace.h"

namespace robot {

struct Heightmap {
  int size = 0;
  std::vector<float> height;   ///< above the table, m (0 where nothing was seen)
  std::vector<uint8_t> color;  ///< RGB8 of the highest point
  std::vector<uint8_t> seen;   ///< 1 where at least one point landed
};

/// The heightmap of a frame. `table_z`: the table's z in the base frame; `depth_factor`: the
/// calibration's correction of the camera's depth scale.
Heightmap heightmapFromRgbd(const RgbdFrame& f, const CameraPose& pose, const sim::Workspace& ws,
                            double table_z = 0.0, double depth_factor = 1.0);

/// Cells nobody saw (what the camera cannot see past an object's top edge: mostly the table in
/// the gaps between blocks, whose tops all face the camera) take the lowest of their seen
/// neighbours within `radius` cells.
void fillHoles(Heightmap& h, int radius = 2);

}  // namespace robot
