#include "engine/recording.h"

#include <gtest/gtest.h>

#include "nets/grasp_oracle.h"
#include "robot/sim_executor.h"
#include "tests/sim/test_scenes.h"

namespace engine {
namespace {

using sim::ShapeType;
using sim::testing::object;

TEST(Recording, EveryTriedEdgeOfTheTreeIsRecordedWithItsLabel) {
  SearchConfig c;
  c.method = "mcts";
  c.budget = 30;
  c.early_stop = false;
  sim::SimPool pool(1, sim::SimConfig{});
  sim::Renderer renderer;
  nets::OracleEvaluator oracle;
  nets::DirectEvaluator direct(oracle);
  TransitionCache transitions;
  GraspCache grasps;
  SearchContext ctx{&pool, &renderer, &direct, &direct, &transitions, &grasps};
  robot::SimExecutor exec(
      sim::testing::scene({object(ShapeType::Cube, 0.50, 0.0), object(ShapeType::Cube, 0.454, 0.0),
                           object(ShapeType::Cube, 0.546, 0.0), object(ShapeType::Cube, 0.50, 0.046)}),
      sim::SimConfig{});
  const robot::Observed o = exec.observe();
  TreeSearch search(c, ctx);
  search.run(o.state, std::make_shared<const sim::Observation>(o.image),
             oracle.evaluate(o.image, false), 1);
  const auto recs = recordTree(search.tree(), search.rules(), renderer, 3, 0);
  ASSERT_FALSE(recs.empty());
  int searched = 0, root_visits = 0;
  for (const nets::PushRecord& r : recs) {
    EXPECT_EQ(r.scene, 3);
    EXPECT_EQ(r.mask.size(), 224u * 224u);
    if (r.kind == nets::PushRecord::Searched) {
      ++searched;
      EXPECT_GE(r.visits, 1);
      EXPECT_GE(r.q_max, r.q);
      EXPECT_LE(r.q_max, 1.2f + 1e-6f);
      if (r.depth == 0) root_visits += r.visits;
    }
    if (r.depth == 0) {
      EXPECT_EQ(r.state_hash, o.state.hash());
    }
  }
  EXPECT_GT(searched, 0);
  EXPECT_EQ(root_visits, 30);  // every rollout passed through one root edge
}

}  // namespace
}  // namespace engine
