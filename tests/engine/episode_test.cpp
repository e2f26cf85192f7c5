#include "engine/episode.h"

#include <gtest/gtest.h>

#include <vector>

#include "robot/sim_executor.h"
#include "tests/sim/test_scenes.h"

namespace engine {
namespace {

using sim::ShapeType;
using sim::testing::object;

// Plays a fixed list of grasps, one a decision, and records the states it was shown.
class ScriptedPlanner : public Planner {
 public:
  explicit ScriptedPlanner(std::vector<sim::Grasp> grasps) : grasps_(std::move(grasps)) {}
  Plan plan(const robot::Observed& obs) override {
    seen.push_back(obs.state);
    Plan p;
    if (next_ >= grasps_.size()) {
      p.stuck = true;
      return p;
    }
    p.action.kind = robot::Action::Kind::Grasp;
    p.action.grasp = grasps_[next_++];
    return p;
  }
  std::string name() const override { return "scripted"; }
  std::vector<sim::State> seen;

 private:
  std::vector<sim::Grasp> grasps_;
  size_t next_ = 0;
};

// The target at (0.5, 0), a neighbour at (0.5, 0.07).
std::shared_ptr<const sim::Scene> twoCubes() {
  return sim::testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Cube, 0.5, 0.07)});
}

const sim::Grasp kNeighbour{0.5, 0.07, 0.0}, kTarget{0.5, 0.0, 0.0}, kBeside{0.5, -0.06, 0.0},
    kOntoNeighbour{0.5, 0.0, M_PI / 2};

// As in the paper's metrics: a failed grasp is one more action, and the next decision sees the
// scene it left (the lifted neighbour set down outside the workspace).
TEST(Episode, AFailedGraspIsFollowedByTheNextDecision) {
  robot::SimExecutor exec(twoCubes(), sim::SimConfig{});
  ScriptedPlanner planner({kNeighbour, kTarget});
  const EpisodeResult ep = runEpisode(planner, exec, {16, true});
  EXPECT_TRUE(ep.success);
  EXPECT_EQ(ep.end, "retrieved");
  EXPECT_EQ(ep.actions, 2);
  EXPECT_EQ(ep.grasps, 2);
  ASSERT_EQ(ep.steps.size(), 2u);
  EXPECT_EQ(ep.steps[0].outcome.grasp.outcome, sim::GraspOutcome::WrongObject);
  EXPECT_FALSE(ep.steps[0].outcome.target_lost);
  ASSERT_EQ(planner.seen.size(), 2u);
  EXPECT_GT(planner.seen[1].pose(1).x, sim::Workspace{}.x_max);
  EXPECT_NEAR(planner.seen[1].pose(0).x, 0.5, 1e-3);
}

TEST(Episode, WithoutRetriesAFailedGraspEndsIt) {
  robot::SimExecutor exec(twoCubes(), sim::SimConfig{});
  ScriptedPlanner planner({kNeighbour, kTarget});
  const EpisodeResult ep = runEpisode(planner, exec, {16, false});
  EXPECT_FALSE(ep.success);
  EXPECT_EQ(ep.end, "grasp-failed");
  EXPECT_EQ(ep.actions, 1);
}

// A grasp that moved nothing would be planned again from the same state: the episode ends.
TEST(Episode, AFailedGraspThatMovedNothingEndsIt) {
  for (const sim::Grasp& g : {kOntoNeighbour, kBeside}) {
    robot::SimExecutor exec(twoCubes(), sim::SimConfig{});
    ScriptedPlanner planner({g, kTarget});
    const EpisodeResult ep = runEpisode(planner, exec, {16, true});
    EXPECT_FALSE(ep.success);
    EXPECT_EQ(ep.end, "grasp-failed");
    EXPECT_EQ(ep.actions, 1);
    EXPECT_TRUE(ep.steps[0].outcome.unchanged);
  }
}

// The action cap counts failed grasps.
TEST(Episode, FailedGraspsCountTowardsTheActionCap) {
  robot::SimExecutor exec(sim::testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Cube, 0.5, 0.07),
                                               object(ShapeType::Cube, 0.36, 0.0)}),
                          sim::SimConfig{});
  ScriptedPlanner planner({kNeighbour, {0.36, 0.0, 0.0}, kTarget});
  const EpisodeResult ep = runEpisode(planner, exec, {2, true});
  EXPECT_FALSE(ep.success);
  EXPECT_EQ(ep.end, "action-cap");
  EXPECT_EQ(ep.grasps, 2);
}

}  // namespace
}  // namespace engine
