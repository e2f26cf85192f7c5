#include "nets/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "nets/evaluator.h"
#include "nets/network_impl.h"
#include "nets/rotation.h"
#include "nets/rotation_impl.h"
#include "nets/train_steps.h"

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
  int sample = 0, angle = 0;
  std::vector<int> attempts;
  int64_t offset = 0;  ///< of its first attempt in the label tensors
  bool windowed = false;  ///< cropped to TrainConfig::window at (row0, col0) of its rotated frame
  int64_t row0 = 0, col0 = 0;
};

struct Confusion {
  long long tp = 0, fp = 0, fn = 0, tn = 0;
};

}  // namespace

double rarePositiveWeight(long long successes, double rare) {
  if (!(rare >= 0) || !std::isfinite(rare))
    throw std::invalid_argument("train gpn: rare_positives must be a finite number >= 0");
  if (rare == 0 || successes <= 0) return 1.0;
  return std::max(1.0, rare / static_cast<double>(successes));
}

TrainReport trainGpn(Network& net, const std::vector<GraspSample>& samples, const TrainConfig& cfg,
                     const std::function<void(const std::string&)>& log) {
  if (net.spec().kind != "gpn" || net.spec().channels != 4)
    throw std::invalid_argument("train gpn: the network must be a 4-channel GPN");
  if (cfg.batch < 1 || cfg.epochs < 1 || !(cfg.lr > 0)) throw std::invalid_argument("train gpn: bad batch, epochs or lr");
  if (cfg.window < 0 || cfg.window % 32 != 0)
    throw std::invalid_argument("train gpn: window " + std::to_string(cfg.window) + ": expected 0 or a multiple of 32");
  rarePositiveWeight(1, cfg.rare_positives);  // checks it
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
  if (!cfg.keep_normalisation) {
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

  // Everything a batch needs, made once on the device: the normalised observations, the 16
  // rotation grids, and per item the flat pixel of every attempt in its rotated frame, its
  // label and whether it ran with physics (else its descent collided).
  const int64_t n = samples.front().obs.size, big = n + 2 * cfg.pad;
  // Filled and normalised in place: one copy of the observations (4 x 224 x 224 floats, 0.8 MB
  // a state), not the several a stack and two operators would make at once.
  torch::Tensor obs_all = torch::empty({static_cast<int64_t>(samples.size()), 4, n, n}, torch::kFloat32);
  for (size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].obs.size != n) throw std::invalid_argument("train gpn: observations must share one size");
    obs_all[static_cast<int64_t>(i)].copy_(obsTensor(samples[i].obs));
  }
  obs_all.sub_(mean.cpu()).div_(stdev.cpu());
  obs_all = obs_all.to(device);
  const torch::TensorOptions fo = torch::TensorOptions().device(device).dtype(torch::kFloat32);
  std::vector<double> phi16;
  for (int a = 0; a < kGraspAngles; ++a) phi16.push_back(rotationToColumns(2 * kPi * a / kGraspAngles));
  const torch::Tensor grids = detail::rotationGrid(torch::tensor(phi16, torch::kFloat64), big, fo);
  struct Labels {
    torch::Tensor pixel, label, ran, weight;  // per attempt, on the device; pixel: in its item's image
  };
  std::vector<long long> successes(samples.size(), 0);
  for (size_t i = 0; i < samples.size(); ++i)
    for (const GraspAttempt& a : samples[i].attempts) successes[i] += a.success() ? 1 : 0;
  const int64_t w = cfg.window > 0 && cfg.window < big ? cfg.window : big;
  auto labelItems = [&](std::vector<Item>& items) {
    std::vector<int64_t> pix, rows, cols;
    std::vector<float> lab, ran, wt;
    for (Item& it : items) {
      it.offset = static_cast<int64_t>(pix.size());
      const GraspSample& s = samples[it.sample];
      rows.clear(), cols.clear();
      for (int k : it.attempts) {
        const GraspAttempt& a = s.attempts[k];
        double pr, pc;
        rotatedPixel(a.row + cfg.pad, a.col + cfg.pad, static_cast<int>(big), phi16[it.angle], pr, pc);
        rows.push_back(std::clamp<int64_t>(std::llround(pr), 0, big - 1));
        cols.push_back(std::clamp<int64_t>(std::llround(pc), 0, big - 1));
        lab.push_back(a.success() ? 1.0f : 0.0f);
        ran.push_back(a.outcome == kCollisionOnDescent ? 0.0f : 1.0f);
        wt.push_back(a.success() ? static_cast<float>(rarePositiveWeight(successes[it.sample], cfg.rare_positives)) : 1.0f);
      }
      if (w < big) {
        constexpr int64_t kReach = 31;  // the finger check's reach along the closing axis
        const auto [r_lo, r_hi] = std::minmax_element(rows.begin(), rows.end());
        const auto [c_lo, c_hi] = std::minmax_element(cols.begin(), cols.end());
        it.row0 = alignedWindowStart(*r_lo - kReach, *r_hi + kReach, 0.5 * (*r_lo + *r_hi), w, big);
        it.col0 = alignedWindowStart(*c_lo - kReach, *c_hi + kReach, 0.5 * (*c_lo + *c_hi), w, big);
        it.windowed = it.row0 >= 0 && it.col0 >= 0;
        if (!it.windowed) it.row0 = it.col0 = 0;
      }
      const int64_t side = it.windowed ? w : big;
      for (size_t k = 0; k < rows.size(); ++k) pix.push_back((rows[k] - it.row0) * side + (cols[k] - it.col0));
    }
    return Labels{torch::tensor(pix).to(device), torch::tensor(lab).to(device), torch::tensor(ran).to(device),
                  torch::tensor(wt).to(device)};
  };
  const Labels train_labels = labelItems(train), test_labels = labelItems(test);
  {
    const torch::Tensor w_cpu = train_labels.weight.to(torch::kCPU);
    const torch::Tensor heavy = w_cpu > 1.0f;
    rep.weighted_successes = heavy.sum().item<int64_t>();
    rep.success_weight = w_cpu.masked_select(heavy).sum().item<double>();
  }
  for (const Item& it : train) ++(it.windowed ? rep.windowed_items : rep.whole_items);

  // One batch: each item's state rotated so that its grasp angle's closing axis lies along the
  // columns (cropped to its window); the logits at its attempts' pixels, their labels and
  // physics flags. The windowed and the whole images run as two passes.
  auto forwardItems = [&](const std::vector<Item>& items, const Labels& lb, size_t begin, size_t end,
                          torch::Tensor& labels, torch::Tensor& simulated, torch::Tensor& weights) {
    std::vector<torch::Tensor> logits, ys, sims, wts;
    for (const bool windowed : {true, false}) {
      std::vector<int64_t> which_state, which_angle, attempt_idx, item_of;
      std::vector<const Item*> group;
      for (size_t i = begin; i < end; ++i) {
        if (items[i].windowed != windowed) continue;
        which_state.push_back(items[i].sample);
        which_angle.push_back(items[i].angle);
        for (size_t k = 0; k < items[i].attempts.size(); ++k) {
          attempt_idx.push_back(items[i].offset + static_cast<int64_t>(k));
          item_of.push_back(static_cast<int64_t>(group.size()));
        }
        group.push_back(&items[i]);
      }
      if (group.empty()) continue;
      torch::Tensor x = obs_all.index_select(0, torch::tensor(which_state).to(device));
      x = F::pad(x, F::PadFuncOptions({cfg.pad, cfg.pad, cfg.pad, cfg.pad}));
      x = detail::rotate(x, grids.index_select(0, torch::tensor(which_angle).to(device)), false);
      if (windowed) {
        std::vector<torch::Tensor> crops;
        for (size_t g = 0; g < group.size(); ++g)
          crops.push_back(x[static_cast<int64_t>(g)].narrow(1, group[g]->row0, w).narrow(2, group[g]->col0, w));
        x = torch::stack(crops);
      }
      const torch::Tensor out = model->forward(x).view({x.size(0), x.size(2) * x.size(3)});  // logits
      const torch::Tensor idx = torch::tensor(attempt_idx).to(device);
      ys.push_back(lb.label.index_select(0, idx));
      sims.push_back(lb.ran.index_select(0, idx));
      wts.push_back(lb.weight.index_select(0, idx));
      logits.push_back(out.index({torch::tensor(item_of).to(device), lb.pixel.index_select(0, idx)}));
    }
    labels = torch::cat(ys);
    simulated = torch::cat(sims);
    weights = torch::cat(wts);
    return torch::cat(logits);
  };

  const double steps_total = static_cast<double>(cfg.epochs) * ((train.size() + cfg.batch - 1) / cfg.batch);
  detail::TrainSteps steps(steps_total, cfg.max_steps, cfg.max_seconds, cfg.log_every, log);
  bool stop = false;
  for (int epoch = 0; epoch < cfg.epochs && !stop; ++epoch) {
    model->train();
    for (size_t i = train.size(); i > 1; --i) std::swap(train[i - 1], train[rng() % i]);
    steps.newEpoch();
    for (size_t b = 0; b < train.size() && !stop; b += cfg.batch) {
      torch::Tensor y, simulated, weight;
      const torch::Tensor logit =
          forwardItems(train, train_labels, b, std::min(train.size(), b + cfg.batch), y, simulated, weight);
      // Cosine decay of the learning rate to a tenth, over the epochs or the time cap.
      steps.setCosineRate(opt, cfg.lr, 0.1 * cfg.lr);
      // The (weighted) mean over the attempts run with physics plus collision_weight times the
      // mean over the colliding descents (far more numerous; labelled without physics).
      const torch::Tensor each = F::binary_cross_entropy_with_logits(
          logit, y, F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kNone));
      const torch::Tensor ran = simulated * weight;  // colliding descents are never successes: weight 1
      const torch::Tensor hit = 1 - simulated;
      const torch::Tensor loss = (each * ran).sum() / ran.sum().clamp_min(1) +
                                 cfg.collision_weight * (each * hit).sum() / hit.sum().clamp_min(1);
      stop = steps.step(opt, loss);
    }
    rep.epoch_loss.push_back(steps.epochMean());
    if (log) log("epoch " + std::to_string(epoch + 1) + ": loss " + std::to_string(rep.epoch_loss.back()));
  }
  rep.steps = steps.steps();
  rep.first_loss = steps.firstLoss();
  rep.last_loss = steps.lastLoss();
  // Held-out precision and recall.
  model->eval();
  {
    torch::NoGradGuard ng;
    Confusion all, sim;
    for (size_t b = 0; b < test.size(); b += 32) {
      torch::Tensor y, simulated, weight;
      const torch::Tensor v =
          torch::sigmoid(forwardItems(test, test_labels, b, std::min(test.size(), b + 32), y, simulated, weight))
              .to(torch::kCPU);
      const torch::Tensor yc = y.to(torch::kCPU), sc = simulated.to(torch::kCPU);
      const auto va = v.accessor<float, 1>(), ya = yc.accessor<float, 1>(), sa = sc.accessor<float, 1>();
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
