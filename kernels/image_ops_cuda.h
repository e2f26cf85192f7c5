// The CUDA launchers behind kernels/image_ops.h, on raw device pointers (no torch headers in
// the .cu). Private to kernels/. `stream` is a cudaStream_t. Every launcher checks its launch
// and throws std::runtime_error with CUDA's message.
#pragma once

#include <stdint.h>

namespace kernels::cuda {

/// out [M, C, frame, frame] from x [B, C, n, n]: frame j samples x[src[j]] under cs[2 j],
/// cs[2 j + 1], at the rotated big frame's pixels from corners[2 j], corners[2 j + 1] (null: 0).
void rotateFrames(const float* x, int64_t C, int64_t n, const int64_t* src, const float* cs, int64_t M,
                  int64_t pad, uint64_t nearest_channels, const int64_t* corners, int64_t frame, float* out,
                  void* stream);

/// out [B, k, n, n] from maps [B*k, w, w], windows at corners (null: 0) of frames of size big;
/// cs [2 k] the frames' (cos, sin) of -phi_a.
void unrotateCrop(const float* maps, int64_t B, int64_t k, int64_t big, int64_t w, int64_t pad,
                  const int64_t* corners, const float* cs, float* out, void* stream);

/// best [B, 4] from maps [B, k, n, n] and ids [B, n, n]; cs [4 k]: per orientation (cos, sin)
/// of phi_a then of -phi_a. keys: B scratch words. gated [B, k, n, n] or null.
void graspReduce(const float* maps, const uint8_t* ids, int64_t B, int64_t k, int64_t n, const float* cs,
                 bool gating, int64_t pad, int64_t win_rows, int64_t win_cols, int64_t fin_rows, int64_t fin_cols,
                 int64_t fin_free, unsigned long long* keys, float* best, float* gated, void* stream);

/// out [2, L, S, S] (zeroed by the caller) from objects [L, S, S] and the labels.
void spreadLabels(const uint8_t* objects, int64_t L, int64_t S, const int64_t* starts, const float* values,
                  const float* visits, const int64_t* kinds, float* out, void* stream);

/// height [B, n, n], mask [B, n, n], color [B, n, n, 3] from the packed meshes and the states;
/// keys: B n n scratch words. poses [B, K, 7] as float.
void rasterize(const float* vertices, const int32_t* triangles, const int64_t* ranges, int64_t S,
               int64_t max_tris, const float* poses, const int64_t* shapes, const uint8_t* colors, int64_t B,
               int64_t K, int64_t n, float x_min, float y_min, float inv_res, unsigned long long* keys,
               float* height, uint8_t* mask, uint8_t* color, void* stream);

}  // namespace kernels::cuda
