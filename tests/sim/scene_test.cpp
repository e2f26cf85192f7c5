#include "sim/scene.h"

#include <gtest/gtest.h>

#include "tests/test_paths.h"

namespace sim {
namespace {

std::string errorOf(const std::string& text) {
  try {
    parseScene(text, "cases/x.txt");
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, ParsesPlainAndScientificNumbers) {
  const Scene s = parseScene(
      "cube.urdf 0.3 0.47 0.65 0.5 0.0 0.0225 0 0 0\n"
      "\n"
      "rect 9.1e-01 5.2e-01 1.3e-01 5.412345678901234567e-01 -9.8e-03 2.35e-02 0 0 "
      "-2.123456789012345678e-02\n",
      "cases/x.txt");
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].shape, ShapeType::Cube);
  EXPECT_EQ(s.objects[1].shape, ShapeType::Rect);
  EXPECT_DOUBLE_EQ(s.objects[1].position[0], 0.5412345678901234567);
  EXPECT_DOUBLE_EQ(s.objects[1].rpy[2], -0.02123456789012345678);
  EXPECT_EQ(s.name, "x");
}

TEST(Scene, ErrorsNameFileLineAndField) {
  EXPECT_EQ(errorOf("cube.urdf 0.3 0.4 0.6 0.5 0 0.0225 0 0 0\nsphere.urdf 0.3 0.4 0.6 0.5 0 0.0225 0 0 0\n"),
            "cases/x.txt:2: field shape: unknown shape 'sphere.urdf' (valid: cube, rect, half-cube, "
            "triangle, cylinder, concave, half-cylinder)");
  EXPECT_EQ(errorOf("cube.urdf 0.3 0.4 0.6 0.5 0 0.0225 0 0\n"),
            "cases/x.txt:1: expected 10 fields (shape R G B x y z rx ry rz), found 9");
  EXPECT_EQ(errorOf("cube.urdf 0.3 0.4 0.6 0.5 abc 0.0225 0 0 0\n"),
            "cases/x.txt:1: field y: 'abc' is not a number");
  EXPECT_EQ(errorOf("cube.urdf 0.3 0.4 0.6 0.5 nan 0.0225 0 0 0\n"),
            "cases/x.txt:1: field y: value is nan");
  EXPECT_EQ(errorOf("cube.urdf 0.3 0.4 0.6 0.9 0 0.0225 0 0 0\n"),
            "cases/x.txt:1: field x/y: object at (0.9, 0) is outside the workspace");
  EXPECT_EQ(errorOf("cube.urdf 1.3 0.4 0.6 0.5 0 0.0225 0 0 0\n"),
            "cases/x.txt:1: field R: colour 1.3 is outside [0, 1]");
  EXPECT_EQ(errorOf("cube.urdf 0.3 0.4 0.6 0.5 0 0.5 0 0 0\n"),
            "cases/x.txt:1: field z: 0.5 is not on the table (expected 0..0.3)");
  EXPECT_EQ(errorOf("\n# nothing\n"), "cases/x.txt: no objects (row 0 must be the target)");
  EXPECT_EQ(errorOf("cube.urdf 0.3 0.4 0.6 0.5 0 0.0225 0 0 1e999\n"),
            "cases/x.txt:1: field rz: '1e999' is not a number");
}

TEST(Scene, MissingFileIsAnError) {
  EXPECT_THROW(loadScene("/nonexistent/case.txt"), CaseError);
}

TEST(Scene, WriteThenParseGivesTheSameScene) {
  Scene s;
  ObjectSpec a;
  a.shape = ShapeType::Concave;
  a.rgb = {0.1, 0.2, 0.3};
  a.position = {0.51234567890123456, -0.1, 0.0225};
  a.rpy = {1.5707963267948966, 0, -2.9};
  s.objects = {a, a};
  s.objects[1].shape = ShapeType::HalfCylinder;
  const Scene back = parseScene(formatScene(s), "mem");
  ASSERT_EQ(back.objects.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.objects[i].shape, s.objects[i].shape);
    EXPECT_EQ(back.objects[i].rgb, s.objects[i].rgb);
    EXPECT_EQ(back.objects[i].position, s.objects[i].position);  // bit-exact
    EXPECT_EQ(back.objects[i].rpy, s.objects[i].rpy);
  }
}

TEST(Scene, EveryPublishedCaseParsesAndRoundTrips) {
  int files = 0;
  for (const char* sub : {"hard", "simple", "single"}) {
    const std::string dir = testing_paths::sharedCases(sub);
    if (dir.empty()) GTEST_SKIP() << "../shared/cases not present";
    for (const std::string& f : listCaseFiles(dir)) {
      const Scene s = loadScene(f);
      EXPECT_GE(s.objects.size(), 1u) << f;
      const Scene back = parseScene(formatScene(s), f);
      for (size_t i = 0; i < s.objects.size(); ++i)
        EXPECT_EQ(back.objects[i].position, s.objects[i].position) << f;
      ++files;
    }
  }
  EXPECT_EQ(files, 22 + 10 + 6);
}

TEST(Scene, ShippedCasesParse) {
  const auto files = listCaseFiles(testing_paths::sourceDir() + "/data/cases");
  EXPECT_EQ(files.size(), 20u);
  for (const std::string& f : files) EXPECT_GE(loadScene(f).objects.size(), 5u) << f;
}

}  // namespace
}  // namespace sim
