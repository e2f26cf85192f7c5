#include "experiments/eval_setup.h"

#include <chrono>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace experiments {

EvalStack::EvalStack(const Config& cfg, const EvalOptions& o) {
  if (o.server != "on" && o.server != "off" && o.server != "auto")
    throw std::invalid_argument("--server: expected on, off or auto, got '" + o.server + "'");
  if (o.server_threads < 1 || o.server_threads > 256)
    throw std::invalid_argument("--server-threads: expected 1..256");
  const bool net_g = o.gpn != "oracle", net_p = o.ppn != "constant";
  oracle_ = std::make_unique<nets::OracleEvaluator>(oracleConfig(cfg));
  nets::Evaluator* grasps = oracle_.get();
  nets::Evaluator* pushes = oracle_.get();
  if (net_g || net_p) {
    nets::TorchEvalConfig tc = torchEvalConfig(cfg);
    tc.device = o.device;
    tc.precision = o.precision;
    tc.eta = cfg.search.eta;
    std::shared_ptr<nets::Network> g, p;
    if (net_g) g = std::make_shared<nets::Network>(nets::Network::load(o.gpn));
    if (net_p) p = std::make_shared<nets::Network>(nets::Network::load(o.ppn));
    torch_ = std::make_unique<nets::TorchEvaluator>(g, p, tc);
    if (o.device != "cpu") {
      // cudnn's benchmark mode tunes each new pass shape once; do it before anything is timed.
      const auto t0 = std::chrono::steady_clock::now();
      const bool serve = o.server == "on" || o.server == "auto";
      torch_->warmup(serve ? cfg.server.max_batch : 1);
      spdlog::info("{}: passes tuned in {:.1f} s", torch_->name(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    if (net_g) grasps = torch_.get();
    if (net_p) pushes = torch_.get();
  } else if (o.device != "cpu") {
    throw std::invalid_argument("--device " + o.device +
                                ": the stand-in evaluators run on the CPU (give --gpn/--ppn checkpoints)");
  }
  split_ = std::make_unique<nets::SplitEvaluator>(*grasps, *pushes);
  const bool serve = o.server == "on" || (o.server == "auto" && (net_g || net_p));
  if (serve) {
    // A network is driven by one thread per device; the stateless oracle may have several.
    const int n = (net_g || net_p) ? 1 : o.server_threads;
    std::vector<nets::Evaluator*> backends(n, split_.get());
    server_ = std::make_unique<nets::BatchingServer>(backends, cfg.server);
    async_ = server_.get();
  } else {
    direct_ = std::make_unique<nets::DirectEvaluator>(*split_);
    async_ = direct_.get();
  }
}

std::string EvalStack::describe() const { return async_->name(); }

void addEvalOptions(cxxopts::Options& opts) {
  opts.add_options("evaluation")
      ("gpn", "grasp evaluator: 'oracle' (geometric stand-in) or a GPN checkpoint",
       cxxopts::value<std::string>()->default_value("oracle"))
      ("ppn", "push evaluator: 'constant' (stand-in prior) or a PPN checkpoint",
       cxxopts::value<std::string>()->default_value("constant"))
      ("device", "cpu | cuda | cuda:N (networks)", cxxopts::value<std::string>()->default_value("cpu"))
      ("precision", "fp32 | fp16 | bf16 (networks on CUDA)",
       cxxopts::value<std::string>()->default_value("fp32"))
      ("server", "batching server: on | off | auto (on with a network)",
       cxxopts::value<std::string>()->default_value("auto"))
      ("server-threads", "server threads for the stand-ins (networks: one per device)",
       cxxopts::value<int>()->default_value("1"));
}

EvalOptions evalOptions(const cxxopts::ParseResult& a) {
  EvalOptions o;
  o.gpn = a["gpn"].as<std::string>();
  o.ppn = a["ppn"].as<std::string>();
  o.device = a["device"].as<std::string>();
  o.precision = a["precision"].as<std::string>();
  o.server = a["server"].as<std::string>();
  o.server_threads = a["server-threads"].as<int>();
  return o;
}

}  // namespace experiments
