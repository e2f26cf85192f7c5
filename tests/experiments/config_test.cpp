#include "experiments/config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/test_paths.h"

namespace experiments {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, PaperJsonHoldsExactlyTheDefaults) {
  const std::string path = testing_paths::sourceDir() + "/configs/paper.json";
  const Config loaded = loadConfig(path, {});
  EXPECT_EQ(configToJson(loaded), configToJson(Config{}));
  // And it lists every key: the file is the resolved default configuration.
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), configToJson(Config{}));
}

TEST(Config, TestPresetLoads) {
  const Config c = loadConfig(testing_paths::sourceDir() + "/configs/test.json", {});
  EXPECT_LT(c.cases.max_objects, Config{}.cases.max_objects);
}

// The project's grasp gate (configs/fingers.json): the heightmap finger check and no published
// window, everything else the defaults.
TEST(Config, FingersPresetIsTheHeightmapGate) {
  const Config c = loadConfig(testing_paths::sourceDir() + "/configs/fingers.json", {});
  EXPECT_EQ(c.nets.finger_check, "heightmap");
  EXPECT_EQ(c.nets.finger_rows, 11);
  EXPECT_EQ(c.nets.finger_free_px, 35);
  EXPECT_GE(c.nets.window_halve, 1.0);
  EXPECT_GE(c.nets.window_zero, 1.0);
  EXPECT_EQ(c.nets.window, 0);
  EXPECT_TRUE(c.nets.gating);
  Config d = c;
  d.nets = Config{}.nets;
  EXPECT_EQ(configToJson(d), configToJson(Config{}));
}

// configs/fingers_margin.json: the same gate with a pixel of margin across the pads (13 rows).
TEST(Config, FingersMarginPresetWidensOnlyTheRows) {
  const std::string dir = testing_paths::sourceDir() + "/configs/";
  const Config m = loadConfig(dir + "fingers_margin.json", {});
  EXPECT_EQ(m.nets.finger_rows, 13);
  Config f = loadConfig(dir + "fingers.json", {});
  EXPECT_NE(configToJson(f), configToJson(m));
  f.nets.finger_rows = 13;
  EXPECT_EQ(configToJson(f), configToJson(m));
}

TEST(Config, FingersSoftPresetAddsOnlyTheSoftRowsToTheMargin) {
  const std::string dir = testing_paths::sourceDir() + "/configs/";
  const Config s = loadConfig(dir + "fingers_soft.json", {});
  EXPECT_EQ(s.nets.finger_rows, 13);
  EXPECT_EQ(s.nets.finger_rows_soft, 11);
  Config m = loadConfig(dir + "fingers_margin.json", {});
  EXPECT_EQ(m.nets.finger_rows_soft, 0);
  EXPECT_NE(configToJson(m), configToJson(s));
  m.nets.finger_rows_soft = 11;
  m.nets.finger_soft_value = 0.5;
  EXPECT_EQ(configToJson(m), configToJson(s));
}

TEST(Config, SetOverridesAndTypes) {
  const Config c = loadConfig("", {"sim.time_step=0.005", "sim.solver_iterations=20",
                                   "sim.inertia=unit", "seed=77"});
  EXPECT_DOUBLE_EQ(c.sim.time_step, 0.005);
  EXPECT_EQ(c.sim.solver_iterations, 20);
  EXPECT_EQ(c.sim.inertia, "unit");
  EXPECT_EQ(c.seed, 77u);
}

TEST(Config, ErrorsNameTheKey) {
  EXPECT_EQ(errorOf([] { loadConfig("", {"sim.time_stepp=0.01"}); }),
            "--set: unknown key 'sim.time_stepp'");
  EXPECT_EQ(errorOf([] { loadConfig("", {"sim.time_step=0.5"}); }),
            "--set: sim.time_step: 0.5 is out of range (0, 0.02]");
  EXPECT_EQ(errorOf([] { loadConfig("", {"sim.time_step=0"}); }),
            "--set: sim.time_step: 0 is out of range (0, 0.02]");
  EXPECT_EQ(errorOf([] { loadConfig("", {"sim.solver_iterations=2.5"}); }),
            "--set: sim.solver_iterations: expected an integer, got 2.5");
  EXPECT_EQ(errorOf([] { loadConfig("", {"sim.inertia=heavy"}); }),
            "--set: sim.inertia: 'heavy' is not one of computed, unit");
  EXPECT_EQ(errorOf([] { loadConfig("", {"sim.time_step"}); }),
            "--set 'sim.time_step': expected section.key=value");
  EXPECT_EQ(errorOf([] { loadConfig("", {"cases.min_objects=9", "cases.max_objects=6"}); }),
            "--set: cases.max_objects (6) is below cases.min_objects (9)");
  Config c;
  EXPECT_EQ(errorOf([&] { applyJson(c, R"({"sim": {"push_sped": 1}})", "my.json"); }),
            "my.json: unknown key 'sim.push_sped'");
  EXPECT_EQ(errorOf([&] { applyJson(c, R"({"simulator": {}})", "my.json"); }),
            "my.json: unknown key 'simulator'");
  EXPECT_EQ(errorOf([&] { applyJson(c, R"({"sim": {"push_speed": "fast"}})", "my.json"); }),
            "my.json: sim.push_speed: expected a number");
  EXPECT_NE(errorOf([&] { applyJson(c, R"({"sim": )", "my.json"); }).find("my.json: invalid JSON"),
            std::string::npos);
  EXPECT_EQ(errorOf([] { loadConfig("/no/such.json", {}); }), "/no/such.json: cannot open config file");
}

TEST(Config, NestedSectionsAndComments) {
  Config c;
  applyJson(c, R"({"_comment": "x", "cases": {"grasp_search": {"stride": 3}}})", "m.json");
  EXPECT_EQ(c.cases.grasp_search.stride, 3);
}

TEST(Config, DescribeListsEveryKeyWithItsRange) {
  const std::string d = describeConfig();
  EXPECT_NE(d.find("sim.time_step"), std::string::npos);
  EXPECT_NE(d.find("(0, 0.02]"), std::string::npos);
  EXPECT_NE(d.find("cases.grasp_search.max_candidates"), std::string::npos);
}

}  // namespace
}  // namespace experiments
