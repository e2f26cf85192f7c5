// The batched image math around the networks (issue 5): rotations into and out of the
// networks' frames, the grasp map's gating and reduction, PPN's label spreading, and a
// rasteriser of many states at once. Every operation takes and returns at::Tensor: inputs on
// the CPU run the reference (plain loops, the definition), inputs on CUDA run the CUDA kernel
// (built with MORE_WITH_CUDA and a CUDA LibTorch; otherwise a CUDA input is a clear error).
// `composed::` holds the same operations built from generic torch ops (affine_grid +
// grid_sample, integral images, masked max, ...), the baseline `moretree bench kernels` times.
//
// Conventions (nets/rotation.h): images are [.., rows, cols], row following x, column
// following y. A frame rotated by phi samples its source at R(phi) q for each output location
// q, in normalised coordinates with align_corners = false (x = column, y = row, centre 0),
// zeros outside; the GPN's orientation a of k uses phi = pi/2 - 2 pi a / k.
#pragma once

#include <cstdint>

namespace at {
class Tensor;
}

namespace kernels {

/// The rotation of orientation a of k (nets::rotationToColumns(2 pi a / k)).
double graspAngle(int64_t a, int64_t k);

/// rotate_pad: x [B, C, n, n] (float) padded by `pad` on every side and rotated to the k
/// orientations: [B*k, C, n + 2 pad, n + 2 pad], frame i*k + a of state i at orientation a.
/// Channel c is sampled nearest when bit c of `nearest_channels` is set (masks), else
/// bilinear (colour, height). `corners` and `frame`: windows, as rotateFrames.
at::Tensor rotatePad(const at::Tensor& x, int64_t k, int64_t pad, uint64_t nearest_channels,
                     const at::Tensor* corners = nullptr, int64_t frame = 0);

/// The same with explicit frames (PPN's one rotation per push): frame j is source src[j]
/// (int64 [M]) rotated by phis[j] (float64 [M], radians): [M, C, n + 2 pad, n + 2 pad].
/// With `corners` (int64 [M, 2], row and column) each frame is only the frame x frame window
/// of its rotated n + 2 pad frame at that corner: [M, C, frame, frame] (the GPN's nets.window).
at::Tensor rotateFrames(const at::Tensor& x, const at::Tensor& src, const at::Tensor& phis, int64_t pad,
                        uint64_t nearest_channels, const at::Tensor* corners = nullptr, int64_t frame = 0);

/// unrotate_crop: maps [B*k, big, big] (or [B*k, 1, big, big]) in the k rotated frames back to
/// the unrotated image, bilinear, cropped by `pad`: [B, k, big - 2 pad, big - 2 pad]. With
/// `corners` ([B*k, 2], as rotateFrames) the maps are windows [B*k, w, w] of rotated frames of
/// size `big` (zeros beyond each window).
at::Tensor unrotateCrop(const at::Tensor& maps, int64_t k, int64_t pad, const at::Tensor* corners = nullptr,
                        int64_t big = 0);

/// The published gating of the grasp map (method.md), in each orientation's rotated frame,
/// where the fingers close along the columns.
struct GateSpec {
  bool gating = true;       ///< false: the map is only truncated to the target
  int64_t pad = 48;         ///< the rotated frames' padding (big = n + 2 pad)
  int64_t window_rows = 13, window_cols = 40;  ///< across the fingers: other objects' pixels
  int64_t finger_rows = 11, finger_cols = 63, finger_free = 40;  ///< the finger pads
};

/// grasp_reduce, in one pass: maps [B, k, n, n] (unrotated, float), ids [B, n, n] (uint8: 0
/// table, 1 the target, > 1 other objects). A pixel's value is kept on the target only, and,
/// with gating, halved when more than 1/20 of the 13 x 40 window across the fingers is other
/// objects, zeroed above 1/10 or when the finger pads (11 x 63 with the middle 40 free) touch
/// any object. The window is read in orientation a's rotated frame at the pixel's nearest
/// location there, the ids rotated nearest. Returns [B, 4] float: the best (value, row, col,
/// angle), the first in (angle, row, col) order on ties; (0, -1, -1, -1) without a target.
/// With `gated` non-null it also gets the gated maps [B, k, n, n].
at::Tensor graspReduce(const at::Tensor& maps, const at::Tensor& ids, const GateSpec& spec,
                       at::Tensor* gated = nullptr);

/// The weights of PPN's labels (method.md): kind 0 an MCTS label (weight N(s,a)), 1 a
/// collision (0.001), 2 a push into thin air (0.0001).
constexpr double kCollisionLabelWeight = 0.001, kAirLabelWeight = 0.0001;

/// spread_labels: objects [L, S, S] (uint8, nonzero inside an object) in each label's rotated
/// frame, start pixels [L, 2] (int64 row, col in that frame), values [L] and visits [L] (float),
/// kinds [L] (int64, above). Each label's value covers the 3 x 3 patch at its start; patch pixels
/// inside an object get value 0 (the push is invalid there). Returns [2, L, S, S] float: the
/// label maps and the weight maps (the label's weight on the patch, 0 elsewhere).
at::Tensor spreadLabels(const at::Tensor& objects, const at::Tensor& starts, const at::Tensor& values,
                        const at::Tensor& visits, const at::Tensor& kinds);

/// The top-down view rasterize renders (sim::Workspace's image).
struct RasterSpec {
  int64_t size = 224;
  double x_min = 0.276, y_min = -0.224, resolution = 0.002;
};

/// rasterize: many states at once, as sim::Renderer draws one. The meshes of every shape are
/// packed: vertices [V, 3] (float, shape frame), triangles [T, 3] (int32, into vertices),
/// ranges [S, 2] (int64: first triangle and count of shape s). Per state and object: poses
/// [B, K, 7] (float64 x, y, z, qw, qx, qy, qz), shapes [B, K] (int64 shape index, -1 none),
/// colours [B, K, 3] (uint8). Returns height [B, n, n] float (m above the table), and in
/// `mask` [B, n, n] uint8 (object index + 1 of the top surface, 0 table) and `color`
/// [B, n, n, 3] uint8. The topmost surface wins; on a tie the earlier object.
at::Tensor rasterize(const at::Tensor& vertices, const at::Tensor& triangles, const at::Tensor& ranges,
                     const at::Tensor& poses, const at::Tensor& shapes, const at::Tensor& colors,
                     const RasterSpec& spec, at::Tensor* mask, at::Tensor* color);

/// True when a CUDA input runs a CUDA kernel in this build (both the kernels and LibTorch were
/// built with CUDA).
bool kernelsOnCuda();

namespace composed {

/// rotatePad from affine_grid + grid_sample (two passes when channels mix nearest and bilinear).
at::Tensor rotatePad(const at::Tensor& x, int64_t k, int64_t pad, uint64_t nearest_channels);
/// unrotateCrop from affine_grid + grid_sample and a narrow.
at::Tensor unrotateCrop(const at::Tensor& maps, int64_t k, int64_t pad);
/// graspReduce as the evaluator composes it: the ids rotated by grid_sample, integral-image
/// box sums, the gate rotated back (nearest), the truncation and a masked max.
at::Tensor graspReduce(const at::Tensor& maps, const at::Tensor& ids, const GateSpec& spec,
                       at::Tensor* gated = nullptr);
/// spreadLabels from index_put and a mask.
at::Tensor spreadLabels(const at::Tensor& objects, const at::Tensor& starts, const at::Tensor& values,
                        const at::Tensor& visits, const at::Tensor& kinds);

}  // namespace composed
}  // namespace kernels
