// Simulated transitions keyed by (state, push), so that no push is simulated twice from the
// same state, by any thread.
#pragma once

#include <atomic>
#include <cstddef>
#include <future>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "sim/world.h"

namespace engine {

/// The outcome of one push from one state.
struct Transition {
  sim::State next;
  sim::PushReport report;
};

/// Thread-safe. Concurrent requests for the same (state, push) simulate it once; the others
/// wait for that result.
class TransitionCache {
 public:
  explicit TransitionCache(size_t shards = 64);

  /// The transition of `push` from `from`; on a miss it is simulated in `world` (which is left
  /// in the resulting state). A set `cancel` cuts that simulation short: then nothing is
  /// cached and the result is null. (A caller waiting on a push that another caller's flag cut
  /// short simulates it itself.)
  std::shared_ptr<const Transition> get(const sim::State& from, const sim::Push& push,
                                        sim::World& world,
                                        const std::atomic<bool>* cancel = nullptr);

  size_t hits() const;
  size_t misses() const;
  size_t size() const;
  void clear();

 private:
  struct Key {
    sim::State state;
    sim::Push push;
    bool operator==(const Key& o) const;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  using Entry = std::shared_future<std::shared_ptr<const Transition>>;
  struct Shard {
    mutable std::mutex mutex;
    std::unordered_map<Key, Entry, KeyHash> map;
    size_t hits = 0, misses = 0;
  };
  /// Sum of count(shard) over the shards, each read under its lock.
  template <typename F>
  size_t sum(F count) const;

  std::vector<Shard> shards_;
};

}  // namespace engine
