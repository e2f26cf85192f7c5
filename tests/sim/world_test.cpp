#include "sim/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "sim/random_push.h"
#include "sim/renderer.h"
#include "tests/sim/test_scenes.h"
#include "tests/test_paths.h"

namespace sim {
namespace {

using testing::object;

std::shared_ptr<const Scene> clutter() {
  const std::string dir = testing_paths::sharedCases("hard");
  if (!dir.empty()) return std::make_shared<const Scene>(loadScene(dir + "/test22.txt"));
  return std::make_shared<const Scene>(loadScene(testing_paths::sourceDir() + "/data/cases/case000.txt"));
}

TEST(World, LoadedCaseRestsWhereItWasPlaced) {
  World w;
  auto sc = clutter();
  const State s = w.load(sc);
  for (int i = 0; i < s.numObjects(); ++i) {
    const Pose p = s.pose(i);
    EXPECT_NEAR(p.x, sc->objects[i].position[0], 0.002) << i;
    EXPECT_NEAR(p.y, sc->objects[i].position[1], 0.002) << i;
    EXPECT_NEAR(p.z, 0.0225, 0.002) << i;
  }
}

TEST(World, RestoreAndPushIsBitIdenticalInOneWorldAndAcrossWorlds) {
  World a, b;
  const State s = a.load(clutter());
  std::mt19937_64 rng(3);
  for (int k = 0; k < 5; ++k) {
    a.restore(s);
    const auto push = randomValidPush(a, rng);
    ASSERT_TRUE(push);
    a.push(s, *push);
    const State first = a.state();
    // Unrelated work in between must not matter.
    a.push(s, {0.30, -0.2, 0.40, -0.2});
    a.push(s, *push);
    EXPECT_EQ(a.state(), first) << "push " << k << " differs in the same world";
    // A second world that was used for another scene before.
    b.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0)}));
    b.push(s, *push);
    EXPECT_EQ(b.state(), first) << "push " << k << " differs across worlds";
  }
}

// The best of k random pushes by a score of the state they lead to: the world ends in the
// state of the highest score, each candidate's push simulated from the same start.
TEST(World, PushBestOfRandomKeepsTheBestScoredState) {
  World w;
  const State s = w.load(testing::scene({object(ShapeType::Cube, 0.50, 0.0), object(ShapeType::Cube, 0.45, 0.05),
                                         object(ShapeType::Rect, 0.55, -0.05, 0.3)}));
  auto targetX = [](const World& x) -> std::optional<double> { return x.state().pose(0).x; };
  // The candidates the same seed draws, one by one from s.
  std::mt19937_64 rng(11), again(11);
  double best = -1;
  std::vector<State> seen;
  for (int k = 0; k < 4; ++k) {
    w.restore(s);
    const auto push = randomValidPush(w, again);
    ASSERT_TRUE(push);
    w.push(*push);
    seen.push_back(w.state());
    best = std::max(best, w.state().pose(0).x);
  }
  w.restore(s);
  long long simulated = 0;
  ASSERT_TRUE(pushBestOfRandom(w, rng, 4, targetX, &simulated));
  EXPECT_EQ(simulated, 4);
  EXPECT_DOUBLE_EQ(w.state().pose(0).x, best);
  EXPECT_NE(std::find(seen.begin(), seen.end(), w.state()), seen.end());
  // No candidate: false, and the world as it was.
  w.restore(s);
  EXPECT_FALSE(pushBestOfRandom(w, rng, 3, [](const World&) -> std::optional<double> { return std::nullopt; }));
  EXPECT_EQ(w.state(), s);
}

