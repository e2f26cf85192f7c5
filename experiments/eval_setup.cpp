#include "experiments/eval_setup.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "nets/torch_info.h"

namespace experiments {

std::vector<std::string> resolveDevices(const EvalOptions& o) {
  if (o.devices.empty()) return {o.device};
  std::vector<std::string> out;
  for (const std::string& d : o.devices) {
    if (d == "all") {
      const int n = nets::torchCudaDevices();
      if (n == 0) {
        spdlog::info("--devices all: no CUDA device is visible; the networks run on the CPU");
        out.push_back("cpu");
      }
      for (int i = 0; i < n; ++i) out.push_back("cuda:" + std::to_string(i));
      continue;
    }
    if (!nets::isDeviceName(d)) throw std::invalid_argument("--devices: '" + d + "' is not cpu, cuda, cuda:N or all");
    out.push_back(d);
  }
  if (out.empty()) throw std::invalid_argument("--devices: no device named");
  return out;
}

EvalStack::EvalStack(const Config& cfg, const EvalOptions& o) {
  if (o.server != "on" && o.server != "off" && o.server != "auto")
    throw std::invalid_argument("--server: expected on, off or auto, got '" + o.server + "'");
  if (o.server_threads < 0 || o.server_threads > 256)
    throw std::invalid_argument("--server-threads: expected 0 (auto) or 1..256, got " + std::to_string(o.server_threads));
  const bool net_g = o.gpn != "oracle", net_p = o.ppn != "constant";
  oracle_ = std::make_unique<nets::OracleEvaluator>(oracleConfig(cfg));
  const bool serve = o.server == "on" || (o.server == "auto" && (net_g || net_p));
  const std::vector<std::string> devices = resolveDevices(o);
  if (devices.size() > 1 && !serve)
    throw std::invalid_argument("--devices: several devices need the batching server (--server on)");
  // With networks every server thread drives its own replica (a TorchEvaluator is not shared
  // between threads), server_threads of them per device; without a server there is one. The
  // stateless oracle is shared.
  // Auto (0): two a device where the networks run on CUDA devices (each replica on its own
  // stream, nets.own_stream: their passes overlap on the device), else one. Session 27 on two
  // H100 machines, 16 tree threads: 11.9x and 11.3x the 1-thread speed against 8.3x and 10.3x
  // with one on the first; 9.0x and 10.6x against 9.6x and 10.1x on the second. The queue wait
  // halved on both (docs/benchmarks.md, "Session 27").
  const bool all_cuda = std::all_of(devices.begin(), devices.end(), [](const std::string& d) { return d != "cpu"; });
  const int per_device = o.server_threads > 0 ? o.server_threads : (net_g || net_p) && all_cuda ? 2 : 1;
  const int threads = serve ? per_device * static_cast<int>(devices.size()) : 1;
  const int replicas = (net_g || net_p) ? threads : 0;
  std::shared_ptr<nets::Network> g, p;
  nets::TorchEvalConfig tc = torchEvalConfig(cfg);
  if (net_g || net_p) {
    tc.precision = o.precision;
    tc.eta = cfg.search.eta;
    if (net_g) g = std::make_shared<nets::Network>(nets::Network::load(o.gpn));
    if (net_p) p = std::make_shared<nets::Network>(nets::Network::load(o.ppn));
  } else {
    for (const std::string& d : devices)
      if (d != "cpu")
        throw std::invalid_argument("--device " + d +
                                    ": the stand-in evaluators run on the CPU (give --gpn/--ppn checkpoints)");
  }
  for (int r = 0; r < std::max(1, replicas); ++r) {
    nets::Evaluator* grasps = oracle_.get();
    nets::Evaluator* pushes = oracle_.get();
    if (replicas > 0) {
      // Each replica holds its own copy of the weights on the device (loaded again).
      auto gr = g && r > 0 ? std::make_shared<nets::Network>(nets::Network::load(o.gpn)) : g;
      auto pr = p && r > 0 ? std::make_shared<nets::Network>(nets::Network::load(o.ppn)) : p;
      // Server thread r drives replica r, on device r mod D: each device gets server_threads
      // replicas, taken in turn.
      tc.device = devices[r % devices.size()];
      replica_devices_.push_back(tc.device);
      torch_.push_back(std::make_unique<nets::TorchEvaluator>(gr, pr, tc));
      nets::TorchEvaluator& t = *torch_.back();
      if (tc.device != "cpu") {
        // cudnn's benchmark mode tunes each new pass shape once; do it before anything is timed.
        const auto t0 = std::chrono::steady_clock::now();
        t.warmup(serve ? cfg.server.max_batch : 1);
        spdlog::info("{}: passes tuned in {:.1f} s", t.name(),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      if (net_g) grasps = &t;
      if (net_p) pushes = &t;
    }
    split_.push_back(std::make_unique<nets::SplitEvaluator>(*grasps, *pushes));
  }
  if (serve) {
    std::vector<nets::Evaluator*> backends;
    for (int i = 0; i < threads; ++i) backends.push_back(split_[std::min<size_t>(i, split_.size() - 1)].get());
    server_ = std::make_unique<nets::BatchingServer>(backends, cfg.server);
    gpn_ = ppn_ = server_.get();
    if (net_g != net_p) {
      stand_in_ = std::make_unique<nets::DirectEvaluator>(*oracle_);
      (net_g ? ppn_ : gpn_) = stand_in_.get();
    }
  } else {
    direct_ = std::make_unique<nets::DirectEvaluator>(*split_.front());
    gpn_ = ppn_ = direct_.get();
  }
}

std::string EvalStack::describe() const {
  return gpn_ == ppn_ ? gpn_->name() : "grasps: " + gpn_->name() + "; pushes: " + ppn_->name();
}

std::string shippedModel(const std::string& file, const std::string& stand_ins) {
  const char* env = std::getenv("MORETREE_MODELS");
  const std::string dir = env && *env ? env : MORE_MODELS_DIR;
  const std::string path = dir + "/" + file;
  if (!std::filesystem::is_regular_file(path))
    throw std::invalid_argument("shipped checkpoint " + path + ": no such file (set MORETREE_MODELS to the folder "
                                "holding it, or give " + stand_ins + ")");
  return path;
}

void addEvalOptions(cxxopts::Options& opts, const std::string& gpn_default, const std::string& ppn_default) {
  opts.add_options("evaluation")
      ("gpn", "grasp evaluator: 'oracle' (geometric stand-in), 'shipped' (the project's trained GPN, "
       "data/models/" + std::string(kShippedGpn) + ") or a GPN checkpoint",
       cxxopts::value<std::string>()->default_value(gpn_default))
      ("ppn", "push evaluator: 'constant' (stand-in prior), 'shipped' (the project's trained PPN, "
       "data/models/" + std::string(kShippedPpn) + ") or a PPN checkpoint",
       cxxopts::value<std::string>()->default_value(ppn_default))
      ("device", "cpu | cuda | cuda:N (networks)", cxxopts::value<std::string>()->default_value("cpu"))
      ("devices", "several devices for the networks, one replica and server thread each (times "
       "--server-threads), sharing one queue: e.g. cuda:0,cuda:1, or all (every visible GPU, else the "
       "CPU); overrides --device", cxxopts::value<std::vector<std::string>>())
      ("precision", "fp32 | fp16 | bf16 (networks on CUDA)",
       cxxopts::value<std::string>()->default_value("fp32"))
      ("server", "batching server: on | off | auto (on with a network)",
       cxxopts::value<std::string>()->default_value("auto"))
      ("server-threads", "server threads per device (with networks each drives its own replica on the device); "
       "0: 2 where the networks run on CUDA, else 1",
       cxxopts::value<int>()->default_value("0"));
}

EvalOptions evalOptions(const cxxopts::ParseResult& a) {
  EvalOptions o;
  o.gpn = a["gpn"].as<std::string>();
  o.ppn = a["ppn"].as<std::string>();
  if (o.gpn == "shipped") o.gpn = shippedModel(kShippedGpn);
  if (o.ppn == "shipped") o.ppn = shippedModel(kShippedPpn, "--ppn constant / --ppn FILE");
  o.device = a["device"].as<std::string>();
  o.precision = a["precision"].as<std::string>();
  o.server = a["server"].as<std::string>();
  o.server_threads = a["server-threads"].as<int>();
  if (a.count("devices")) o.devices = a["devices"].as<std::vector<std::string>>();
  return o;
}

}  // namespace experiments
