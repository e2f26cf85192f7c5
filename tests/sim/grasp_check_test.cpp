#include "sim/grasp_check.h"

#include <gtest/gtest.h>

#include <set>

#include "sim/renderer.h"
#include "tests/sim/test_scenes.h"
#include "tests/test_paths.h"

namespace sim {
namespace {

TEST(GraspCheck, FindsTheGraspOfALoneCube) {
  World w;
  Renderer r;
  const State s = w.load(testing::scene({testing::object(ShapeType::Cube, 0.5, 0.0)}));
  const auto res = searchTargetGrasps(w, r.render(s), {}, true);
  ASSERT_EQ(res.successes.size(), 1u);
  EXPECT_NEAR(res.successes[0].x, 0.5, 0.03);
}

// The 22 published hard cases are adversarial: no grasp of the target succeeds before a push.
// Where this gripper model disagrees, the case is listed here and reported (the model is not
// tuned to pass): in test04 the target half cube sits in a 26.7 mm channel between four rects;
// the 22 mm fingers fit into it and close across the cube's 45 mm side.
const std::set<std::string> kKnownDisagreements = {"test04"};

TEST(GraspCheck, NoPublishedHardCaseIsGraspableBeforeAPush) {
  const std::string dir = testing_paths::sharedCases("hard");
  if (dir.empty()) GTEST_SKIP() << "../shared/cases not present";
  World w;
  Renderer r;
  GraspSearch search;
  search.max_candidates = 100000;  // exhaustive
  int cases = 0;
  for (const std::string& f : listCaseFiles(dir)) {
    const auto scene = std::make_shared<const Scene>(loadScene(f));
    const State s = w.load(scene);
    const auto res = searchTargetGrasps(w, r.render(s), search, true);
    if (kKnownDisagreements.count(scene->name)) {
      EXPECT_FALSE(res.successes.empty()) << f << " now agrees: drop it from the list";
    } else {
      EXPECT_TRUE(res.exhausted) << f;
      EXPECT_GT(res.tried, 400) << f;
      EXPECT_TRUE(res.successes.empty())
          << f << ": grasp (" << res.successes[0].x << ", " << res.successes[0].y << ", "
          << res.successes[0].theta << ") succeeds";
    }
    ++cases;
  }
  EXPECT_EQ(cases, 22);
}

}  // namespace
}  // namespace sim