TEST(World, PushUntilLeaningFindsATippedSlabOrLeavesTheWorldAsItWas) {
  // A row of standing slabs (half-cubes, 22.5 mm thick) 1.5 mm apart: pushes tip them onto
  // each other.
  std::vector<ObjectSpec> row;
  for (int k = 0; k < 5; ++k) row.push_back(object(ShapeType::HalfCube, 0.45 + 0.024 * k, 0.0));
  World w;
  w.load(testing::scene(row));
  std::mt19937_64 rng(3);
  long long simulated = 0;
  const int j = pushUntilLeaning(w, rng, 400, kLeaningDegrees, &simulated);
  ASSERT_GE(j, 0) << "no push of " << simulated << " tipped a slab";
  EXPECT_GE(simulated, 1);
  EXPECT_LE(simulated, 400);
  const State after = w.state();
  EXPECT_GT(leanDegrees(after.pose(j)), kLeaningDegrees);
  for (int i = 0; i < after.numObjects(); ++i) EXPECT_LE(leanDegrees(after.pose(i)), leanDegrees(after.pose(j))) << i;
  // A lone cube slides but never tips: -1 after every try, and the world as it was.
  const State lone = w.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0)}));
  simulated = 0;
  EXPECT_EQ(pushUntilLeaning(w, rng, 20, kLeaningDegrees, &simulated), -1);
  EXPECT_EQ(simulated, 20);
  EXPECT_EQ(w.state(), lone);
}

TEST(World, FailedGraspStateGoesOnFromTheFirstGraspThatFailsAndMovesSomething) {
  World w;
  const State s = w.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Cube, 0.5, 0.07),
                                         object(ShapeType::Cube, 0.36, 0.0)}));
  // The free descents on the target: all on it, none colliding, the one across the neighbour
  // (theta = pi / 2 at the target's centre) not among them.
  const std::vector<Grasp> free = freeTargetGrasps(w, Renderer(w.config().workspace).render(s), 2, 16);
  ASSERT_FALSE(free.empty());
  for (const Grasp& g : free) {
    EXPECT_LT(w.graspDescentCollision(g), 0);
    EXPECT_LT(std::max(std::abs(g.x - 0.5), std::abs(g.y)), 0.0235);  // within the 45 mm cube, a pixel's centre
  }
  // In order: a colliding descent (skipped, not run), an empty close beside the target (moves
  // nothing), the neighbour lifted instead (the target stays inside): the third is the one.
  const std::vector<Grasp> cands = {{0.5, 0.0, M_PI / 2}, {0.5, -0.06, 0.0}, {0.5, 0.07, 0.0}};
  long long run = 0;
  EXPECT_EQ(failedGraspState(w, cands, 1, &run), -1);  // only one may run: the empty close
  EXPECT_EQ(run, 1);
  EXPECT_EQ(w.state(), s);
  run = 0;
  ASSERT_EQ(failedGraspState(w, cands, 8, &run), 2);
  EXPECT_EQ(run, 2);
  const State after = w.state();
  EXPECT_GT(after.pose(1).x, w.config().workspace.x_max);  // set down outside
  EXPECT_NEAR(after.pose(0).x, 0.5, 1e-3);
  // From there no candidate fails that way any more (the neighbour is gone): -1, as it was.
  EXPECT_EQ(failedGraspState(w, {{0.5, 0.07, 0.0}, {0.5, -0.06, 0.0}}, 8), -1);
  EXPECT_EQ(w.state(), after);
}

TEST(World, WithTargetSwapsTheRowsAndKeepsTheColoursInPlace) {
  ObjectSpec a = object(ShapeType::Cube, 0.45, 0.0), b = object(ShapeType::Rect, 0.55, 0.05, 0.3);
  a.rgb = {78 / 255.0, 121 / 255.0, 167 / 255.0};
  b.rgb = {0.9, 0.5, 0.2};
  World w;
  const State s = w.load(testing::scene({a, b}));
  EXPECT_EQ(withTarget(s, 0), s);
  const State t = withTarget(s, 1);
  ASSERT_EQ(t.numObjects(), 2);
  EXPECT_NE(t.scene(), s.scene());
  EXPECT_EQ(t.scene()->name, "test-target1");
  EXPECT_EQ(t.scene()->objects[0].shape, ShapeType::Rect);
  EXPECT_EQ(t.scene()->objects[1].shape, ShapeType::Cube);
  EXPECT_EQ(t.scene()->objects[0].rgb, a.rgb);  // the target is still the blue one
  EXPECT_EQ(t.scene()->objects[1].rgb, b.rgb);
  EXPECT_DOUBLE_EQ(t.pose(0).x, s.pose(1).x);
  EXPECT_DOUBLE_EQ(t.pose(1).y, s.pose(0).y);
  // Restored, the world holds the rect as its target where it stood.
  w.restore(t);
  const State back = w.state();
  EXPECT_EQ(back.scene(), t.scene());
  EXPECT_NEAR(back.pose(0).x, 0.55, 1e-4);
  EXPECT_NEAR(back.pose(1).x, 0.45, 1e-4);
  EXPECT_THROW(withTarget(s, 2), std::out_of_range);
  EXPECT_THROW(withTarget(s, -1), std::out_of_range);
}

