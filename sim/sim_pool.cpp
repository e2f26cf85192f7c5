#include "sim/sim_pool.h"

#include <stdexcept>

namespace sim {

SimPool::SimPool(int size, const SimConfig& config) {
  if (size < 1) throw std::invalid_argument("SimPool: size must be at least 1");
  for (int i = 0; i < size; ++i) {
    worlds_.push_back(std::make_unique<World>(config));
    free_.push_back(worlds_.back().get());
  }
}

SimPool::Lease SimPool::acquire() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !free_.empty(); });
  World* w = free_.back();
  free_.pop_back();
  return Lease(this, w);
}

void SimPool::release(World* w) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(w);
  }
  cv_.notify_one();
}

}  // namespace sim
