// The per-pixel arithmetic of the image operations, shared by the CPU references
// (image_ops.cpp) and the CUDA kernels (image_ops.cu), so that both compute the same floats.
// Private to kernels/. Plain C++ with __host__ __device__ where nvcc compiles it.
#pragma once

#include <math.h>
#include <stdint.h>

#ifdef __CUDACC__
#define MORE_HD __host__ __device__ __forceinline__
#else
#define MORE_HD inline
#endif

namespace kernels::math {

/// Where output pixel (row, col) of a size x size frame samples its source under the rotation
/// (c, s) = (cos phi, sin phi): grid_sample's unnormalised source coordinates
/// (align_corners = false), p = R(phi) q.
MORE_HD void sourceOf(int64_t row, int64_t col, int64_t size, float c, float s, float& src_row, float& src_col) {
  const float qx = (2.0f * col + 1.0f) / size - 1.0f, qy = (2.0f * row + 1.0f) / size - 1.0f;
  const float sx = c * qx - s * qy, sy = s * qx + c * qy;
  src_col = ((sx + 1.0f) * size - 1.0f) * 0.5f;
  src_row = ((sy + 1.0f) * size - 1.0f) * 0.5f;
}

/// Bilinear sample of an n x n image at (row, col) seen `pad` pixels inside a zero border.
MORE_HD float bilinear(const float* img, int64_t n, int64_t pad, float row, float col) {
  const float r = row - pad, c = col - pad;
  const float r0f = floorf(r), c0f = floorf(c);
  const int64_t r0 = static_cast<int64_t>(r0f), c0 = static_cast<int64_t>(c0f);
  const float fr = r - r0f, fc = c - c0f;
  float v = 0.0f;
  for (int dr = 0; dr < 2; ++dr)
    for (int dc = 0; dc < 2; ++dc) {
      const int64_t rr = r0 + dr, cc = c0 + dc;
      if (rr < 0 || rr >= n || cc < 0 || cc >= n) continue;
      const float w = (dr ? fr : 1.0f - fr) * (dc ? fc : 1.0f - fc);
      v += w * img[rr * n + cc];
    }
  return v;
}

/// Nearest pixel (round half to even, as grid_sample) of (row, col), or -1 outside n x n
/// seen `pad` pixels inside a zero border.
MORE_HD int64_t nearestIndex(int64_t n, int64_t pad, float row, float col) {
  const int64_t r = static_cast<int64_t>(rintf(row)) - pad, c = static_cast<int64_t>(rintf(col)) - pad;
  if (r < 0 || r >= n || c < 0 || c >= n) return -1;
  return r * n + c;
}

/// The id (0 table, 1 target, > 1 others) at pixel (i, j) of a big x big frame rotated by
/// (c, s), of the n x n ids padded by pad; 0 outside the frame.
MORE_HD int rotatedId(const uint8_t* ids, int64_t n, int64_t pad, int64_t big, float c, float s, int64_t i, int64_t j) {
  if (i < 0 || i >= big || j < 0 || j >= big) return 0;
  float sr, sc;
  sourceOf(i, j, big, c, s, sr, sc);
  const int64_t idx = nearestIndex(n, pad, sr, sc);
  return idx < 0 ? 0 : ids[idx];
}

/// The published gate (1, 0.5 or 0) at pixel (i, j) of a rotated frame (fingers closing along
/// the columns): the window's count of other objects' pixels and the finger pads' contact.
MORE_HD float gateAt(const uint8_t* ids, int64_t n, int64_t pad, int64_t big, float c, float s, int64_t i, int64_t j,
                     int64_t win_rows, int64_t win_cols, int64_t fin_rows, int64_t fin_cols, int64_t fin_free) {
  // The finger pads: rows -half..half, columns -fin_cols/2 .. +fin_cols/2 less the free middle.
  const int64_t half = fin_rows / 2, left = fin_cols / 2;
  const int64_t free0 = (fin_cols - fin_free + 1) / 2, free_lo = -left + free0, free_hi = free_lo + fin_free - 1;
  for (int64_t dr = -half; dr <= half; ++dr)
    for (int64_t dc = -left; dc < fin_cols - left; ++dc) {
      if (dc >= free_lo && dc <= free_hi) continue;
      if (rotatedId(ids, n, pad, big, c, s, i + dr, j + dc) > 0) return 0.0f;
    }
  const int64_t top = win_rows / 2, wl = win_cols / 2;
  const float area = static_cast<float>(win_rows * win_cols);
  int64_t cnt = 0;
  for (int64_t dr = -top; dr < win_rows - top; ++dr)
    for (int64_t dc = -wl; dc < win_cols - wl; ++dc)
      if (rotatedId(ids, n, pad, big, c, s, i + dr, j + dc) > 1) {
        ++cnt;
        if (cnt > area / 10) return 0.0f;
      }
  return cnt > area / 20 ? 0.5f : 1.0f;
}

/// A value's 32-bit key that orders as the floats do (for max reductions over packed keys).
MORE_HD uint32_t orderedBits(float v) {
  union {
    float f;
    uint32_t u;
  } x;
  x.f = v;
  return (x.u & 0x80000000u) ? ~x.u : (x.u | 0x80000000u);
}

MORE_HD float fromOrderedBits(uint32_t k) {
  union {
    float f;
    uint32_t u;
  } x;
  x.u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
  return x.f;
}

/// The weight of a PPN label of kind (0 MCTS, 1 collision, 2 thin air) with N(s,a) visits.
MORE_HD float labelWeight(int64_t kind, float visits) {
  return kind == 0 ? visits : kind == 1 ? 0.001f : 0.0001f;
}

// ---- rasterisation (as sim::Renderer) ----

/// A vertex in image coordinates: u continuous row, v continuous column, z height.
struct RVtx {
  float u, v, z;
};

/// The rotation matrix of a quaternion, as Eigen's Quaternionf::toRotationMatrix computes it.
MORE_HD void quatMatrix(float w, float x, float y, float z, float R[9]) {
  const float tx = 2.0f * x, ty = 2.0f * y, tz = 2.0f * z;
  const float twx = tx * w, twy = ty * w, twz = tz * w;
  const float txx = tx * x, txy = ty * x, txz = tz * x;
  const float tyy = ty * y, tyz = tz * y, tzz = tz * z;
  R[0] = 1.0f - (tyy + tzz);
  R[1] = txy - twz;
  R[2] = txz + twy;
  R[3] = txy + twz;
  R[4] = 1.0f - (txx + tzz);
  R[5] = tyz - twx;
  R[6] = txz - twy;
  R[7] = tyz + twx;
  R[8] = 1.0f - (txx + tyy);
}

/// A mesh vertex in image coordinates under rotation R and translation t.
MORE_HD RVtx imageVertex(const float* mv, const float R[9], const float t[3], float x_min, float y_min, float inv_res) {
  const float wx = (R[0] * mv[0] + R[1] * mv[1]) + R[2] * mv[2] + t[0];
  const float wy = (R[3] * mv[0] + R[4] * mv[1]) + R[5] * mv[2] + t[1];
  const float wz = (R[6] * mv[0] + R[7] * mv[1]) + R[8] * mv[2] + t[2];
  return {(wx - x_min) * inv_res, (wy - y_min) * inv_res, wz > 0.0f ? wz : 0.0f};
}

/// A triangle set up for pixel tests (edge functions, bounding box), or empty when it faces
/// down or is seen edge-on.
struct RTri {
  float A0, B0, C0, A1, B1, C1, A2, B2, C2, inv, eps, za, zb, zc;
  int r0, r1, c0, c1;
  bool empty;
};

MORE_HD float fmin3(float a, float b, float c) { return fminf(a, fminf(b, c)); }
MORE_HD float fmax3(float a, float b, float c) { return fmaxf(a, fmaxf(b, c)); }

MORE_HD RTri setupTriangle(const RVtx& a, const RVtx& b, const RVtx& c, int size) {
  RTri t{};
  const float area = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
  t.empty = !(area > 1e-9f);
  if (t.empty) return t;
  const int r0 = static_cast<int>(floorf(fmin3(a.u, b.u, c.u) - 0.5f));
  const int r1 = static_cast<int>(ceilf(fmax3(a.u, b.u, c.u) - 0.5f));
  const int c0 = static_cast<int>(floorf(fmin3(a.v, b.v, c.v) - 0.5f));
  const int c1 = static_cast<int>(ceilf(fmax3(a.v, b.v, c.v) - 0.5f));
  t.r0 = r0 > 0 ? r0 : 0;
  t.r1 = r1 < size - 1 ? r1 : size - 1;
  t.c0 = c0 > 0 ? c0 : 0;
  t.c1 = c1 < size - 1 ? c1 : size - 1;
  t.empty = t.r0 > t.r1 || t.c0 > t.c1;
  t.inv = 1.0f / area;
  // Edge functions e_i(u, v) = A_i u + B_i v + C_i, positive inside: (b, c), (c, a), (a, b).
  t.A0 = -(c.v - b.v), t.B0 = (c.u - b.u), t.C0 = -(t.A0 * b.u + t.B0 * b.v);
  t.A1 = -(a.v - c.v), t.B1 = (a.u - c.u), t.C1 = -(t.A1 * c.u + t.B1 * c.v);
  t.A2 = -(b.v - a.v), t.B2 = (b.u - a.u), t.C2 = -(t.A2 * a.u + t.B2 * a.v);
  t.eps = -1e-4f * area;
  t.za = a.z, t.zb = b.z, t.zc = c.z;
  return t;
}

/// The triangle's height at pixel (r, col) (centre (r + 0.5, col + 0.5)), or -1 outside it.
MORE_HD float triangleHeight(const RTri& t, int r, int col) {
  const float u = r + 0.5f, v = col + 0.5f;
  const float w0 = t.A0 * u + t.B0 * v + t.C0;
  const float w1 = t.A1 * u + t.B1 * v + t.C1;
  const float w2 = t.A2 * u + t.B2 * v + t.C2;
  if (w0 < t.eps || w1 < t.eps || w2 < t.eps) return -1.0f;
  return (w0 * t.za + w1 * t.zb + w2 * t.zc) * t.inv;
}

}  // namespace kernels::math
