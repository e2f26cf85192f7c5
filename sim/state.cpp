#include "sim/state.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

namespace sim {
namespace {

uint64_t hashFloats(const std::vector<float>& v) {
  uint64_t h = 0xcbf29ce484222325ull ^ v.size();
  for (float f : v) {
    uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    h ^= bits;
    h *= 0x100000001b3ull;
    h ^= h >> 29;
  }
  return h;
}

Eigen::Quaterniond rpyToQuat(const std::array<double, 3>& rpy) {
  return Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX());
}

}  // namespace

State::State(std::shared_ptr<const Scene> scene, std::vector<float> data)
    : scene_(std::move(scene)), data_(std::move(data)), hash_(hashFloats(data_)) {}

Pose State::pose(int i) const {
  const float* d = &data_[static_cast<size_t>(i) * kFloatsPerObject];
  Eigen::Matrix3d m;
  m << d[3], d[4], d[5], d[6], d[7], d[8], d[9], d[10], d[11];
  Eigen::Quaterniond q(m);
  q.normalize();
  const auto& c = shapeGeometry(scene_->objects[i].shape).centroid;
  Eigen::Vector3d origin = Eigen::Vector3d(d[0], d[1], d[2]) - q * Eigen::Vector3d(c[0], c[1], 0);
  return {origin.x(), origin.y(), origin.z(), q.x(), q.y(), q.z(), q.w()};
}

double leanDegrees(const Pose& p) {
  // The world's vertical in the object's frame: the third row of its rotation matrix.
  const double up[3] = {2 * (p.qx * p.qz - p.qw * p.qy), 2 * (p.qy * p.qz + p.qw * p.qx),
                        1 - 2 * (p.qx * p.qx + p.qy * p.qy)};
  const double c = std::max({std::abs(up[0]), std::abs(up[1]), std::abs(up[2])});
  return std::acos(std::min(1.0, c)) * 180.0 / M_PI;
}

double State::speed(int i) const {
  const float* d = &data_[static_cast<size_t>(i) * kFloatsPerObject];
  return std::sqrt(double(d[12]) * d[12] + double(d[13]) * d[13] + double(d[14]) * d[14]);
}

Pose scenePose(const ObjectSpec& obj) {
  Eigen::Quaterniond q = rpyToQuat(obj.rpy);
  return {obj.position[0], obj.position[1], obj.position[2], q.x(), q.y(), q.z(), q.w()};
}

State stateFromScene(std::shared_ptr<const Scene> scene) {
  std::vector<float> data;
  data.reserve(scene->objects.size() * State::kFloatsPerObject);
  for (const ObjectSpec& obj : scene->objects) {
    Eigen::Quaterniond q = rpyToQuat(obj.rpy);
    const auto& c = shapeGeometry(obj.shape).centroid;
    Eigen::Vector3d com = Eigen::Vector3d(obj.position[0], obj.position[1], obj.position[2]) +
                          q * Eigen::Vector3d(c[0], c[1], 0);
    const Eigen::Matrix3d m = q.toRotationMatrix();
    for (double v : {com.x(), com.y(), com.z()}) data.push_back(static_cast<float>(v));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) data.push_back(static_cast<float>(m(r, c)));
    for (int k = 0; k < 6; ++k) data.push_back(0.0f);
  }
  return State(std::move(scene), std::move(data));
}

}  // namespace sim
