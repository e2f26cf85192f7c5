// kernels/image_ops.h: argument checks, the CPU references (loops over image_math.h), the
// dispatch to the CUDA kernels, and the same operations composed from generic torch ops.
#include "kernels/image_ops.h"

#include <torch/torch.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/image_math.h"

#if defined(MORE_WITH_CUDA) && defined(MORE_TORCH_CUDA)
#include <c10/cuda/CUDAGuard.h>
#include <c10/cuda/CUDAStream.h>

#include "kernels/image_ops_cuda.h"
#define MORE_KERNELS_ON_CUDA 1
#endif

namespace kernels {
namespace F = torch::nn::functional;
using torch::Tensor;

namespace {

std::string shapeOf(const Tensor& t) {
  std::ostringstream s;
  s << t.sizes();
  return s.str();
}

void require(bool ok, const std::string& op, const std::string& what) {
  if (!ok) throw std::invalid_argument(op + ": " + what);
}

void requireTensor(const Tensor& t, const std::string& op, const std::string& name, int64_t dim,
                   torch::ScalarType type, const std::string& layout) {
  require(t.defined(), op, name + " is undefined");
  require(t.dim() == dim && t.scalar_type() == type, op,
          name + " must be " + layout + " " + std::string(c10::toString(type)) + ", got " + shapeOf(t) + " " +
              std::string(c10::toString(t.scalar_type())));
}

void sameDevice(const std::string& op, std::initializer_list<const Tensor*> ts) {
  const torch::Device d = (*ts.begin())->device();
  for (const Tensor* t : ts) require(t->device() == d, op, "all inputs must be on one device");
}

// Whether a device's inputs run the CUDA kernel; a CUDA input without kernels is an error.
bool onCuda(const Tensor& t, const std::string& op) {
  if (t.device().is_cpu()) return false;
#ifdef MORE_KERNELS_ON_CUDA
  if (t.device().is_cuda()) return true;
#endif
  throw std::invalid_argument(op + ": inputs on " + t.device().str() +
                              " need the CUDA kernels, which this build lacks (CPU inputs run the reference)");
}

#ifdef MORE_KERNELS_ON_CUDA
void* streamOf(const Tensor& t) { return c10::cuda::getCurrentCUDAStream(t.device().index()).stream(); }
#endif

// (cos, sin) of each angle as floats (the kernels' and the references' rotation).
std::vector<float> cosSin(const std::vector<double>& phis) {
  std::vector<float> cs;
  for (double p : phis) {
    cs.push_back(static_cast<float>(std::cos(p)));
    cs.push_back(static_cast<float>(std::sin(p)));
  }
  return cs;
}

std::vector<double> graspPhis(int64_t k, double sign) {
  std::vector<double> p;
  for (int64_t a = 0; a < k; ++a) p.push_back(sign * graspAngle(a, k));
  return p;
}

[[maybe_unused]] Tensor floatsOn(const std::vector<float>& v, const torch::Device& d) {
  return torch::tensor(v, torch::kFloat32).to(d);
}

void checkFrames(const Tensor& x, int64_t pad, const std::string& op) {
  requireTensor(x, op, "x", 4, torch::kFloat32, "[B, C, n, n]");
  require(x.size(2) == x.size(3), op, "x must hold square images, got " + shapeOf(x));
  require(pad >= 0, op, "pad must be >= 0");
  require(x.size(1) <= 64, op, "at most 64 channels (nearest_channels is a 64-bit mask)");
}

}  // namespace

double graspAngle(int64_t a, int64_t k) { return M_PI / 2 - 2 * M_PI * static_cast<double>(a) / static_cast<double>(k); }

bool kernelsOnCuda() {
#ifdef MORE_KERNELS_ON_CUDA
  return true;
#else
  return false;
#endif
}

// ---------------------------------------------------------------- rotations

namespace {

// Window corners [M, 2] (int64, on the host), or empty without windows; checked against the
// frame sizes.
Tensor checkCorners(const Tensor* corners, int64_t M, int64_t big, int64_t frame, const std::string& op) {
  if (!corners) {
    require(frame == big, op, "a frame smaller than the rotated image needs window corners");
    return {};
  }
  requireTensor(*corners, op, "corners", 2, torch::kInt64, "[M, 2]");
  require(corners->size(0) == M && corners->size(1) == 2, op, "corners must hold one (row, col) per frame");
  require(frame >= 1 && frame <= big, op, "the window must lie within the rotated frame");
  const Tensor c = corners->to(torch::kCPU).contiguous();
  require(M == 0 || (c.min().item<int64_t>() >= 0 && c.max().item<int64_t>() <= big - frame), op,
          "window corners must keep the window inside the rotated frame");
  return c;
}

}  // namespace

Tensor rotateFrames(const Tensor& x_in, const Tensor& src_in, const Tensor& phis_in, int64_t pad,
                    uint64_t nearest_channels, const Tensor* corners_in, int64_t frame_in) {
  const std::string op = "rotate_pad";
  checkFrames(x_in, pad, op);
  requireTensor(src_in, op, "src", 1, torch::kInt64, "[M]");
  requireTensor(phis_in, op, "phis", 1, torch::kFloat64, "[M]");
  require(src_in.size(0) == phis_in.size(0), op, "src and phis must have one entry per frame");
  const Tensor x = x_in.contiguous();
  const int64_t B = x.size(0), C = x.size(1), n = x.size(2), big = n + 2 * pad, M = src_in.size(0);
  const int64_t frame = frame_in > 0 ? frame_in : big;
  const Tensor corners = checkCorners(corners_in, M, big, frame, op);
  const int64_t* cp = corners.defined() ? corners.data_ptr<int64_t>() : nullptr;
  const Tensor src = src_in.to(torch::kCPU).contiguous();
  const Tensor phis = phis_in.to(torch::kCPU).contiguous();
  const int64_t* sp = src.data_ptr<int64_t>();
  for (int64_t j = 0; j < M; ++j) require(sp[j] >= 0 && sp[j] < B, op, "src[" + std::to_string(j) + "] out of range");
  const std::vector<float> cs = cosSin(std::vector<double>(phis.data_ptr<double>(), phis.data_ptr<double>() + M));
  Tensor out = torch::empty({M, C, frame, frame}, x.options());
  if (onCuda(x, op)) {
#ifdef MORE_KERNELS_ON_CUDA
    const c10::cuda::CUDAGuard guard(x.device());
    const Tensor src_d = src.to(x.device()), cs_d = floatsOn(cs, x.device());
    const Tensor corners_d = corners.defined() ? corners.to(x.device()) : Tensor();
    cuda::rotateFrames(x.data_ptr<float>(), C, n, src_d.data_ptr<int64_t>(), cs_d.data_ptr<float>(), M, pad,
                       nearest_channels, corners_d.defined() ? corners_d.data_ptr<int64_t>() : nullptr, frame,
                       out.data_ptr<float>(), streamOf(x));
#endif
    return out;
  }
  const float* xp = x.data_ptr<float>();
  float* op_ = out.data_ptr<float>();
  at::parallel_for(0, M * C, 1, [&](int64_t begin, int64_t end) {
    for (int64_t f = begin; f < end; ++f) {
      const int64_t j = f / C, ch = f % C;
      const int64_t r0 = cp ? cp[2 * j] : 0, c0 = cp ? cp[2 * j + 1] : 0;
      const float* img = xp + (sp[j] * C + ch) * n * n;
      float* o = op_ + f * frame * frame;
      const bool nearest = (nearest_channels >> ch) & 1u;
      for (int64_t r = 0; r < frame; ++r)
        for (int64_t c = 0; c < frame; ++c) {
          float sr, sc;
          math::sourceOf(r + r0, c + c0, big, cs[2 * j], cs[2 * j + 1], sr, sc);
          float v;
          if (nearest) {
            const int64_t at = math::nearestIndex(n, pad, sr, sc);
            v = at < 0 ? 0.0f : img[at];
          } else {
            v = math::bilinear(img, n, pad, sr, sc);
          }
          o[r * frame + c] = v;
        }
    }
  });
  return out;
}

Tensor rotatePad(const Tensor& x, int64_t k, int64_t pad, uint64_t nearest_channels, const Tensor* corners,
                 int64_t frame) {
  checkFrames(x, pad, "rotate_pad");
  require(k >= 1, "rotate_pad", "k must be >= 1");
  const int64_t B = x.size(0);
  std::vector<int64_t> src;
  std::vector<double> phis;
  for (int64_t i = 0; i < B; ++i)
    for (int64_t a = 0; a < k; ++a) {
      src.push_back(i);
      phis.push_back(graspAngle(a, k));
    }
  return rotateFrames(x, torch::tensor(src, torch::kInt64), torch::tensor(phis, torch::kFloat64), pad,
                      nearest_channels, corners, frame);
}

Tensor unrotateCrop(const Tensor& maps_in, int64_t k, int64_t pad, const Tensor* corners_in, int64_t big_in) {
  const std::string op = "unrotate_crop";
  require(maps_in.defined(), op, "maps is undefined");
  const Tensor maps3 = maps_in.dim() == 4 && maps_in.size(1) == 1 ? maps_in.squeeze(1) : maps_in;
  requireTensor(maps3, op, "maps", 3, torch::kFloat32, "[B*k, w, w]");
  require(k >= 1 && maps3.size(0) % k == 0, op, "maps must hold k frames per state, got " + shapeOf(maps_in));
  const int64_t w = maps3.size(1), big = big_in > 0 ? big_in : w;
  require(maps3.size(2) == w && big > 2 * pad && pad >= 0, op, "frames must be square and larger than 2 pad");
  const Tensor corners = checkCorners(corners_in, maps3.size(0), big, w, op);
  const int64_t* cp = corners.defined() ? corners.data_ptr<int64_t>() : nullptr;
  const Tensor maps = maps3.contiguous();
  const int64_t B = maps.size(0) / k, n = big - 2 * pad;
  const std::vector<float> cs = cosSin(graspPhis(k, -1.0));
  Tensor out = torch::empty({B, k, n, n}, maps.options());
  if (onCuda(maps, op)) {
#ifdef MORE_KERNELS_ON_CUDA
    const c10::cuda::CUDAGuard guard(maps.device());
    const Tensor cs_d = floatsOn(cs, maps.device());
    const Tensor corners_d = corners.defined() ? corners.to(maps.device()) : Tensor();
    cuda::unrotateCrop(maps.data_ptr<float>(), B, k, big, w, pad,
                       corners_d.defined() ? corners_d.data_ptr<int64_t>() : nullptr, cs_d.data_ptr<float>(),
                       out.data_ptr<float>(), streamOf(maps));
#endif
    return out;
  }
  const float* mp = maps.data_ptr<float>();
  float* o = out.data_ptr<float>();
  at::parallel_for(0, B * k, 1, [&](int64_t begin, int64_t end) {
    for (int64_t f = begin; f < end; ++f) {
      const int64_t a = f % k;
      const float r0 = cp ? static_cast<float>(cp[2 * f]) : 0.0f, c0 = cp ? static_cast<float>(cp[2 * f + 1]) : 0.0f;
      for (int64_t r = 0; r < n; ++r)
        for (int64_t c = 0; c < n; ++c) {
          float sr, sc;
          math::sourceOf(r + pad, c + pad, big, cs[2 * a], cs[2 * a + 1], sr, sc);
          o[(f * n + r) * n + c] = math::bilinear(mp + f * w * w, w, 0, sr - r0, sc - c0);
        }
    }
  });
  return out;
}

// ---------------------------------------------------------------- grasp_reduce

namespace {

void checkGrasp(const Tensor& maps, const Tensor& ids, const GateSpec& spec, const std::string& op) {
  requireTensor(maps, op, "maps", 4, torch::kFloat32, "[B, k, n, n]");
  requireTensor(ids, op, "ids", 3, torch::kUInt8, "[B, n, n]");
  require(maps.size(2) == maps.size(3) && ids.size(0) == maps.size(0) && ids.size(1) == maps.size(2) &&
              ids.size(2) == maps.size(3),
          op, "maps " + shapeOf(maps) + " and ids " + shapeOf(ids) + " must agree");
  require(static_cast<int64_t>(maps.size(1)) * maps.size(2) * maps.size(3) < (int64_t{1} << 32), op,
          "a state's map must have fewer than 2^32 entries");
  require(spec.pad >= 0 && spec.window_rows > 0 && spec.window_cols > 0 && spec.finger_rows > 0 &&
              spec.finger_cols > 0 && spec.finger_free >= 0 && spec.finger_free <= spec.finger_cols,
          op, "bad gate sizes");
  sameDevice(op, {&maps, &ids});
}

}  // namespace

Tensor graspReduce(const Tensor& maps_in, const Tensor& ids_in, const GateSpec& spec, Tensor* gated) {
  const std::string op = "grasp_reduce";
  checkGrasp(maps_in, ids_in, spec, op);
  const Tensor maps = maps_in.contiguous(), ids = ids_in.contiguous();
  const int64_t B = maps.size(0), k = maps.size(1), n = maps.size(2), pad = spec.pad, big = n + 2 * pad;
  std::vector<float> cs;  // per orientation: (cos, sin) of phi, then of -phi
  for (int64_t a = 0; a < k; ++a) {
    const std::vector<float> f = cosSin({graspAngle(a, k), -graspAngle(a, k)});
    cs.insert(cs.end(), f.begin(), f.end());
  }
  Tensor best = torch::empty({B, 4}, maps.options());
  Tensor g = gated ? torch::empty_like(maps) : Tensor();
  if (onCuda(maps, op)) {
#ifdef MORE_KERNELS_ON_CUDA
    const c10::cuda::CUDAGuard guard(maps.device());
    const Tensor cs_d = floatsOn(cs, maps.device());
    Tensor keys = torch::empty({B}, maps.options().dtype(torch::kInt64));
    cuda::graspReduce(maps.data_ptr<float>(), ids.data_ptr<uint8_t>(), B, k, n, cs_d.data_ptr<float>(), spec.gating,
                      pad, spec.window_rows, spec.window_cols, spec.finger_rows, spec.finger_cols, spec.finger_free,
                      reinterpret_cast<unsigned long long*>(keys.data_ptr<int64_t>()), best.data_ptr<float>(),
                      gated ? g.data_ptr<float>() : nullptr, streamOf(maps));
#endif
    if (gated) *gated = g;
    return best;
  }
  const float* mp = maps.data_ptr<float>();
  const uint8_t* ip = ids.data_ptr<uint8_t>();
  float* bp = best.data_ptr<float>();
  float* gp = gated ? g.data_ptr<float>() : nullptr;
  at::parallel_for(0, B, 1, [&](int64_t begin, int64_t end) {
    for (int64_t b = begin; b < end; ++b) {
      const uint8_t* id = ip + b * n * n;
      float bv = 0.0f;
      int64_t bi = -1;
      for (int64_t a = 0; a < k; ++a)
        for (int64_t p = 0; p < n * n; ++p) {
          const int64_t at = (b * k + a) * n * n + p;
          float v = 0.0f;
          if (id[p] == 1) {
            v = mp[at];
            if (spec.gating) {
              float sr, sc;
              math::sourceOf(p / n + pad, p % n + pad, big, cs[4 * a + 2], cs[4 * a + 3], sr, sc);
              const int64_t i = static_cast<int64_t>(rintf(sr)), j = static_cast<int64_t>(rintf(sc));
              v *= (i < 0 || i >= big || j < 0 || j >= big)
                       ? 0.0f
                       : math::gateAt(id, n, pad, big, cs[4 * a], cs[4 * a + 1], i, j, spec.window_rows,
                                      spec.window_cols, spec.finger_rows, spec.finger_cols, spec.finger_free);
            }
            if (bi < 0 || v > bv) bv = v, bi = a * n * n + p;
          }
          if (gp) gp[at] = v;
        }
      float* o = bp + 4 * b;
      if (bi < 0) {
        o[0] = 0.0f, o[1] = -1.0f, o[2] = -1.0f, o[3] = -1.0f;
      } else {
        o[0] = bv, o[1] = static_cast<float>((bi % (n * n)) / n), o[2] = static_cast<float>(bi % n),
        o[3] = static_cast<float>(bi / (n * n));
      }
    }
  });
  if (gated) *gated = g;
  return best;
}

// ---------------------------------------------------------------- spread_labels

namespace {

void checkLabels(const Tensor& objects, const Tensor& starts, const Tensor& values, const Tensor& visits,
                 const Tensor& kinds, const std::string& op) {
  requireTensor(objects, op, "objects", 3, torch::kUInt8, "[L, S, S]");
  require(objects.size(1) == objects.size(2), op, "objects must be square, got " + shapeOf(objects));
  const int64_t L = objects.size(0);
  requireTensor(starts, op, "starts", 2, torch::kInt64, "[L, 2]");
  requireTensor(values, op, "values", 1, torch::kFloat32, "[L]");
  requireTensor(visits, op, "visits", 1, torch::kFloat32, "[L]");
  requireTensor(kinds, op, "kinds", 1, torch::kInt64, "[L]");
  require(starts.size(0) == L && starts.size(1) == 2 && values.size(0) == L && visits.size(0) == L &&
              kinds.size(0) == L,
          op, "every input must hold one entry per label (" + std::to_string(L) + ")");
  const Tensor kc = kinds.to(torch::kCPU);
  require(L == 0 || (kc.min().item<int64_t>() >= 0 && kc.max().item<int64_t>() <= 2), op,
          "kinds must be 0 (MCTS), 1 (collision) or 2 (thin air)");
  sameDevice(op, {&objects, &starts, &values, &visits, &kinds});
}

}  // namespace

Tensor spreadLabels(const Tensor& objects_in, const Tensor& starts_in, const Tensor& values_in,
                    const Tensor& visits_in, const Tensor& kinds_in) {
  const std::string op = "spread_labels";
  checkLabels(objects_in, starts_in, values_in, visits_in, kinds_in, op);
  const Tensor objects = objects_in.contiguous(), starts = starts_in.contiguous(), values = values_in.contiguous(),
               visits = visits_in.contiguous(), kinds = kinds_in.contiguous();
  const int64_t L = objects.size(0), S = objects.size(1);
  Tensor out = torch::zeros({2, L, S, S}, objects.options().dtype(torch::kFloat32));
  if (onCuda(objects, op)) {
#ifdef MORE_KERNELS_ON_CUDA
    const c10::cuda::CUDAGuard guard(objects.device());
    cuda::spreadLabels(objects.data_ptr<uint8_t>(), L, S, starts.data_ptr<int64_t>(), values.data_ptr<float>(),
                       visits.data_ptr<float>(), kinds.data_ptr<int64_t>(), out.data_ptr<float>(),
                       streamOf(objects));
#endif
    return out;
  }
  const uint8_t* ob = objects.data_ptr<uint8_t>();
  const int64_t* st = starts.data_ptr<int64_t>();
  const float *va = values.data_ptr<float>(), *vi = visits.data_ptr<float>();
  const int64_t* ki = kinds.data_ptr<int64_t>();
  float* o = out.data_ptr<float>();
  for (int64_t l = 0; l < L; ++l)
    for (int64_t d = 0; d < 9; ++d) {
      const int64_t r = st[2 * l] + d / 3 - 1, c = st[2 * l + 1] + d % 3 - 1;
      if (r < 0 || r >= S || c < 0 || c >= S) continue;
      const int64_t at = (l * S + r) * S + c;
      o[at] = ob[at] ? 0.0f : va[l];
      o[L * S * S + at] = math::labelWeight(ki[l], vi[l]);
    }
  return out;
}

// ---------------------------------------------------------------- rasterize

Tensor rasterize(const Tensor& vertices_in, const Tensor& triangles_in, const Tensor& ranges_in, const Tensor& poses_in,
                 const Tensor& shapes_in, const Tensor& colors_in, const RasterSpec& spec, Tensor* mask, Tensor* color) {
  const std::string op = "rasterize";
  requireTensor(vertices_in, op, "vertices", 2, torch::kFloat32, "[V, 3]");
  requireTensor(triangles_in, op, "triangles", 2, torch::kInt32, "[T, 3]");
  requireTensor(ranges_in, op, "ranges", 2, torch::kInt64, "[S, 2]");
  requireTensor(poses_in, op, "poses", 3, torch::kFloat64, "[B, K, 7]");
  requireTensor(shapes_in, op, "shapes", 2, torch::kInt64, "[B, K]");
  requireTensor(colors_in, op, "colors", 3, torch::kUInt8, "[B, K, 3]");
  require(vertices_in.size(1) == 3 && triangles_in.size(1) == 3 && ranges_in.size(1) == 2 && poses_in.size(2) == 7 &&
              colors_in.size(2) == 3,
          op, "bad inner sizes (vertices [V, 3], triangles [T, 3], ranges [S, 2], poses [B, K, 7], colors [B, K, 3])");
  const int64_t B = poses_in.size(0), K = poses_in.size(1), n = spec.size, S = ranges_in.size(0);
  require(shapes_in.size(0) == B && shapes_in.size(1) == K && colors_in.size(0) == B && colors_in.size(1) == K, op,
          "poses, shapes and colors must be [B, K, ..] alike");
  require(n > 0 && spec.resolution > 0, op, "the image needs a positive size and resolution");
  require(mask && color, op, "mask and color outputs are required");
  sameDevice(op, {&vertices_in, &triangles_in, &ranges_in, &poses_in, &shapes_in, &colors_in});
  // The meshes' indices are checked on the host (they are small).
  const Tensor ranges_c = ranges_in.to(torch::kCPU).contiguous(), tris_c = triangles_in.to(torch::kCPU).contiguous();
  const int64_t V = vertices_in.size(0), T = triangles_in.size(0);
  int64_t max_tris = 0;
  for (int64_t s = 0; s < S; ++s) {
    const int64_t first = ranges_c[s][0].item<int64_t>(), count = ranges_c[s][1].item<int64_t>();
    require(first >= 0 && count >= 0 && first + count <= T, op, "ranges[" + std::to_string(s) + "] out of range");
    max_tris = std::max(max_tris, count);
  }
  require(T == 0 || (tris_c.min().item<int32_t>() >= 0 && tris_c.max().item<int32_t>() < V), op,
          "triangles index past the vertices");
  const Tensor shapes = shapes_in.contiguous();
  {
    const Tensor sc = shapes.to(torch::kCPU);
    require(B * K == 0 || (sc.min().item<int64_t>() >= -1 && sc.max().item<int64_t>() < S), op,
            "shapes must be -1 (none) or a shape index below " + std::to_string(S));
  }
  Tensor height = torch::empty({B, n, n}, poses_in.options().dtype(torch::kFloat32));
  *mask = torch::empty({B, n, n}, poses_in.options().dtype(torch::kUInt8));
  *color = torch::empty({B, n, n, 3}, poses_in.options().dtype(torch::kUInt8));
  const float x_min = static_cast<float>(spec.x_min), y_min = static_cast<float>(spec.y_min);
  const float inv_res = static_cast<float>(1.0 / spec.resolution);
  const Tensor posesf = poses_in.to(torch::kFloat32).contiguous();  // as the renderer: float(pose)
  const Tensor vertices = vertices_in.contiguous(), colors = colors_in.contiguous();
  if (onCuda(poses_in, op)) {
#ifdef MORE_KERNELS_ON_CUDA
    const auto dev = poses_in.device();
    const c10::cuda::CUDAGuard guard(dev);
    const Tensor tris_d = tris_c.to(dev), ranges_d = ranges_c.to(dev);
    Tensor keys = torch::empty({B, n, n}, poses_in.options().dtype(torch::kInt64));
    cuda::rasterize(vertices.data_ptr<float>(), tris_d.data_ptr<int32_t>(), ranges_d.data_ptr<int64_t>(), S, max_tris,
                    posesf.data_ptr<float>(), shapes.data_ptr<int64_t>(), colors.data_ptr<uint8_t>(), B, K, n, x_min,
                    y_min, inv_res, reinterpret_cast<unsigned long long*>(keys.data_ptr<int64_t>()),
                    height.data_ptr<float>(), mask->data_ptr<uint8_t>(), color->data_ptr<uint8_t>(), streamOf(poses_in));
#endif
    return height;
  }
  height.zero_();
  mask->zero_();
  color->zero_();
  const float* vp = vertices.data_ptr<float>();
  const int32_t* tp = tris_c.data_ptr<int32_t>();
  const int64_t* rp = ranges_c.data_ptr<int64_t>();
  const float* pp = posesf.data_ptr<float>();
  const int64_t* sp = shapes.data_ptr<int64_t>();
  const uint8_t* cp = colors.data_ptr<uint8_t>();
  float* hp = height.data_ptr<float>();
  uint8_t* mp = mask->data_ptr<uint8_t>();
  uint8_t* op_ = color->data_ptr<uint8_t>();
  at::parallel_for(0, B, 1, [&](int64_t begin, int64_t end) {
    for (int64_t b = begin; b < end; ++b)
      for (int64_t o = 0; o < K; ++o) {
        const int64_t s = sp[b * K + o];
        if (s < 0) continue;
        const float* pz = pp + 7 * (b * K + o);
        float R[9];
        math::quatMatrix(pz[3], pz[4], pz[5], pz[6], R);
        const float tr[3] = {pz[0], pz[1], pz[2]};
        const uint8_t id = static_cast<uint8_t>(std::min<int64_t>(o + 1, 255));
        const uint8_t* rgb = cp + 3 * (b * K + o);
        for (int64_t t = rp[2 * s]; t < rp[2 * s] + rp[2 * s + 1]; ++t) {
          const int32_t* tri = tp + 3 * t;
          const math::RTri rt = math::setupTriangle(math::imageVertex(vp + 3 * tri[0], R, tr, x_min, y_min, inv_res),
                                                    math::imageVertex(vp + 3 * tri[1], R, tr, x_min, y_min, inv_res),
                                                    math::imageVertex(vp + 3 * tri[2], R, tr, x_min, y_min, inv_res),
                                                    static_cast<int>(n));
          if (rt.empty) continue;
          for (int r = rt.r0; r <= rt.r1; ++r)
            for (int c = rt.c0; c <= rt.c1; ++c) {
              const float z = math::triangleHeight(rt, r, c);
              const int64_t at = (b * n + r) * n + c;
              if (z > hp[at]) {
                hp[at] = z;
                mp[at] = id;
                op_[3 * at] = rgb[0], op_[3 * at + 1] = rgb[1], op_[3 * at + 2] = rgb[2];
              }
            }
        }
      }
  });
  return height;
}

// ---------------------------------------------------------------- composed from torch ops

namespace composed {
namespace {

Tensor grids(const std::vector<double>& phis, int64_t size, const torch::Device& d) {
  const Tensor p = torch::tensor(phis, torch::kFloat64);
  const Tensor c = torch::cos(p), s = torch::sin(p), z = torch::zeros_like(p);
  const Tensor theta = torch::stack({torch::stack({c, -s, z}, 1), torch::stack({s, c, z}, 1)}, 1).to(torch::kFloat32);
  return F::affine_grid(theta, {p.size(0), 1, size, size}, /*align_corners=*/false).to(d);
}

Tensor sample(const Tensor& x, const Tensor& grid, bool nearest) {
  F::GridSampleFuncOptions o;
  o.padding_mode(torch::kZeros).align_corners(false);
  if (nearest) o.mode(torch::kNearest);
  else o.mode(torch::kBilinear);
  return F::grid_sample(x, grid, o);
}

Tensor perAngle(const Tensor& t, int64_t k) {
  std::vector<int64_t> shape = t.sizes().vec(), flat = t.sizes().vec();
  shape.insert(shape.begin() + 1, k);
  flat[0] *= k;
  return t.unsqueeze(1).expand(shape).reshape(flat);
}

// Sums of h x w boxes starting (top, left) before each pixel, of x [N, 1, H, W] (zeros outside).
Tensor boxSums(const Tensor& x, int64_t h, int64_t w, int64_t top, int64_t left) {
  const int64_t H = x.size(2), W = x.size(3), pr = std::max(top, h - top), pc = std::max(left, w - left);
  const Tensor I = F::pad(x, F::PadFuncOptions({pc + 1, pc, pr + 1, pr})).cumsum(2).cumsum(3);
  const int64_t r0 = pr - top, c0 = pc - left;
  auto at = [&](int64_t r, int64_t c) { return I.narrow(2, r, H).narrow(3, c, W); };
  return at(r0 + h, c0 + w) - at(r0, c0 + w) - at(r0 + h, c0) + at(r0, c0);
}

}  // namespace

Tensor rotatePad(const Tensor& x, int64_t k, int64_t pad, uint64_t nearest_channels) {
  checkFrames(x, pad, "rotate_pad");
  const int64_t n = x.size(2), big = n + 2 * pad, C = x.size(1);
  const Tensor g = grids(graspPhis(k, 1.0), big, x.device()).repeat({x.size(0), 1, 1, 1});
  const Tensor xp = perAngle(F::pad(x, F::PadFuncOptions({pad, pad, pad, pad})), k);
  if (nearest_channels == 0) return sample(xp, g, false);
  std::vector<Tensor> chans;
  for (int64_t c = 0; c < C; ++c) chans.push_back(sample(xp.narrow(1, c, 1), g, (nearest_channels >> c) & 1u));
  return torch::cat(chans, 1);
}

Tensor unrotateCrop(const Tensor& maps, int64_t k, int64_t pad) {
  const Tensor m = maps.dim() == 3 ? maps.unsqueeze(1) : maps;
  const int64_t big = m.size(2), n = big - 2 * pad, B = m.size(0) / k;
  const Tensor g = grids(graspPhis(k, -1.0), big, m.device()).repeat({B, 1, 1, 1});
  return sample(m, g, false).narrow(2, pad, n).narrow(3, pad, n).reshape({B, k, n, n});
}

Tensor graspReduce(const Tensor& maps, const Tensor& ids, const GateSpec& spec, Tensor* gated) {
  checkGrasp(maps, ids, spec, "grasp_reduce");
  const int64_t B = maps.size(0), k = maps.size(1), n = maps.size(2), pad = spec.pad, big = n + 2 * pad;
  const Tensor idf = ids.to(torch::kFloat32).unsqueeze(1);  // [B, 1, n, n]
  Tensor out = maps * (idf == 1.0).to(torch::kFloat32);
  if (spec.gating) {
    const Tensor fwd = grids(graspPhis(k, 1.0), big, maps.device()).repeat({B, 1, 1, 1});
    const Tensor back = grids(graspPhis(k, -1.0), big, maps.device()).repeat({B, 1, 1, 1});
    const Tensor idr = sample(perAngle(F::pad(idf, F::PadFuncOptions({pad, pad, pad, pad})), k), fwd, true);
    const Tensor other = (idr > 1.5).to(torch::kFloat32), any = (idr > 0.5).to(torch::kFloat32);
    const int64_t half = spec.finger_rows / 2, left = spec.finger_cols / 2;
    const int64_t free0 = (spec.finger_cols - spec.finger_free + 1) / 2;
    const Tensor cnt = boxSums(other, spec.window_rows, spec.window_cols, spec.window_rows / 2, spec.window_cols / 2);
    const Tensor hit = boxSums(any, 2 * half + 1, spec.finger_cols, half, left) -
                       boxSums(any, 2 * half + 1, spec.finger_free, half, left - free0);
    const double area = static_cast<double>(spec.window_rows * spec.window_cols);
    Tensor gate = torch::where(cnt > area / 10, torch::zeros_like(cnt),
                               torch::where(cnt > area / 20, 0.5 * torch::ones_like(cnt), torch::ones_like(cnt)));
    gate = gate * (hit < 0.5).to(torch::kFloat32);
    const Tensor g = sample(gate, back, true).narrow(2, pad, n).narrow(3, pad, n).reshape({B, k, n, n});
    out = out * g;
  }
  if (gated) *gated = out;
  const Tensor flat = out.reshape({B, -1});
  // The first best pixel among the target's (a masked max: other pixels at -1).
  const Tensor target = (idf == 1.0).expand({B, k, n, n}).reshape({B, -1});
  const Tensor masked = torch::where(target, flat, torch::full_like(flat, -1.0f));
  const auto [val, arg] = masked.max(1);
  const Tensor has = target.any(1);
  const Tensor argf = arg.to(torch::kFloat32);
  const Tensor nn = torch::full_like(argf, static_cast<float>(n * n));
  const Tensor a = torch::floor(argf / nn), p = argf - a * nn;
  const Tensor row = torch::floor(p / n), col = p - row * n;
  Tensor best = torch::stack({val, row, col, a}, 1);
  const Tensor none = torch::tensor({0.0f, -1.0f, -1.0f, -1.0f}, best.options()).expand({B, 4});
  return torch::where(has.unsqueeze(1), best, none);
}

Tensor spreadLabels(const Tensor& objects, const Tensor& starts, const Tensor& values, const Tensor& visits,
                    const Tensor& kinds) {
  checkLabels(objects, starts, values, visits, kinds, "spread_labels");
  const int64_t L = objects.size(0), S = objects.size(1);
  const auto fo = values.options();
  const Tensor weight = torch::where(kinds == 0, visits,
                                     torch::where(kinds == 1, torch::full_like(visits, kCollisionLabelWeight),
                                                  torch::full_like(visits, kAirLabelWeight)));
  // The start as a one-pixel map, grown to its 3 x 3 patch by a max pool.
  Tensor seed = torch::zeros({L, 1, S + 2, S + 2}, fo);
  const Tensor rows = (starts.select(1, 0) + 1).clamp(-1, S + 2), cols = (starts.select(1, 1) + 1).clamp(-1, S + 2);
  const Tensor inside = (rows >= 0) & (rows < S + 2) & (cols >= 0) & (cols < S + 2);
  const Tensor li = torch::arange(L, starts.options()).masked_select(inside);
  seed.index_put_({li, torch::zeros_like(li), rows.masked_select(inside), cols.masked_select(inside)},
                  torch::ones({li.size(0)}, fo));
  const Tensor patch =
      F::max_pool2d(seed, F::MaxPool2dFuncOptions(3).stride(1).padding(1)).narrow(2, 1, S).narrow(3, 1, S).squeeze(1);
  const Tensor free = (objects == 0).to(torch::kFloat32);
  const Tensor label = patch * free * values.view({L, 1, 1});
  const Tensor w = patch * weight.view({L, 1, 1});
  return torch::stack({label, w}, 0);
}

}  // namespace composed
}  // namespace kernels
