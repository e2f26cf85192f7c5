#include "engine/transition_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "engine/push_sampler.h"
#include "sim/renderer.h"
#include "sim/sim_pool.h"
#include "tests/test_paths.h"

namespace engine {
namespace {

TEST(TransitionCache, SimulatesEachPushOnceAndGivesTheSameResult) {
  sim::World w;
  const sim::State s = w.load(std::make_shared<const sim::Scene>(
      sim::loadScene(testing_paths::sourceDir() + "/data/cases/case002.txt")));
  const auto candidates = samplePushes(sim::Renderer().render(s), sim::Workspace{}, 1);
  ASSERT_GE(candidates.size(), 3u);
  TransitionCache cache;
  const auto a = cache.get(s, candidates[0].push, w);
  EXPECT_EQ(w.state(), a->next);  // the world is left in the resulting state
  const auto b = cache.get(s, candidates[0].push, w);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(cache.hits(), 1u);
  EXPECT_EQ(cache.misses(), 1u);
  // A different push, or the same push from another state, is another entry.
  cache.get(s, candidates[1].push, w);
  cache.get(a->next, candidates[0].push, w);
  EXPECT_EQ(cache.size(), 3u);
  // The cached result is what a fresh world computes.
  sim::World fresh;
  fresh.push(s, candidates[0].push);
  EXPECT_EQ(fresh.state(), a->next);
  cache.clear();
  EXPECT_EQ(cache.size(), 0u);
}

// Case 003 loaded through one of the pool's worlds, with push candidates of its state.
void loadCase003(sim::SimPool& pool, sim::State& s, std::vector<PushCandidate>& candidates) {
  auto lease = pool.acquire();
  s = lease->load(std::make_shared<const sim::Scene>(
      sim::loadScene(testing_paths::sourceDir() + "/data/cases/case003.txt")));
  candidates = samplePushes(sim::Renderer().render(s), sim::Workspace{}, 2);
}

TEST(TransitionCache, ConcurrentRequestsSimulateOnce) {
  sim::SimPool pool(4, sim::SimConfig{});
  sim::State s;
  std::vector<PushCandidate> candidates;
  loadCase003(pool, s, candidates);
  ASSERT_GE(candidates.size(), 2u);
  TransitionCache cache(4);
  std::vector<std::shared_ptr<const Transition>> results(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      auto lease = pool.acquire();
      results[t] = cache.get(s, candidates[t % 2].push, *lease);
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(cache.misses(), 2u);
  EXPECT_EQ(cache.hits(), 6u);
  for (int t = 2; t < 8; ++t) EXPECT_EQ(results[t].get(), results[t % 2].get());
}

TEST(TransitionCache, ACancelledPushIsNotCachedAndAWaiterSimulatesItItself) {
  sim::SimPool pool(2, sim::SimConfig{});
  sim::State s;
  std::vector<PushCandidate> candidates;
  loadCase003(pool, s, candidates);
  ASSERT_GE(candidates.size(), 1u);
  const sim::Push push = candidates[0].push;
  sim::World fresh;
  fresh.push(s, push);
  const sim::State expected = fresh.state();

  // A flag already set: the world reports the push cancelled, the cache keeps nothing, and
  // the world's next push is exact again.
  std::atomic<bool> cancel{true};
  {
    auto lease = pool.acquire();
    EXPECT_TRUE(lease->push(s, push, &cancel).cancelled);
    TransitionCache cache;
    EXPECT_EQ(cache.get(s, push, *lease, &cancel), nullptr);
    EXPECT_EQ(cache.size(), 0u);
    const auto t = cache.get(s, push, *lease);
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->next, expected);
  }

  // Cut short while another caller (without a flag) waits on it: the waiter gets the exact
  // result all the same.
  cancel = false;
  TransitionCache cache;
  std::shared_ptr<const Transition> first, second;
  std::thread a([&] {
    auto lease = pool.acquire();
    first = cache.get(s, push, *lease, &cancel);
  });
  while (cache.size() == 0) std::this_thread::yield();
  std::thread b([&] {
    auto lease = pool.acquire();
    second = cache.get(s, push, *lease);
  });
  cancel = true;
  a.join();
  b.join();
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(second->next, expected);
  if (first) {
    EXPECT_EQ(first->next, expected);  // it may have finished before the flag
  }
}

}  // namespace
}  // namespace engine
