#include "nets/batching_server.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace nets {
namespace {

// A backend whose answers identify the query: value = the observation's first height.
class EchoBackend : public Evaluator {
 public:
  std::vector<GraspResult> evaluateGrasps(const std::vector<GraspQuery>& b) override {
    ++calls;
    max_seen = std::max<int>(max_seen, b.size());
    std::vector<GraspResult> out;
    for (const GraspQuery& q : b) {
      GraspResult r;
      r.value = q.obs->height[0];
      r.row = static_cast<int>(q.obs->height[1]);
      out.push_back(r);
    }
    return out;
  }
  std::vector<std::vector<float>> evaluatePushes(const std::vector<PushQuery>& b) override {
    ++calls;
    std::vector<std::vector<float>> out;
    for (const PushQuery& q : b) {
      std::vector<float> v;
      for (const PushPoint& p : q.pushes) v.push_back(q.obs->height[0] + p.row);
      out.push_back(v);
    }
    return out;
  }
  std::string name() const override { return "echo"; }
  std::atomic<int> calls{0};
  std::atomic<int> max_seen{0};
};

std::shared_ptr<const sim::Observation> obsWith(float a, float b) {
  auto o = std::make_shared<sim::Observation>();
  o->size = 1;
  o->height = {a, b};
  return o;
}

TEST(BatchingServer, EachOfEightCallersGetsItsOwnResult) {
  EchoBackend backend;
  BatchingServer server({&backend}, {8, 20.0});
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0};
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        const float id = t * 1000.0f + i;
        // The unbatched answer, computed directly, must equal the batched one.
        const GraspResult direct = backend.evaluateGrasps({{obsWith(id, t), false}}).front();
        const GraspResult r = server.submitGrasp({obsWith(id, t), false}).get();
        if (r.value != direct.value || r.row != direct.row) ++wrong;
        const std::vector<float> v =
            server.submitPushes({obsWith(id, 0), {{1, 0, 0.0}, {2, 0, 0.0}}}).get();
        if (v.size() != 2 || v[0] != id + 1 || v[1] != id + 2) ++wrong;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(wrong.load(), 0);
  const ServerStats s = server.stats();
  EXPECT_EQ(s.grasp_states, 400u);
  EXPECT_EQ(s.push_states, 400u);
  EXPECT_EQ(s.pushes, 800u);
  EXPECT_GT(s.meanBatch(), 1.0);  // 8 callers at once are gathered
  EXPECT_LE(s.max_batch_seen, 8u);
}

TEST(BatchingServer, AFullBatchGoesWithoutWaitingForTheDeadline) {
  EchoBackend backend;
  BatchingServer server({&backend}, {4, 1000.0});  // a 1 s deadline
  std::vector<std::future<GraspResult>> fs;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 4; ++i) fs.push_back(server.submitGrasp({obsWith(float(i), 0), false}));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(fs[i].get().value, float(i));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
  EXPECT_EQ(server.stats().batches, 1u);
}

TEST(BatchingServer, BackendErrorsReachTheCallers) {
  class Failing : public EchoBackend {
    std::vector<GraspResult> evaluateGrasps(const std::vector<GraspQuery>&) override {
      throw std::runtime_error("device lost");
    }
  } backend;
  BatchingServer server({&backend}, {4, 0.5});
  auto f = server.submitGrasp({obsWith(1, 0), false});
  EXPECT_THROW(f.get(), std::runtime_error);
  // The server still serves.
  EXPECT_EQ(server.submitPushes({obsWith(1, 0), {{1, 0, 0}}}).get().front(), 2.0f);
}

TEST(BatchingServer, RejectsBadConfigurations) {
  EchoBackend backend;
  EXPECT_THROW(BatchingServer({}, {}), std::invalid_argument);
  EXPECT_THROW(BatchingServer({&backend}, {0, 1.0}), std::invalid_argument);
  EXPECT_THROW(BatchingServer({&backend}, {4, -1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace nets
