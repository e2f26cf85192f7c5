// A pool of identical worlds, built once and lent to threads.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <vector>

#include "sim/world.h"

namespace sim {

class SimPool {
 public:
  /// Builds `size` worlds with the same configuration.
  SimPool(int size, const SimConfig& config);

  /// A world on loan; it goes back to the pool when the lease is destroyed.
  class Lease {
   public:
    Lease(SimPool* pool, World* world) : pool_(pool), world_(world) {}
    Lease(Lease&& o) noexcept : pool_(o.pool_), world_(o.world_) { o.world_ = nullptr; }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() {
      if (world_) pool_->release(world_);
    }
    World& operator*() const { return *world_; }
    World* operator->() const { return world_; }

   private:
    SimPool* pool_;
    World* world_;
  };

  /// Borrows a free world, waiting until one is returned if all are out.
  Lease acquire();
  /// The i-th world, for callers that pin one world per thread.
  World& world(int i) { return *worlds_.at(i); }
  int size() const { return static_cast<int>(worlds_.size()); }

 private:
  void release(World* w);
  std::vector<std::unique_ptr<World>> worlds_;
  std::vector<World*> free_;
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace sim
