// Drawing actions onto observation images (RGB8, row following x, column following y).
#pragma once

#include <cstdint>
#include <vector>

#include "sim/sim_config.h"
#include "sim/world.h"

namespace experiments {

/// An arrow from the push's start to its end.
void drawPush(std::vector<uint8_t>& rgb, int size, const sim::Workspace& ws, const sim::Push& p,
              const uint8_t colour[3]);

/// The two open finger pads of a grasp and its centre.
void drawGrasp(std::vector<uint8_t>& rgb, int size, const sim::SimConfig& cfg,
               const sim::Grasp& g, const uint8_t colour[3]);

}  // namespace experiments
