#include "nets/rotation.h"

#include <cmath>

#include "nets/rotation_impl.h"

namespace nets {
namespace F = torch::nn::functional;

namespace detail {

torch::Tensor rotationGrid(const torch::Tensor& phis, int64_t size, const torch::TensorOptions& o) {
  const torch::Tensor c = torch::cos(phis), s = torch::sin(phis), z = torch::zeros_like(phis);
  const torch::Tensor theta =
      torch::stack({torch::stack({c, -s, z}, 1), torch::stack({s, c, z}, 1)}, 1).to(o);
  return F::affine_grid(theta, {phis.size(0), 1, size, size}, /*align_corners=*/false);
}

torch::Tensor rotate(const torch::Tensor& x, const torch::Tensor& grid, bool nearest) {
  F::GridSampleFuncOptions opts;
  opts.padding_mode(torch::kZeros).align_corners(false);
  if (nearest) opts.mode(torch::kNearest);
  else opts.mode(torch::kBilinear);
  return F::grid_sample(x, grid.to(x.dtype()), opts);
}

}  // namespace detail

double rotationToColumns(double direction) { return M_PI / 2 - direction; }

void rotatedPixel(double row, double col, int size, double phi, double& out_row, double& out_col) {
  // Normalised coordinates of the pixel centre, then p = R(-phi) q.
  const double qx = (2.0 * col + 1) / size - 1, qy = (2.0 * row + 1) / size - 1;
  const double c = std::cos(phi), s = std::sin(phi);
  const double px = c * qx + s * qy, py = -s * qx + c * qy;
  out_col = ((px + 1) * size - 1) / 2;
  out_row = ((py + 1) * size - 1) / 2;
}

std::vector<float> rotateImage(const std::vector<float>& img, int size, double phi, bool nearest) {
  torch::InferenceMode guard;
  const torch::Tensor x =
      torch::from_blob(const_cast<float*>(img.data()), {1, 1, size, size}, torch::kFloat32);
  const torch::Tensor grid = detail::rotationGrid(torch::tensor({phi}, torch::kFloat64), size,
                                                  torch::TensorOptions().dtype(torch::kFloat32));
  const torch::Tensor y = detail::rotate(x, grid, nearest).contiguous();
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + y.numel());
}

int64_t alignedWindowStart(double need0, double need1, double mid, int64_t w, int64_t big) {
  constexpr int64_t kAlign = 32;
  int64_t best = -1;
  double best_off = 0;
  for (int64_t p = 0; p + w <= big; p += kAlign) {
    if ((p > 0 && need0 < p) || (p + w < big && need1 > p + w - 1)) continue;
    const double off = std::abs(p + 0.5 * (w - 1) - mid);
    if (best < 0 || off < best_off) best = p, best_off = off;
  }
  return best;
}

}  // namespace nets