TEST(World, PushingALoneCubeMovesItThePushLessTheContactOffset) {
  World w;
  w.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0)}));
  // The tip (radius 0.015) meets the cube's face (at x = 0.4775) after 0.0125 m.
  const PushReport r = w.push({0.45, 0.0, 0.55, 0.0});
  EXPECT_FALSE(r.start_blocked);
  EXPECT_FALSE(r.failed());
  EXPECT_TRUE(r.settled);
  ASSERT_EQ(r.moved, std::vector<int>{0});
  const Pose p = w.state().pose(0);
  EXPECT_NEAR(p.x - 0.5, 0.1 - 0.0125, 0.005);
  EXPECT_NEAR(p.y, 0.0, 0.003);
  EXPECT_NEAR(p.z, 0.0225, 0.001);
  // Upright: the body's z axis still points up.
  const double up = 1 - 2 * (p.qx * p.qx + p.qy * p.qy);
  EXPECT_GT(up, std::cos(0.02));
  EXPECT_GT(r.peak_force, 0.0);
}

TEST(World, PushingTheTargetOffTheEdgeFails) {
  World w;
  w.load(testing::scene({object(ShapeType::Cube, 0.70, 0.0), object(ShapeType::Cube, 0.4, 0.0)}));
  const PushReport r = w.push({0.64, 0.0, 0.74, 0.0});
  EXPECT_TRUE(r.target_left);
  EXPECT_TRUE(r.failed());
  EXPECT_EQ(r.left_workspace, std::vector<int>{0});
  // The same push on a non-target object is no failure.
  World v;
  v.load(testing::scene({object(ShapeType::Cube, 0.4, 0.0), object(ShapeType::Cube, 0.70, 0.0)}));
  const PushReport q = v.push({0.64, 0.0, 0.74, 0.0});
  EXPECT_EQ(q.left_workspace, std::vector<int>{1});
  EXPECT_FALSE(q.failed());
}

TEST(World, GatherPacksBlocksAgainstTheTarget) {
  World w;
  w.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Cube, 0.5, 0.1),
                         object(ShapeType::Cube, 0.6, 0.0)}));
  const State s = w.gather(0.5, 0.0, 6.0, 160);
  EXPECT_NEAR(s.pose(0).x, 0.5, 0.01);  // the target is not pulled
  for (int i = 1; i < 3; ++i) {
    const Pose p = s.pose(i);
    EXPECT_LT(std::hypot(p.x - 0.5, p.y), 0.055) << i;  // touching (0.045 apart) or nearly
    EXPECT_NEAR(p.z, 0.0225, 0.001) << i;
  }
  EXPECT_EQ(s.speed(1), 0.0);
}

TEST(World, APushStartingInsideAnObjectIsRefused) {
  World w;
  const State s = w.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0)}));
  EXPECT_TRUE(w.tipBlocked(0.5, 0.0));
  EXPECT_FALSE(w.tipBlocked(0.45, 0.0));
  const PushReport r = w.push({0.5, 0.0, 0.6, 0.0});
  EXPECT_TRUE(r.start_blocked);
  EXPECT_EQ(r.steps, 0);
  EXPECT_EQ(w.state(), s);
}

