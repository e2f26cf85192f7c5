#include "nets/grasp_oracle.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nets {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

OracleEvaluator::OracleEvaluator(const OracleConfig& cfg) : cfg_(cfg) {
  if (cfg.resolution <= 0 || cfg.opening <= 0 || cfg.finger_thickness <= 0 ||
      cfg.finger_width <= 0 || cfg.stride < 1 || cfg.margin_px < 0 || cfg.safety_px < 0)
    throw std::invalid_argument("oracle: resolution, opening, finger sizes and stride must be positive");
  const double sp = cfg.safety_px;
  const double in = cfg.opening / 2 / cfg.resolution - sp;
  const double out = in + cfg.finger_thickness / cfg.resolution + 2 * sp;
  const double half_w = cfg.finger_width / 2 / cfg.resolution + sp;
  const double m = cfg.margin_px;
  centre_tolerance_ = cfg.finger_width / 4 / cfg.resolution;
  const int reach = static_cast<int>(std::ceil(std::hypot(out + m, half_w + m))) + 1;
  masks_.resize(kGraspAngles);
  for (int a = 0; a < kGraspAngles; ++a) {
    const double th = 2 * kPi * a / kGraspAngles;
    const double ur = std::cos(th), uc = std::sin(th);  // closing axis in (row, col)
    AngleMasks& am = masks_[a];
    for (int dr = -reach; dr <= reach; ++dr)
      for (int dc = -reach; dc <= reach; ++dc) {
        const double s = std::abs(dr * ur + dc * uc);  // along the closing axis
        const double t = std::abs(-dr * uc + dc * ur); // across it
        if (t <= half_w && s >= in && s <= out)
          am.fingers.push_back({dr, dc});
        else if (t <= half_w + m && s >= in - m && s <= out + m)
          am.margin.push_back({dr, dc});
        else if (t <= half_w && s < in)
          am.between.push_back({dr, dc});
      }
  }
}

float OracleEvaluator::value(const sim::Observation& obs, const std::vector<uint8_t>& tall,
                             const std::vector<uint8_t>& other_tall, int row, int col,
                             int angle, double centre_r, double centre_c, double radius) const {
  const int n = obs.size;
  const AngleMasks& am = masks_[angle];
  auto hits = [&](const std::vector<Offset>& offs, const std::vector<uint8_t>& bad) {
    for (const Offset& o : offs) {
      const int r = row + o.dr, c = col + o.dc;
      if (r >= 0 && r < n && c >= 0 && c < n && bad[r * n + c]) return true;
    }
    return false;
  };
  // The target's centre must lie within the pads' width, so that they close across it rather
  // than on the edge of a chord it may slip out of.
  const double th = 2 * kPi * angle / kGraspAngles;
  const double across = std::abs(-(centre_r - row) * std::sin(th) + (centre_c - col) * std::cos(th));
  if (across > centre_tolerance_) return 0.0f;
  if (hits(am.fingers, tall) || hits(am.between, other_tall)) return 0.0f;
  float v = 0.85f;
  if (!hits(am.margin, tall)) v += 0.1f;
  const double d = std::hypot(row - centre_r, col - centre_c);
  v += static_cast<float>(0.05 * std::max(0.0, 1.0 - d / std::max(radius, 1.0)));
  return v;
}

GraspResult OracleEvaluator::evaluate(const sim::Observation& obs, bool want_map) const {
  const int n = obs.size;
  GraspResult res;
  if (want_map) res.map.assign(static_cast<size_t>(kGraspAngles) * n * n, 0.0f);
  // The target's top, centre and extent.
  float top = 0;
  double sr = 0, sc = 0;
  int count = 0;
  for (int i = 0; i < n * n; ++i)
    if (obs.mask[i] == 1) {
      top = std::max(top, obs.height[i]);
      sr += i / n, sc += i % n, ++count;
    }
  if (count == 0) return res;  // the target is not in view: nothing to grasp
  sr /= count, sc /= count;
  double radius = 0;
  for (int i = 0; i < n * n; ++i)
    if (obs.mask[i] == 1) radius = std::max(radius, std::hypot(i / n - sr, i % n - sc));
  const float z0 = std::max(top - static_cast<float>(cfg_.grasp_depth), 0.001f);
  std::vector<uint8_t> tall(n * n), other_tall(n * n);
  for (int i = 0; i < n * n; ++i) {
    tall[i] = obs.height[i] >= z0;
    other_tall[i] = tall[i] && obs.mask[i] > 1;
  }
  const int stride = want_map ? 1 : cfg_.stride;
  for (int r = 0; r < n; r += stride)
    for (int c = 0; c < n; c += stride) {
      if (obs.mask[r * n + c] != 1) continue;
      for (int a = 0; a < kGraspAngles; ++a) {
        const float v = value(obs, tall, other_tall, r, c, a, sr, sc, radius);
        if (want_map) res.map[(static_cast<size_t>(a) * n + r) * n + c] = v;
        if (v > res.value) res.value = v, res.row = r, res.col = c, res.angle = a;
      }
    }
  return res;
}

float OracleEvaluator::graspValue(const sim::Observation& obs, int row, int col,
                                  int angle) const {
  if (angle < 0 || angle >= kGraspAngles || row < 0 || col < 0 || row >= obs.size ||
      col >= obs.size || obs.maskAt(row, col) != 1)
    return 0.0f;
  GraspResult full = evaluate(obs, true);
  return full.map[(static_cast<size_t>(angle) * obs.size + row) * obs.size + col];
}

std::vector<GraspResult> OracleEvaluator::evaluateGrasps(const std::vector<GraspQuery>& batch) {
  std::vector<GraspResult> out;
  out.reserve(batch.size());
  for (const GraspQuery& q : batch) {
    if (!q.obs) throw std::invalid_argument("oracle: grasp query without an observation");
    out.push_back(evaluate(*q.obs, q.want_map));
  }
  return out;
}

std::vector<std::vector<float>> OracleEvaluator::evaluatePushes(
    const std::vector<PushQuery>& batch) {
  std::vector<std::vector<float>> out;
  out.reserve(batch.size());
  for (const PushQuery& q : batch) out.emplace_back(q.pushes.size(), static_cast<float>(cfg_.push_value));
  return out;
}

}  // namespace nets
