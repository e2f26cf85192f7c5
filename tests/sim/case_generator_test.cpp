#include "sim/case_generator.h"

#include <gtest/gtest.h>

#include "sim/renderer.h"
#include "sim/world.h"
#include "tests/test_paths.h"

namespace sim {
namespace {

TEST(CaseGenerator, DeterministicAdversarialAndInRange) {
  CaseGeneratorConfig gen;
  gen.min_objects = 5;
  gen.max_objects = 8;
  SimConfig sim;
  for (int i = 0; i < 3; ++i) {
    const GeneratedCase a = generateCase(42, i, gen, sim);
    const GeneratedCase b = generateCase(42, i, gen, sim);
    EXPECT_EQ(formatScene(a.scene), formatScene(b.scene)) << "case " << i;
    EXPECT_GE(a.scene.objects.size(), 5u);
    EXPECT_LE(a.scene.objects.size(), 8u);
    EXPECT_TRUE(a.check.successes.empty());
    EXPECT_TRUE(a.check.exhausted);
    // Written and read back, it is still adversarial.
    World w(sim);
    Renderer r;
    const State s = w.load(std::make_shared<const Scene>(parseScene(formatScene(a.scene), "gen")));
    GraspSearch exhaustive;
    exhaustive.max_candidates = 100000;
    EXPECT_TRUE(searchTargetGrasps(w, r.render(s), exhaustive, true).successes.empty()) << "case " << i;
  }
  EXPECT_NE(formatScene(generateCase(42, 0, gen, sim).scene), formatScene(generateCase(43, 0, gen, sim).scene));
}

// The committed default set (data/cases, seed 1) is adversarial under the current simulator.
TEST(CaseGenerator, ShippedCasesAreAdversarial) {
  World w;
  Renderer r;
  GraspSearch exhaustive;
  exhaustive.max_candidates = 100000;
  for (const std::string& f : listCaseFiles(testing_paths::sourceDir() + "/data/cases")) {
    const State s = w.load(std::make_shared<const Scene>(loadScene(f)));
    EXPECT_TRUE(searchTargetGrasps(w, r.render(s), exhaustive, true).successes.empty()) << f;
  }
}

TEST(CaseGenerator, QuaternionToRpyInvertsTheCaseConvention) {
  // Rz(0.7) * Ry(0.2) * Rx(-0.4) as a quaternion, by hand.
  const double r = -0.4, p = 0.2, y = 0.7;
  const double cr = cos(r / 2), sr = sin(r / 2), cp = cos(p / 2), sp = sin(p / 2),
               cy = cos(y / 2), sy = sin(y / 2);
  const double qw = cr * cp * cy + sr * sp * sy, qx = sr * cp * cy - cr * sp * sy,
               qy = cr * sp * cy + sr * cp * sy, qz = cr * cp * sy - sr * sp * cy;
  const auto rpy = quatToRpy(qx, qy, qz, qw);
  EXPECT_NEAR(rpy[0], r, 1e-12);
  EXPECT_NEAR(rpy[1], p, 1e-12);
  EXPECT_NEAR(rpy[2], y, 1e-12);
}

}  // namespace
}  // namespace sim