// The cube's widest extent (its diagonal, 0.064 m) fits the opening (0.07 m as the published
// code models the 2F-85; the hardware's stroke is 0.085 m), so every orientation holds.
TEST(World, GraspAcrossAnIsolatedCubeSucceedsAtEveryOrientation) {
  World w;
  const State s = w.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0, 0.3)}));
  for (int k = 0; k < 16; ++k) {
    const double theta = 2 * M_PI * k / 16;
    const GraspReport r = w.grasp({0.5, 0.0, theta});
    EXPECT_EQ(r.outcome, GraspOutcome::Success) << "theta " << theta << ": " << graspOutcomeName(r.outcome);
    EXPECT_EQ(r.lifted, std::vector<int>{0});
    EXPECT_GT(r.finger_gap, 0.04);  // the cube is between the fingers
    EXPECT_NEAR(r.depth, 0.005, 1e-3);  // 0.04 below the top, above the table
    EXPECT_EQ(w.state(), s) << "a grasp leaves the state as it was";
  }
}

// A cylinder squeezed across at any orientation and up to 6 mm off its axis is held: the pads'
// rolling and spinning friction (their contact patch) keep it from swinging out about the one
// contact point Bullet keeps on each side. Without them (rolling friction 0, the sessions
// before 23) some of these grasps drop it, a millimetre from ones that hold.
TEST(World, ASqueezedCylinderHoldsAtEveryOrientationAndOffset) {
  auto held = [](const SimConfig& cfg) {
    World w(cfg);
    w.load(testing::scene({object(ShapeType::Cylinder, 0.5, 0.0, 0.3)}));
    int ok = 0;
    for (int k = 0; k < 16; ++k)
      for (int mm = -6; mm <= 6; ++mm) {
        const double theta = 2 * M_PI * k / 16, d = 0.001 * mm;
        ok += w.grasp({0.5 - d * std::sin(theta), d * std::cos(theta), theta}).success();
      }
    return ok;
  };
  EXPECT_EQ(held(SimConfig{}), 16 * 13);
  SimConfig bare;
  bare.finger_rolling_friction = 0;
  EXPECT_LT(held(bare), 16 * 13);
}

// Every shape alone can be picked up; a round one from (nearly) every direction.
TEST(World, EveryShapeCanBeGraspedAlone) {
  World w;
  for (int s = 0; s < kNumShapes; ++s) {
    const auto shape = static_cast<ShapeType>(s);
    w.load(testing::scene({object(shape, 0.5, 0.0)}));
    const ShapeGeometry& g = shapeGeometry(shape);
    // Centred on the centre of mass, which for the arch lies in its solid back.
    const double cx = 0.5 + g.centroid[0], cy = g.centroid[1];
    int ok = 0;
    for (int k = 0; k < 16; ++k) ok += w.grasp({cx, cy, M_PI * k / 8}).success();
    EXPECT_GE(ok, 1) << shapeName(shape);
    if (shape == ShapeType::Cylinder || shape == ShapeType::Cube) {
      EXPECT_GE(ok, 14) << shapeName(shape);
    }
  }
}

TEST(World, ARectFitsTheOpeningOnlyAcrossItsShortSide) {
  World w;
  w.load(testing::scene({object(ShapeType::Rect, 0.5, 0.0)}));  // 0.045 (x) by 0.090 (y)
  EXPECT_TRUE(w.grasp({0.5, 0.0, 0.0}).success());               // closing across x
  const GraspReport along = w.grasp({0.5, 0.0, M_PI / 2});       // 0.090 > the opening
  EXPECT_EQ(along.outcome, GraspOutcome::CollisionOnDescent);
  EXPECT_EQ(along.collided_object, 0);
}

TEST(World, GraspOfNothingIsEmptyAndIntoANeighbourCollides) {
  World w;
  w.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Cube, 0.5, 0.07)}));
  // Centred beside the target: the fingers close on nothing.
  EXPECT_EQ(w.grasp({0.5, -0.06, 0.0}).outcome, GraspOutcome::Empty);
  // With the hardware's full stroke as well.
  SimConfig wide;
  wide.gripper_opening = 0.085;
  wide.finger_thickness = 0.02;
  World v(wide);
  v.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0, 0.5)}));
  for (int k = 0; k < 8; ++k) EXPECT_TRUE(v.grasp({0.5, 0.0, M_PI * k / 8}).success()) << k;
  // Closing along y: a finger comes down on the neighbour.
  const GraspReport r = w.grasp({0.5, 0.0, M_PI / 2});
  EXPECT_EQ(r.outcome, GraspOutcome::CollisionOnDescent);
  EXPECT_EQ(r.collided_object, 1);
}

