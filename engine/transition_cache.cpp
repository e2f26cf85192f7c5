#include "engine/transition_cache.h"

#include <cstring>

namespace engine {
namespace {

uint64_t bits(double d) {
  uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

}  // namespace

bool TransitionCache::Key::operator==(const Key& o) const {
  return push.x0 == o.push.x0 && push.y0 == o.push.y0 && push.x1 == o.push.x1 &&
         push.y1 == o.push.y1 && state == o.state;
}

size_t TransitionCache::KeyHash::operator()(const Key& k) const {
  uint64_t h = k.state.hash();
  for (double d : {k.push.x0, k.push.y0, k.push.x1, k.push.y1}) {
    h ^= bits(d) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  }
  return static_cast<size_t>(h);
}

TransitionCache::TransitionCache(size_t shards) : shards_(shards == 0 ? 1 : shards) {}

std::shared_ptr<const Transition> TransitionCache::get(const sim::State& from,
                                                       const sim::Push& push,
                                                       sim::World& world,
                                                       const std::atomic<bool>* cancel) {
  const Key key{from, push};
  Shard& shard = shards_[KeyHash()(key) % shards_.size()];
  for (;;) {
    std::unique_lock<std::mutex> lock(shard.mutex);
    auto it = shard.map.find(key);
    if (it != shard.map.end()) {
      ++shard.hits;
      const Entry e = it->second;
      lock.unlock();  // another thread may still be simulating it
      std::shared_ptr<const Transition> t = e.get();
      if (t) return t;
      if (cancel && cancel->load(std::memory_order_relaxed)) return nullptr;
      continue;  // that simulation was cut short (and its entry removed): run it here
    }
    ++shard.misses;
    std::promise<std::shared_ptr<const Transition>> promise;
    shard.map.emplace(key, promise.get_future().share());
    lock.unlock();
    try {
      auto t = std::make_shared<Transition>();
      t->report = world.push(from, push, cancel);
      if (t->report.cancelled) {
        lock.lock();
        shard.map.erase(key);
        lock.unlock();
        promise.set_value(nullptr);
        return nullptr;
      }
      t->next = world.state();
      promise.set_value(t);
      return t;
    } catch (...) {
      promise.set_exception(std::current_exception());
      throw;
    }
  }
}

template <typename F>
size_t TransitionCache::sum(F count) const {
  size_t n = 0;
  for (const Shard& s : shards_) {
    std::lock_guard<std::mutex> lock(s.mutex);
    n += count(s);
  }
  return n;
}

size_t TransitionCache::hits() const { return sum([](const Shard& s) { return s.hits; }); }
size_t TransitionCache::misses() const { return sum([](const Shard& s) { return s.misses; }); }
size_t TransitionCache::size() const { return sum([](const Shard& s) { return s.map.size(); }); }

void TransitionCache::clear() {
  for (Shard& s : shards_) {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.map.clear();
    s.hits = s.misses = 0;
  }
}

}  // namespace engine
