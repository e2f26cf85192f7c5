#include "nets/train.h"

#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "nets/evaluator.h"
#include "nets/network_impl.h"
#include "nets/rotation.h"
#include "nets/rotation_impl.h"

namespace nets {
namespace F = torch::nn::functional;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint8_t kCollisionOnDescent = 1;  // GraspAttempt::outcome

torch::Tensor obsTensor(const sim::Observation& o) {
  const int64_t n = o.size;
  const torch::Tensor rgb = torch::from_blob(const_cast<uint8_t*>(o.color.data()), {n, n, 3}, torch::kUInt8)
                                .permute({2, 0, 1}).to(torch::kFloat32) / 255.0;
  const torch::Tensor h = torch::from_blob(const_cast<float*>(o.height.data()), {1, n, n}, torch::kFloat32).clone();
  return torch::cat({rgb, h}, 0);
}

// One forward pass: a state rotated to one grasp angle, with every attempt of that angle.
struct Item {
  int sample, angle;
  std::vector<int> attempts;
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Confusion {
  long long tp = 0, fp = 0, fn = 0, tn = 0;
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
    std::vector<Item> per(kGraspAngles);
    for (size_t a = 0; a < samples[s].attempts.size(); ++a) {
      const int angle = samples[s].attempts[a].angle;
      per[angle].sample = static_cast<int>(s);
      per[angle].angle = angle;
      per[angle].attempts.push_back(static_cast<int>(a));
      ++(held ? rep.test_attempts : rep.train_attempts);
    }
    for (Item& it : per)
      if (!it.attempts.empty()) (held ? test : train).push_back(std::move(it));
  }
  if (train.empty()) throw std::invalid_argument("train gpn: no training attempts (all held out?)");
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
  if (device.is_cuda()) {  // TF32 matmuls and convolutions, tuned kernels for the fixed shapes
    at::globalContext().setAllowTF32CuBLAS(true);
    at::globalContext().setAllowTF32CuDNN(true);
    at::globalContext().setBenchmarkCuDNN(true);
  }
  auto& model = net.impl().net;
  model->to(device, torch::kFloat32);
  const torch::Tensor mean = torch::tensor(net.normalisation().mean).view({1, 4, 1, 1}).to(device);
  const torch::Tensor stdev = torch::tensor(net.normalisation().stdev).view({1, 4, 1, 1}).to(device);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.lr).weight_decay(cfg.weight_decay));
  std::mt19937_64 rng(cfg.seed);
  torch::manual_seed(cfg.seed);

  // One batch: each item's state rotated so that its grasp angle's closing axis lies along the
  // columns; the logits at every attempt's pixel in that frame, with labels and whether the
  // attempt ran with physics (else its descent collided).
  auto forwardItems = [&](const std::vector<Item>& items, size_t begin, size_t end, torch::Tensor& labels,
                          torch::Tensor& simulated) {
    std::vector<torch::Tensor> xs;
    std::vector<double> phis;
    std::vector<int64_t> which, rows, cols;
    std::vector<float> ys, sim;
    int64_t big = 0;
    for (size_t i = begin; i < end; ++i) {
      const GraspSample& s = samples[items[i].sample];
      big = s.obs.size + 2 * cfg.pad;
      xs.push_back(obsTensor(s.obs));
      const double phi = rotationToColumns(2 * kPi * items[i].angle / kGraspAngles);
      phis.push_back(phi);
      for (int k : items[i].attempts) {
        const GraspAttempt& a = s.attempts[k];
        double pr, pc;
        rotatedPixel(a.row + cfg.pad, a.col + cfg.pad, static_cast<int>(big), phi, pr, pc);
        which.push_back(static_cast<int64_t>(i - begin));
        rows.push_back(std::clamp<int64_t>(std::llround(pr), 0, big - 1));
        cols.push_back(std::clamp<int64_t>(std::llround(pc), 0, big - 1));
        ys.push_back(a.success() ? 1.0f : 0.0f);
        sim.push_back(a.outcome == kCollisionOnDescent ? 0.0f : 1.0f);
      }
    }
    torch::Tensor x = (torch::stack(xs).to(device) - mean) / stdev;
    x = F::pad(x, F::PadFuncOptions({cfg.pad, cfg.pad, cfg.pad, cfg.pad}));
    const torch::Tensor grid = detail::rotationGrid(torch::tensor(phis, torch::kFloat64), big,
                                                    torch::TensorOptions().device(device).dtype(torch::kFloat32));
    x = detail::rotate(x, grid, false);
    const torch::Tensor out = model->forward(x).squeeze(1);  // [B, big, big] logits
    labels = torch::tensor(ys).to(device);
    simulated = torch::tensor(sim);
    return out.index({torch::tensor(which).to(device), torch::tensor(rows).to(device), torch::tensor(cols).to(device)});
  };

  std::vector<double> recent;
  for (int epoch = 0; epoch < cfg.epochs; ++epoch) {
    model->train();
    for (size_t i = train.size(); i > 1; --i) std::swap(train[i - 1], train[rng() % i]);
    double total = 0;
    int steps = 0;
    for (size_t b = 0; b < train.size(); b += cfg.batch) {
      torch::Tensor y, simulated;
      const torch::Tensor logit = forwardItems(train, b, std::min(train.size(), b + cfg.batch), y, simulated);
      // Cosine decay of the learning rate to a tenth, over the epochs or the time cap.
      const double steps_total = static_cast<double>(cfg.epochs) * ((train.size() + cfg.batch - 1) / cfg.batch);
      double progress = rep.steps / steps_total;
      if (cfg.max_steps > 0) progress = std::max(progress, rep.steps / static_cast<double>(cfg.max_steps));
      if (cfg.max_seconds > 0) progress = std::max(progress, secondsSince(t0) / cfg.max_seconds);
      for (auto& group : opt.param_groups())
        static_cast<torch::optim::AdamOptions&>(group.options()).lr(
            cfg.lr * (0.1 + 0.45 * (1 + std::cos(kPi * std::min(1.0, progress)))));
      // The mean over the attempts run with physics plus collision_weight times the mean over
      // the colliding descents (far more numerous; labelled without physics).
      const torch::Tensor each = F::binary_cross_entropy_with_logits(
          logit, y, F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kNone));
      const torch::Tensor ran = simulated.to(device), hit = 1 - ran;
      const torch::Tensor loss = (each * ran).sum() / ran.sum().clamp_min(1) +
                                 cfg.collision_weight * (each * hit).sum() / hit.sum().clamp_min(1);
      opt.zero_grad();
      loss.backward();
      opt.step();
      const double l = loss.item<double>();
      total += l, ++steps, ++rep.steps;
      if (rep.steps <= 10) rep.first_loss += l / 10;
      recent.push_back(l);
      if (recent.size() > 10) recent.erase(recent.begin());
      if (log && cfg.log_every > 0 && rep.steps % cfg.log_every == 0)
        log("step " + std::to_string(rep.steps) + ": loss " + std::to_string(total / steps) + ", " +
            std::to_string(static_cast<int>(secondsSince(t0))) + " s");
      if (cfg.max_steps > 0 && rep.steps >= cfg.max_steps) break;
      if (cfg.max_seconds > 0 && secondsSince(t0) > cfg.max_seconds) break;
    }
    rep.epoch_loss.push_back(total / std::max(1, steps));
    if (log) log("epoch " + std::to_string(epoch + 1) + ": loss " + std::to_string(rep.epoch_loss.back()));
    if (cfg.max_steps > 0 && rep.steps >= cfg.max_steps) break;
    if (cfg.max_seconds > 0 && secondsSince(t0) > cfg.max_seconds) break;
  }
  if (rep.steps < 10) rep.first_loss *= 10.0 / rep.steps;
  rep.last_loss = std::accumulate(recent.begin(), recent.end(), 0.0) / std::max<size_t>(1, recent.size());
  // Held-out precision and recall.
  model->eval();
  {
    torch::NoGradGuard ng;
    Confusion all, sim;
    for (size_t b = 0; b < test.size(); b += 32) {
      torch::Tensor y, simulated;
      const torch::Tensor v = torch::sigmoid(forwardItems(test, b, std::min(test.size(), b + 32), y, simulated)).to(torch::kCPU);
      const torch::Tensor yc = y.to(torch::kCPU);
      const auto va = v.accessor<float, 1>(), ya = yc.accessor<float, 1>(), sa = simulated.accessor<float, 1>();
      for (int64_t i = 0; i < v.size(0); ++i) {
        const bool pos = va[i] > cfg.threshold, ok = ya[i] > 0.5f;
        for (Confusion* c : {&all, sa[i] > 0.5f ? &sim : nullptr}) {
          if (c) pos ? (ok ? ++c->tp : ++c->fp) : (ok ? ++c->fn : ++c->tn);
        }
      }
    }
    rep.tp = all.tp, rep.fp = all.fp, rep.fn = all.fn, rep.tn = all.tn;
    rep.sim_tp = sim.tp, rep.sim_fp = sim.fp, rep.sim_fn = sim.fn, rep.sim_tn = sim.tn;
  }
  model->to(torch::kCPU);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace nets
