// CUDA kernels of kernels/image_ops.h. The arithmetic is image_math.h's, shared with the CPU
// references; this file only maps it onto threads. Compiled with --fmad=false so that the
// floats are the references' (no fused multiply-adds).
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#include "kernels/image_math.h"
#include "kernels/image_ops_cuda.h"

namespace kernels::cuda {
namespace {

using namespace kernels::math;

void check(const char* what) {
  const cudaError_t e = cudaGetLastError();
  if (e != cudaSuccess) throw std::runtime_error(std::string(what) + ": " + cudaGetErrorString(e));
}

unsigned blocksFor(int64_t n, unsigned threads) { return static_cast<unsigned>((n + threads - 1) / threads); }

// The rotations' grid: a block of 32 x 8 output pixels (columns x rows) of one frame, the frames
// along z (strided where there are more than the grid's 65,535). Row, column and frame come
// from the block and thread indices, with no 64-bit division per pixel (session 17 on the H200:
// the flat-index version spent 70 us a state in rotate_pad, 375 GB/s of writes).
constexpr unsigned kTileCols = 32, kTileRows = 8, kMaxFramesZ = 65535;

dim3 tileGrid(int64_t size, int64_t frames) {
  return dim3(static_cast<unsigned>((size + kTileCols - 1) / kTileCols),
              static_cast<unsigned>((size + kTileRows - 1) / kTileRows),
              static_cast<unsigned>(frames < kMaxFramesZ ? frames : kMaxFramesZ));
}

// One thread per output pixel of a frame; the source point is computed once and sampled in
// every channel.
__global__ void rotateFramesKernel(const float* __restrict__ x, int64_t C, int64_t n, const int64_t* __restrict__ src,
                                   const float* __restrict__ cs, int64_t M, int64_t pad, uint64_t nearest,
                                   const int64_t* __restrict__ corners, int64_t frame, float* __restrict__ out) {
  const int64_t big = n + 2 * pad, per = frame * frame;
  const int64_t col = static_cast<int64_t>(blockIdx.x) * kTileCols + threadIdx.x;
  const int64_t row = static_cast<int64_t>(blockIdx.y) * kTileRows + threadIdx.y;
  if (col >= frame || row >= frame) return;
  for (int64_t j = blockIdx.z; j < M; j += gridDim.z) {
    const int64_t r0 = corners ? corners[2 * j] : 0, c0 = corners ? corners[2 * j + 1] : 0;
    float sr, sc;
    sourceOf(row + r0, col + c0, big, cs[2 * j], cs[2 * j + 1], sr, sc);
    const int64_t at = nearestIndex(n, pad, sr, sc);
    const float* img = x + src[j] * C * n * n;
    float* o = out + j * C * per + row * frame + col;
    for (int64_t ch = 0; ch < C; ++ch, img += n * n, o += per)
      *o = ((nearest >> ch) & 1u) ? (at < 0 ? 0.0f : img[at]) : bilinear(img, n, pad, sr, sc);
  }
}

// One thread per output pixel of a map; the frames (state b, orientation a) along z.
__global__ void unrotateCropKernel(const float* __restrict__ maps, int64_t B, int64_t k, int64_t big, int64_t w,
                                   int64_t pad, const int64_t* __restrict__ corners, const float* __restrict__ cs,
                                   float* __restrict__ out) {
  const int64_t n = big - 2 * pad, per = n * n;
  const int64_t col = static_cast<int64_t>(blockIdx.x) * kTileCols + threadIdx.x;
  const int64_t row = static_cast<int64_t>(blockIdx.y) * kTileRows + threadIdx.y;
  if (col >= n || row >= n) return;
  for (int64_t f = blockIdx.z; f < B * k; f += gridDim.z) {  // f = b * k + a
    const int64_t a = f % k;
    const float r0 = corners ? static_cast<float>(corners[2 * f]) : 0.0f;
    const float c0 = corners ? static_cast<float>(corners[2 * f + 1]) : 0.0f;
    float sr, sc;
    sourceOf(row + pad, col + pad, big, cs[2 * a], cs[2 * a + 1], sr, sc);
    out[f * per + row * n + col] = bilinear(maps + f * w * w, w, 0, sr - r0, sc - c0);
  }
}

// One thread per pixel and orientation: the target's pixels are gated and folded into their
// state's best key (value's ordered bits above, the complement of the flat index below, so
// that ties go to the first pixel).
__global__ void graspReduceKernel(const float* __restrict__ maps, const uint8_t* __restrict__ ids, int64_t B,
                                  int64_t k, int64_t n, const float* __restrict__ cs, bool gating, int64_t pad,
                                  int64_t win_rows, int64_t win_cols, int64_t fin_rows, int64_t fin_cols,
                                  int64_t fin_free, unsigned long long* __restrict__ keys, float* __restrict__ gated) {
  const int64_t per = n * n;
  const int64_t idx = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (idx >= B * k * per) return;
  const int64_t p = idx % per, a = (idx / per) % k, b = idx / (per * k);
  const uint8_t* id = ids + b * per;
  float v = 0.0f;
  if (id[p] == 1) {
    v = maps[idx];
    if (gating) {
      const int64_t big = n + 2 * pad;
      float sr, sc;
      sourceOf(p / n + pad, p % n + pad, big, cs[4 * a + 2], cs[4 * a + 3], sr, sc);
      const int64_t i = static_cast<int64_t>(rintf(sr)), j = static_cast<int64_t>(rintf(sc));
      const float g = (i < 0 || i >= big || j < 0 || j >= big)
                          ? 0.0f
                          : gateAt(id, n, pad, big, cs[4 * a], cs[4 * a + 1], i, j, win_rows, win_cols, fin_rows,
                                   fin_cols, fin_free);
      v *= g;
    }
    const uint32_t flat = static_cast<uint32_t>(idx - b * k * per);
    atomicMax(keys + b, (static_cast<unsigned long long>(orderedBits(v)) << 32) | (0xffffffffu - flat));
  }
  if (gated) gated[idx] = v;
}

__global__ void decodeBestKernel(const unsigned long long* __restrict__ keys, int64_t B, int64_t n,
                                 float* __restrict__ best) {
  const int64_t b = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (b >= B) return;
  const unsigned long long key = keys[b];
  float* o = best + 4 * b;
  if (key == 0) {
    o[0] = 0.0f, o[1] = -1.0f, o[2] = -1.0f, o[3] = -1.0f;
    return;
  }
  const int64_t flat = 0xffffffffu - static_cast<uint32_t>(key & 0xffffffffu);
  o[0] = fromOrderedBits(static_cast<uint32_t>(key >> 32));
  o[1] = static_cast<float>((flat % (n * n)) / n);
  o[2] = static_cast<float>(flat % n);
  o[3] = static_cast<float>(flat / (n * n));
}

__global__ void spreadLabelsKernel(const uint8_t* __restrict__ objects, int64_t L, int64_t S,
                                   const int64_t* __restrict__ starts, const float* __restrict__ values,
                                   const float* __restrict__ visits, const int64_t* __restrict__ kinds,
                                   float* __restrict__ out) {
  const int64_t idx = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (idx >= L * 9) return;
  const int64_t l = idx / 9, d = idx % 9;
  const int64_t r = starts[2 * l] + d / 3 - 1, c = starts[2 * l + 1] + d % 3 - 1;
  if (r < 0 || r >= S || c < 0 || c >= S) return;
  const int64_t at = (l * S + r) * S + c;
  out[at] = objects[at] ? 0.0f : values[l];
  out[L * S * S + at] = labelWeight(kinds[l], visits[l]);
}

// One thread per (state, object, triangle): its pixels fold into the z-buffer's keys (the
// height's bits above, the complement of the object index below: on a tie the earlier object).
__global__ void rasterKeysKernel(const float* __restrict__ vertices, const int32_t* __restrict__ triangles,
                                 const int64_t* __restrict__ ranges, int64_t S, int64_t max_tris,
                                 const float* __restrict__ poses, const int64_t* __restrict__ shapes, int64_t B,
                                 int64_t K, int64_t n, float x_min, float y_min, float inv_res,
                                 unsigned long long* __restrict__ keys) {
  const int64_t idx = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (idx >= B * K * max_tris) return;
  const int64_t t = idx % max_tris, o = idx / max_tris;  // o = b * K + object
  const int64_t shape = shapes[o];
  if (shape < 0 || shape >= S || t >= ranges[2 * shape + 1]) return;
  const float* pz = poses + 7 * o;
  float R[9];
  quatMatrix(pz[3], pz[4], pz[5], pz[6], R);
  const float tr[3] = {pz[0], pz[1], pz[2]};
  const int32_t* tri = triangles + 3 * (ranges[2 * shape] + t);
  const RVtx va = imageVertex(vertices + 3 * tri[0], R, tr, x_min, y_min, inv_res);
  const RVtx vb = imageVertex(vertices + 3 * tri[1], R, tr, x_min, y_min, inv_res);
  const RVtx vc = imageVertex(vertices + 3 * tri[2], R, tr, x_min, y_min, inv_res);
  const RTri rt = setupTriangle(va, vb, vc, static_cast<int>(n));
  if (rt.empty) return;
  const int64_t b = o / K, obj = o % K;
  unsigned long long* kb = keys + b * n * n;
  const unsigned long long low = 0xffffffffull - static_cast<unsigned long long>(obj);
  for (int r = rt.r0; r <= rt.r1; ++r)
    for (int c = rt.c0; c <= rt.c1; ++c) {
      const float z = triangleHeight(rt, r, c);
      if (!(z > 0.0f)) continue;
      atomicMax(kb + r * n + c, (static_cast<unsigned long long>(__float_as_uint(z)) << 32) | low);
    }
}

__global__ void rasterDecodeKernel(const unsigned long long* __restrict__ keys, const uint8_t* __restrict__ colors,
                                   int64_t B, int64_t K, int64_t n, float* __restrict__ height,
                                   uint8_t* __restrict__ mask, uint8_t* __restrict__ color) {
  const int64_t idx = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (idx >= B * n * n) return;
  const unsigned long long key = keys[idx];
  if (key == 0) {
    height[idx] = 0.0f, mask[idx] = 0;
    color[3 * idx] = color[3 * idx + 1] = color[3 * idx + 2] = 0;
    return;
  }
  const int64_t b = idx / (n * n), obj = 0xffffffffll - static_cast<int64_t>(key & 0xffffffffull);
  height[idx] = __uint_as_float(static_cast<uint32_t>(key >> 32));
  mask[idx] = static_cast<uint8_t>(obj + 1 < 255 ? obj + 1 : 255);
  const uint8_t* rgb = colors + 3 * (b * K + obj);
  color[3 * idx] = rgb[0], color[3 * idx + 1] = rgb[1], color[3 * idx + 2] = rgb[2];
}

constexpr unsigned kThreads = 256;

}  // namespace

void rotateFrames(const float* x, int64_t C, int64_t n, const int64_t* src, const float* cs, int64_t M, int64_t pad,
                  uint64_t nearest_channels, const int64_t* corners, int64_t frame, float* out, void* stream) {
  const int64_t total = M * C * frame * frame;
  if (total == 0) return;
  rotateFramesKernel<<<tileGrid(frame, M), dim3(kTileCols, kTileRows), 0, static_cast<cudaStream_t>(stream)>>>(
      x, C, n, src, cs, M, pad, nearest_channels, corners, frame, out);
  check("rotate_pad kernel");
}

void unrotateCrop(const float* maps, int64_t B, int64_t k, int64_t big, int64_t w, int64_t pad,
                  const int64_t* corners, const float* cs, float* out, void* stream) {
  const int64_t total = B * k * (big - 2 * pad) * (big - 2 * pad);
  if (total == 0) return;
  unrotateCropKernel<<<tileGrid(big - 2 * pad, B * k), dim3(kTileCols, kTileRows), 0,
                       static_cast<cudaStream_t>(stream)>>>(
      maps, B, k, big, w, pad, corners, cs, out);
  check("unrotate_crop kernel");
}

void graspReduce(const float* maps, const uint8_t* ids, int64_t B, int64_t k, int64_t n, const float* cs, bool gating,
                 int64_t pad, int64_t win_rows, int64_t win_cols, int64_t fin_rows, int64_t fin_cols,
                 int64_t fin_free, unsigned long long* keys, float* best, float* gated, void* stream) {
  if (B == 0) return;
  const cudaStream_t s = static_cast<cudaStream_t>(stream);
  if (cudaMemsetAsync(keys, 0, sizeof(unsigned long long) * B, s) != cudaSuccess) check("grasp_reduce memset");
  const int64_t total = B * k * n * n;
  if (total > 0)
    graspReduceKernel<<<blocksFor(total, kThreads), kThreads, 0, s>>>(maps, ids, B, k, n, cs, gating, pad, win_rows,
                                                                      win_cols, fin_rows, fin_cols, fin_free, keys,
                                                                      gated);
  check("grasp_reduce kernel");
  decodeBestKernel<<<blocksFor(B, kThreads), kThreads, 0, s>>>(keys, B, n, best);
  check("grasp_reduce decode");
}

void spreadLabels(const uint8_t* objects, int64_t L, int64_t S, const int64_t* starts, const float* values,
                  const float* visits, const int64_t* kinds, float* out, void* stream) {
  if (L == 0) return;
  spreadLabelsKernel<<<blocksFor(L * 9, kThreads), kThreads, 0, static_cast<cudaStream_t>(stream)>>>(
      objects, L, S, starts, values, visits, kinds, out);
  check("spread_labels kernel");
}

void rasterize(const float* vertices, const int32_t* triangles, const int64_t* ranges, int64_t S, int64_t max_tris,
               const float* poses, const int64_t* shapes, const uint8_t* colors, int64_t B, int64_t K, int64_t n,
               float x_min, float y_min, float inv_res, unsigned long long* keys, float* height, uint8_t* mask,
               uint8_t* color, void* stream) {
  if (B == 0 || n == 0) return;
  const cudaStream_t s = static_cast<cudaStream_t>(stream);
  if (cudaMemsetAsync(keys, 0, sizeof(unsigned long long) * B * n * n, s) != cudaSuccess) check("rasterize memset");
  const int64_t work = B * K * max_tris;
  if (work > 0)
    rasterKeysKernel<<<blocksFor(work, kThreads), kThreads, 0, s>>>(vertices, triangles, ranges, S, max_tris, poses,
                                                                    shapes, B, K, n, x_min, y_min, inv_res, keys);
  check("rasterize kernel");
  rasterDecodeKernel<<<blocksFor(B * n * n, kThreads), kThreads, 0, s>>>(keys, colors, B, K, n, height, mask, color);
  check("rasterize decode");
}

}  // namespace kernels::cuda
