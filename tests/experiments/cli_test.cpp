#include "experiments/cli.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "experiments/png_io.h"
#include "sim/renderer.h"

namespace experiments {
namespace {

TEST(Cli, Lists) {
  EXPECT_EQ(parseIntList("1,2,16", "threads"), (std::vector<int>{1, 2, 16}));
  EXPECT_EQ(parseDoubleList("0.3,-0.1,0.4,0", "push"), (std::vector<double>{0.3, -0.1, 0.4, 0}));
  EXPECT_EQ(parseRange("5-11", "objects"), (std::pair<int, int>{5, 11}));
  EXPECT_EQ(parseRange("7", "objects"), (std::pair<int, int>{7, 7}));
  try {
    parseIntList("1,x", "threads");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--threads: 'x' is not a number");
  }
  try {  // callers that name the flag with its dashes get them once
    parseIntList("1,x", "--threads");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--threads: 'x' is not a number");
  }
  EXPECT_THROW(parseIntList("2.5", "threads"), std::invalid_argument);
  EXPECT_THROW(parseRange("9-5", "objects"), std::invalid_argument);
}

TEST(Cli, WritesTheObservationImages) {
  auto scene = std::make_shared<sim::Scene>();
  sim::ObjectSpec o;
  o.position = {0.5, 0.0, 0.0225};
  scene->objects = {o};
  const sim::Observation obs = sim::Renderer().render(sim::stateFromScene(scene));
  const auto dir = (std::filesystem::temp_directory_path() / "moretree_cli_test").string();
  makeOutputDir(dir);
  writeObservation(obs, dir, "x_");
  const PngImage mask = readPng(dir + "/x_mask.png");
  ASSERT_EQ(mask.width, 224);
  EXPECT_EQ(mask.pixels, obs.mask);  // object ids exactly
  const PngImage color = readPng(dir + "/x_color.png");
  EXPECT_EQ(color.pixels, obs.color);
  for (const char* f : {"x_height.png", "x_height_1e-4m.png", "x_mask_vis.png"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
}

}  // namespace
}  // namespace experiments