TEST(World, AGraspClosingOnTwoTouchingObjectsFails) {
  World w;
  // Two half cubes side by side along x (each 0.0225 thick), 0.046 m together.
  w.load(testing::scene({object(ShapeType::HalfCube, 0.5, 0.0), object(ShapeType::HalfCube, 0.523, 0.0)}));
  const GraspReport r = w.grasp({0.5115, 0.0, 0.0});
  EXPECT_FALSE(r.success());
  EXPECT_EQ(r.outcome, GraspOutcome::WrongObject);
  // The target alone, closing along y where nothing else is near, succeeds.
  EXPECT_TRUE(w.grasp({0.5, 0.0, M_PI / 2}).success());
}

// A failed grasp leaves the scene as the hand left it: a lifted neighbour is set down outside
// the workspace (not counted as pushed out later), and a grasp that moved nothing says so.
TEST(World, AFailedGraspSetsWhatItLiftedDownOutsideTheWorkspace) {
  World w;
  const State s = w.load(testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Cube, 0.5, 0.07),
                                         object(ShapeType::Cube, 0.36, 0.0)}));
  const Workspace& ws = w.config().workspace;
  State after;
  // Centred on the neighbour at y = 0.07: it is lifted instead of the target.
  const GraspReport r = w.grasp({0.5, 0.07, 0.0}, &after);
  ASSERT_EQ(r.outcome, GraspOutcome::WrongObject);
  EXPECT_EQ(r.lifted, std::vector<int>{1});
  EXPECT_EQ(w.state(), s);  // the world itself is as it was
  EXPECT_EQ(r.moved, std::vector<int>{1});
  const Pose set = after.pose(1);
  EXPECT_GT(set.x, ws.x_max);
  EXPECT_NEAR(set.z, 0.0225, 0.002);  // resting on the table, on a face
  EXPECT_LT(leanDegrees(set), 1.0);
  for (int i : {0, 2}) {
    EXPECT_NEAR(after.pose(i).x, s.pose(i).x, 1e-3) << i;
    EXPECT_NEAR(after.pose(i).y, s.pose(i).y, 1e-3) << i;
  }
  // A second one is set down beside the first, not on it.
  State twice;
  w.restore(after);
  ASSERT_EQ(w.grasp({0.36, 0.0, 0.0}, &twice).outcome, GraspOutcome::WrongObject);
  EXPECT_GT(twice.pose(2).x, twice.pose(1).x + 0.1);
  EXPECT_NEAR(twice.pose(1).x, set.x, 1e-3);
  // A push from that state does not count the set-down objects as leaving the workspace.
  w.restore(twice);
  const PushReport p = w.push({0.5, -0.08, 0.5, 0.02});
  EXPECT_TRUE(p.left_workspace.empty());
  EXPECT_FALSE(p.moved.empty());
  // Beside the target, closing on nothing: nothing moves.
  State empty;
  w.restore(s);
  ASSERT_EQ(w.grasp({0.5, -0.06, 0.0}, &empty).outcome, GraspOutcome::Empty);
  EXPECT_TRUE(empty.valid());
  EXPECT_NEAR(empty.pose(0).x, s.pose(0).x, 1e-3);
  // A collision on the way down (a finger on the neighbour) stops before anything moves.
  State hit;
  ASSERT_EQ(w.grasp({0.5, 0.0, M_PI / 2}, &hit).outcome, GraspOutcome::CollisionOnDescent);
  EXPECT_EQ(hit, s);
  EXPECT_TRUE(w.grasp({0.5, 0.0, M_PI / 2}, &hit).moved.empty());
}

}  // namespace
}  // namespace sim
