#include "sim/state.h"

#include <gtest/gtest.h>

#include <cmath>

#include <unordered_set>

#include "tests/sim/test_scenes.h"

namespace sim {
namespace {

using testing::object;

TEST(State, PoseOfTheOriginNotTheCentreOfMass) {
  // The triangle's centre of mass is 7.5 mm from its origin along its x axis.
  auto sc = testing::scene({object(ShapeType::Triangle, 0.5, 0.1, M_PI / 2)});
  const State s = stateFromScene(sc);
  EXPECT_NEAR(s.data()[0], 0.5, 1e-6);
  EXPECT_NEAR(s.data()[1], 0.1 + 0.0075, 1e-6);
  const Pose p = s.pose(0);
  EXPECT_NEAR(p.x, 0.5, 1e-6);
  EXPECT_NEAR(p.y, 0.1, 1e-6);
  EXPECT_NEAR(p.z, 0.0225, 1e-6);
}

TEST(State, LeanIsTheAngleToTheNearestAxis) {
  auto about = [](double ax, double ay, double az, double deg) {
    const double n = std::sqrt(ax * ax + ay * ay + az * az), h = deg * M_PI / 360.0;
    Pose p;
    p.qx = ax / n * std::sin(h), p.qy = ay / n * std::sin(h), p.qz = az / n * std::sin(h), p.qw = std::cos(h);
    return leanDegrees(p);
  };
  EXPECT_NEAR(leanDegrees(Pose{}), 0.0, 1e-9);
  EXPECT_NEAR(about(0, 0, 1, 73), 0.0, 1e-9);   // turned about the vertical: still on its face
  EXPECT_NEAR(about(1, 0, 0, 30), 30.0, 1e-9);  // tipped 30 degrees
  EXPECT_NEAR(about(0, 1, 0, 120), 30.0, 1e-9);  // past its side by 30
  EXPECT_NEAR(about(1, 0, 0, 90), 0.0, 1e-9);   // on its side: resting on a face
  EXPECT_NEAR(about(1, 0, 0, 45), 45.0, 1e-9);  // on an edge
  // A cube on its corner: the vertical along a body diagonal.
  EXPECT_NEAR(about(1, -1, 0, std::acos(1 / std::sqrt(3.0)) * 180 / M_PI), std::acos(1 / std::sqrt(3.0)) * 180 / M_PI,
              1e-6);
}

TEST(State, HashAndEqualityFollowContents) {
  auto sc = testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Rect, 0.6, 0.0)});
  const State a = stateFromScene(sc);
  const State b = a;  // copies share the scene
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.hash(), b.hash());
  std::vector<float> d = a.data();
  d[0] = std::nextafter(d[0], 1.0f);
  const State c(sc, d);
  EXPECT_NE(a, c);
  EXPECT_NE(a.hash(), c.hash());
  std::unordered_set<State, StateHash> set{a, b, c};
  EXPECT_EQ(set.size(), 2u);
}

}  // namespace
}  // namespace sim
