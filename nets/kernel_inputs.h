// The simulator's states as the image kernels' tensors (kernels/image_ops.h): the shapes'
// meshes packed, and many states' poses, shapes and colours.
#pragma once

#include <vector>

#include "kernels/image_ops.h"
#include "sim/observation.h"
#include "sim/state.h"
#include "sim/workspace.h"

namespace at {
class Tensor;
}

namespace nets {

/// Every shape's render mesh, packed: vertices [V, 3], triangles [T, 3], ranges [S, 2] (by
/// sim::ShapeType's value).
void packMeshes(at::Tensor& vertices, at::Tensor& triangles, at::Tensor& ranges);

/// States (of any scenes) as poses [B, K, 7], shapes [B, K] and colours [B, K, 3], K the most
/// objects of any state (absent objects have shape -1).
void packStates(const std::vector<sim::State>& states, at::Tensor& poses, at::Tensor& shapes, at::Tensor& colors);

/// The workspace's image as rasterize's spec.
kernels::RasterSpec rasterSpec(const sim::Workspace& ws);

/// Observations as tensors: heights [B, n, n] float, masks [B, n, n] uint8.
void packObservations(const std::vector<sim::Observation>& obs, at::Tensor& heights, at::Tensor& masks);

}  // namespace nets
