// Builds the evaluators a run asks for: the stand-ins (geometric grasp oracle, constant push
// prior) or trained networks (GPN / PPN checkpoints), behind the batching server or answered
// directly.
#pragma once

#include <cxxopts.hpp>
#include <memory>
#include <string>
#include <vector>

#include "experiments/config.h"
#include "nets/batching_server.h"
#include "nets/grasp_oracle.h"
#include "nets/network.h"
#include "nets/torch_evaluator.h"

namespace experiments {

struct EvalOptions {
  std::string gpn = "oracle";    ///< "oracle" or a GPN checkpoint
  std::string ppn = "constant";  ///< "constant" or a PPN checkpoint
  std::string device = "cpu";    ///< cpu | cuda | cuda:N
  std::string precision = "fp32";  ///< fp32 | fp16 | bf16
  std::string server = "auto";   ///< on | off | auto (on with a network, off for the stand-ins)
  int server_threads = 0;        ///< server threads per device (0: 2 with networks on CUDA, else 1); with networks each has its own replica
  /// Devices for the networks' replicas (--devices): empty uses `device`; "all" is every
  /// visible CUDA device, or the CPU where there is none. The same device may be named twice
  /// (two logical devices, e.g. for tests on one GPU or the CPU).
  std::vector<std::string> devices;
};

/// The devices a run places its replicas on: opts.devices resolved ("all" expanded), or
/// {opts.device}. Each is cpu, cuda or cuda:N; anything else is an error naming it.
std::vector<std::string> resolveDevices(const EvalOptions& opts);

class EvalStack {
 public:
  EvalStack(const Config& cfg, const EvalOptions& opts);
  nets::AsyncEvaluator& gpn() { return *gpn_; }
  nets::AsyncEvaluator& ppn() { return *ppn_; }
  /// The server, when one is used (for its statistics), else nullptr.
  nets::BatchingServer* server() { return server_.get(); }
  /// The network replicas (none with the stand-ins), e.g. for their profiles.
  std::vector<nets::TorchEvaluator*> replicas() const {
    std::vector<nets::TorchEvaluator*> out;
    for (const auto& t : torch_) out.push_back(t.get());
    return out;
  }
  std::string describe() const;
  /// The device of each replica, in server-thread order.
  const std::vector<std::string>& replicaDevices() const { return replica_devices_; }

 private:
  std::unique_ptr<nets::OracleEvaluator> oracle_;
  std::vector<std::unique_ptr<nets::TorchEvaluator>> torch_;  // one replica per server thread
  std::vector<std::unique_ptr<nets::SplitEvaluator>> split_;
  std::unique_ptr<nets::BatchingServer> server_;
  std::unique_ptr<nets::DirectEvaluator> direct_;
  // Beside a served network, the stand-in of the other side is answered on the caller's
  // thread: it is cheap CPU work and would only queue behind the network's batches.
  std::unique_ptr<nets::DirectEvaluator> stand_in_;
  std::vector<std::string> replica_devices_;
  nets::AsyncEvaluator* gpn_ = nullptr;
  nets::AsyncEvaluator* ppn_ = nullptr;
};

/// Adds --gpn, --ppn, --device, --devices, --precision, --server and --server-threads.
/// `gpn_default` is --gpn's default: "oracle",
/// or "shipped" (solve and demo: the project's trained GPN, shippedModel(kShippedGpn));
/// `ppn_default` --ppn's: "constant", or "shipped" (solve and demo: shippedModel(kShippedPpn)).
void addEvalOptions(cxxopts::Options& opts, const std::string& gpn_default = "oracle",
                    const std::string& ppn_default = "constant");
/// The flags' values; --gpn/--ppn "shipped" become the shipped checkpoint's path.
EvalOptions evalOptions(const cxxopts::ParseResult& args);

/// The path of a checkpoint shipped with the project (data/models/`file`): under
/// $MORETREE_MODELS when set, else the source tree's data/models. A missing file is an error
/// that names the path and the stand-in flags (`stand_ins`, e.g. "--ppn constant / --ppn FILE").
std::string shippedModel(const std::string& file, const std::string& stand_ins = "--gpn oracle / --gpn FILE");

/// The shipped GPN (--gpn shipped, the default of solve and demo): session 35's fine-tune of round 1
/// on grasps at leaning targets (docs/training.md, "Session 35"). Round 0, gpn.pt, was the shipped
/// GPN before; it stays for the tests and benchmarks that name it.
inline constexpr const char* kShippedGpn = "gpn_l3.pt";
/// The shipped PPN (--ppn shipped, the default of solve and demo): session 39's PPN v6, the epoch
/// of the lowest held-out loss, trained on the first MCTS records labelled by the fixed fp16 GPN
/// (data/records/mcts_s39.txz; docs/training.md, "Session 39"). With it MORE-50 took 2.48 actions
/// on Table I's cases (the constant prior 2.52, PPN v2 2.68). ppn.pt and ppn_v2.pt stay for the
/// results that name them.
inline constexpr const char* kShippedPpn = "ppn_v6.pt";

}  // namespace experiments
