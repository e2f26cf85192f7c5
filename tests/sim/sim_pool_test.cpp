#include "sim/sim_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>

#include "sim/random_push.h"
#include "tests/test_paths.h"

namespace sim {
namespace {

TEST(SimPool, ThreadsGetDistinctWorldsAndAgreeBitForBit) {
  SimPool pool(3, SimConfig{});
  auto scene = std::make_shared<const Scene>(loadScene(testing_paths::sourceDir() + "/data/cases/case001.txt"));
  State start;
  std::vector<Push> pushes;
  {
    SimPool::Lease w = pool.acquire();
    start = w->load(scene);
    std::mt19937_64 rng(11);
    for (int k = 0; k < 6; ++k) pushes.push_back(*randomValidPush(*w, rng));
  }
  std::vector<State> expected;
  {
    World ref;
    for (const Push& p : pushes) {
      ref.push(start, p);
      expected.push_back(ref.state());
    }
  }
  std::atomic<int> in_use{0}, max_in_use{0}, mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 6; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 6; ++k) {
        SimPool::Lease w = pool.acquire();
        const int n = ++in_use;
        int m = max_in_use.load();
        while (n > m && !max_in_use.compare_exchange_weak(m, n)) {}
        const size_t i = (t + k) % pushes.size();
        w->push(start, pushes[i]);
        if (w->state() != expected[i]) ++mismatches;
        --in_use;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_LE(max_in_use.load(), 3);
}

}  // namespace
}  // namespace sim
