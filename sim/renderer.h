// Top-down orthographic rasteriser of the blocks' triangle meshes with a z-buffer.
#pragma once

#include <vector>

#include "sim/observation.h"
#include "sim/state.h"
#include "sim/workspace.h"

namespace sim {

/// Renders states into observations. Reentrant: one Renderer may serve many threads.
class Renderer {
 public:
  explicit Renderer(const Workspace& ws = {}) : ws_(ws) {}

  /// Renders the objects of a state (colour, height, segmentation).
  Observation render(const State& state) const;
  /// Renders into `out`, reusing its buffers.
  void render(const State& state, Observation& out) const;
  /// Renders objects of a scene at explicit origin poses.
  void render(const Scene& scene, const std::vector<Pose>& poses, Observation& out) const;

  const Workspace& workspace() const { return ws_; }

 private:
  Workspace ws_;
};

}  // namespace sim
