// The fused Adam step of train_steps.h.
#include "nets/train_steps.h"

#include <ATen/ops/_fused_adam.h>

#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace nets::detail {

namespace {

// The optimiser's state is keyed by the parameter's TensorImpl: in LibTorch 1.13 by its address
// as an ostream prints it (c10::guts::to_string), in 2.x by the address itself.
template <typename Key>
Key stateKey(const torch::Tensor& p) {
  if constexpr (std::is_same_v<Key, std::string>) {
    std::ostringstream os;
    os << static_cast<const void*>(p.unsafeGetTensorImpl());
    return os.str();
  } else {
    return p.unsafeGetTensorImpl();
  }
}

// The key of `p`'s entry in `opt`'s state map.
auto keyOf(torch::optim::Adam& opt, const torch::Tensor& p) {
  return stateKey<typename std::decay_t<decltype(opt.state())>::key_type>(p);
}

}  // namespace

torch::optim::AdamParamState* adamState(torch::optim::Adam& opt, const torch::Tensor& p) {
  auto it = opt.state().find(keyOf(opt, p));
  return it == opt.state().end() ? nullptr : static_cast<torch::optim::AdamParamState*>(it->second.get());
}

void fusedAdamStep(torch::optim::Adam& opt) {
  torch::NoGradGuard ng;
  for (auto& group : opt.param_groups()) {
    const auto& o = static_cast<const torch::optim::AdamOptions&>(group.options());
    if (o.amsgrad()) throw std::invalid_argument("fusedAdamStep: amsgrad is not supported");
    std::vector<torch::Tensor> params, grads, avgs, sqs;
    std::vector<float> counts;
    std::vector<torch::optim::AdamParamState*> states;
    for (auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      if (!p.is_cuda()) throw std::invalid_argument("fusedAdamStep: a parameter is not on a CUDA device");
      auto& slot = opt.state()[keyOf(opt, p)];
      if (!slot) {
        auto st = std::make_unique<torch::optim::AdamParamState>();
        st->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        st->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        slot = std::move(st);
      }
      auto& st = static_cast<torch::optim::AdamParamState&>(*slot);
      params.push_back(p);
      grads.push_back(p.grad());
      avgs.push_back(st.exp_avg());
      sqs.push_back(st.exp_avg_sq());
      counts.push_back(static_cast<float>(st.step() + 1));
      states.push_back(&st);
    }
    if (params.empty()) continue;
    // The kernel reads each parameter's count after this step from a float tensor on its device:
    // one upload from pinned memory, so the host does not wait for the device.
    const torch::Tensor all =
        torch::tensor(counts).pin_memory().to(params.front().device(), /*non_blocking=*/true);
    const std::vector<torch::Tensor> steps = all.unbind();
    at::_fused_adam_(params, grads, avgs, sqs, /*max_exp_avg_sqs=*/{}, steps, o.lr(), std::get<0>(o.betas()),
                     std::get<1>(o.betas()), o.weight_decay(), o.eps(), /*amsgrad=*/false, /*maximize=*/false);
    for (auto* st : states) st->step(st->step() + 1);
  }
}

}  // namespace nets::detail
