#include "nets/batching_server.h"

#include <algorithm>
#include <stdexcept>

namespace nets {

BatchingServer::BatchingServer(std::vector<Evaluator*> backends, const ServerConfig& cfg)
    : cfg_(cfg), backends_(std::move(backends)) {
  if (backends_.empty()) throw std::invalid_argument("batching server: no backend");
  if (cfg_.max_batch < 1 || cfg_.max_batch > 4096)
    throw std::invalid_argument("batching server: max_batch must be in [1, 4096]");
  if (cfg_.max_wait_ms < 0 || cfg_.max_wait_ms > 1000)
    throw std::invalid_argument("batching server: max_wait_ms must be in [0, 1000]");
  stats_.backend_batches.assign(backends_.size(), 0);
  for (size_t i = 0; i < backends_.size(); ++i) threads_.emplace_back([this, i] { serve(i); });
}

BatchingServer::~BatchingServer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : threads_) t.join();
}

std::string BatchingServer::name() const {
  return backends_.front()->name() + " (batched x" + std::to_string(backends_.size()) +
         ", max " + std::to_string(cfg_.max_batch) + ")";
}

bool BatchingServer::rendersStates() const {
  for (Evaluator* b : backends_)
    if (!b->rendersStates()) return false;
  return true;
}

std::future<GraspResult> BatchingServer::submitGrasp(GraspQuery q) {
  // The query's own share of the work, here on the caller's thread (Evaluator::prepareGrasp).
  // Made for the first backend; another kind of backend works from the observation.
  backends_.front()->prepareGrasp(q);
  GraspJob job{std::move(q), {}, Clock::now()};
  std::future<GraspResult> f = job.p.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) throw std::runtime_error("batching server: stopped");
    grasps_.push_back(std::move(job));
  }
  cv_.notify_one();
  return f;
}

std::future<std::vector<float>> BatchingServer::submitPushes(PushQuery q) {
  PushJob job{std::move(q), {}, Clock::now()};
  std::future<std::vector<float>> f = job.p.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) throw std::runtime_error("batching server: stopped");
    pushes_.push_back(std::move(job));
  }
  cv_.notify_one();
  return f;
}

void BatchingServer::serve(size_t index) {
  Evaluator* backend = backends_[index];
  const auto max_wait = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double, std::milli>(cfg_.max_wait_ms));
  const size_t max_batch = static_cast<size_t>(cfg_.max_batch);
  for (;;) {
    std::vector<GraspJob> gj;
    std::vector<PushJob> pj;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || !grasps_.empty() || !pushes_.empty(); });
      if (grasps_.empty() && pushes_.empty()) return;  // stopping, nothing left
      // Serve the queue whose oldest query waited longest; wait for a full batch until its
      // deadline.
      const bool grasp_first =
          !grasps_.empty() && (pushes_.empty() || grasps_.front().t <= pushes_.front().t);
      const Clock::time_point deadline =
          (grasp_first ? grasps_.front().t : pushes_.front().t) + max_wait;
      cv_.wait_until(lock, deadline, [&] {
        return stop_ || (grasp_first ? grasps_.size() : pushes_.size()) >= max_batch;
      });
      if (grasp_first) {
        while (!grasps_.empty() && gj.size() < max_batch) {
          gj.push_back(std::move(grasps_.front()));
          grasps_.pop_front();
        }
      } else {
        while (!pushes_.empty() && pj.size() < max_batch) {
          pj.push_back(std::move(pushes_.front()));
          pushes_.pop_front();
        }
      }
      if (gj.empty() && pj.empty()) continue;  // another server thread took them
    }
    const Clock::time_point start = Clock::now();
    double waited = 0;
    uint64_t pushes = 0;
    std::vector<GraspResult> grs;
    std::vector<std::vector<float>> prs;
    std::exception_ptr error;
    try {
      if (!gj.empty()) {
        std::vector<GraspQuery> qs;
        for (GraspJob& j : gj) {
          waited += std::chrono::duration<double>(start - j.t).count();
          qs.push_back(std::move(j.q));
        }
        grs = backend->evaluateGrasps(qs);
        if (grs.size() != gj.size()) throw std::runtime_error("batching server: backend returned a wrong count");
      } else {
        std::vector<PushQuery> qs;
        for (PushJob& j : pj) {
          waited += std::chrono::duration<double>(start - j.t).count();
          pushes += j.q.pushes.size();
          qs.push_back(std::move(j.q));
        }
        prs = backend->evaluatePushes(qs);
        if (prs.size() != pj.size()) throw std::runtime_error("batching server: backend returned a wrong count");
      }
    } catch (...) {
      error = std::current_exception();
    }
    const double forward = std::chrono::duration<double>(Clock::now() - start).count();
    {
      // The statistics first, so that a caller holding its result sees its batch counted.
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.batches;
      ++stats_.backend_batches[index];
      stats_.grasp_states += gj.size();
      stats_.push_states += pj.size();
      stats_.pushes += pushes;
      stats_.max_batch_seen = std::max<uint64_t>(stats_.max_batch_seen, gj.size() + pj.size());
      stats_.queue_wait_s += waited;
      stats_.forward_s += forward;
    }
    // Every caller of a failed batch gets the error; the server keeps serving.
    for (size_t i = 0; i < gj.size(); ++i)
      error ? gj[i].p.set_exception(error) : gj[i].p.set_value(std::move(grs[i]));
    for (size_t i = 0; i < pj.size(); ++i)
      error ? pj[i].p.set_exception(error) : pj[i].p.set_value(std::move(prs[i]));
  }
}

std::vector<GraspResult> BatchingServer::evaluateGrasps(const std::vector<GraspQuery>& batch) {
  std::vector<std::future<GraspResult>> fs;
  for (const GraspQuery& q : batch) fs.push_back(submitGrasp(q));
  std::vector<GraspResult> out;
  for (auto& f : fs) out.push_back(f.get());
  return out;
}

std::vector<std::vector<float>> BatchingServer::evaluatePushes(
    const std::vector<PushQuery>& batch) {
  std::vector<std::future<std::vector<float>>> fs;
  for (const PushQuery& q : batch) fs.push_back(submitPushes(q));
  std::vector<std::vector<float>> out;
  for (auto& f : fs) out.push_back(f.get());
  return out;
}

ServerStats BatchingServer::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void BatchingServer::resetStats() {
  std::lock_guard<std::mutex> lock(mutex_);
  stats_ = {};
  stats_.backend_batches.assign(backends_.size(), 0);
}

}  // namespace nets
