#include "robot/camera.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "sim/scene.h"
#include "sim/shapes.h"

namespace robot {
namespace {

const uint8_t kTable[3] = {120, 120, 118};

}  // namespace

CameraPose CameraPose::lookAt(const std::array<double, 3>& eye, const std::array<double, 3>& at) {
  const Eigen::Vector3d e(eye[0], eye[1], eye[2]), a(at[0], at[1], at[2]);
  const Eigen::Vector3d z = (a - e).normalized();
  // Image up towards -x of the base: the image's y (down) as close to +x as z allows.
  Eigen::Vector3d y = Eigen::Vector3d::UnitX() - z * z.x();
  if (y.norm() < 1e-9) y = Eigen::Vector3d::UnitY() - z * z.y();
  y.normalize();
  const Eigen::Vector3d x = y.cross(z);
  CameraPose p;
  for (int r = 0; r < 3; ++r) {
    p.R[3 * r + 0] = x[r];
    p.R[3 * r + 1] = y[r];
    p.R[3 * r + 2] = z[r];
    p.t[r] = e[r];
  }
  return p;
}

SimCamera::SimCamera(Intrinsics k, CameraPose pose, std::function<sim::State()> source, double noise_a,
                     double noise_b, uint64_t seed, double table_z)
    : k_(k), pose_(pose), source_(std::move(source)), noise_a_(noise_a), noise_b_(noise_b), table_z_(table_z),
      seed_(seed) {
  if (k_.width < 1 || k_.height < 1 || k_.width > 4096 || k_.height > 4096 || !(k_.fx > 0) || !(k_.fy > 0))
    throw std::invalid_argument("camera intrinsics: bad image size or focal length");
  if (!(k_.depth_scale > 0)) throw std::invalid_argument("camera intrinsics: depth_scale must be positive");
}

RgbdFrame SimCamera::capture() {
  const sim::State s = source_();
  if (!s.valid()) throw std::runtime_error("simulated camera: no scene to render");
  const int w = k_.width, h = k_.height;
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = pose_.R[i];
  const Eigen::Vector3d t(pose_.t[0], pose_.t[1], pose_.t[2]);
  const Eigen::Matrix3d Rt = R.transpose();
  RgbdFrame f;
  f.intrinsics = k_;
  f.color.assign(static_cast<size_t>(w) * h * 3, 0);
  std::vector<float> zbuf(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  // The table: the plane z = table_z along each pixel's ray.
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d ray = R * Eigen::Vector3d((u + 0.5 - k_.cx) / k_.fx, (v + 0.5 - k_.cy) / k_.fy, 1.0);
      if (ray.z() >= -1e-9) continue;
      const double zc = (table_z_ - t.z()) / ray.z();  // depth along the optical axis
      if (zc <= 0) continue;
      const size_t i = static_cast<size_t>(v) * w + u;
      zbuf[i] = static_cast<float>(zc);
      for (int c = 0; c < 3; ++c) f.color[3 * i + c] = kTable[c];
    }
  // The objects' meshes, z-buffered with perspective-correct depth (1/z is affine in the image).
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
  const sim::Scene& scene = *s.scene();
  for (int o = 0; o < s.numObjects(); ++o) {
    const sim::ObjectSpec& spec = scene.objects[o];
    const sim::Mesh& mesh = sim::shapeGeometry(spec.shape).mesh;
    const sim::Pose p = s.pose(o);
    const Eigen::Matrix3d Ro = Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz).toRotationMatrix();
    const Eigen::Vector3d to(p.x, p.y, p.z);
    std::vector<Eigen::Vector3d> wv(mesh.vertices.size()), cv(mesh.vertices.size());
    for (size_t k = 0; k < mesh.vertices.size(); ++k) {
      wv[k] = Ro * Eigen::Vector3d(mesh.vertices[k][0], mesh.vertices[k][1], mesh.vertices[k][2]) + to;
      cv[k] = Rt * (wv[k] - t);
    }
    for (const auto& tri : mesh.triangles) {
      const Eigen::Vector3d &a = cv[tri[0]], &b = cv[tri[1]], &c = cv[tri[2]];
      if (a.z() < 0.05 || b.z() < 0.05 || c.z() < 0.05) continue;  // behind or at the lens
      const Eigen::Vector3d n = (wv[tri[1]] - wv[tri[0]]).cross(wv[tri[2]] - wv[tri[0]]).normalized();
      const double shade = 0.55 + 0.45 * std::abs(n.dot(light));
      uint8_t rgb[3];
      for (int ch = 0; ch < 3; ++ch) rgb[ch] = static_cast<uint8_t>(std::clamp(std::lround(spec.rgb[ch] * 255 * shade), 0L, 255L));
      const double ua = k_.fx * a.x() / a.z() + k_.cx, va = k_.fy * a.y() / a.z() + k_.cy;
      const double ub = k_.fx * b.x() / b.z() + k_.cx, vb = k_.fy * b.y() / b.z() + k_.cy;
      const double uc = k_.fx * c.x() / c.z() + k_.cx, vc = k_.fy * c.y() / c.z() + k_.cy;
      const double area = (ub - ua) * (vc - va) - (uc - ua) * (vb - va);
      if (std::abs(area) < 1e-12) continue;
      const int u0 = std::max(0, static_cast<int>(std::floor(std::min({ua, ub, uc}))));
      const int u1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({ua, ub, uc}))));
      const int v0 = std::max(0, static_cast<int>(std::floor(std::min({va, vb, vc}))));
      const int v1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({va, vb, vc}))));
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          const double px = u + 0.5, py = v + 0.5;
          const double l0 = ((ub - px) * (vc - py) - (uc - px) * (vb - py)) / area;
          const double l1 = ((uc - px) * (va - py) - (ua - px) * (vc - py)) / area;
          const double l2 = 1.0 - l0 - l1;
          if (l0 < 0 || l1 < 0 || l2 < 0) continue;
          const double inv_z = l0 / a.z() + l1 / b.z() + l2 / c.z();
          const float z = static_cast<float>(1.0 / inv_z);
          const size_t i = static_cast<size_t>(v) * w + u;
          if (z >= zbuf[i]) continue;
          zbuf[i] = z;
          for (int ch = 0; ch < 3; ++ch) f.color[3 * i + ch] = rgb[ch];
        }
    }
  }
  if (board_on_) {
    // The board: each pixel's ray meets its plane; squares by the board coordinates.
    const std::array<double, 6> tp = tool_();
    const Eigen::Vector3d rv(tp[3], tp[4], tp[5]);
    const Eigen::Matrix3d Rb = rv.norm() < 1e-12 ? Eigen::Matrix3d::Identity()
                                                 : Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix();
    const Eigen::Vector3d o = Rb * Eigen::Vector3d(0, 0, board_.offset_z) + Eigen::Vector3d(tp[0], tp[1], tp[2]);
    const Eigen::Vector3d nrm = Rb.col(2);
    const double hx = (board_.cols + 1) * board_.square / 2, hy = (board_.rows + 1) * board_.square / 2;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const Eigen::Vector3d dc((u + 0.5 - k_.cx) / k_.fx, (v + 0.5 - k_.cy) / k_.fy, 1.0);
        const Eigen::Vector3d d = R * dc;
        const double den = d.dot(nrm);
        if (std::abs(den) < 1e-9) continue;
        const double lam = (o - t).dot(nrm) / den;  // the optical-axis depth (dc.z = 1)
        if (lam <= 0.05) continue;
        const size_t i = static_cast<size_t>(v) * w + u;
        if (lam >= zbuf[i]) continue;
        const Eigen::Vector3d q = Rb.transpose() * (t + lam * d - o);
        if (std::abs(q.x()) > hx + board_.margin || std::abs(q.y()) > hy + board_.margin) continue;
        bool white = true;
        if (std::abs(q.x()) < hx && std::abs(q.y()) < hy) {
          const int a = static_cast<int>(std::floor((q.x() + hx) / board_.square));
          const int b = static_cast<int>(std::floor((q.y() + hy) / board_.square));
          white = (a + b) % 2 == 1;
        }
        zbuf[i] = static_cast<float>(lam);
        for (int ch = 0; ch < 3; ++ch) f.color[3 * i + ch] = white ? 235 : 20;
      }
  }
  std::mt19937_64 rng(seed_ * 0x9E3779B97F4A7C15ull + frames_++);
  std::normal_distribution<double> gauss(0.0, 1.0);
  f.depth.assign(zbuf.size(), 0);
  for (size_t i = 0; i < zbuf.size(); ++i) {
    if (!std::isfinite(zbuf[i])) continue;
    double z = zbuf[i] * gain_;
    if (noise_a_ > 0 || noise_b_ > 0) z += (noise_a_ + noise_b_ * z * z) * gauss(rng);
    const long d = std::lround(z / k_.depth_scale);
    f.depth[i] = static_cast<uint16_t>(std::clamp(d, 0L, 65535L));
  }
  return f;
}

void SimCamera::attachCheckerboard(const Checkerboard& b, std::function<std::array<double, 6>()> tool) {
  if (b.cols < 3 || b.rows < 3 || !(b.square > 0)) throw std::invalid_argument("checkerboard: needs at least 3 x 3 inner corners and a positive square");
  board_ = b;
  tool_ = std::move(tool);
  board_on_ = true;
}

}  // namespace robot
