// The bookkeeping both trainers share (private to nets/): the optimiser step, the loss of the
// first and the last 10 steps, the epoch's mean, the progress line and the stop rules.
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <numeric>
#include <string>

namespace nets::detail {

/// One step of `opt` (Adam, no amsgrad) as a single multi-tensor kernel over all its CUDA
/// parameters (at::_fused_adam_), instead of the loop of several kernels a parameter that
/// torch::optim::Adam::step runs. The moments and step counts are the optimiser's own state, so
/// torch::save / torch::load of `opt` and a later opt.step() carry on from it.
void fusedAdamStep(torch::optim::Adam& opt);

/// The state torch::optim::Adam keeps for parameter `p` (nullptr before its first step): the
/// entry fusedAdamStep reads and writes.
torch::optim::AdamParamState* adamState(torch::optim::Adam& opt, const torch::Tensor& p);

inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class TrainSteps {
 public:
  TrainSteps(double steps_total, int max_steps, double max_seconds, int log_every,
             const std::function<void(const std::string&)>& log)
      : steps_total_(steps_total), max_steps_(max_steps), max_seconds_(max_seconds), log_every_(log_every), log_(log) {}

  /// How far the run is, in [0, 1]: by steps over the epochs, the step cap or the time cap.
  double progress() const {
    double p = steps_ / steps_total_;
    if (max_steps_ > 0) p = std::max(p, steps_ / static_cast<double>(max_steps_));
    if (max_seconds_ > 0) p = std::max(p, secondsSince(t0_) / max_seconds_);
    return std::min(1.0, p);
  }
  /// Cosine from lr to lr_final over the run, set on every parameter group of `opt`.
  double setCosineRate(torch::optim::Adam& opt, double lr, double lr_final) const {
    const double r = lr_final + (lr - lr_final) * 0.5 * (1 + std::cos(3.14159265358979323846 * progress()));
    for (auto& group : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(r);
    return r;
  }
  /// One optimiser step on `loss`; true when a cap says stop. The loss stays on its device: it is
  /// read back only for the progress line and the figures below, so a CUDA run never waits on
  /// its own steps. On CUDA an Adam step is one fused multi-tensor kernel (fusedAdamStep).
  bool step(torch::optim::Optimizer& opt, const torch::Tensor& loss) {
    opt.zero_grad();
    loss.backward();
    auto* adam = dynamic_cast<torch::optim::Adam*>(&opt);
    if (adam && loss.is_cuda() && fused_adam_) fusedAdamStep(*adam);
    else opt.step();
    const torch::Tensor l = loss.detach().to(torch::kFloat64);
    epoch_total_ = epoch_total_.defined() ? epoch_total_ + l : l;
    ++epoch_steps_, ++steps_;
    if (first_n_ < 10) first_ = first_.defined() ? first_ + l : l, ++first_n_;
    recent_.push_back(l);
    if (recent_.size() > 10) recent_.pop_front();
    if (log_ && log_every_ > 0 && steps_ % log_every_ == 0)
      log_("step " + std::to_string(steps_) + ": loss " + std::to_string(epochMean()) + ", " +
           std::to_string(static_cast<int>(seconds())) + " s");
    return (max_steps_ > 0 && steps_ >= max_steps_) || (max_seconds_ > 0 && seconds() > max_seconds_);
  }
  /// Off: every Adam step is torch::optim::Adam's own loop over the parameters (several kernels
  /// each), as on the CPU.
  void setFusedAdam(bool on) { fused_adam_ = on; }
  void newEpoch() { epoch_total_ = torch::Tensor(), epoch_steps_ = 0; }
  /// Counts steps done by an earlier run (a resumed schedule).
  void skip(int steps) { steps_ += steps; }
  double epochMean() const { return epoch_steps_ ? epoch_total_.item<double>() / epoch_steps_ : 0.0; }
  int steps() const { return steps_; }
  double firstLoss() const { return first_n_ ? first_.item<double>() / first_n_ : 0.0; }
  double lastLoss() const {
    if (recent_.empty()) return 0.0;
    double total = 0;
    for (const torch::Tensor& l : recent_) total += l.item<double>();
    return total / static_cast<double>(recent_.size());
  }
  double seconds() const { return secondsSince(t0_); }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  double steps_total_;
  int max_steps_;
  double max_seconds_;
  int log_every_;
  std::function<void(const std::string&)> log_;
  int steps_ = 0, epoch_steps_ = 0, first_n_ = 0;
  torch::Tensor first_, epoch_total_;  // sums of the losses, on the loss's device
  std::deque<torch::Tensor> recent_;
  bool fused_adam_ = true;
};

}  // namespace nets::detail
