#include "engine/tree.h"

#include <gtest/gtest.h>

#include <cmath>

namespace engine {
namespace {

TEST(Formulas, UctMatchesHandComputedValues) {
  // Q = 0.5, N(s) = 10, N(s,a) = 2, C = 2: 0.5 + 2 sqrt(ln 10 / 2) = 0.5 + 2 * 1.07298 = 2.64596.
  EXPECT_NEAR(uctScore(0.5, 10, 2, 2.0), 2.645966, 1e-5);
  // C = 0 picks by Q alone.
  EXPECT_DOUBLE_EQ(uctScore(0.3, 10, 2, 0.0), 0.3);
  // An unvisited edge is tried first.
  EXPECT_TRUE(std::isinf(uctScore(0.0, 10, 0, 2.0)));
  // The published code's sqrt(2) * sqrt(2 ln N / n) is C = 2.
  EXPECT_NEAR(uctScore(0, 7, 3, 2.0), std::sqrt(2.0) * std::sqrt(2 * std::log(7.0) / 3), 1e-12);
}

TEST(Formulas, MeanOfBestM) {
  const std::vector<float> r = {1.2f, 0.6f, 0.3f, 0.0f};
  EXPECT_NEAR(meanBestM(r, 1), 1.2, 1e-6);
  EXPECT_NEAR(meanBestM(r, 2), 0.9, 1e-6);
  EXPECT_NEAR(meanBestM(r, 10), 0.525, 1e-6);  // fewer than m: the mean of all
  EXPECT_EQ(meanBestM({}, 10), 0.0);
}

TEST(Formulas, MoreSelectionAndFinalChoice) {
  const std::vector<float> r = {1.2f, 0.6f, 0.3f, 0.1f};
  // (3): (q_p + best 3) / N = (0.4 + 2.1) / 5 = 0.5.
  EXPECT_NEAR(moreScore(0.4, r, 3, 5), 0.5, 1e-6);
  // A new child: N = 1, no results: its prior.
  EXPECT_NEAR(moreScore(0.7, {}, 3, 1), 0.7, 1e-12);
  // (4): q_p + max r.
  EXPECT_NEAR(moreFinal(0.4, r), 1.6, 1e-6);
  EXPECT_NEAR(moreFinal(0.4, {}), 0.4, 1e-12);
}

TEST(Formulas, TerminalReward) {
  EXPECT_NEAR(terminalReward(0.9, 0.8, 0.2), 1.18, 1e-12);
  EXPECT_NEAR(terminalReward(0.5, 0.8, 0.2), 0.1, 1e-12);
  EXPECT_NEAR(terminalReward(1.3, 0.8, 0.2), 1.2, 1e-12);  // clipped: eta = 1.2
  EXPECT_NEAR(terminalReward(-0.1, 0.8, 0.2), 0.0, 1e-12);
}

TEST(Tree, ResultsStaySortedAndCapped) {
  Node n;
  for (float r : {0.2f, 0.9f, 0.1f, 0.5f, 0.7f}) Tree::addResult(n, r, 3);
  ASSERT_EQ(n.results.size(), 3u);
  EXPECT_FLOAT_EQ(n.results[0], 0.9f);
  EXPECT_FLOAT_EQ(n.results[1], 0.7f);
  EXPECT_FLOAT_EQ(n.results[2], 0.5f);
  EXPECT_EQ(n.results_seen, 5);
}

TEST(Tree, ChildrenAreContiguous) {
  Tree t;
  t.reset(sim::State());
  std::vector<PushCandidate> pushes(3);
  const int first = t.addChildren(0, pushes, {0.1f, 0.2f, 0.3f}, 1);
  EXPECT_EQ(first, 1);
  EXPECT_EQ(t.node(0).num_children, 3);
  const int second = t.addChildren(2, std::vector<PushCandidate>(2), {}, 0);
  EXPECT_EQ(second, 4);
  EXPECT_EQ(t.node(5).parent, 2);
  EXPECT_EQ(t.node(5).depth, 2);
  EXPECT_FLOAT_EQ(t.node(3).prior, 0.3f);
  EXPECT_EQ(t.node(3).visits, 1);
  EXPECT_NE(t.toDot(10).find("digraph"), std::string::npos);
}

}  // namespace
}  // namespace engine
