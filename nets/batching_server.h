// The batching inference server: any number of caller threads submit single queries and get
// futures; one server thread per device gathers up to max_batch queries (or waits until
// max_wait after the first), runs them as one batch through its backend, and hands each
// caller its own result.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "nets/evaluator.h"

namespace nets {

struct ServerConfig {
  int max_batch = 64;       ///< states per forward pass, [1, 4096]
  /// How long a batch waits for more after its first query, [0, 1000]. Default 0: a batch
  /// takes what has queued while the last one ran (session 26 on an H100, 16 tree threads:
  /// 8-15% faster a case than 1 ms, since a batch of 5 states costs the GPN nearly 5 of 1).
  double max_wait_ms = 0.0;
};

struct ServerStats {
  uint64_t batches = 0;         ///< backend calls
  uint64_t grasp_states = 0;    ///< grasp queries answered
  uint64_t push_states = 0;     ///< push queries answered
  uint64_t pushes = 0;          ///< pushes valued within them
  uint64_t max_batch_seen = 0;
  double queue_wait_s = 0;      ///< summed over queries: submit to the start of their batch
  double forward_s = 0;         ///< summed over batches: time inside the backend
  std::vector<uint64_t> backend_batches;  ///< batches run by each backend (server thread)
  double meanBatch() const {
    return batches ? static_cast<double>(grasp_states + push_states) / batches : 0.0;
  }
  double meanWaitMs() const {
    const uint64_t n = grasp_states + push_states;
    return n ? 1e3 * queue_wait_s / n : 0.0;
  }
};

class BatchingServer : public AsyncEvaluator, public Evaluator {
 public:
  /// One server thread per backend; each backend is called from its own thread only. The
  /// threads share one queue: whichever is free takes the next batch, so backends on several
  /// devices share the load by how fast each turns its batches around.
  BatchingServer(std::vector<Evaluator*> backends, const ServerConfig& cfg);
  ~BatchingServer() override;
  BatchingServer(const BatchingServer&) = delete;
  BatchingServer& operator=(const BatchingServer&) = delete;

  std::future<GraspResult> submitGrasp(GraspQuery q) override;
  std::future<std::vector<float>> submitPushes(PushQuery q) override;

  /// Synchronous batches: every query is submitted, then all are awaited.
  std::vector<GraspResult> evaluateGrasps(const std::vector<GraspQuery>& batch) override;
  std::vector<std::vector<float>> evaluatePushes(const std::vector<PushQuery>& batch) override;
  std::string name() const override;
  /// Every backend renders states (GraspQuery::state).
  bool rendersStates() const override;

  ServerStats stats() const;
  void resetStats();
  const ServerConfig& config() const { return cfg_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct GraspJob {
    GraspQuery q;
    std::promise<GraspResult> p;
    Clock::time_point t;
  };
  struct PushJob {
    PushQuery q;
    std::promise<std::vector<float>> p;
    Clock::time_point t;
  };
  void serve(size_t backend);

  ServerConfig cfg_;
  std::vector<Evaluator*> backends_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<GraspJob> grasps_;
  std::deque<PushJob> pushes_;
  bool stop_ = false;
  ServerStats stats_;
  std::vector<std::thread> threads_;
};

}  // namespace nets
