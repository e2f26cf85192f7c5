#include "experiments/prediction.h"

#include <cstring>
#include <stdexcept>

namespace experiments {

using nlohmann::json;

uint64_t observationHash(const sim::Observation& obs) {
  uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* data, size_t bytes) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  };
  mix(obs.color.data(), obs.color.size());
  mix(obs.height.data(), obs.height.size() * sizeof(float));
  mix(obs.mask.data(), obs.mask.size());
  return h;
}

json Prediction::toJson() const {
  json j = {{"observation_hash", std::to_string(observation_hash)}, {"device", device}, {"gating", gating}, {"window", window}, {"clipped", clipped}};
  if (has_grasp) {
    json s = json::array();
    for (const Sample& x : grasp_samples) s.push_back({x.angle, x.row, x.col, x.value});
    j["grasp"] = {{"value", grasp.value}, {"row", grasp.row}, {"col", grasp.col}, {"angle", grasp.angle},
                  {"angle_max", angle_max}, {"samples", s}};
  }
  if (!pushes.empty()) {
    json p = json::array();
    for (size_t i = 0; i < pushes.size(); ++i)
      p.push_back({pushes[i].row, pushes[i].col, pushes[i].angle, push_values[i]});
    j["pushes"] = p;
  }
  return j;
}

Prediction Prediction::fromJson(const json& j, const std::string& where) {
  Prediction p;
  auto field = [&](const json& o, const char* key) -> const json& {
    if (!o.is_object() || !o.contains(key)) throw std::runtime_error(where + ": missing field '" + key + "'");
    return o.at(key);
  };
  try {
    p.observation_hash = std::stoull(field(j, "observation_hash").get<std::string>());
    p.device = field(j, "device").get<std::string>();
    p.gating = field(j, "gating").get<bool>();
    p.clipped = field(j, "clipped").get<bool>();
    p.window = j.value("window", 0);
    if (j.contains("grasp")) {
      const json& g = j.at("grasp");
      p.has_grasp = true;
      p.grasp.value = field(g, "value").get<float>();
      p.grasp.row = field(g, "row").get<int>();
      p.grasp.col = field(g, "col").get<int>();
      p.grasp.angle = field(g, "angle").get<int>();
      p.angle_max = field(g, "angle_max").get<std::vector<float>>();
      for (const json& s : field(g, "samples"))
        p.grasp_samples.push_back({s.at(0).get<int>(), s.at(1).get<int>(), s.at(2).get<int>(), s.at(3).get<float>()});
    }
    if (j.contains("pushes"))
      for (const json& s : j.at("pushes")) {
        p.pushes.push_back({s.at(0).get<int>(), s.at(1).get<int>(), s.at(2).get<double>()});
        p.push_values.push_back(s.at(3).get<float>());
      }
  } catch (const json::exception& e) {
    throw std::runtime_error(where + ": " + e.what());
  } catch (const std::invalid_argument&) {
    throw std::runtime_error(where + ": observation_hash is not a number");
  }
  return p;
}

Prediction predict(nets::TorchEvaluator& ev, const std::shared_ptr<const sim::Observation>& obs,
                   bool run_gpn, bool run_ppn, const Config& cfg, nets::GraspResult* grasp_out,
                   std::vector<engine::PushCandidate>* pushes_out) {
  Prediction pred;
  pred.observation_hash = observationHash(*obs);
  const size_t px = obs->mask.size();
  if (run_gpn) {
    nets::GraspResult g = ev.evaluateGrasps({{obs, true}}).front();
    pred.has_grasp = true;
    pred.grasp = g;
    pred.grasp.map.clear();
    pred.angle_max.assign(nets::kGraspAngles, 0.0f);
    for (int a = 0; a < nets::kGraspAngles; ++a)
      for (size_t i = 0; i < px; ++i) pred.angle_max[a] = std::max(pred.angle_max[a], g.map[a * px + i]);
    // About 64 target pixels spread over the target, each at the next orientation.
    std::vector<size_t> target;
    for (size_t i = 0; i < px; ++i)
      if (obs->mask[i] == 1) target.push_back(i);
    const size_t step = std::max<size_t>(1, target.size() / 64);
    for (size_t k = 0; k < target.size(); k += step) {
      const int a = static_cast<int>((k / step) % nets::kGraspAngles);
      const int n = obs->size;
      pred.grasp_samples.push_back({a, static_cast<int>(target[k] / n), static_cast<int>(target[k] % n),
                                    g.map[a * px + target[k]]});
    }
    if (grasp_out) *grasp_out = std::move(g);
  }
  if (run_ppn) {
    const auto cands = engine::samplePushes(*obs, cfg.sim.workspace, cfg.seed, cfg.search.sampler);
    for (const engine::PushCandidate& c : cands) pred.pushes.push_back({c.start.row, c.start.col, c.angle});
    if (!cands.empty()) pred.push_values = ev.evaluatePushes({{obs, pred.pushes}}).front();
    if (pushes_out) *pushes_out = cands;
  }
  return pred;
}

}  // namespace experiments
