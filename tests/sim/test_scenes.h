// Small scenes built in code for the simulator tests.
#pragma once

#include <memory>

#include "sim/scene.h"

namespace sim::testing {

inline ObjectSpec object(ShapeType s, double x, double y, double yaw = 0, double roll = 0) {
  ObjectSpec o;
  o.shape = s;
  o.rgb = {0.3, 0.5, 0.7};
  o.position = {x, y, roll != 0 ? shapeGeometry(s).half_extents[1] : 0.0225};
  o.rpy = {roll, 0, yaw};
  return o;
}

inline std::shared_ptr<const Scene> scene(std::vector<ObjectSpec> objects) {
  auto s = std::make_shared<Scene>();
  s->objects = std::move(objects);
  s->name = "test";
  return s;
}

}  // namespace sim::testing
