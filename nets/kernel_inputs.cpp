#include "nets/kernel_inputs.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "sim/shapes.h"

namespace nets {

void packMeshes(at::Tensor& vertices, at::Tensor& triangles, at::Tensor& ranges) {
  std::vector<float> v;
  std::vector<int32_t> t;
  std::vector<int64_t> r;
  for (int s = 0; s < sim::kNumShapes; ++s) {
    const sim::Mesh& m = sim::shapeGeometry(static_cast<sim::ShapeType>(s)).mesh;
    const int32_t base = static_cast<int32_t>(v.size() / 3);
    r.push_back(static_cast<int64_t>(t.size() / 3));
    r.push_back(static_cast<int64_t>(m.triangles.size()));
    for (const auto& p : m.vertices) v.insert(v.end(), p.begin(), p.end());
    for (const auto& tri : m.triangles)
      for (int i : tri) t.push_back(base + i);
  }
  vertices = torch::tensor(v, torch::kFloat32).view({-1, 3});
  triangles = torch::tensor(t, torch::kInt32).view({-1, 3});
  ranges = torch::tensor(r, torch::kInt64).view({-1, 2});
}

void packStates(const std::vector<sim::State>& states, at::Tensor& poses, at::Tensor& shapes, at::Tensor& colors) {
  const int64_t B = static_cast<int64_t>(states.size());
  int64_t K = 0;
  for (const sim::State& s : states) K = std::max<int64_t>(K, s.numObjects());
  poses = torch::zeros({B, K, 7}, torch::kFloat64);
  shapes = torch::full({B, K}, -1, torch::kInt64);
  colors = torch::zeros({B, K, 3}, torch::kUInt8);
  auto pa = poses.accessor<double, 3>();
  auto sa = shapes.accessor<int64_t, 2>();
  auto ca = colors.accessor<uint8_t, 3>();
  for (int64_t b = 0; b < B; ++b) {
    const sim::State& st = states[b];
    const sim::Scene& scene = *st.scene();
    for (int i = 0; i < st.numObjects() && i < static_cast<int>(scene.objects.size()); ++i) {
      const sim::Pose p = st.pose(i);
      const double q[7] = {p.x, p.y, p.z, p.qw, p.qx, p.qy, p.qz};
      for (int j = 0; j < 7; ++j) pa[b][i][j] = q[j];
      sa[b][i] = static_cast<int64_t>(scene.objects[i].shape);
      for (int j = 0; j < 3; ++j) ca[b][i][j] = static_cast<uint8_t>(std::lround(scene.objects[i].rgb[j] * 255));
    }
  }
}

kernels::RasterSpec rasterSpec(const sim::Workspace& ws) {
  kernels::RasterSpec r;
  r.size = ws.size;
  r.x_min = ws.x_min;
  r.y_min = ws.y_min;
  r.resolution = ws.resolution;
  return r;
}

void packObservations(const std::vector<sim::Observation>& obs, at::Tensor& heights, at::Tensor& masks) {
  const int64_t B = static_cast<int64_t>(obs.size()), n = obs.empty() ? 0 : obs.front().size;
  heights = torch::empty({B, n, n}, torch::kFloat32);
  masks = torch::empty({B, n, n}, torch::kUInt8);
  for (int64_t b = 0; b < B; ++b) {
    std::copy(obs[b].height.begin(), obs[b].height.end(), heights[b].data_ptr<float>());
    std::copy(obs[b].mask.begin(), obs[b].mask.end(), masks[b].data_ptr<uint8_t>());
  }
}

}  // namespace nets
