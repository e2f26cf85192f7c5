// Drawing actions onto observation images (RGB8, row following x, column following y).
#pragma once

#include <cstdint>
#include <vector>

#include "nets/evaluator.h"
#include "sim/renderer.h"
#include "sim/sim_config.h"
#include "sim/world.h"

namespace experiments {

/// An arrow from the push's start to its end.
void drawPush(std::vector<uint8_t>& rgb, int size, const sim::Workspace& ws, const sim::Push& p,
              const uint8_t colour[3]);

/// The two open finger pads of a grasp and its centre.
void drawGrasp(std::vector<uint8_t>& rgb, int size, const sim::SimConfig& cfg,
               const sim::Grasp& g, const uint8_t colour[3]);

/// Blends `values` ([size*size], scaled by 1/vmax and clipped to [0, 1]) over the image in the
/// jet colours (blue low, red high) where `where` is non-zero (everywhere if it is empty);
/// `alpha` is the weight of the colours.
void blendJet(std::vector<uint8_t>& rgb, int size, const std::vector<float>& values, float vmax,
              const std::vector<uint8_t>& where, float alpha);

/// The observation with the grasp map's maximum over orientations jet-coloured on the target and
/// the best grasp drawn in white (g needs its full map), over `also` (e.g. a grasp known to
/// succeed) in green.
std::vector<uint8_t> graspPicture(const sim::Observation& obs, const nets::GraspResult& g, const sim::SimConfig& cfg,
                                  const std::vector<sim::Grasp>& also = {});

}  // namespace experiments
