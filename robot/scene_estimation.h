// From the camera's heightmap to a scene the planner can simulate: segments by colour among the
// cells that stand above the table, the target by its colour, and each segment fitted to the
// known shapes for position and yaw (the footprint that best covers it).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "robot/perception.h"
#include "sim/scene.h"
#include "sim/shapes.h"

namespace robot {

struct EstimationConfig {
  double min_height = 0.008;     ///< m: a cell above this belongs to an object
  double colour_distance = 40;   ///< RGB distance joining neighbouring cells into one segment
  int min_cells = 40;            ///< smaller segments are dropped (noise, slivers)
  std::array<double, 3> target_rgb{78 / 255.0, 121 / 255.0, 167 / 255.0};  ///< the target's colour
  std::vector<sim::ShapeType> shapes = {sim::ShapeType::Cube, sim::ShapeType::Rect, sim::ShapeType::HalfCube,
                                        sim::ShapeType::Triangle, sim::ShapeType::Cylinder, sim::ShapeType::Concave};
  double yaw_step_deg = 2;
};

struct Segment {
  std::vector<int> cells;  ///< row * size + col
  std::array<double, 3> rgb{};  ///< mean colour in [0, 1]
};

/// The colour segments of the heightmap's object cells, largest first.
std::vector<Segment> segment(const Heightmap& h, const EstimationConfig& cfg);

struct FittedObject {
  sim::ShapeType shape = sim::ShapeType::Cube;
  double x = 0, y = 0, yaw = 0;  ///< base frame, m and rad
  double iou = 0;                ///< of the footprint with the segment
  std::array<double, 3> rgb{};
};

/// The best shape, position and yaw for one segment.
FittedObject fitSegment(const Segment& s, const sim::Workspace& ws, const EstimationConfig& cfg);

/// The scene: objects[0] the segment nearest the target's colour (std::runtime_error when
/// nothing stands on the table).
sim::Scene estimateScene(const Heightmap& h, const sim::Workspace& ws, const EstimationConfig& cfg = {});

/// The smallest rotation (rad) taking yaw a to yaw b for a shape's footprint symmetry.
double yawError(sim::ShapeType shape, double a, double b);

}  // namespace robot
