#include "experiments/eval_setup.h"

#include <cxxopts.hpp>
#include <stdexcept>

namespace experiments {

EvalStack::EvalStack(const Config& cfg, const EvalOptions& o) {
  if (o.gpn != "oracle" || o.ppn != "constant")
    throw std::invalid_argument(
        "--gpn/--ppn: only the stand-ins 'oracle' and 'constant' exist in this build; loading "
        "GPN/PPN checkpoints arrives with the networks (issue 3)");
  if (o.device != "cpu")
    throw std::invalid_argument("--device " + o.device +
                                ": the stand-in evaluators run on the CPU only");
  if (o.server != "on" && o.server != "off" && o.server != "auto")
    throw std::invalid_argument("--server: expected on, off or auto, got '" + o.server + "'");
  if (o.server_threads < 1 || o.server_threads > 256)
    throw std::invalid_argument("--server-threads: expected 1..256");
  oracle_ = std::make_unique<nets::OracleEvaluator>(oracleConfig(cfg));
  if (o.server == "on") {
    // The oracle is stateless: each server thread may share it.
    std::vector<nets::Evaluator*> backends(o.server_threads, oracle_.get());
    server_ = std::make_unique<nets::BatchingServer>(backends, cfg.server);
    gpn_ = ppn_ = server_.get();
  } else {
    direct_ = std::make_unique<nets::DirectEvaluator>(*oracle_);
    gpn_ = ppn_ = direct_.get();
  }
}

std::string EvalStack::describe() const { return gpn_->name(); }

void addEvalOptions(cxxopts::Options& opts) {
  opts.add_options("evaluation")
      ("gpn", "grasp evaluator: 'oracle' (geometric stand-in) or a GPN checkpoint",
       cxxopts::value<std::string>()->default_value("oracle"))
      ("ppn", "push evaluator: 'constant' (stand-in prior) or a PPN checkpoint",
       cxxopts::value<std::string>()->default_value("constant"))
      ("device", "cpu | cuda", cxxopts::value<std::string>()->default_value("cpu"))
      ("server", "batching server: on | off | auto (off for the stand-ins)",
       cxxopts::value<std::string>()->default_value("auto"))
      ("server-threads", "server threads (backends)",
       cxxopts::value<int>()->default_value("1"));
}

EvalOptions evalOptions(const cxxopts::ParseResult& a) {
  EvalOptions o;
  o.gpn = a["gpn"].as<std::string>();
  o.ppn = a["ppn"].as<std::string>();
  o.device = a["device"].as<std::string>();
  o.server = a["server"].as<std::string>();
  o.server_threads = a["server-threads"].as<int>();
  return o;
}

}  // namespace experiments
