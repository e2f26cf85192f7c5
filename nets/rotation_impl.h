// Tensor forms of the rotations (private to nets/).
#pragma once

#include <torch/torch.h>

namespace nets::detail {

/// Sampling grids for rotations by phis ([N], radians) of size x size images.
torch::Tensor rotationGrid(const torch::Tensor& phis, int64_t size, const torch::TensorOptions& o);

/// Samples x ([N, C, H, W]) through the grids.
torch::Tensor rotate(const torch::Tensor& x, const torch::Tensor& grid, bool nearest);

}  // namespace nets::detail
