#include "sim/renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

namespace sim {

int Observation::pixelCount(int object) const {
  return static_cast<int>(std::count(mask.begin(), mask.end(), static_cast<uint8_t>(object + 1)));
}

namespace {

struct Vtx {
  float u, v, z;  // u: continuous row coordinate, v: continuous column coordinate
};

// Rasterises one upward-facing triangle; pixel centres at (r + 0.5, c + 0.5).
void rasterTriangle(const Vtx& a, const Vtx& b, const Vtx& c, int size, uint8_t id,
                    const uint8_t rgb[3], Observation& o) {
  const float area = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
  if (area <= 1e-9f) return;  // facing down, or seen edge-on
  const int r0 = std::max(0, static_cast<int>(std::floor(std::min({a.u, b.u, c.u}) - 0.5f)));
  const int r1 = std::min(size - 1, static_cast<int>(std::ceil(std::max({a.u, b.u, c.u}) - 0.5f)));
  const int c0 = std::max(0, static_cast<int>(std::floor(std::min({a.v, b.v, c.v}) - 0.5f)));
  const int c1 = std::min(size - 1, static_cast<int>(std::ceil(std::max({a.v, b.v, c.v}) - 0.5f)));
  if (r0 > r1 || c0 > c1) return;
  const float inv = 1.0f / area;
  // Edge functions e_i(u, v) = A_i u + B_i v + C_i, positive inside.
  auto edge = [](const Vtx& p, const Vtx& q, float& A, float& B, float& C) {
    A = -(q.v - p.v);
    B = (q.u - p.u);
    C = -(A * p.u + B * p.v);
  };
  float A0, B0, C0, A1, B1, C1, A2, B2, C2;
  edge(b, c, A0, B0, C0);  // weight of a
  edge(c, a, A1, B1, C1);  // weight of b
  edge(a, b, A2, B2, C2);  // weight of c
  const float eps = -1e-4f * area;
  for (int r = r0; r <= r1; ++r) {
    const float u = r + 0.5f;
    float* hrow = &o.height[r * size];
    uint8_t* mrow = &o.mask[r * size];
    uint8_t* crow = &o.color[r * size * 3];
    for (int col = c0; col <= c1; ++col) {
      const float v = col + 0.5f;
      const float w0 = A0 * u + B0 * v + C0;
      const float w1 = A1 * u + B1 * v + C1;
      const float w2 = A2 * u + B2 * v + C2;
      if (w0 < eps || w1 < eps || w2 < eps) continue;
      const float z = (w0 * a.z + w1 * b.z + w2 * c.z) * inv;
      if (z > hrow[col]) {
        hrow[col] = z;
        mrow[col] = id;
        crow[col * 3 + 0] = rgb[0];
        crow[col * 3 + 1] = rgb[1];
        crow[col * 3 + 2] = rgb[2];
      }
    }
  }
}

}  // namespace

Observation Renderer::render(const State& state) const {
  Observation o;
  render(state, o);
  return o;
}

void Renderer::render(const State& state, Observation& out) const {
  std::vector<Pose> poses(state.numObjects());
  for (int i = 0; i < state.numObjects(); ++i) poses[i] = state.pose(i);
  render(*state.scene(), poses, out);
}

void Renderer::render(const Scene& scene, const std::vector<Pose>& poses, Observation& o) const {
  const int n = ws_.size;
  o.size = n;
  o.color.assign(static_cast<size_t>(n) * n * 3, 0);
  o.height.assign(static_cast<size_t>(n) * n, 0.0f);
  o.mask.assign(static_cast<size_t>(n) * n, 0);
  const float inv_res = static_cast<float>(1.0 / ws_.resolution);
  std::vector<Vtx> vt;
  for (size_t i = 0; i < scene.objects.size() && i < poses.size(); ++i) {
    const ObjectSpec& obj = scene.objects[i];
    const Mesh& mesh = shapeGeometry(obj.shape).mesh;
    const Pose& p = poses[i];
    const Eigen::Matrix3f R =
        Eigen::Quaternionf(float(p.qw), float(p.qx), float(p.qy), float(p.qz)).toRotationMatrix();
    const Eigen::Vector3f t(float(p.x), float(p.y), float(p.z));
    vt.resize(mesh.vertices.size());
    for (size_t k = 0; k < mesh.vertices.size(); ++k) {
      const auto& mv = mesh.vertices[k];
      Eigen::Vector3f w = R * Eigen::Vector3f(mv[0], mv[1], mv[2]) + t;
      vt[k] = {(w.x() - float(ws_.x_min)) * inv_res, (w.y() - float(ws_.y_min)) * inv_res,
               std::max(0.0f, w.z())};
    }
    const uint8_t rgb[3] = {static_cast<uint8_t>(std::lround(obj.rgb[0] * 255)),
                            static_cast<uint8_t>(std::lround(obj.rgb[1] * 255)),
                            static_cast<uint8_t>(std::lround(obj.rgb[2] * 255))};
    const uint8_t id = static_cast<uint8_t>(std::min<size_t>(i + 1, 255));
    for (const auto& tri : mesh.triangles)
      rasterTriangle(vt[tri[0]], vt[tri[1]], vt[tri[2]], n, id, rgb, o);
  }
}

}  // namespace sim
