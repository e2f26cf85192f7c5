// Training of the PPN from the search's push records (method.md, "Push Prediction Network"):
// each push's state rotated so that the push points to +x, exactly as TorchEvaluator feeds it,
// and its Q spread over the 3 x 3 patch at the start pixel by kernels::spreadLabels.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <tuple>

#include "kernels/image_ops.h"
#include "nets/network_impl.h"
#include "nets/rotation.h"
#include "nets/rotation_impl.h"
#include "nets/train.h"
#include "nets/train_steps.h"

namespace nets {
namespace F = torch::nn::functional;

namespace {

// One label: a push of one state, in its rotated frame.
struct Label {
  int state = 0;
  double phi = 0;       ///< the rotation that turns the push to +columns
  int64_t row = 0, col = 0;  ///< the start pixel in the rotated, padded frame
  float value = 0, visits = 0;
  int64_t kind = 0;     ///< kernels::spreadLabels: 0 searched, 1 rejected (collision), 2 thin air
  bool root = false;    ///< its state is a tree's root (depth 0)
};

// Training (evaluate_only false) or the held-out figures alone (true: every scene held out,
// the network and its normalisation untouched, one PpnEpoch with epoch 0).
PpnTrainReport runPpn(Network& net, const std::vector<PushRecord>& records, const PpnTrainConfig& cfg, bool evaluate_only,
                      const std::function<void(const PpnEpoch&)>& on_epoch,
                      const std::function<void(const std::string&)>& log) {
  if (net.spec().kind != "ppn" || net.spec().channels != 2)
    throw std::invalid_argument("train ppn: the network must be a 2-channel PPN");
  if (cfg.batch < 1 || cfg.epochs < 1 || !(cfg.lr > 0) || cfg.lr_final < 0)
    throw std::invalid_argument("train ppn: bad batch, epochs or learning rate");
  if (!(cfg.fraction > 0) || cfg.fraction > 1) throw std::invalid_argument("train ppn: fraction must be in (0, 1]");
  if (cfg.min_visits < 1) throw std::invalid_argument("train ppn: min_visits must be at least 1");
  if (cfg.max_depth < -1) throw std::invalid_argument("train ppn: max_depth must be -1 (every state) or at least 0");
  if (!(cfg.weight_decay >= 0)) throw std::invalid_argument("train ppn: weight_decay must be at least 0");
  if (!(cfg.rank_weight >= 0)) throw std::invalid_argument("train ppn: rank_weight must be at least 0");
  if (!(cfg.rank_temp > 0)) throw std::invalid_argument("train ppn: rank_temp must be above 0");
  if (records.empty()) throw std::invalid_argument("train ppn: no push records");
  const auto t0 = std::chrono::steady_clock::now();
  PpnTrainReport rep;

  // States: the records of one tree node share (scene, target, state hash) and its mask.
  const size_t area = records.front().mask.size();
  const int64_t n = std::llround(std::sqrt(static_cast<double>(area)));
  if (n < 8 || static_cast<size_t>(n * n) != area) throw std::invalid_argument("train ppn: the masks are not square images");
  std::map<std::tuple<int, int, uint64_t>, int> state_of;
  std::vector<const PushRecord*> state_rec;
  std::vector<int> label_state;
  for (const PushRecord& r : records) {
    if (r.mask.size() != area) throw std::invalid_argument("train ppn: the records' masks must share one size");
    const auto key = std::make_tuple(r.scene, r.target, r.state_hash);
    auto it = state_of.find(key);
    if (it == state_of.end()) {
      it = state_of.emplace(key, static_cast<int>(state_rec.size())).first;
      state_rec.push_back(&r);
    }
    label_state.push_back(it->second);
  }
  // Held-out scenes, then the share of the training scenes kept (by scene: a scene's augmented
  // targets stay together).
  std::vector<int> train_scenes, test_scenes;
  for (const PushRecord* r : state_rec) {
    const bool held = evaluate_only || (cfg.holdout_every > 0 && r->scene % cfg.holdout_every == 0);
    (held ? test_scenes : train_scenes).push_back(r->scene);
  }
  for (auto* v : {&train_scenes, &test_scenes}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  std::mt19937_64 subset(cfg.subset_seed);
  std::shuffle(train_scenes.begin(), train_scenes.end(), subset);
  train_scenes.resize(std::max<size_t>(1, static_cast<size_t>(std::llround(cfg.fraction * train_scenes.size()))));
  std::sort(train_scenes.begin(), train_scenes.end());
  rep.train_scenes = static_cast<int>(train_scenes.size());
  rep.test_scenes = static_cast<int>(test_scenes.size());
  auto inSet = [](const std::vector<int>& v, int s) { return std::binary_search(v.begin(), v.end(), s); };

  const int64_t big = n + 2 * cfg.pad;
  std::vector<Label> train, test;
  std::vector<char> state_used(state_rec.size(), 0);
  for (size_t i = 0; i < records.size(); ++i) {
    const PushRecord& r = records[i];
    const bool is_test = inSet(test_scenes, r.scene);
    if (!is_test && !inSet(train_scenes, r.scene)) continue;
    if (r.kind == PushRecord::Searched && r.visits < cfg.min_visits) continue;
    if (!is_test && cfg.max_depth >= 0 && r.depth > cfg.max_depth) continue;
    Label l;
    l.root = r.depth == 0;
    l.state = label_state[i];
    l.phi = rotationToColumns(r.angle);
    double pr, pc;
    rotatedPixel(r.row + cfg.pad, r.col + cfg.pad, static_cast<int>(big), l.phi, pr, pc);
    l.row = std::clamp<int64_t>(std::llround(pr), 0, big - 1);
    l.col = std::clamp<int64_t>(std::llround(pc), 0, big - 1);
    l.kind = r.kind == PushRecord::Searched ? 0 : r.kind == PushRecord::Rejected ? 1 : 2;
    l.value = l.kind == 0 ? static_cast<float>(std::clamp<double>(r.q, 0.0, cfg.eta)) : 0.0f;
    l.visits = static_cast<float>(std::max(1, r.visits));
    if (!state_used[l.state]) {
      state_used[l.state] = 1;
      ++(is_test ? rep.test_states : rep.train_states);
    }
    (is_test ? test : train).push_back(l);
  }
  rep.train_labels = static_cast<long long>(train.size());
  rep.test_labels = static_cast<long long>(test.size());
  if (train.empty() && !evaluate_only) throw std::invalid_argument("train ppn: no training labels (all held out?)");
  if (test.empty() && evaluate_only) throw std::invalid_argument("eval ppn: no labels left (--min-visits too high?)");

  // Every state's mask once, as bytes; the channels are made per batch.
  torch::Tensor masks = torch::empty({static_cast<int64_t>(state_rec.size()), n, n}, torch::kUInt8);
  for (size_t s = 0; s < state_rec.size(); ++s)
    std::memcpy(masks.data_ptr<uint8_t>() + s * area, state_rec[s]->mask.data(), area);
  auto channels = [](const torch::Tensor& ids) { return torch::stack({ids > 0, ids == 1}, 1).to(torch::kFloat32); };
  // Normalisation from the training states (all objects, target).
  if (!cfg.keep_normalisation && !evaluate_only) {
    std::vector<int64_t> used;
    for (size_t s = 0; s < state_rec.size(); ++s)
      if (state_used[s] && inSet(train_scenes, state_rec[s]->scene)) used.push_back(static_cast<int64_t>(s));
    // Both channels are binary: the mean is the share p of set pixels, the deviation sqrt(p (1 - p)).
    const torch::Tensor ids = masks.index_select(0, torch::tensor(used));
    const double px = static_cast<double>(ids.numel());
    Normalisation norm;
    for (const torch::Tensor& set : {ids > 0, ids == 1}) {
      const double p = set.sum().item<double>() / px;
      norm.mean.push_back(static_cast<float>(p));
      norm.stdev.push_back(static_cast<float>(std::max(1e-4, std::sqrt(p * (1 - p)))));
    }
    net.setNormalisation(norm);
  }
  const torch::Device device(cfg.device);
  if (device.is_cuda()) {
    at::globalContext().setAllowTF32CuBLAS(true);
    at::globalContext().setAllowTF32CuDNN(true);
    at::globalContext().setBenchmarkCuDNN(true);
  }
  auto& model = net.impl().net;
  model->to(device, torch::kFloat32);
  masks = masks.to(device);
  const torch::Tensor mean = torch::tensor(net.normalisation().mean).view({1, 2, 1, 1}).to(device);
  const torch::Tensor stdev = torch::tensor(net.normalisation().stdev).view({1, 2, 1, 1}).to(device);
  const torch::TensorOptions fo = torch::TensorOptions().device(device).dtype(torch::kFloat32);
  // The kernel (or on the CPU its reference); the composed ops where CUDA lacks the kernels.
  const auto spread = !device.is_cuda() || kernels::kernelsOnCuda() ? &kernels::spreadLabels
                                                                    : &kernels::composed::spreadLabels;

  // The labels as tensors on the device, once: a batch is then a few gathers by its indices, and
  // the host never waits for the device between steps.
  struct Table {
    torch::Tensor state, phi, start, value, visits, kind;
  };
  auto toTable = [&](const std::vector<Label>& ls) {
    std::vector<int64_t> st, starts, kinds;
    std::vector<double> phis;
    std::vector<float> values, visits;
    for (const Label& l : ls) {
      st.push_back(l.state);
      phis.push_back(l.phi);
      starts.push_back(l.row);
      starts.push_back(l.col);
      values.push_back(l.value);
      visits.push_back(l.visits);
      kinds.push_back(l.kind);
    }
    const int64_t m = static_cast<int64_t>(ls.size());
    return Table{torch::tensor(st).to(device), torch::tensor(phis, torch::kFloat64).to(device),
                 torch::tensor(starts).view({m, 2}).to(device), torch::tensor(values).to(device),
                 torch::tensor(visits).to(device), torch::tensor(kinds).to(device)};
  };
  const Table train_table = toTable(train), test_table = toTable(test);
  // Indices on the device, from pinned memory without waiting.
  auto upload = [&](const std::vector<int64_t>& v) {
    torch::Tensor t = torch::tensor(v);
    return device.is_cuda() ? t.pin_memory().to(device, /*non_blocking=*/true) : t;
  };
  // With the ranking term, each training state's labels (batches are then whole states).
  std::vector<std::vector<int64_t>> state_labels;
  if (cfg.rank_weight > 0) {
    std::map<int, size_t> slot;
    for (size_t i = 0; i < train.size(); ++i) {
      auto it = slot.emplace(train[i].state, state_labels.size()).first;
      if (it->second == state_labels.size()) state_labels.emplace_back();
      state_labels[it->second].push_back(static_cast<int64_t>(i));
    }
  }

  // One batch (the labels at `idx` of `t`): the pushes' states rotated as the evaluator rotates
  // them (normalised, padded with zeros, nearest), the network's raw output, and the spread
  // labels and weights.
  struct Batch {
    torch::Tensor out, label, weight;
  };
  auto forward = [&](const Table& t, const torch::Tensor& idx) {
    const torch::Tensor ids = masks.index_select(0, t.state.index_select(0, idx));
    const torch::Tensor x = F::pad((channels(ids) - mean) / stdev, F::PadFuncOptions({cfg.pad, cfg.pad, cfg.pad, cfg.pad}));
    const torch::Tensor objects = F::pad((ids > 0).to(torch::kFloat32).unsqueeze(1),
                                         F::PadFuncOptions({cfg.pad, cfg.pad, cfg.pad, cfg.pad}));
    const torch::Tensor r = detail::rotate(torch::cat({x, objects}, 1),
                                           detail::rotationGrid(t.phi.index_select(0, idx), big, fo), true);
    Batch out;
    out.out = model->forward(r.narrow(1, 0, 2).contiguous()).squeeze(1);  // [m, big, big]
    const torch::Tensor obj = (r.select(1, 2) > 0.5).to(torch::kUInt8).contiguous();
    const torch::Tensor lab = spread(obj, t.start.index_select(0, idx).contiguous(), t.value.index_select(0, idx),
                                     t.visits.index_select(0, idx), t.kind.index_select(0, idx));
    out.label = lab[0];
    out.weight = lab[1];
    return out;
  };
  auto lossOf = [&](const Batch& bt) {
    const torch::Tensor each = F::smooth_l1_loss(bt.out, bt.label, F::SmoothL1LossFuncOptions().reduction(torch::kNone).beta(cfg.beta));
    return (each * bt.weight).sum() / (bt.weight > 0).sum().clamp_min(1);
  };
  // The ranking term (cfg.rank_weight): the searched pushes of each state of a batch as one row
  // of a [groups, width] matrix, padded far below every value.
  struct RankRows {
    std::vector<int64_t> pos, row, slot;  // a label's place in the batch, and its row and slot in the matrix
    int64_t groups = 0, width = 0;
  };
  // Each output's values as the evaluator reads them: the max of the 7 x 7 window at a pixel.
  auto windowMax = [](const torch::Tensor& out) {
    return F::max_pool2d(out.unsqueeze(1), F::MaxPool2dFuncOptions(7).stride(1).padding(3)).squeeze(1);
  };
  auto rankLoss = [&](const Batch& bt, const Table& t, const std::vector<int64_t>& idx, const RankRows& rr) {
    std::vector<int64_t> cells_of(rr.row.size()), labels_of(rr.pos.size());
    for (size_t j = 0; j < cells_of.size(); ++j) cells_of[j] = rr.row[j] * rr.width + rr.slot[j];
    for (size_t j = 0; j < labels_of.size(); ++j) labels_of[j] = idx[static_cast<size_t>(rr.pos[j])];
    const torch::Tensor pos = upload(rr.pos), cell = upload(cells_of), lab = upload(labels_of);
    const torch::Tensor start = t.start.index_select(0, lab);
    const torch::Tensor win = windowMax(bt.out.index_select(0, pos));
    const int64_t k = pos.size(0);
    const torch::Tensor flat = (torch::arange(k, torch::TensorOptions().dtype(torch::kInt64).device(device)) * big +
                                start.select(1, 0)) * big + start.select(1, 1);
    const torch::Tensor v = win.reshape({-1}).index_select(0, flat) / cfg.rank_temp;
    const torch::Tensor q = t.value.index_select(0, lab) / cfg.rank_temp;
    const int64_t cells = rr.groups * rr.width;
    const torch::Tensor vm = torch::full({cells}, -1e4, fo).index_copy(0, cell, v).view({rr.groups, rr.width});
    const torch::Tensor qm = torch::full({cells}, -1e4, fo).index_copy(0, cell, q).view({rr.groups, rr.width});
    return -(torch::softmax(qm, 1) * torch::log_softmax(vm, 1)).sum(1).mean();
  };

  // Held out: the loss, and the values as the evaluator reads them (7 x 7 max at the start
  // pixel, clipped) against the tree's Q.
  auto heldOut = [&](PpnEpoch& ep) {
    model->eval();
    torch::NoGradGuard ng;
    double vloss = 0, abs_err = 0;
    long long searched = 0;
    std::map<int, std::vector<std::pair<float, float>>> per_state;  // (predicted, Q) of searched pushes
    std::vector<char> is_root(state_rec.size(), 0);
    for (size_t b = 0; b < test.size(); b += 32) {
      const size_t e = std::min(test.size(), b + 32);
      const Batch bt = forward(test_table, torch::arange(static_cast<int64_t>(b), static_cast<int64_t>(e),
                                                         torch::TensorOptions().dtype(torch::kInt64).device(device)));
      vloss += lossOf(bt).item<double>() * static_cast<double>(e - b);
      const torch::Tensor win = windowMax(bt.out);
      std::vector<int64_t> flat;
      for (size_t i = b; i < e; ++i) flat.push_back((static_cast<int64_t>(i - b) * big + test[i].row) * big + test[i].col);
      const torch::Tensor v = win.reshape({-1}).index_select(0, torch::tensor(flat).to(device)).clamp(0.0, cfg.eta).to(torch::kCPU);
      const auto va = v.accessor<float, 1>();
      for (size_t i = b; i < e; ++i) {
        if (test[i].kind != 0) continue;
        abs_err += std::abs(va[i - b] - test[i].value);
        ++searched;
        per_state[test[i].state].emplace_back(va[i - b], test[i].value);
        is_root[test[i].state] = test[i].root;
      }
    }
    ep.val_loss = vloss / static_cast<double>(test.size());
    ep.val_mae = searched ? abs_err / static_cast<double>(searched) : 0.0;
    int states = 0, agree = 0, roots = 0, root_agree = 0;
    double chance = 0, regret = 0, regret_chance = 0, root_chance = 0;
    for (const auto& [s, v] : per_state) {
      if (v.size() < 2) continue;
      ++states;
      const auto best_pred = std::max_element(v.begin(), v.end(), [](auto& a, auto& c) { return a.first < c.first; });
      float best_q = 0;
      double sum_q = 0;
      for (const auto& pq : v) best_q = std::max(best_q, pq.second), sum_q += pq.second;
      int best = 0;
      for (const auto& pq : v) best += pq.second >= best_q;
      const bool agrees = best_pred->second >= best_q;
      const double share = static_cast<double>(best) / static_cast<double>(v.size());  // a random pick's
      agree += agrees;
      chance += share;
      if (is_root[s]) {
        ++roots;
        root_agree += agrees;
        root_chance += share;
      }
      regret += best_q - best_pred->second;
      regret_chance += best_q - sum_q / static_cast<double>(v.size());
    }
    if (states) {
      ep.val_top1 = static_cast<double>(agree) / states;
      ep.top1_chance = chance / states;
      ep.regret = regret / states;
      ep.regret_chance = regret_chance / states;
    }
    ep.root_states = roots;
    if (roots) {
      ep.root_top1 = static_cast<double>(root_agree) / roots;
      ep.root_chance = root_chance / roots;
    }
  };
  if (evaluate_only) {
    PpnEpoch ep;
    ep.epoch = 0;
    heldOut(ep);
    ep.seconds = detail::secondsSince(t0);
    rep.epochs.push_back(ep);
    if (on_epoch) on_epoch(ep);
    model->to(torch::kCPU);
    rep.seconds = ep.seconds;
    return rep;
  }

  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.lr).weight_decay(cfg.weight_decay));
  if (cfg.first_epoch < 0 || cfg.first_epoch > cfg.epochs) throw std::invalid_argument("train ppn: first_epoch out of range");
  const std::string adam = cfg.checkpoint + ".adam";
  if (cfg.first_epoch > 0 && !cfg.checkpoint.empty()) {
    if (!std::filesystem::exists(adam)) throw std::runtime_error(adam + ": no optimiser state to resume from");
    torch::load(opt, adam);
  }
  torch::manual_seed(cfg.seed);
  // Whole states cut into batches of at most cfg.batch labels (a state never split; one with
  // more labels is a batch of its own): where each batch's states begin in `states`.
  auto packStates = [&](const std::vector<size_t>& states) {
    std::vector<size_t> begins;
    size_t labels = 0;
    for (size_t k = 0; k < states.size(); ++k) {
      const size_t m = state_labels[states[k]].size();
      if (begins.empty() || labels + m > static_cast<size_t>(cfg.batch)) begins.push_back(k), labels = 0;
      labels += m;
    }
    begins.push_back(states.size());
    return begins;
  };
  std::vector<size_t> states(state_labels.size());
  std::iota(states.begin(), states.end(), size_t{0});
  // The ranking term's batches per epoch as packed in the states' own order (a shuffle changes
  // it a little), so that the cosine spans the epochs.
  const int64_t per_epoch = cfg.rank_weight > 0 ? static_cast<int64_t>(packStates(states).size()) - 1
                                                : (static_cast<int64_t>(train.size()) + cfg.batch - 1) / cfg.batch;
  detail::TrainSteps steps(static_cast<double>(cfg.epochs) * per_epoch, cfg.max_steps, cfg.max_seconds, cfg.log_every, log);
  steps.skip(static_cast<int>(cfg.first_epoch * per_epoch));
  steps.setFusedAdam(cfg.fused_adam);
  rep.epochs_done = cfg.first_epoch;
  std::vector<int64_t> order(train.size());
  const bool fill = cfg.rank_weight > 0 && (cfg.fill_batches > 0 || (cfg.fill_batches < 0 && device.is_cuda()));
  bool stop = false;
  for (int epoch = cfg.first_epoch; epoch < cfg.epochs && !stop; ++epoch) {
    const double run = detail::secondsSince(t0), per = epoch > cfg.first_epoch ? run / (epoch - cfg.first_epoch) : 0.0;
    if (cfg.stop_seconds > 0 && per > 0 && run + per > cfg.stop_seconds) break;
    model->train();
    // Each epoch's order from its own seed: a resumed run sees the same batches.
    std::mt19937_64 rng(cfg.seed * 1000003ULL + static_cast<uint64_t>(epoch));
    steps.newEpoch();
    double lr = cfg.lr;
    if (cfg.rank_weight > 0) {
      std::iota(states.begin(), states.end(), size_t{0});
      std::shuffle(states.begin(), states.end(), rng);
      const std::vector<size_t> begins = packStates(states);
      for (size_t b = 0; b + 1 < begins.size() && !stop; ++b) {
        std::vector<int64_t> idx;
        RankRows rr;
        for (size_t k = begins[b]; k < begins[b + 1]; ++k) {
          std::vector<int64_t> searched;
          for (int64_t i : state_labels[states[k]]) {
            if (train[static_cast<size_t>(i)].kind == 0) searched.push_back(static_cast<int64_t>(idx.size()));
            idx.push_back(i);
          }
          if (searched.size() < 2) continue;
          rr.width = std::max<int64_t>(rr.width, static_cast<int64_t>(searched.size()));
          for (size_t j = 0; j < searched.size(); ++j) {
            rr.pos.push_back(searched[j]);
            rr.row.push_back(rr.groups);
            rr.slot.push_back(static_cast<int64_t>(j));
          }
          ++rr.groups;
        }
        lr = steps.setCosineRate(opt, cfg.lr, cfg.lr_final);
        const int64_t real = static_cast<int64_t>(idx.size());
        while (fill && idx.size() < static_cast<size_t>(cfg.batch)) idx.push_back(static_cast<int64_t>(rng() % train.size()));
        const torch::Tensor bidx = upload(idx);
        Batch bt = forward(train_table, bidx);
        if (static_cast<int64_t>(idx.size()) > real)  // the fillers weigh nothing in the regression
          bt.weight.narrow(0, real, static_cast<int64_t>(idx.size()) - real).zero_();
        torch::Tensor loss = lossOf(bt);
        if (rr.groups > 0) loss = loss + cfg.rank_weight * rankLoss(bt, train_table, idx, rr);
        stop = steps.step(opt, loss);
      }
    } else {
      std::iota(order.begin(), order.end(), int64_t{0});
      std::shuffle(order.begin(), order.end(), rng);
      const torch::Tensor shuffled = upload(order);
      const int64_t count = static_cast<int64_t>(order.size());
      for (int64_t b = 0; b < count && !stop; b += cfg.batch) {
        lr = steps.setCosineRate(opt, cfg.lr, cfg.lr_final);
        stop = steps.step(opt, lossOf(forward(train_table, shuffled.narrow(0, b, std::min<int64_t>(cfg.batch, count - b)))));
      }
    }
    PpnEpoch ep;
    ep.epoch = epoch + 1;
    ep.train_loss = steps.epochMean();
    ep.lr = lr;
    if (!test.empty()) heldOut(ep);
    ep.seconds = detail::secondsSince(t0);
    rep.epochs.push_back(ep);
    ep.complete = !stop;  // a step or time cap ends the epoch early
    if (ep.complete) rep.epochs_done = epoch + 1;
    if (!cfg.checkpoint.empty()) {
      net.save(cfg.checkpoint);
      torch::save(opt, adam + ".tmp");
      std::filesystem::rename(adam + ".tmp", adam);
    }
    if (on_epoch) on_epoch(ep);
    if (log)
      log("epoch " + std::to_string(ep.epoch) + ": loss " + std::to_string(ep.train_loss) + ", held out: loss " +
          std::to_string(ep.val_loss) + ", |value - Q| " + std::to_string(ep.val_mae) + ", best push agrees " +
          std::to_string(ep.val_top1) + " (chance " + std::to_string(ep.top1_chance) + "), regret " +
          std::to_string(ep.regret) + " (chance " + std::to_string(ep.regret_chance) + "), at " +
          std::to_string(ep.root_states) + " roots " + std::to_string(ep.root_top1) + " (chance " +
          std::to_string(ep.root_chance) + ")");
  }
  rep.steps = steps.steps() - static_cast<int>(cfg.first_epoch * per_epoch);
  rep.first_loss = steps.firstLoss();
  rep.last_loss = steps.lastLoss();
  model->to(torch::kCPU);
  rep.seconds = detail::secondsSince(t0);
  return rep;
}

}  // namespace

PpnTrainReport trainPpn(Network& net, const std::vector<PushRecord>& records, const PpnTrainConfig& cfg,
                        const std::function<void(const PpnEpoch&)>& on_epoch,
                        const std::function<void(const std::string&)>& log) {
  return runPpn(net, records, cfg, false, on_epoch, log);
}

PpnEpoch evaluatePpn(Network& net, const std::vector<PushRecord>& records, const PpnTrainConfig& cfg,
                     PpnTrainReport* report) {
  PpnTrainReport r = runPpn(net, records, cfg, true, {}, {});
  if (report) *report = r;
  return r.epochs.front();
}

}  // namespace nets
