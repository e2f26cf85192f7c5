#include "nets/train.h"

#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "nets/network_impl.h"
#include "nets/rotation.h"
#include "nets/rotation_impl.h"

namespace nets {
namespace F = torch::nn::functional;

namespace {

constexpr double kPi = 3.14159265358979323846;

torch::Tensor obsTensor(const sim::Observation& o) {
  const int64_t n = o.size;
  const torch::Tensor rgb = torch::from_blob(const_cast<uint8_t*>(o.color.data()), {n, n, 3}, torch::kUInt8)
                                .permute({2, 0, 1}).to(torch::kFloat32) / 255.0;
  const torch::Tensor h = torch::from_blob(const_cast<float*>(o.height.data()), {1, n, n}, torch::kFloat32).clone();
  return torch::cat({rgb, h}, 0);
}

struct Item {
  int sample, attempt;
};

}  // namespace

TrainReport trainGpn(Network& net, const std::vector<GraspSample>& samples, const TrainConfig& cfg,
                     const std::function<void(const std::string&)>& log) {
  if (net.spec().kind != "gpn" || net.spec().channels != 4)
    throw std::invalid_argument("train gpn: the network must be a 4-channel GPN");
  if (cfg.batch < 1 || cfg.epochs < 1 || !(cfg.lr > 0)) throw std::invalid_argument("train gpn: bad batch, epochs or lr");
  const auto t0 = std::chrono::steady_clock::now();
  TrainReport rep;
  std::vector<Item> train, test;
  for (size_t s = 0; s < samples.size(); ++s) {
    const bool held = cfg.holdout_every > 0 && samples[s].scene % cfg.holdout_every == 0;
    for (size_t a = 0; a < samples[s].attempts.size(); ++a)
      (held ? test : train).push_back({static_cast<int>(s), static_cast<int>(a)});
  }
  if (train.empty()) throw std::invalid_argument("train gpn: no training attempts (all held out?)");
  rep.train_attempts = static_cast<long long>(train.size());
  rep.test_attempts = static_cast<long long>(test.size());
  // Normalisation from the training observations.
  {
    std::vector<double> sum(4, 0.0), sq(4, 0.0);
    double count = 0;
    std::vector<char> seen(samples.size(), 0);
    for (const Item& it : train) {
      if (seen[it.sample]) continue;
      seen[it.sample] = 1;
      const torch::Tensor x = obsTensor(samples[it.sample].obs).to(torch::kFloat64);
      for (int c = 0; c < 4; ++c) {
        sum[c] += x[c].sum().item<double>();
        sq[c] += (x[c] * x[c]).sum().item<double>();
      }
      count += static_cast<double>(x.size(1) * x.size(2));
    }
    Normalisation norm;
    for (int c = 0; c < 4; ++c) {
      const double m = sum[c] / count;
      norm.mean.push_back(static_cast<float>(m));
      norm.stdev.push_back(static_cast<float>(std::max(1e-4, std::sqrt(std::max(0.0, sq[c] / count - m * m)))));
    }
    net.setNormalisation(norm);
  }
  const torch::Device device(cfg.device);
  auto& model = net.impl().net;
  model->to(device, torch::kFloat32);
  const torch::Tensor mean = torch::tensor(net.normalisation().mean).view({1, 4, 1, 1}).to(device);
  const torch::Tensor stdev = torch::tensor(net.normalisation().stdev).view({1, 4, 1, 1}).to(device);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.lr).weight_decay(cfg.weight_decay));
  std::mt19937_64 rng(cfg.seed);
  torch::manual_seed(cfg.seed);

  // One batch: inputs rotated so each attempt's closing axis lies along the columns, and the
  // attempt's pixel in that frame.
  auto forwardItems = [&](const std::vector<Item>& items, size_t begin, size_t end, torch::Tensor& labels) {
    std::vector<torch::Tensor> xs;
    std::vector<double> phis;
    std::vector<int64_t> rows, cols;
    std::vector<float> ys;
    int64_t big = 0;
    for (size_t i = begin; i < end; ++i) {
      const GraspSample& s = samples[items[i].sample];
      const GraspAttempt& a = s.attempts[items[i].attempt];
      big = s.obs.size + 2 * cfg.pad;
      xs.push_back(obsTensor(s.obs));
      const double phi = rotationToColumns(2 * kPi * a.angle / 16);
      phis.push_back(phi);
      double pr, pc;
      rotatedPixel(a.row + cfg.pad, a.col + cfg.pad, static_cast<int>(big), phi, pr, pc);
      rows.push_back(std::clamp<int64_t>(std::llround(pr), 0, big - 1));
      cols.push_back(std::clamp<int64_t>(std::llround(pc), 0, big - 1));
      ys.push_back(a.success() ? 1.0f : 0.0f);
    }
    torch::Tensor x = (torch::stack(xs).to(device) - mean) / stdev;
    x = F::pad(x, F::PadFuncOptions({cfg.pad, cfg.pad, cfg.pad, cfg.pad}));
    const torch::Tensor grid = detail::rotationGrid(torch::tensor(phis, torch::kFloat64), big,
                                                    torch::TensorOptions().device(device).dtype(torch::kFloat32));
    x = detail::rotate(x, grid, false);
    const torch::Tensor out = model->forward(x).squeeze(1);  // [B, big, big] logits
    const int64_t b = static_cast<int64_t>(end - begin);
    const torch::Tensor idx = torch::arange(b, torch::TensorOptions().dtype(torch::kLong).device(device));
    const torch::Tensor r = torch::tensor(rows).to(device), c = torch::tensor(cols).to(device);
    labels = torch::tensor(ys).to(device);
    return out.index({idx, r, c});
  };

  std::vector<double> recent;
  for (int epoch = 0; epoch < cfg.epochs; ++epoch) {
    model->train();
    for (size_t i = train.size(); i > 1; --i) std::swap(train[i - 1], train[rng() % i]);
    double total = 0;
    int steps = 0;
    for (size_t b = 0; b < train.size(); b += cfg.batch) {
      torch::Tensor y;
      const torch::Tensor logit = forwardItems(train, b, std::min(train.size(), b + cfg.batch), y);
      const torch::Tensor loss = F::binary_cross_entropy_with_logits(logit, y);
      opt.zero_grad();
      loss.backward();
      opt.step();
      const double l = loss.item<double>();
      total += l, ++steps, ++rep.steps;
      if (rep.steps <= 10) rep.first_loss += l / 10;
      recent.push_back(l);
      if (recent.size() > 10) recent.erase(recent.begin());
      if (cfg.max_steps > 0 && rep.steps >= cfg.max_steps) break;
    }
    rep.epoch_loss.push_back(total / std::max(1, steps));
    if (log) log("epoch " + std::to_string(epoch + 1) + ": loss " + std::to_string(rep.epoch_loss.back()));
    if (cfg.max_steps > 0 && rep.steps >= cfg.max_steps) break;
  }
  if (rep.steps < 10) rep.first_loss *= 10.0 / rep.steps;
  rep.last_loss = std::accumulate(recent.begin(), recent.end(), 0.0) / std::max<size_t>(1, recent.size());
  // Held-out precision and recall.
  model->eval();
  {
    torch::NoGradGuard ng;
    for (size_t b = 0; b < test.size(); b += 64) {
      torch::Tensor y;
      const torch::Tensor v = torch::sigmoid(forwardItems(test, b, std::min(test.size(), b + 64), y)).to(torch::kCPU);
      const torch::Tensor yc = y.to(torch::kCPU);
      for (int64_t i = 0; i < v.size(0); ++i) {
        const bool pos = v[i].item<float>() > cfg.threshold, ok = yc[i].item<float>() > 0.5f;
        pos ? (ok ? ++rep.tp : ++rep.fp) : (ok ? ++rep.fn : ++rep.tn);
      }
    }
  }
  model->to(torch::kCPU);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace nets
