// The `moretree` subcommands: one file each, dispatched by main.cpp.
#pragma once

#include <string>
#include <vector>

namespace experiments {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  ///< argv[0] is the subcommand's name
};

int runDemo(int argc, char** argv);   // cmd_demo.cpp
int runSim(int argc, char** argv);    // cmd_sim.cpp
int runCases(int argc, char** argv);  // cmd_cases.cpp
int runInfo(int argc, char** argv);   // cmd_info.cpp
int runConfig(int argc, char** argv); // cmd_config.cpp
int runSolve(int argc, char** argv);  // cmd_solve.cpp
int runBench(int argc, char** argv);  // cmd_bench.cpp
int runCollect(int argc, char** argv); // cmd_collect.cpp
int runNets(int argc, char** argv);    // cmd_nets.cpp
int runTrain(int argc, char** argv);   // cmd_train.cpp
int runEval(int argc, char** argv);    // cmd_eval.cpp (the grid; `eval gpn` below)
int evalGpnCommand(int argc, char** argv);  // cmd_train.cpp
int evalPpnCommand(int argc, char** argv);  // cmd_train.cpp
int runTables(int argc, char** argv);  // cmd_eval.cpp
int runSweep(int argc, char** argv);   // cmd_sweep.cpp
int runExport(int argc, char** argv);  // cmd_export.cpp
int simBenchCommand(int argc, char** argv);  // cmd_sim.cpp (`sim bench`, also run by `bench all`)
int runRobot(int argc, char** argv);   // cmd_robot.cpp
int benchKernels(int argc, char** argv);  // cmd_bench_kernels.cpp (`bench kernels`, also run by `bench all`)

/// Every subcommand, in the order `moretree --help` lists them.
const std::vector<Command>& commands();

}  // namespace experiments
