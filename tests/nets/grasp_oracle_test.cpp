#include "nets/grasp_oracle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sim/random_push.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "tests/sim/test_scenes.h"
#include "tests/test_paths.h"

namespace nets {
namespace {

using sim::ShapeType;
using sim::testing::object;

constexpr double kPi = 3.14159265358979323846;

sim::Grasp toGrasp(const GraspResult& g) {
  sim::Grasp out;
  sim::pixelToWorld(sim::Workspace{}, {g.row, g.col}, out.x, out.y);
  out.theta = 2 * kPi * g.angle / kGraspAngles;
  return out;
}

TEST(GraspOracle, AFreeCubeIsGraspableAndThePhysicsAgrees) {
  sim::World world;
  const sim::State s = world.load(sim::testing::scene({object(ShapeType::Cube, 0.5, 0.0)}));
  const sim::Observation obs = sim::Renderer().render(s);
  OracleEvaluator oracle;
  const GraspResult g = oracle.evaluate(obs, false);
  ASSERT_GT(g.value, 0.8);
  EXPECT_LE(g.value, 1.0);
  EXPECT_EQ(obs.maskAt(g.row, g.col), 1);  // truncated to the target
  EXPECT_TRUE(world.grasp(toGrasp(g)).success());
}

TEST(GraspOracle, MapHasTheShapeAndRangeAndAgreesWithTheBest) {
  sim::World world;
  const sim::State s = world.load(sim::testing::scene({object(ShapeType::Rect, 0.5, 0.0, 0.3)}));
  const sim::Observation obs = sim::Renderer().render(s);
  OracleEvaluator oracle;
  const GraspResult g = oracle.evaluate(obs, true);
  ASSERT_EQ(g.map.size(), static_cast<size_t>(kGraspAngles) * obs.size * obs.size);
  float mx = 0;
  for (size_t i = 0; i < g.map.size(); ++i) {
    ASSERT_GE(g.map[i], 0.0f);
    ASSERT_LE(g.map[i], 1.0f);
    if (g.map[i] > 0) {
      ASSERT_EQ(obs.mask[i % (obs.size * obs.size)], 1);
    }
    mx = std::max(mx, g.map[i]);
  }
  EXPECT_FLOAT_EQ(mx, g.value);
  EXPECT_FLOAT_EQ(oracle.graspValue(obs, g.row, g.col, g.angle), g.value);
  EXPECT_EQ(oracle.graspValue(obs, 0, 0, 0), 0.0f);  // off the target
}

TEST(GraspOracle, NeighboursOnThreeSidesBlockEveryGrasp) {
  sim::World world;
  const sim::State s = world.load(sim::testing::scene(
      {object(ShapeType::Cube, 0.50, 0.0), object(ShapeType::Cube, 0.454, 0.0),
       object(ShapeType::Cube, 0.546, 0.0), object(ShapeType::Cube, 0.50, 0.046)}));
  const GraspResult g = OracleEvaluator().evaluate(sim::Renderer().render(s), false);
  EXPECT_EQ(g.value, 0.0f);
}

TEST(GraspOracle, ATargetOutOfViewHasNoGrasp) {
  sim::Observation obs;
  obs.size = 8;
  obs.color.assign(8 * 8 * 3, 0);
  obs.height.assign(64, 0.0f);
  obs.mask.assign(64, 0);
  const GraspResult g = OracleEvaluator().evaluate(obs, false);
  EXPECT_EQ(g.value, 0.0f);
  EXPECT_EQ(g.angle, -1);
}

TEST(GraspOracle, PushValuesAreTheConstantPrior) {
  OracleConfig c;
  c.push_value = 0.3;
  OracleEvaluator oracle(c);
  auto obs = std::make_shared<sim::Observation>();
  const auto v = oracle.evaluatePushes({{obs, {{1, 2, 0.0}, {3, 4, 1.0}}}});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], std::vector<float>({0.3f, 0.3f}));
}

// On the committed generated cases and states after random pushes: when the oracle says
// graspable, the physics grasp at its best pose holds the target.
TEST(GraspOracle, AgreesWithThePhysicsOnGeneratedStates) {
  const auto files = sim::listCaseFiles(testing_paths::sourceDir() + "/data/cases");
  ASSERT_FALSE(files.empty());
  sim::World world;
  sim::Renderer renderer;
  OracleEvaluator oracle;
  std::mt19937_64 rng(4);
  int graspable = 0, held = 0;
  for (const std::string& f : files) {
    world.load(std::make_shared<const sim::Scene>(sim::loadScene(f, sim::Workspace{})));
    for (int k = 0; k < 4; ++k) {
      const auto push = sim::randomValidPush(world, rng);
      if (push) world.push(*push);
      const sim::State s = world.state();
      const GraspResult g = oracle.evaluate(renderer.render(s), false);
      if (g.value <= 0.8) continue;
      ++graspable;
      held += world.grasp(toGrasp(g)).success();
      world.restore(s);
    }
  }
  std::printf("oracle says graspable: %d states; physics holds the target in %d\n", graspable,
              held);
  ASSERT_GE(graspable, 10);
  EXPECT_GE(held, 0.9 * graspable);
}

}  // namespace
}  // namespace nets
